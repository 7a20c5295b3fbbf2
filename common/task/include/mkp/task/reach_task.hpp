#pragma once
// The reach part of the task (issue 25): which hand reaches, how far its grasp point is from the
// task's reach point, and whether it is there. One definition for the reach and posture agents,
// the solve predicate and the reports.
//
// A hand is at the point when its grasp point (palm centre, manikin::ArmPoints::grasp) lies within
// the task's tolerance of it and, when an approach direction is asked, the hand's axis (wrist to
// finger tip) is within kApproachTolerance of that direction.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "mkp/manikin/manikin.hpp"
#include "mkp/state/state.hpp"

namespace mkp::task {

/// The hand's axis may differ this much from an asked approach direction (rad): 15 degrees.
inline constexpr double kApproachTolerance = 15.0 * 3.14159265358979323846 / 180.0;

/// The body of the state as the manikin's BodyPose (posture classes beyond kneel read as stand).
[[nodiscard]] manikin::BodyPose bodyPose(const bb::DynamicState& s);
/// Writes `body` into the state's body fields.
void setBodyPose(bb::DynamicState& s, const manikin::BodyPose& body);

/// Every field of the state's reach as a number, in a fixed order (the keys of memos over it).
[[nodiscard]] std::vector<double> reachFields(const bb::DynamicState& s);

/// The reach point of the state.
[[nodiscard]] Eigen::Vector3d reachPointOf(const bb::DynamicState& s);
/// The approach direction the task asks of the hand (unit, as validated), if any.
[[nodiscard]] std::optional<Eigen::Vector3d> approachOf(const bb::DynamicState& s);

/// How far out along an approach line the hand is staged before it goes in (m from the point): as
/// far as a forearm and a hand (the forearm then lies along the line when the hand goes in), but
/// 0.15 m in front of the shoulder's plane, and at least 0.6 of that length: a deep hole's entry
/// is farther out than a shallow one's, and the shoulder stands about a comfortable reach back.
[[nodiscard]] double approachStage(const manikin::Manikin& m, manikin::Side side,
                                   const manikin::TrunkPose& pose, const manikin::BodyPose& body,
                                   const Eigen::Vector3d& point, const Eigen::Vector3d& approach);

struct HandReach {
  manikin::Side side = manikin::Side::kRight;
  double distance = 0.0;  // grasp point to the reach point, m
  double angle = 0.0;     // hand axis to the approach direction, rad (0 when none is asked)
  bool reached = false;
};
/// The hand the task names, or for "either" the one whose grasp point is nearer the point (the
/// right one on a tie): the arm that has moved toward the point keeps it.
[[nodiscard]] manikin::Side reachingSide(const manikin::Manikin& m, const bb::DynamicState& s);
/// The reaching hand's distance and direction and whether it is at the point. Without a reach in
/// the task: reached false, distance 0.
[[nodiscard]] HandReach handReach(const manikin::Manikin& m, const bb::DynamicState& s);
[[nodiscard]] inline bool handReached(const manikin::Manikin& m, const bb::DynamicState& s) {
  return handReach(m, s).reached;
}

}  // namespace mkp::task
