#include "mkp/reach/reach.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace mkp::reach {
namespace {

using manikin::ArmAngles;
using manikin::kArmJoints;
using Vector7d = Eigen::Matrix<double, 7, 1>;

void requireFinite(const Eigen::Vector3d& v, const char* what, bool nonzero) {
  if (!v.allFinite() || (nonzero && v.norm() == 0.0)) {
    std::ostringstream msg;
    msg << "reach: " << what << " must be finite" << (nonzero ? " and non-zero" : "") << ", got ("
        << v.x() << ", " << v.y() << ", " << v.z() << ")";
    throw std::invalid_argument(msg.str());
  }
}

Vector7d toVector(const ArmAngles& q) {
  Vector7d v;
  for (std::size_t i = 0; i < kArmJoints; ++i) v(static_cast<int>(i)) = q.value(i);
  return v;
}
ArmAngles toAngles(const Vector7d& v) {
  ArmAngles q;
  for (std::size_t i = 0; i < kArmJoints; ++i) q.setValue(i, v(static_cast<int>(i)));
  return q;
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

ReachStep step(const manikin::Manikin& m, manikin::Side side, const manikin::TrunkPose& pose,
               const manikin::BodyPose& body, const Eigen::Vector3d& target_W,
               const std::optional<Eigen::Vector3d>& approach_unit, const ReachOptions& o) {
  ReachStep r;
  const double reach = m.armReach(side);
  const manikin::Manikin::ArmKinematics kin = m.armKinematics_W(side, pose, body);
  Eigen::Vector3d e_p = target_W - kin.grasp;
  r.distance = e_p.norm();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  if (approach_unit) {
    axis = kin.hand_axis;
    r.angle = angleBetween(axis, *approach_unit);
  }
  if (r.distance <= o.tolerance && (!approach_unit || r.angle <= o.angle_tolerance)) {
    r.converged = true;
    return r;
  }
  // A far target would ask for a huge linearised step; aim at a point on the way instead.
  const double cap = o.max_error_fraction * reach;
  if (r.distance > cap) e_p *= cap / r.distance;

  Eigen::Matrix<double, 6, 7> J = Eigen::Matrix<double, 6, 7>::Zero();
  Eigen::Matrix<double, 6, 1> err = Eigen::Matrix<double, 6, 1>::Zero();
  J.topRows<3>() = kin.grasp_jacobian;
  err.head<3>() = e_p;
  if (approach_unit) {
    J.bottomRows<3>() = o.approach_weight * kin.axis_jacobian;
    err.tail<3>() = o.approach_weight * (*approach_unit - axis);
  }
  const manikin::ArmLimits& lim = manikin::armLimits();
  const Vector7d q = toVector(body.armOf(side));
  const double lambda = o.damping_fraction * reach;
  std::array<bool, kArmJoints> free{};
  free.fill(true);
  Vector7d dq = Vector7d::Zero();
  for (std::size_t pass = 0; pass <= kArmJoints; ++pass) {
    Eigen::Matrix<double, 6, 7> Jf = J;
    for (int i = 0; i < 7; ++i) {
      if (!free[static_cast<std::size_t>(i)]) Jf.col(i).setZero();
    }
    const Eigen::Matrix<double, 6, 6> A =
        Jf * Jf.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
    dq = Jf.transpose() * A.ldlt().solve(err);
    // Drop the joints that sit at a limit and would be pushed through it: their share of the
    // step goes to the joints that can still move.
    bool dropped = false;
    for (std::size_t i = 0; i < kArmJoints; ++i) {
      const int k = static_cast<int>(i);
      if (!free[i]) continue;
      if ((q(k) <= lim.lo[i] + 1e-12 && dq(k) < 0) || (q(k) >= lim.hi[i] - 1e-12 && dq(k) > 0)) {
        free[i] = false;
        dropped = true;
      }
    }
    if (!dropped) break;
  }
  const double biggest = dq.cwiseAbs().maxCoeff();
  if (biggest > o.max_step) dq *= o.max_step / biggest;
  Vector7d next = q + dq;
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    const int k = static_cast<int>(i);
    next(k) = std::clamp(next(k), lim.lo[i], lim.hi[i]);
  }
  const Vector7d delta = next - q;
  r.delta = toAngles(delta);
  r.stalled = delta.cwiseAbs().maxCoeff() < 1e-10;
  return r;
}

std::optional<Eigen::Vector3d> unitApproach(const std::optional<Eigen::Vector3d>& approach_W) {
  if (!approach_W) return std::nullopt;
  requireFinite(*approach_W, "approach direction", true);
  return approach_W->normalized();
}

}  // namespace

