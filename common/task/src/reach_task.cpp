#include "mkp/task/reach_task.hpp"

#include <algorithm>
#include <cmath>

#include "mkp/task/task_model.hpp"

namespace mkp::task {

manikin::BodyPose bodyPose(const bb::DynamicState& s) {
  manikin::BodyPose b;
  for (std::size_t side = 0; side < 2; ++side) {
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j) b.arm[side].setValue(j, s.arm[side][j]);
  }
  b.trunk_flexion = s.trunk_flexion;
  b.pelvis_drop = s.pelvis_drop;
  b.posture = s.posture <= static_cast<std::uint32_t>(manikin::Posture::kKneel)
                  ? static_cast<manikin::Posture>(s.posture)
                  : manikin::Posture::kStand;
  return b;
}

void setBodyPose(bb::DynamicState& s, const manikin::BodyPose& b) {
  for (std::size_t side = 0; side < 2; ++side) {
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j) s.arm[side][j] = b.arm[side].value(j);
  }
  s.trunk_flexion = b.trunk_flexion;
  s.pelvis_drop = b.pelvis_drop;
  s.posture = static_cast<std::uint32_t>(b.posture);
}

std::vector<double> reachFields(const bb::DynamicState& s) {
  return {static_cast<double>(s.reach_set),
          static_cast<double>(s.reach_only),
          s.reach[0],
          s.reach[1],
          s.reach[2],
          s.reach_tolerance,
          static_cast<double>(s.reach_hand),
          static_cast<double>(s.approach_set),
          s.reach_approach[0],
          s.reach_approach[1],
          s.reach_approach[2]};
}

Eigen::Vector3d reachPointOf(const bb::DynamicState& s) {
  return {s.reach[0], s.reach[1], s.reach[2]};
}

std::optional<Eigen::Vector3d> approachOf(const bb::DynamicState& s) {
  if (!s.approach_set) return std::nullopt;
  return Eigen::Vector3d(s.reach_approach[0], s.reach_approach[1], s.reach_approach[2]);
}

double approachStage(const manikin::Manikin& m, manikin::Side side, const manikin::TrunkPose& pose,
                     const manikin::BodyPose& body, const Eigen::Vector3d& point,
                     const Eigen::Vector3d& approach) {
  constexpr double kStageAhead = 0.15;    // m in front of the shoulder's plane, at least
  constexpr double kApproachStage = 0.6;  // of a forearm and hand, at least
  const double forearm_hand = m.forearmLength() + m.handLength();
  const double shoulder_depth =
      (point - m.armPoints_W(side, pose, body).shoulder).dot(approach.normalized());
  return std::clamp(shoulder_depth - kStageAhead, kApproachStage * forearm_hand, forearm_hand);
}

namespace {
double graspDistance(const manikin::Manikin& m, manikin::Side side, const bb::DynamicState& s) {
  return (m.armPoints_W(side, trunkPose(s), bodyPose(s)).grasp - reachPointOf(s)).norm();
}
}  // namespace

manikin::Side reachingSide(const manikin::Manikin& m, const bb::DynamicState& s) {
  if (s.reach_hand == 1) return manikin::Side::kLeft;
  if (s.reach_hand == 2) return manikin::Side::kRight;
  return graspDistance(m, manikin::Side::kLeft, s) < graspDistance(m, manikin::Side::kRight, s)
             ? manikin::Side::kLeft
             : manikin::Side::kRight;
}

HandReach handReach(const manikin::Manikin& m, const bb::DynamicState& s) {
  HandReach r;
  if (!s.reach_set) return r;
  r.side = reachingSide(m, s);
  const manikin::TrunkPose pose = trunkPose(s);
  const manikin::BodyPose body = bodyPose(s);
  r.distance = (m.armPoints_W(r.side, pose, body).grasp - reachPointOf(s)).norm();
  if (const std::optional<Eigen::Vector3d> approach = approachOf(s)) {
    const Eigen::Vector3d& a = *approach;
    const Eigen::Vector3d axis = m.handAxis_W(r.side, pose, body);
    r.angle = a.norm() > 0 ? std::acos(std::clamp(axis.dot(a.normalized()), -1.0, 1.0)) : 0.0;
  }
  r.reached = r.distance <= s.reach_tolerance && r.angle <= kApproachTolerance;
  return r;
}

}  // namespace mkp::task
