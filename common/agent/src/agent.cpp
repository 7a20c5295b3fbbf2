#include "mkp/agent/agent.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace mkp::agent {

void rejectOptions(const std::string& agent_name, const std::vector<std::string>& args) {
  for (const auto& arg : args) {
    if (arg != "--")
      throw std::invalid_argument(
          fmt::format("{} takes no agent options, got {}", agent_name, arg));
  }
}

void Output::replaceWaypoints(const std::vector<std::pair<double, double>>& points) {
  if (points.size() > bb::kMaxWaypoints) {
    throw std::invalid_argument(fmt::format("{} intermediate targets proposed, at most {}",
                                            points.size(), bb::kMaxWaypoints));
  }
  proposals.waypoint_op = static_cast<std::uint32_t>(bb::WaypointOp::kReplace);
  proposals.waypoint_count = static_cast<std::uint32_t>(points.size());
  proposals.waypoint_heading_mask = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    proposals.waypoints[i][0] = points[i].first;
    proposals.waypoints[i][1] = points[i].second;
  }
}

void Output::addWaypoint(double x, double y) {
  proposals.waypoint_op = static_cast<std::uint32_t>(bb::WaypointOp::kAdd);
  proposals.waypoint_count = 1;
  proposals.waypoint_heading_mask = 0;
  proposals.waypoints[0][0] = x;
  proposals.waypoints[0][1] = y;
}

void Output::clearWaypoints() {
  proposals.waypoint_op = static_cast<std::uint32_t>(bb::WaypointOp::kClear);
  proposals.waypoint_count = 0;
  proposals.waypoint_heading_mask = 0;
}

void Output::setWaypointHeading(std::size_t i, double heading_rad) {
  if (i >= proposals.waypoint_count) {
    throw std::invalid_argument(fmt::format("a trunk heading for intermediate target {} of {}", i,
                                            proposals.waypoint_count));
  }
  proposals.waypoint_headings[i] = heading_rad;
  proposals.waypoint_heading_mask |= 1U << i;
}

void Output::setSpot(double x, double y) {
  proposals.spot_op = static_cast<std::uint32_t>(bb::SpotOp::kSet);
  proposals.spot[0] = x;
  proposals.spot[1] = y;
  proposals.spot_heading_set = 0;
}

void Output::setSpotHeading(double heading_rad) {
  if (proposals.spot_op != static_cast<std::uint32_t>(bb::SpotOp::kSet))
    throw std::invalid_argument("a trunk heading for the spot before setSpot");
  proposals.spot_heading = heading_rad;
  proposals.spot_heading_set = 1;
}

void Output::clearSpot() {
  proposals.spot_op = static_cast<std::uint32_t>(bb::SpotOp::kClear);
  proposals.spot_heading_set = 0;
}

void Output::requestCone(double eps_rad) {
  proposals.cone_request = 1;
  proposals.cone_eps = eps_rad;
}

}  // namespace mkp::agent
