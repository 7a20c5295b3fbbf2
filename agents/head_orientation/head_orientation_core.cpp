#include "head_orientation_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mkp::agents {

HeadOrientationCore::HeadOrientationCore(const task::TaskParams& params)
    : params_(params), manikin_(params.stature) {}

std::unique_ptr<const agent::Agent> HeadOrientationCore::make(const agent::Context& context) {
  agent::rejectOptions("head_orientation", context.args);
  return std::make_unique<HeadOrientationCore>(task::TaskModel::paramsOf(context.scene));
}

agent::Output HeadOrientationCore::compute(const bb::DynamicState& s, const agent::Memory&) const {
  return {contribution(s)};
}

bb::Contribution HeadOrientationCore::contribution(const bb::DynamicState& s) const {
  bb::Contribution c{};
  if (s.reach_only) {  // nothing to see: the head at rest (header)
    c.v[bb::kAlpha] = -s.alpha;
    c.v[bb::kBeta] = -s.beta;
    c.v[bb::kThetaB] = -s.theta_b;
    return c;
  }
  const auto pose = task::trunkPose(s);
  const Eigen::Vector3d p_WE = manikin_.p_WE(pose, task::headAngles(s), task::bodyPose(s));
  const Eigen::Vector3d u_W = task::targetOf(s) - p_WE;
  // Eye on the target (or a target too far for the arithmetic): nothing to aim at.
  if (!(u_W.norm() > 1e-9) || !std::isfinite(u_W.norm())) return c;
  // The head's angles are relative to the upper body (the trunk frame while it is upright).
  const Eigen::Vector3d u_U = task::upperBodyRotation(manikin_, s).transpose() * u_W;
  const manikin::HeadAngles want = manikin::headAnglesToward(u_U);
  const auto& lim = params_.head_limits;
  const double alpha_c = std::clamp(want.alpha, lim.alpha_min, lim.alpha_max);
  const double theta_c = std::clamp(want.theta_b, lim.theta_min, lim.theta_max);
  c.v[bb::kAlpha] = alpha_c - s.alpha;
  c.v[bb::kBeta] = std::clamp(0.0, lim.beta_min, lim.beta_max) - s.beta;
  c.v[bb::kThetaB] = theta_c - s.theta_b;
  if (task::givenHeading(s)) return c;  // the route's heading and place hold the trunk (header)
  // Yaw beyond the neck's range: the trunk turns.
  c.v[bb::kTheta] = want.theta_b - theta_c;
  // Pitch beyond the neck's range: step back so the target's elevation comes within it. Not for
  // an excess within half the cone's half-angle: the gaze is still well inside the cone, and
  // attraction holding the trunk on a standing spot at the limit would otherwise undo each step
  // back, a shuttle that never goes still.
  if (std::abs(want.alpha - alpha_c) > 0.5 * s.eps) {
    const double h = u_W.z();
    const double limit = want.alpha < lim.alpha_min ? -lim.alpha_min : lim.alpha_max;
    const Eigen::Vector2d u_xy(u_W.x(), u_W.y());
    const double d_eye = u_xy.norm();
    if (limit > 1e-3 && limit < M_PI / 2 - 1e-3 && h * (want.alpha < 0 ? 1.0 : -1.0) > 0) {
      const double back = std::abs(h) / std::tan(limit) - d_eye;
      if (back > 0) {
        Eigen::Vector2d away = d_eye > 1e-6
                                   ? Eigen::Vector2d(-u_xy / d_eye)
                                   : Eigen::Vector2d(std::sin(s.theta), -std::cos(s.theta));
        c.v[bb::kX] = back * away.x();
        c.v[bb::kY] = back * away.y();
      }
    }
  }
  return c;
}

}  // namespace mkp::agents
