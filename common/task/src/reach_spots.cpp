#include "mkp/task/reach_spots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "mkp/arm_path/arm_path.hpp"
#include "mkp/reach/reach.hpp"
#include "mkp/task/reach_task.hpp"

namespace mkp::task {

namespace {

constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }

using P = manikin::Posture;
constexpr std::array kSettings = {
    BodySetting{P::kStand, deg(0), 0},    BodySetting{P::kStand, deg(10), 0},
    BodySetting{P::kStand, deg(20), 0},   BodySetting{P::kStoop, deg(30), 0},
    BodySetting{P::kStoop, deg(45), 0},   BodySetting{P::kStoop, deg(60), 0},
    BodySetting{P::kStoop, deg(75), 0},   BodySetting{P::kStoop, deg(90), 0},
    BodySetting{P::kSquat, deg(0), 0.5},  BodySetting{P::kSquat, deg(20), 0.5},
    BodySetting{P::kSquat, deg(40), 0.5}, BodySetting{P::kSquat, deg(60), 0.5},
    BodySetting{P::kSquat, deg(0), 1},    BodySetting{P::kSquat, deg(20), 1},
    BodySetting{P::kSquat, deg(40), 1},   BodySetting{P::kSquat, deg(60), 1},
    BodySetting{P::kKneel, deg(0), 0},    BodySetting{P::kKneel, deg(20), 0},
    BodySetting{P::kKneel, deg(40), 0},   BodySetting{P::kKneel, deg(60), 0},
    BodySetting{P::kKneel, deg(80), 0},   BodySetting{P::kKneel, deg(0), 1},
    BodySetting{P::kKneel, deg(20), 1},   BodySetting{P::kKneel, deg(40), 1},
    BodySetting{P::kKneel, deg(60), 1},   BodySetting{P::kKneel, deg(80), 1},
};

/// The arm solve of a candidate pose: a few millimetres and a couple of degrees are enough for
/// the 2 cm and 15° of the predicate, and a hundred and fifty steps per start keep an unreachable
/// setting cheap to reject.
reach::ReachOptions poseReachOptions() {
  reach::ReachOptions o;
  o.tolerance = 0.004;
  o.angle_tolerance = 0.03;
  o.max_iterations = 150;
  return o;
}

constexpr double kPoseMargin = 0.25;  // of the reach's tolerances, the pose's hand error at most
constexpr int kOutSteps = 600;
constexpr int kOutStall = 10;
constexpr int kBackStall = 40;      // steps without coming 1 mrad nearer the resting arm
constexpr double kLiftElbow = 2.0;  // rad, the elbow folded on a lifted way
constexpr int kClearSteps = 5;  // pushes out of a contact per step, at most  // steps without the
                                // hand coming out by a millimetre
constexpr double kOutStep = 0.03;       // m farther out along the line than the hand, each step
constexpr double kOutJointStep = 0.05;  // rad, the largest change of a joint in one step
constexpr double kWayNode = 0.05;       // rad (joint-space distance) between the way's arms
/// Where the shoulder stands round the elbow, for the places that put the forearm along the
/// approach line (reachSpotCandidates): the upper arm turned from straight back along the line
/// by these angles (rad) about the vertical, from well out to one side to the other.
constexpr std::array kOnLineSwing = {
    -75 * std::numbers::pi / 180, -60 * std::numbers::pi / 180, -45 * std::numbers::pi / 180,
    -30 * std::numbers::pi / 180, -15 * std::numbers::pi / 180, 0.0,
    15 * std::numbers::pi / 180,  30 * std::numbers::pi / 180,  45 * std::numbers::pi / 180,
    60 * std::numbers::pi / 180,  75 * std::numbers::pi / 180};

/// The body of a setting, its arms at rest, for a manikin of stature H.
manikin::BodyPose bodyOf(const BodySetting& setting, double H) {
  manikin::BodyPose body{};
  body.posture = setting.posture;
  const manikin::BodyLimits lim = manikin::bodyLimits(setting.posture);
  body.trunk_flexion =
      std::clamp(setting.trunk_flexion, lim.trunk_flexion_lo, lim.trunk_flexion_hi);
  body.pelvis_drop =
      H * (lim.pelvis_drop_lo + setting.pelvis_u * (lim.pelvis_drop_hi - lim.pelvis_drop_lo));
  return body;
}

/// The head aimed at the target within its limits (the eye moves with the head: a few
/// fixed-point passes; the angles are relative to the upper body, which the flexion turns).
void aimHead(const TaskModel& model, bb::DynamicState& s) {
  const auto& lim = model.params().head_limits;
  s.alpha = s.beta = s.theta_b = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d u_U =
        upperBodyRotation(model.manikin(), s).transpose() * (targetOf(s) - model.eye(s));
    if (!(u_U.norm() > 1e-9)) return;
    const manikin::HeadAngles h = manikin::headAnglesToward(u_U);
    s.alpha = std::clamp(h.alpha, lim.alpha_min, lim.alpha_max);
    s.theta_b = std::clamp(h.theta_b, lim.theta_min, lim.theta_max);
  }
}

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

