// The reaching arm's ways to a reach pose (mkp/task/reach_spots.hpp: wayIn, directWay): from
// rest straight, raised, searched in the arm's joints (common/arm_path, OMPL), withdrawn from a
// hole along its axis, or with the trunk walked in. Apart from the poses (reach_spots.cpp) so that
// an agent that never asks a way does not load OMPL (about 10 ms of every process's start).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "mkp/arm_path/arm_path.hpp"
#include "mkp/reach/reach.hpp"
#include "mkp/task/reach_spots.hpp"
#include "mkp/task/reach_task.hpp"

namespace mkp::task {

namespace {

constexpr int kOutSteps = 600;
constexpr int kOutStall = 10;           // steps without the hand coming out by a millimetre
constexpr int kBackStall = 40;          // steps without coming 1 mrad nearer the resting arm
constexpr double kLiftElbow = 2.0;      // rad, the elbow folded on a lifted way
constexpr int kClearSteps = 5;          // pushes out of a contact per step, at most
constexpr double kOutStep = 0.03;       // m farther out along the line than the hand, each step
constexpr double kOutJointStep = 0.05;  // rad, the largest change of a joint in one step
constexpr double kWayNode = 0.05;       // rad (joint-space distance) between the way's arms

/// Adds to `dq` a Newton step on the arm's collision-line length in its joints (length over the
/// squared gradient, along minus the gradient), no joint more than kOutJointStep.
void addPushOut(std::array<double, manikin::kArmJoints>& dq, const ArmContact& contact) {
  if (!(contact.length > 0)) return;
  double g2 = 0;
  for (const double g : contact.gradient) g2 += g * g;
  if (!(g2 > 1e-12)) return;
  double push = contact.length / g2;
  double largest = 0;
  for (const double g : contact.gradient) largest = std::max(largest, std::abs(push * g));
  if (largest > kOutJointStep) push *= kOutJointStep / largest;
  for (std::size_t j = 0; j < manikin::kArmJoints; ++j) dq[j] -= push * contact.gradient[j];
}

/// q + dq, within the arm's joint limits.
void moveArm(manikin::ArmAngles& q, const std::array<double, manikin::kArmJoints>& dq) {
  const manikin::ArmLimits& limits = manikin::armLimits();
  for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
    q.setValue(j, std::clamp(q.value(j) + dq[j], limits.lo.at(j), limits.hi.at(j)));
}

bool appendClearLeg(const TaskModel& model, const bb::DynamicState& at, manikin::Side side,
                    manikin::ArmAngles from, manikin::ArmAngles to,
                    std::vector<manikin::ArmAngles>& way);

/// The way in for an approach, found backwards (a hand withdrawn from a hole along its axis is
/// guided by it; one pushed in from outside must be aimed at it). From the pose's arm: first
/// steps on the hand's error toward a point kOutStep farther out along the line than the hand,
/// with the hand along the line, until the hand is the staging distance out (approachStage) or
/// comes out no farther, the arm clear. Each step adds a Newton step on the arm's collision-line
/// length (its gradient in the joints, TaskModel::armContact) while the arm meets something, so
/// that the arm slides off the edges it would cross, and pushes out of a contact before an arm
/// counts as a way point. The arms kWayNode apart, from the outermost to the pose's; empty when
/// the arm ends in an obstacle or a stretch crossed in contact has no clear straight leg.
std::vector<manikin::ArmAngles> wayInOf(const TaskModel& model, const bb::DynamicState& at,
                                        manikin::Side side, const Eigen::Vector3d& point,
                                        const Eigen::Vector3d& approach) {
  const manikin::Manikin& m = model.manikin();
  const manikin::TrunkPose trunk = trunkPose(at);
  const Eigen::Vector3d a = approach.normalized();
  bb::DynamicState probe = at;
  manikin::BodyPose body = bodyPose(at);
  const double stage = approachStage(m, side, trunk, body, point, a);
  reach::ReachOptions fine;
  fine.max_step = kOutJointStep;
  std::vector<manikin::ArmAngles> way = {body.armOf(side)};
  bool along_line = true;
  double best_out = -1.0;
  int since_best = 0;
  bool clear = true;
  bool through_contact = false;  // steps since the last way point ended in contact
  // The contact of the arm as the last step left it (its check below), so as not to ask it twice.
  std::optional<ArmContact> left;
  for (int step = 0; step < kOutSteps && along_line; ++step) {
    manikin::ArmAngles& q = body.armOf(side);
    setBodyPose(probe, body);
    const ArmContact contact = left ? *left : model.armContact(probe, side);
    clear = !contact.collides();
    std::array<double, manikin::kArmJoints> dq{};
    if (along_line) {
      const double out = (point - m.armPoints_W(side, trunk, body).grasp).dot(a);
      if (out > best_out + 1e-3) {
        best_out = out;
        since_best = 0;
      } else {
        since_best += 1;
      }
      along_line = !(clear && (out >= stage || since_best >= kOutStall));
    }
    if (!along_line) break;  // out
    const Eigen::Vector3d goal = point - (std::max(best_out, 0.0) + kOutStep) * a;
    const reach::ReachStep r = reach::reachStep(m, side, trunk, body, goal, a, fine);
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j) dq[j] = r.delta.value(j);
    addPushOut(dq, contact);
    moveArm(q, dq);
    // Out of what the step ran into before the arm counts as a way point (the agent's way must
    // be clear: the repulsion agent holds an arm back at every contact).
    bool node_clear = false;
    for (int k = 0; k <= kClearSteps && !node_clear; ++k) {
      setBodyPose(probe, body);
      const ArmContact now = model.armContact(probe, side);
      left = now;
      node_clear = !now.collides();
      // Every way out of this loop is this break, before the arm moves again: `left` is the
      // contact of the arm the step leaves.
      if (node_clear || k == kClearSteps || !(now.length > 0)) break;
      std::array<double, manikin::kArmJoints> push{};
      addPushOut(push, now);
      moveArm(q, push);
    }
    if (!node_clear) {
      through_contact = true;
      continue;
    }
    // Back out of a stretch the arm crossed in contact: the straight leg from the last way point
    // must be clear, or the agent's arm, moving straight between way points, would cut through
    // what the withdrawal slid past.
    if (through_contact) {
      through_contact = false;
      if (!appendClearLeg(model, at, side, way.back(), q, way)) return {};
      continue;
    }
    if (manikin::armDistance(q, way.back()) >= kWayNode) way.push_back(q);
  }
  setBodyPose(probe, body);
  if (through_contact || !model.armClear(probe, side)) return {};
  if (way.back() != body.armOf(side)) way.push_back(body.armOf(side));
  std::reverse(way.begin(), way.end());
  return way;
}

/// The arm of `at` moved from `from` toward `to` in straight steps of at most kWayNode rad (the
/// joint-space distance), `from` left out and `to` included, appended to `way`; false when an
/// arm member meets something at one of them. By value: callers pass way.back(), which the
/// appending moves.
bool appendClearLeg(const TaskModel& model, const bb::DynamicState& at, manikin::Side side,
                    manikin::ArmAngles from, manikin::ArmAngles to,
                    std::vector<manikin::ArmAngles>& way) {
  const int steps =
      std::max(1, static_cast<int>(std::ceil(manikin::armDistance(from, to) / kWayNode)));
  bb::DynamicState probe = at;
  manikin::BodyPose body = bodyPose(at);
  for (int i = 1; i <= steps; ++i) {
    const double u = static_cast<double>(i) / steps;
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
      body.armOf(side).setValue(j, (1 - u) * from.value(j) + u * to.value(j));
    setBodyPose(probe, body);
    if (!model.armClear(probe, side)) return false;
    way.push_back(body.armOf(side));
  }
  return true;
}

std::vector<manikin::ArmAngles> directLegs(const TaskModel& model, const bb::DynamicState& at,
                                           manikin::Side side, const manikin::ArmAngles& pose,
                                           bool followed);
std::vector<manikin::ArmAngles> backToRest(const TaskModel& model, const bb::DynamicState& at,
                                           manikin::Side side, const manikin::ArmAngles& from);

/// The way from the resting arm to the pose's arm straight in joint space when the arm meets
/// nothing on it, else by way of the arm raised with the elbow folded (the pose's shoulder, the
/// elbow bent to kLiftElbow, the forearm and wrist at rest: the hand up near the body, then out)
/// when that is clear, else a path searched in joint space (arm_path::plan, a few thousand arm
/// queries at most); empty when none is found. `followed`: the arm will follow the way, so a
/// searched one is shortened (else only its existence matters).
std::vector<manikin::ArmAngles> directWayOf(const TaskModel& model, const bb::DynamicState& at,
                                            manikin::Side side, bool followed) {
  return directLegs(model, at, side, bodyPose(at).armOf(side), followed);
}

/// directWayOf's way to `pose` (an arm of `at`'s body) instead of to `at`'s arm.
std::vector<manikin::ArmAngles> directLegs(const TaskModel& model, const bb::DynamicState& at,
                                           manikin::Side side, const manikin::ArmAngles& pose,
                                           bool followed) {
  const manikin::ArmAngles rest = manikin::BodyPose{}.armOf(side);
  std::vector<manikin::ArmAngles> way = {rest};
  if (appendClearLeg(model, at, side, rest, pose, way)) return way;
  manikin::ArmAngles lifted = rest;
  for (std::size_t j = 0; j < 3; ++j) lifted.setValue(j, pose.value(j));
  lifted.setValue(3, std::max(pose.value(3), kLiftElbow));
  way = {rest};
  if (appendClearLeg(model, at, side, rest, lifted, way) &&
      appendClearLeg(model, at, side, lifted, pose, way))
    return way;
  bb::DynamicState probe = at;
  manikin::BodyPose body = bodyPose(at);
  arm_path::Options options;
  options.shorten = followed;
  return arm_path::plan(
      rest, pose,
      [&](const manikin::ArmAngles& q) {
        body.armOf(side) = q;
        setBodyPose(probe, body);
        return model.armClear(probe, side);
      },
      options);
}

/// Without an approach: the way from the resting arm to the pose's, straight in joint space when
/// the arm meets nothing on it; else by way of the arm raised with the elbow folded (the hand up
/// near the body, then out over what stands in front) when that is clear; else found backwards,
/// as the way in with an approach is: from the pose's arm, steps toward the resting arm with a
/// Newton step on the arm's collision-line length while it meets something (a forearm over a rail
/// slides back up over it), until it is back at rest. Empty when the arm stalls on the way (the
/// agent then goes straight, its repulsion sliding the arm).
std::vector<manikin::ArmAngles> wayFromRest(const TaskModel& model, const bb::DynamicState& at,
                                            manikin::Side side) {
  std::vector<manikin::ArmAngles> way = directWayOf(model, at, side, /*followed=*/true);
  if (!way.empty()) return way;
  return backToRest(model, at, side, bodyPose(at).armOf(side));
}

/// The way from the resting arm to `from` (an arm of `at`'s body) found backwards: from `from`,
/// steps toward the resting arm with a Newton step on the arm's collision-line length while it
/// meets something, until it is back at rest; empty when it stalls.
std::vector<manikin::ArmAngles> backToRest(const TaskModel& model, const bb::DynamicState& at,
                                           manikin::Side side, const manikin::ArmAngles& from) {
  const manikin::ArmAngles rest = manikin::BodyPose{}.armOf(side);
  manikin::BodyPose body = bodyPose(at);
  body.armOf(side) = from;
  bb::DynamicState probe = at;
  std::vector<manikin::ArmAngles> way = {from};
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  bool through_contact = false;  // the arm has met something since the last way point
  for (int step = 0; step < kOutSteps; ++step) {
    manikin::ArmAngles& q = body.armOf(side);
    const double to_rest = manikin::armDistance(rest, q);
    setBodyPose(probe, body);
    const ArmContact contact = model.armContact(probe, side);
    // A clear arm is a way point once it is kWayNode from the last, or right after a stretch in
    // contact, with the straight leg from the last way point clear (appendClearLeg).
    if (!contact.collides()) {
      if (through_contact) {
        through_contact = false;
        if (!appendClearLeg(model, at, side, way.back(), q, way)) return {};
      } else if (step > 0 && manikin::armDistance(q, way.back()) >= kWayNode) {
        way.push_back(q);
      }
    } else {
      through_contact = true;
    }
    if (to_rest <= kWayNode && !contact.collides()) {
      if (!appendClearLeg(model, at, side, way.back(), rest, way)) return {};
      std::reverse(way.begin(), way.end());
      return way;
    }
    if (to_rest < best - 1e-3) {
      best = to_rest;
      since_best = 0;
    } else if (++since_best > kBackStall) {
      return {};
    }
    std::array<double, manikin::kArmJoints> dq{};
    const double scale = std::min(1.0, kOutJointStep / std::max(to_rest, 1e-12));
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
      dq[j] = scale * (rest.value(j) - q.value(j));
    addPushOut(dq, contact);
    moveArm(q, dq);
  }
  return {};
}

}  // namespace