ReachStep reachStep(const manikin::Manikin& m, manikin::Side side, const manikin::TrunkPose& pose,
                    const manikin::BodyPose& body, const Eigen::Vector3d& target_W,
                    const std::optional<Eigen::Vector3d>& approach_W, const ReachOptions& options) {
  requireFinite(target_W, "target", false);
  return step(m, side, pose, body, target_W, unitApproach(approach_W), options);
}

ArmSolution solveArm(const manikin::Manikin& m, manikin::Side side, const manikin::TrunkPose& pose,
                     const manikin::BodyPose& body, const Eigen::Vector3d& target_W,
                     const std::optional<Eigen::Vector3d>& approach_W,
                     const ReachOptions& options) {
  requireFinite(target_W, "target", false);
  const std::optional<Eigen::Vector3d> approach = unitApproach(approach_W);
  constexpr double d = std::numbers::pi / 180.0;
  // The body's own arm first (a small move from where it is), then starts that cover the
  // workspace: forward, forward with the elbow bent, sideways, overhead, across, behind, low.
  const ArmAngles starts[] = {body.armOf(side),
                              {90 * d, 0, 0, 0, 0, 0, 0},
                              {60 * d, 10 * d, 0, 90 * d, 0, 0, 0},
                              {0, 90 * d, 0, 0, 0, 0, 0},
                              {150 * d, 10 * d, 0, 20 * d, 0, 0, 0},
                              {70 * d, -20 * d, 40 * d, 90 * d, 0, 0, 0},
                              {-40 * d, 20 * d, 0, 20 * d, 0, 0, 0},
                              {30 * d, 20 * d, 0, 120 * d, 0, 0, 0}};
  ArmSolution best;
  const double reach = m.armReach(side);
  best.overshoot = (target_W - m.armPoints_W(side, pose, body).shoulder).norm() - reach;
  best.beyond_reach = best.overshoot > 0.0;
  double best_score = std::numeric_limits<double>::infinity();
  const auto score = [&](const ReachStep& s) {
    return s.distance + (approach ? options.approach_weight * s.angle : 0.0);
  };
  manikin::BodyPose b = body;
  int iterations = 0;
  for (const ArmAngles& start : starts) {
    b.armOf(side) = start;
    bool done = false;
    for (int it = 0; it <= options.max_iterations; ++it) {
      const ReachStep s = step(m, side, pose, b, target_W, approach, options);
      if (score(s) < best_score) {
        best_score = score(s);
        best.arm = b.armOf(side);
        best.distance = s.distance;
        best.angle = s.angle;
      }
      if (s.converged) {
        best.converged = true;
        best.arm = b.armOf(side);
        best.distance = s.distance;
        best.angle = s.angle;
        done = true;
        break;
      }
      if (s.stalled || it == options.max_iterations) break;
      ++iterations;
      ArmAngles& q = b.armOf(side);
      for (std::size_t i = 0; i < kArmJoints; ++i) q.setValue(i, q.value(i) + s.delta.value(i));
    }
    // Beyond reach the best is the straight arm pointing at the target: no other start helps.
    if (done || (best.beyond_reach && !approach &&
                 best.distance <= best.overshoot + 10 * options.tolerance)) {
      break;
    }
  }
  // The starts are inside the limits, but the body's own arm may not be: clamp what is returned.
  const manikin::ArmLimits& lim = manikin::armLimits();
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    best.arm.setValue(i, std::clamp(best.arm.value(i), lim.lo[i], lim.hi[i]));
  }
  b.armOf(side) = best.arm;
  best.distance = (target_W - m.armPoints_W(side, pose, b).grasp).norm();
  if (approach) best.angle = angleBetween(m.handAxis_W(side, pose, b), *approach);
  best.iterations = iterations;
  return best;
}

}  // namespace mkp::reach