/// The joint-space distance between two arms (rad).
double armDistance(const manikin::ArmAngles& a, const manikin::ArmAngles& b) {
  double d2 = 0;
  for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
    d2 += (a.value(j) - b.value(j)) * (a.value(j) - b.value(j));
  return std::sqrt(d2);
}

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
  for (int step = 0; step < kOutSteps && along_line; ++step) {
    manikin::ArmAngles& q = body.armOf(side);
    setBodyPose(probe, body);
    const ArmContact contact = model.armContact(probe, side);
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
      node_clear = !now.collides();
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
    if (armDistance(q, way.back()) >= kWayNode) way.push_back(q);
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
  const int steps = std::max(1, static_cast<int>(std::ceil(armDistance(from, to) / kWayNode)));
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
    double to_rest = 0;
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
      to_rest += (rest.value(j) - q.value(j)) * (rest.value(j) - q.value(j));
    to_rest = std::sqrt(to_rest);
    setBodyPose(probe, body);
    const ArmContact contact = model.armContact(probe, side);
    // A clear arm is a way point once it is kWayNode from the last, or right after a stretch in
    // contact, with the straight leg from the last way point clear (appendClearLeg).
    if (!contact.collides()) {
      if (through_contact) {
        through_contact = false;
        if (!appendClearLeg(model, at, side, way.back(), q, way)) return {};
      } else if (step > 0 && armDistance(q, way.back()) >= kWayNode) {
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

/// With an approach: the withdrawal's way in (wayInOf) after a direct way from the resting arm
/// to its outermost arm (directLegs); the withdrawal's alone, without that, flagged.
WayIn approachWay(const TaskModel& model, const ReachPose& pose, const Eigen::Vector3d& approach,
                  bool followed) {
  WayIn out;
  out.arms = wayInOf(model, pose.state, pose.side, reachPointOf(pose.state), approach);
  if (out.arms.empty()) return out;
  std::vector<manikin::ArmAngles> legs =
      directLegs(model, pose.state, pose.side, out.arms.front(), followed);
  if (legs.empty()) return out;
  legs.pop_back();  // the withdrawal's outermost arm, its first
  legs.insert(legs.end(), out.arms.begin(), out.arms.end());
  out.arms = std::move(legs);
  out.from_rest = true;
  return out;
}

}  // namespace

bool directWay(const TaskModel& model, const ReachPose& pose) {
  if (const std::optional<Eigen::Vector3d> approach = approachOf(pose.state))
    return approachWay(model, pose, *approach, /*followed=*/false).from_rest;
  return !directWayOf(model, pose.state, pose.side, /*followed=*/false).empty();
}

WayIn wayIn(const TaskModel& model, const ReachPose& pose) {
  const std::optional<Eigen::Vector3d> approach = approachOf(pose.state);
  if (approach) return approachWay(model, pose, *approach, /*followed=*/true);
  WayIn out;
  out.arms = wayFromRest(model, pose.state, pose.side);
  out.from_rest = !out.arms.empty();
  return out;
}

std::span<const BodySetting> bodySettings() { return kSettings; }

std::optional<ReachPose> reachPoseAt(const TaskModel& model, const bb::DynamicState& s,
                                     std::optional<manikin::Posture> only) {
  if (!s.reach_set) return std::nullopt;
  const manikin::Manikin& m = model.manikin();
  const double H = m.stature();
  const Eigen::Vector3d point = reachPointOf(s);
  const std::optional<Eigen::Vector3d> approach = approachOf(s);
  const manikin::TrunkPose trunk = trunkPose(s);
  const manikin::BodyPose rest{};
  const auto shoulderOf = [&](manikin::Side side, const manikin::BodyPose& b) {
    return m.armPoints_W(side, trunk, b).shoulder;
  };
  // The sides to try: the task's hand, or for "either" the nearer shoulder first.
  std::array<manikin::Side, 2> sides{manikin::Side::kRight, manikin::Side::kLeft};
  std::size_t side_count = 1;
  if (s.reach_hand == 1) {
    sides[0] = manikin::Side::kLeft;
  } else if (s.reach_hand == 0) {
    side_count = 2;
    if ((shoulderOf(manikin::Side::kLeft, rest) - point).norm() <
        (shoulderOf(manikin::Side::kRight, rest) - point).norm())
      std::swap(sides[0], sides[1]);
  }
  for (std::size_t i = 0; i < kSettings.size(); ++i) {
    const BodySetting& setting = kSettings[i];
    if (only && setting.posture != *only) continue;
    manikin::BodyPose body = bodyOf(setting, H);
    for (std::size_t k = 0; k < side_count; ++k) {
      const manikin::Side side = sides[k];
      if ((shoulderOf(side, body) - point).norm() > m.armReach(side) + s.reach_tolerance) continue;
      // The body but the reaching arm clear first: a few member queries save an arm solve (the
      // search's cost) at every setting whose trunk or legs meet something.
      bb::DynamicState probe = s;
      setBodyPose(probe, body);
      const ArmMembers arm_members = model.armMembers(side);
      bool body_clear = true;
      for (std::size_t i = 0; i < model.memberCount() && body_clear; ++i) {
        if (std::find(arm_members.begin(), arm_members.end(), i) == arm_members.end())
          body_clear = !model.memberCollides(probe, i);
      }
      if (!body_clear) continue;
      const reach::ArmSolution arm =
          reach::solveArm(m, side, trunk, body, point, approach, poseReachOptions());
      // Well within the tolerances, not at their edge: a hand that only just gets there (a
      // straight arm) steps on its error at the edge and never settles.
      if (arm.distance > kPoseMargin * s.reach_tolerance ||
          arm.angle > kPoseMargin * kApproachTolerance)
        continue;
      manikin::BodyPose solved = body;
      solved.armOf(side) = arm.arm;
      ReachPose pose;
      pose.state = s;
      setBodyPose(pose.state, solved);
      pose.state.eps = model.params().cone_min;
      if (s.reach_only) {
        pose.state.alpha = pose.state.beta = pose.state.theta_b = 0;
      } else {
        aimHead(model, pose.state);
      }
      pose.state.still_ticks = 0;
      if (!evaluate(model, pose.state, 0, true).solved) continue;
      pose.setting = i;
      pose.side = side;
      return pose;
    }
  }
  return std::nullopt;
}

std::optional<ReachPose> ReachPoseMemo::at(const TaskModel& model, const bb::DynamicState& s,
                                           std::optional<manikin::Posture> only, bool with_way) {
  // Every input reachPoseAt reads: the trunk, the target (for the view), the reach.
  std::vector<double> key = {s.x,
                             s.y,
                             s.theta,
                             s.z,
                             s.target[0],
                             s.target[1],
                             s.target[2],
                             s.target_radius,
                             only ? static_cast<double>(*only) : -1.0,
                             with_way ? 1.0 : 0.0};
  const std::vector<double> reach = reachFields(s);
  key.insert(key.end(), reach.begin(), reach.end());
  std::lock_guard lock(mutex_);
  if (key != key_) {
    pose_ = reachPoseAt(model, s, only);
    if (pose_ && with_way) pose_->way_in = wayIn(model, *pose_);
    key_ = key;
  }
  return pose_;
}

bool nearPostedSpot(const bb::DynamicState& s) {
  return s.reach_set && s.spot_set && std::hypot(s.x - s.spot[0], s.y - s.spot[1]) <= kNearSpot;
}

bb::DynamicState atSpot(const bb::DynamicState& s) {
  bb::DynamicState at = s;
  at.x = s.spot[0];
  at.y = s.spot[1];
  if (s.spot_heading_set) {
    at.theta = s.spot_heading;
  } else if (const Eigen::Vector2d to(s.reach[0] - at.x, s.reach[1] - at.y); to.norm() > 1e-9) {
    at.theta = headingToward(to.x(), to.y());
  }
  return at;
}

double reachSpotRadius(const manikin::Manikin& m) {
  // The shoulder ahead of the hips by at most the hip-shoulder length (the trunk at 90°), the
  // shoulders' half width aside, and a straight arm: a stature's worth bounds all three with a
  // margin for a 1.55-1.95 m manikin (0.31 + 0.13 + 0.44 of it), and keeps the candidates to a
  // few hundred cells.
  return 0.9 * m.stature();
}

std::vector<ReachSpot> reachSpotCandidates(const TaskModel& model, const bb::DynamicState& s,
                                           const FloorGrid& grid, const Eigen::Vector2d& start,
                                           const std::vector<Eigen::Vector2d>& banned,
                                           double ban_radius, const std::vector<double>& turns) {
  std::vector<ReachSpot> out;
  if (!s.reach_set) return out;
  const Eigen::Vector2d g(s.reach[0], s.reach[1]);
  const double radius = reachSpotRadius(model.manikin());
  const std::optional<Eigen::Vector3d> approach = approachOf(s);
  std::optional<Eigen::Vector2d> along;  // the approach's floor direction, when it has one
  if (approach && std::hypot(approach->x(), approach->y()) > 0.3) {
    along = Eigen::Vector2d(approach->x(), approach->y()).normalized();
  }
  const auto [ci, cj] = grid.cellOf(g);
  const int r = static_cast<int>(std::ceil(radius / grid.c)) + 1;
  for (int j = std::max(0, cj - r); j <= std::min(grid.ny - 1, cj + r); ++j) {
    for (int i = std::max(0, ci - r); i <= std::min(grid.nx - 1, ci + r); ++i) {
      const Eigen::Vector2d q = grid.centre(i, j);
      const Eigen::Vector2d to = g - q;
      if (to.norm() > radius || q.x() > grid.hi.x() || q.y() > grid.hi.y()) continue;
      if (std::any_of(banned.begin(), banned.end(),
                      [&](const Eigen::Vector2d& b) { return (b - q).norm() <= ban_radius; }))
        continue;
      const double dist = (q - start).norm();
      for (const double turn : turns) {
        if (to.norm() > 1e-9) out.push_back({q, headingToward(to.x(), to.y()) + turn, dist});
        // Behind the point along the approach (within 60° of its line): facing along it too,
        // the way a hand goes into a hole square to its panel.
        if (along && to.norm() > 1e-9 && to.normalized().dot(*along) > 0.5)
          out.push_back({q, headingToward(along->x(), along->y()) + turn, dist});
      }
    }
  }
  // With an approach, the places that put the forearm along the approach line, facing along it:
  // for every body setting and side, the elbow on the line a forearm and hand from the point, the
  // shoulder an upper arm from the elbow at its height, round the line's far side. A hole a hand's
  // width across holds from a band of trunk places narrower than the grid's cells, which the grid
  // alone misses.
  if (along && approach) {
    const manikin::Manikin& m = model.manikin();
    const Eigen::Vector3d p = reachPointOf(s);
    const Eigen::Vector3d a = approach->normalized();
    for (const double turn : turns) {
      manikin::TrunkPose origin;
      origin.theta = headingToward(along->x(), along->y()) + turn;
      origin.z = s.z;
      for (const manikin::Side side : {manikin::Side::kLeft, manikin::Side::kRight}) {
        if ((s.reach_hand == 1 && side != manikin::Side::kLeft) ||
            (s.reach_hand == 2 && side != manikin::Side::kRight))
          continue;
        for (const BodySetting& setting : kSettings) {
          const manikin::ArmPoints rest = m.armPoints_W(side, origin, bodyOf(setting, m.stature()));
          const double upper = (rest.elbow - rest.shoulder).norm();
          const Eigen::Vector3d elbow = p - (rest.grasp - rest.elbow).norm() * a;
          const double dz = rest.shoulder.z() - elbow.z();
          if (std::abs(dz) >= upper) continue;
          const double r = std::sqrt(upper * upper - dz * dz);
          for (const double phi : kOnLineSwing) {
            const Eigen::Vector2d back = -*along;
            const Eigen::Vector2d to_shoulder(std::cos(phi) * back.x() - std::sin(phi) * back.y(),
                                              std::sin(phi) * back.x() + std::cos(phi) * back.y());
            const Eigen::Vector2d q = elbow.head<2>() + r * to_shoulder - rest.shoulder.head<2>();
            if ((g - q).norm() > radius || q.x() < grid.lo.x() || q.y() < grid.lo.y() ||
                q.x() > grid.hi.x() || q.y() > grid.hi.y())
              continue;
            if (std::any_of(banned.begin(), banned.end(),
                            [&](const Eigen::Vector2d& b) { return (b - q).norm() <= ban_radius; }))
              continue;
            out.push_back({q, origin.theta, (q - start).norm()});
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const ReachSpot& a, const ReachSpot& b) {
    if (a.dist != b.dist) return a.dist < b.dist;
    if (a.p.x() != b.p.x()) return a.p.x() < b.p.x();
    if (a.p.y() != b.p.y()) return a.p.y() < b.p.y();
    return a.theta < b.theta;
  });
  return out;
}

}  // namespace mkp::task
