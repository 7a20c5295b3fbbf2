#include "resume.hpp"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace mkp::server {

ResumePoint readResumePoint(const std::filesystem::path& trajectory,
                            const bb::DynamicState& initial) {
  std::ifstream in(trajectory, std::ios::binary);
  if (!in)
    throw std::runtime_error(fmt::format("cannot resume: {} cannot be read", trajectory.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  ResumePoint rp{initial, 0, 0};
  std::size_t start = 0;
  for (std::size_t nl = text.find('\n'); nl != std::string::npos; nl = text.find('\n', start)) {
    const std::string line = text.substr(start, nl - start);
    rp.lines += 1;
    try {
      const auto j = nlohmann::json::parse(line);
      auto& s = rp.state;
      s.tick = j.at("tick").get<std::uint64_t>();
      s.x = j.at("x").get<double>();
      s.y = j.at("y").get<double>();
      s.theta = j.at("theta").get<double>();
      s.z = j.at("z").get<double>();
      s.alpha = j.at("alpha").get<double>();
      s.beta = j.at("beta").get<double>();
      s.theta_b = j.at("theta_b").get<double>();
      s.eps = j.at("eps").get<double>();
      s.waypoint_active = j.at("waypoint").get<std::uint32_t>();
      s.still_ticks = j.at("still").get<std::uint32_t>();
      if (j.contains("target")) {
        const auto& t = j.at("target");
        for (int i = 0; i < 3; ++i) s.target[i] = t.at(i).get<double>();
        const auto& w = j.at("waypoints");
        if (w.size() > bb::kMaxWaypoints) throw std::runtime_error("too many waypoints");
        s.waypoint_count = static_cast<std::uint32_t>(w.size());
        s.waypoint_heading_mask = 0;
        for (std::size_t i = 0; i < w.size(); ++i) {
          s.waypoints[i][0] = w.at(i).at(0).get<double>();
          s.waypoints[i][1] = w.at(i).at(1).get<double>();
          if (w.at(i).size() > 2) {  // [x, y, trunk heading]
            s.waypoint_headings[i] = w.at(i).at(2).get<double>();
            s.waypoint_heading_mask |= 1U << i;
          }
        }
        s.spot_set = 0;
        s.spot_heading_set = 0;
        if (const auto spot = j.find("spot"); spot != j.end() && !spot->is_null()) {
          s.spot[0] = spot->at(0).get<double>();
          s.spot[1] = spot->at(1).get<double>();
          s.spot_set = 1;
          if (spot->size() > 2) {
            s.spot_heading = spot->at(2).get<double>();
            s.spot_heading_set = 1;
          }
        }
        s.delta_pos = j.at("delta_pos").get<double>();
        s.delta_or = j.at("delta_or").get<double>();
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(
          fmt::format("cannot resume: {}: line {}: {}", trajectory.string(), rp.lines, e.what()));
    }
    start = nl + 1;
  }
  rp.bytes = start;  // what follows is a torn tail
  return rp;
}

}  // namespace mkp::server
