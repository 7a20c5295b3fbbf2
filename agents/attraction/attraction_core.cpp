#include "attraction_core.hpp"

#include <cmath>
#include <stdexcept>

#include "mkp/task/reach_spots.hpp"

namespace mkp::agents {

namespace {
constexpr double kPitchMargin = 1.0 * M_PI / 180.0;
constexpr double kMinEyeDistance = 0.10;  // m, below it u's floor projection is not used
}  // namespace

AttractionCore::AttractionCore(const task::TaskParams& params)
    : params_(params), manikin_(params.stature) {}

std::unique_ptr<const agent::Agent> AttractionCore::make(const agent::Context& context) {
  agent::rejectOptions("attraction", context.args);
  return std::make_unique<AttractionCore>(task::TaskModel::paramsOf(context.scene));
}

agent::Output AttractionCore::compute(const bb::DynamicState& s, const agent::Memory&) const {
  return {contribution(s)};
}

double AttractionCore::stopDistance(const bb::DynamicState& s) const {
  double d_stop = params_.standing_distance;
  if (s.reach_only) return d_stop;  // no view asked: the head's pitch does not hold the trunk off
  const Eigen::Vector3d p_WE =
      manikin_.p_WE(task::trunkPose(s), task::headAngles(s), task::bodyPose(s));
  const double h = s.target[2] - p_WE.z();  // target above the eyes when > 0
  // Looking up by φ needs α = -φ >= alpha_min; looking down needs α = -φ <= alpha_max.
  const double limit =
      (h > 0 ? -params_.head_limits.alpha_min : params_.head_limits.alpha_max) - kPitchMargin;
  if (limit > 1e-3 && limit < M_PI / 2 - 1e-3) {
    const double d_eye = std::abs(h) / std::tan(limit);  // least horizontal eye-target distance
    // The eye sits ahead of the trunk axis by its horizontal offset along y_T.
    const Eigen::Vector2d fwd(-std::sin(s.theta), std::cos(s.theta));
    const double e_fwd = fwd.dot(Eigen::Vector2d(p_WE.x() - s.x, p_WE.y() - s.y));
    d_stop = std::max(d_stop, d_eye + e_fwd);
  }
  return d_stop;
}

bb::Contribution AttractionCore::contribution(const bb::DynamicState& s) const {
  bb::Contribution c{};
  const Eigen::Vector2d p(s.x, s.y);
  Eigen::Vector2d goal;
  double d_stop = 0.0;
  double heading = s.theta;
  const std::optional<double> given = task::givenHeading(s);  // walked, or stood, at it
  if (s.waypoint_active < s.waypoint_count && s.waypoint_active < bb::kMaxWaypoints) {
    goal = Eigen::Vector2d(s.waypoints[s.waypoint_active][0], s.waypoints[s.waypoint_active][1]);
    const Eigen::Vector2d to = goal - p;
    if (given) {
      heading = *given;
    } else if (to.norm() > 1e-9) {
      heading = task::headingToward(to.x(), to.y());
    }
  } else if (given) {
    goal = Eigen::Vector2d(s.spot[0], s.spot[1]);  // stand on the spot at its heading
    heading = *given;
  } else {
    if (s.spot_set) {
      goal = Eigen::Vector2d(s.spot[0], s.spot[1]);  // stand on the spot, face the target
    } else {
      goal = Eigen::Vector2d(s.target[0], s.target[1]);
      d_stop = stopDistance(s);
    }
    const Eigen::Vector2d to = goal - p;
    if (const auto facing = task::eyeFacingHeading(manikin_, s, kMinEyeDistance)) {
      heading = *facing;
    } else if (to.norm() > 1e-9) {
      heading = task::headingToward(to.x(), to.y());
    }
  }
  c.v[bb::kTheta] = std::remainder(heading - s.theta, 2 * M_PI);
  const Eigen::Vector2d to = goal - p;
  const double d = to.norm();
  // A reach alone: the reach agent walks the trunk in as far as the arm needs; attraction only
  // faces the point (its standing distance is a viewing distance). On an approach's line at or
  // behind a posted spot, the navigator walks the trunk in once the arm holds the pose's (a way
  // that walks the trunk in, mkp/task/reach_spots.hpp), which attraction cannot tell.
  if (s.reach_only || task::behindSpotOnApproach(s)) return c;
  if (d > d_stop && d > 1e-12 && !(given && std::abs(c.v[bb::kTheta]) > bb::kAlignedTurn)) {
    const Eigen::Vector2d step = (d - d_stop) * to / d;
    c.v[bb::kX] = step.x();
    c.v[bb::kY] = step.y();
  }
  return c;
}

}  // namespace mkp::agents