namespace {

constexpr double kWalkInStep = 0.02;    // m between the walk's body checks
constexpr double kWalkInFarther = 0.1;  // m, the walk's start tried this much farther back twice

/// The way that walks the trunk in (wayIn's file comment): from the pose's trunk back along the
/// approach's floor direction, the body with the pose's arm clear every kWalkInStep, to where the
/// hand is the staging distance out (or kWalkInFarther and twice that farther back, no farther
/// than kWalkInMax), and a direct way from rest to the pose's arm there (directLegs). Empty
/// without one.
WayIn walkInWay(const TaskModel& model, const ReachPose& pose, const Eigen::Vector3d& approach,
                bool followed) {
  WayIn out;
  const Eigen::Vector3d a = approach.normalized();
  const std::optional<Eigen::Vector2d> u = walkInDirection(approach);
  if (!u) return out;
  const bb::DynamicState& at = pose.state;
  const manikin::BodyPose body = bodyPose(at);
  const double along = Eigen::Vector2d(a.x(), a.y()).norm();
  const double first =
      approachStage(model.manikin(), pose.side, trunkPose(at), body, reachPointOf(at), a) / along;
  bb::DynamicState probe = at;
  double walked = 0;
  for (int k = 0; k < 3; ++k) {
    const double start = first + k * kWalkInFarther;
    if (start > kWalkInMax) break;
    while (walked < start) {
      walked = std::min(start, walked + kWalkInStep);
      probe.x = at.x - walked * u->x();
      probe.y = at.y - walked * u->y();
      if (!model.collisionFree(probe)) return out;
    }
    std::vector<manikin::ArmAngles> legs =
        directLegs(model, probe, pose.side, body.armOf(pose.side), followed);
    if (legs.empty()) continue;
    out.arms = std::move(legs);
    out.from_rest = true;
    out.walk_in = start;
    return out;
  }
  return out;
}

/// With an approach: the withdrawal's way in (wayInOf) after a direct way from the resting arm
/// to its outermost arm (directLegs); else the way that walks the trunk in (walkInWay); else the
/// withdrawal's alone, flagged.
WayIn approachWay(const TaskModel& model, const ReachPose& pose, const Eigen::Vector3d& approach,
                  bool followed) {
  WayIn out;
  out.arms = wayInOf(model, pose.state, pose.side, reachPointOf(pose.state), approach);
  if (!out.arms.empty()) {
    std::vector<manikin::ArmAngles> legs =
        directLegs(model, pose.state, pose.side, out.arms.front(), followed);
    if (!legs.empty()) {
      legs.pop_back();  // the withdrawal's outermost arm, its first
      legs.insert(legs.end(), out.arms.begin(), out.arms.end());
      out.arms = std::move(legs);
      out.from_rest = true;
      return out;
    }
  }
  if (WayIn walk = walkInWay(model, pose, approach, followed); walk.from_rest) return walk;
  return out;
}

}  // namespace

std::optional<double> directWay(const TaskModel& model, const ReachPose& pose) {
  if (const std::optional<Eigen::Vector3d> approach = approachOf(pose.state)) {
    const WayIn way = approachWay(model, pose, *approach, /*followed=*/false);
    if (!way.from_rest) return std::nullopt;
    return way.walk_in;
  }
  if (directWayOf(model, pose.state, pose.side, /*followed=*/false).empty()) return std::nullopt;
  return 0.0;
}

WayIn wayIn(const TaskModel& model, const ReachPose& pose) {
  const std::optional<Eigen::Vector3d> approach = approachOf(pose.state);
  if (approach) return approachWay(model, pose, *approach, /*followed=*/true);
  WayIn out;
  out.arms = wayFromRest(model, pose.state, pose.side);
  out.from_rest = !out.arms.empty();
  return out;
}

std::optional<ReachPose> ReachPoseMemo::atWithWay(const TaskModel& model, const bb::DynamicState& s,
                                                  std::optional<manikin::Posture> only) {
  return lookup(model, s, only, &wayIn);
}

}  // namespace mkp::task
