// The geometry of a way that walks the trunk in (mkp/task/reach_spots.hpp), apart from the
// ways themselves: attraction asks it, and linking it must not bring in the arm's search (OMPL,
// which costs every process that loads it about 10 ms at start).
#include <cmath>

#include "mkp/task/reach_spots.hpp"
#include "mkp/task/reach_task.hpp"

namespace mkp::task {

namespace {
// The approach's floor part at least this (a hole's axis 60° off the vertical): else a walk moves
// the hand off its line.
constexpr double kWalkInLevel = 0.5;
}  // namespace

std::optional<Eigen::Vector2d> walkInDirection(const Eigen::Vector3d& approach) {
  const Eigen::Vector3d a = approach.normalized();
  const Eigen::Vector2d along(a.x(), a.y());
  if (!(along.norm() >= kWalkInLevel)) return std::nullopt;
  return along.normalized();
}

namespace {
/// walkInDirection of the task's approach in `s`, none without one.
std::optional<Eigen::Vector2d> walkDirectionOf(const bb::DynamicState& s) {
  const std::optional<Eigen::Vector3d> approach = approachOf(s);
  return approach ? walkInDirection(*approach) : std::nullopt;
}
}  // namespace

Eigen::Vector2d walkInStart(const bb::DynamicState& at, double walk_in) {
  const std::optional<Eigen::Vector2d> u = walkDirectionOf(at);
  if (!u) return {at.x, at.y};
  return Eigen::Vector2d(at.x, at.y) - walk_in * *u;
}

std::optional<double> behindSpotOnApproach(const bb::DynamicState& s) {
  if (!s.reach_set || !s.spot_set) return std::nullopt;
  const std::optional<Eigen::Vector2d> u = walkDirectionOf(s);
  if (!u) return std::nullopt;
  const Eigen::Vector2d from_spot(s.x - s.spot[0], s.y - s.spot[1]);
  const double behind = -from_spot.dot(*u);
  const double aside = std::abs(from_spot.x() * u->y() - from_spot.y() * u->x());
  if (aside > kNearSpot || behind > kWalkInMax + kNearSpot || behind < -kNearSpot)
    return std::nullopt;
  return behind;
}

bool nearOrBehindPostedSpot(const bb::DynamicState& s) {
  return nearPostedSpot(s) || behindSpotOnApproach(s).has_value();
}

bool atWalkInStart(const bb::DynamicState& s, double walk_in, double tolerance) {
  if (!s.reach_set || !s.spot_set || !s.spot_heading_set || s.waypoint_active < s.waypoint_count)
    return false;
  const std::optional<Eigen::Vector2d> u = walkDirectionOf(s);
  if (!u) return false;
  const Eigen::Vector2d off =
      Eigen::Vector2d(s.x, s.y) - (Eigen::Vector2d(s.spot[0], s.spot[1]) - walk_in * *u);
  return off.norm() <= tolerance &&
         std::abs(std::remainder(s.theta - s.spot_heading, 2 * M_PI)) <= bb::kAlignedTurn;
}

}  // namespace mkp::task
