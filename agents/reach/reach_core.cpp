#include "reach_core.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "mkp/reach/reach.hpp"

namespace mkp::agents {

namespace {
constexpr double kBodyStep = 1e-4;       // finite-difference step for trunk flexion (rad), drop (m)
constexpr double kWalkMargin = 0.02;     // m: within this of the comfortable reach, no walk
constexpr double kMaxFlexionStep = 0.1;  // rad, raw
constexpr double kWalkShare = 1.0 / 3.0;
constexpr double kOnLine = 0.02;       // m: the grasp point this near the approach line is on it
constexpr double kSlide = 0.05;        // m: how far ahead of the hand the goal slides in
constexpr double kMaxDropStep = 0.05;  // m, raw
/// A point straight below the shoulder is reached from this many statures away (0.35 m at
/// 1.75 m: a mechanic picks a part off the floor from about there).
constexpr double kMinStandOff = 0.2;
constexpr double kLeastStandOff = 0.05;  // m
/// Near a spot's pose without an approach, the hand this near the point is finished by steps on
/// its error (m).
constexpr double kFineReach = 0.05;
/// The hand within this share of the tolerances is where the task wants it: no more arm steps.
constexpr double kSettled = 0.25;
/// The arm this near one of a way's arms (joint-space distance, rad) is on the way.
constexpr double kOnWay = 0.3;
/// The hand this near the approach line (m) is in the way in's funnel.
constexpr double kFunnel = 0.03;
/// The trunk this near a walk-in's start (m) takes the way's arms there.
constexpr double kAtWalkStart = 0.03;
}  // namespace

/// Where the hand goes next on an approach: the staging point while it is off the line or not
/// lined up with it, else a little further in along the line (`sliding`).
struct ApproachGoal {
  Eigen::Vector3d point;
  bool sliding = false;
};

ApproachGoal approachGoal(const manikin::Manikin& m, manikin::Side side,
                          const manikin::TrunkPose& pose, const manikin::BodyPose& body,
                          const Eigen::Vector3d& p_WR, const Eigen::Vector3d& approach) {
  const Eigen::Vector3d a = approach.normalized();
  const Eigen::Vector3d grasp = m.armPoints_W(side, pose, body).grasp;
  // The grasp point's place along the line p - λ a (λ >= 0 before the point) and off it.
  const double lambda = std::max(0.0, (p_WR - grasp).dot(a));
  const Eigen::Vector3d on_line = p_WR - lambda * a;
  const double off = (grasp - on_line).norm();
  const double angle = std::acos(std::clamp(m.handAxis_W(side, pose, body).dot(a), -1.0, 1.0));
  const double stage = task::approachStage(m, side, pose, body, p_WR, a);
  if (off > kOnLine || angle > task::kApproachTolerance) {
    // Off the line: to the staging point (or where the hand already is along the line, if
    // nearer).
    return {p_WR - std::min(stage, std::max(lambda, kOnLine)) * a, false};
  }
  // On the line and lined up: slide in.
  return {p_WR - std::max(0.0, lambda - kSlide) * a, true};
}

ReachCore::ReachCore(std::shared_ptr<const task::TaskModel> model)
    : model_(model ? std::move(model)
                   : throw std::invalid_argument("reach agent: null task model")),
      manikin_(model_->manikin()) {}

std::unique_ptr<const agent::Agent> ReachCore::make(const agent::Context& context) {
  agent::rejectOptions("reach", context.args);
  return std::make_unique<ReachCore>(std::make_shared<const task::TaskModel>(
      task::TaskModel::fromScene(context.scene, context.environment)));
}

bool ReachCore::bodyClear(const bb::DynamicState& s, manikin::Side side) const {
  const task::ArmMembers arm = model_->armMembers(side);
  for (std::size_t i = 0; i < model_->memberCount(); ++i) {
    if (std::find(arm.begin(), arm.end(), i) != arm.end()) continue;
    if (model_->memberCollides(s, i)) return false;
  }
  return true;
}

agent::Output ReachCore::compute(const bb::DynamicState& s, const agent::Memory& memory) const {
  Memory m = memory.as<Memory>();
  if (!task::nearPostedSpot(s) || m.spot[0] != s.spot[0] || m.spot[1] != s.spot[1]) {
    m = Memory{};
    m.spot[0] = s.spot[0];
    m.spot[1] = s.spot[1];
  } else if (!m.by_steps) {
    const double d = task::handReach(manikin_, s).distance;
    if (m.best_tick == 0 || d < m.best_distance - kArmProgress) {
      m.best_distance = d;
      m.best_tick = s.tick + 1;
    } else if (s.tick + 1 - m.best_tick > kArmStallTicks) {
      m.by_steps = 1;
    }
  }
  agent::Output out;
  out.delta = contribution(s, m.by_steps != 0);
  out.memory = agent::Memory::of(m);
  return out;
}

bb::Contribution ReachCore::contribution(const bb::DynamicState& s, bool by_steps) const {
  bb::Contribution c{};
  if (!s.reach_set) return c;
  const manikin::TrunkPose pose = task::trunkPose(s);
  const manikin::BodyPose body = task::bodyPose(s);
  const Eigen::Vector3d p_WR = task::reachPointOf(s);
  const std::optional<Eigen::Vector3d> approach = task::approachOf(s);
  // Near a posted spot: the reach pose there, in this class (its hand is the reaching one).
  std::optional<task::ReachPose> spot_pose;
  const bool near_spot = task::nearPostedSpot(s);
  if (task::nearOrBehindPostedSpot(s)) {
    spot_pose = spot_pose_.atWithWay(*model_, task::atSpot(s), body.posture);
    // Farther out on the approach's line, only a way that walks the trunk in starts there.
    if (spot_pose && !near_spot && !(spot_pose->way_in.walk_in > 0)) spot_pose.reset();
  }
  const manikin::Side side = spot_pose ? spot_pose->side : task::reachingSide(manikin_, s);
  const std::uint32_t k = static_cast<std::uint32_t>(side);

  // 2. The arm, toward the point or, with an approach, toward where the approach line enters
  // (approachGoal): the forearm lines up with the line before the hand goes in along it.
  const std::optional<ApproachGoal> staged =
      approach ? std::optional(approachGoal(manikin_, side, pose, body, p_WR, *approach))
               : std::nullopt;
  // Near a spot, in joint space toward the pose's arm until the hand is within kFineReach of
  // the point: the arm takes the shape the spot was checked with, where steps on the hand's error
  // alone end against the edge of a hole, or fold the arm the other way round: along the pose's
  // way (task::wayIn) when it starts from rest; with an approach whose way in starts outside,
  // along it once the hand is in its funnel (on the line within kFunnel, lined up with it, no
  // farther out than the way's outermost arm) or the arm on it, and before that by steps on the
  // hand's error to where that arm holds the hand. Then steps on the hand's error finish.
  const Eigen::Vector3d grasp = manikin_.armPoints_W(side, pose, body).grasp;
  std::optional<Eigen::Vector3d> goal;  // steps on the hand's error toward this, else by joints
  // Once the way has stalled (compute(), Memory), steps on the hand's error, the arm's repulsion
  // sliding it.
  const bool by_joints = spot_pose && !by_steps;
  if (by_joints && (grasp - p_WR).norm() > kFineReach) {
    const manikin::ArmAngles& now = body.armOf(side);
    manikin::ArmAngles to = task::bodyPose(spot_pose->state).armOf(side);
    const auto distance = [&](const manikin::ArmAngles& q) { return manikin::armDistance(q, now); };
    const auto nearestOf = [&](const std::vector<manikin::ArmAngles>& way) {
      std::size_t nearest = 0;
      for (std::size_t i = 1; i < way.size(); ++i)
        if (distance(way[i]) < distance(way[nearest])) nearest = i;
      return nearest;
    };
    // The way's arm after the one nearest the arm now, or its first when none is near.
    const auto alongWay = [&](const std::vector<manikin::ArmAngles>& way) {
      const std::size_t nearest = nearestOf(way);
      if (distance(way[nearest]) > kOnWay) return way.front();
      return way[std::min(nearest + 1, way.size() - 1)];
    };
    if (const auto& way = spot_pose->way_in.arms; spot_pose->way_in.from_rest) {
      // A way that walks the trunk in was checked from its start: the arm leaves rest only
      // there, the trunk turned to the spot's heading; once risen onto the way it goes on along
      // it (and holds the way's last arm while the trunk walks in). Else it waits at rest.
      const double walk_in = spot_pose->way_in.walk_in;
      const bool at_start = task::atWalkInStart(s, walk_in, kAtWalkStart);
      const std::size_t nearest = nearestOf(way);
      // Risen: on the way and well off rest (an arm that comes back to rest from elsewhere
      // passes near the way's first arms without having set out from the start).
      const bool risen = distance(way.front()) > kOnWay && distance(way[nearest]) <= kOnWay;
      if (walk_in > 0 && !at_start && !risen) {
        to = way.front();
      } else {
        to = alongWay(way);
      }
    } else if (approach && !way.empty()) {
      const Eigen::Vector3d a = approach->normalized();
      manikin::BodyPose outer = task::bodyPose(spot_pose->state);
      outer.armOf(side) = way.front();
      const Eigen::Vector3d entry =
          manikin_.armPoints_W(side, task::trunkPose(spot_pose->state), outer).grasp;
      const double lambda = (p_WR - grasp).dot(a);
      const double off = (grasp - (p_WR - lambda * a)).norm();
      const double angle =
          std::acos(std::clamp(manikin_.handAxis_W(side, pose, body).dot(a), -1.0, 1.0));
      const bool in_funnel = lambda >= 0 && lambda <= (p_WR - entry).dot(a) + kFunnel &&
                             off <= kFunnel && angle <= task::kApproachTolerance;
      // On the way in joint space counts too: the way's outermost arm holds the hand off the
      // line's direction by up to what the withdrawal's slide off the edges left.
      const std::size_t nearest = nearestOf(way);
      if (in_funnel || distance(way[nearest]) <= kOnWay) {
        to = way[std::min(nearest + 1, way.size() - 1)];
      } else {
        goal = entry;
      }
    }
    if (!goal) {
      for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
        c.v[bb::armDof(k, j)] = to.value(j) - now.value(j);
    }
  } else if (!spot_pose) {
    goal = staged ? staged->point : p_WR;
  } else {
    goal = p_WR;
  }
  // The other arm as the pose has it (at rest): before the spot was posted the nearer hand may
  // have started toward the point, and a hand left half raised meets the rail or the panel the
  // pose was checked clear of.
  if (spot_pose) {
    const std::uint32_t other = 1 - k;
    const manikin::BodyPose pose_body = task::bodyPose(spot_pose->state);
    const manikin::ArmAngles want = pose_body.armOf(static_cast<manikin::Side>(other));
    for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
      c.v[bb::armDof(other, j)] = want.value(j) - s.arm[other][j];
  }
  // The hand well within the tolerance (and the approach's): it stays (steps on a residual error
  // near a straight arm's singularity only jitter, and the task asks no more).
  const task::HandReach there = task::handReach(manikin_, s);
  if (goal && there.side == side && there.distance <= kSettled * s.reach_tolerance &&
      there.angle <= kSettled * task::kApproachTolerance)
    goal.reset();
  if (goal) {
    const reach::ReachStep step = reach::reachStep(manikin_, side, pose, body, *goal, approach);
    for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
      c.v[bb::armDof(k, j)] = step.delta.value(j);
  }

  // 3. The body brings the shoulder within a comfortable reach of the point: a Newton step on
  // the shoulder-point distance in the trunk flexion and the pelvis drop (their finite-difference
  // gradient), only while the distance exceeds it. Not a least-squares share of the hand's error:
  // a hanging hand is below the hip axis, and flexing forward first moves it backward.
  const double reach_len = manikin_.armReach(side);
  const double comfortable = kComfortReach * reach_len;
  const auto shoulderDistance = [&](const manikin::BodyPose& b) {
    return (p_WR - manikin_.armPoints_W(side, pose, b).shoulder).norm();
  };
  const double excess = shoulderDistance(body) - comfortable;
  const Eigen::Vector3d shoulder = manikin_.armPoints_W(side, pose, body).shoulder;
  const Eigen::Vector3d d = p_WR - shoulder;
  const double dz = d.z();
  const double horizontal = std::hypot(d.x(), d.y());
  // Where the point is within a comfortable reach of the standing shoulder; for a point far below
  // or above it, no nearer than kMinStandOff statures: the body bends or squats toward it from
  // there rather than standing on it.
  double wanted = std::max(
      dz * dz < comfortable * comfortable ? std::sqrt(comfortable * comfortable - dz * dz) : 0.0,
      kMinStandOff * manikin_.stature());
  // Only toward a point still ahead of the shoulder along the trunk's way to it: a bent trunk
  // carries the shoulder ahead of the trunk, and past the point the distance grows again.
  const Eigen::Vector2d to_point(p_WR.x() - s.x, p_WR.y() - s.y);
  const bool ahead = to_point.norm() > 1e-9 && Eigen::Vector2d(d.x(), d.y()).dot(to_point) > 0;
  const bool may_walk = ahead && !s.spot_set && !task::givenHeading(s) && bodyClear(s, side);
  bool walking = horizontal > wanted + kWalkMargin && may_walk;
  if (spot_pose) {  // the body of the reach pose at the spot
    c.v[bb::kTrunkFlexion] = std::clamp(spot_pose->state.trunk_flexion - body.trunk_flexion,
                                        -kMaxFlexionStep, kMaxFlexionStep);
    c.v[bb::kPelvisDrop] =
        std::clamp(spot_pose->state.pelvis_drop - body.pelvis_drop, -kMaxDropStep, kMaxDropStep);
  } else if (excess > kWalkMargin && !walking) {  // the body bends once the trunk stands
    Eigen::Vector2d g;
    for (int i = 0; i < 2; ++i) {
      manikin::BodyPose plus = body, minus = body;
      (i == 0 ? plus.trunk_flexion : plus.pelvis_drop) += kBodyStep;
      (i == 0 ? minus.trunk_flexion : minus.pelvis_drop) -= kBodyStep;
      g(i) = (shoulderDistance(plus) - shoulderDistance(minus)) / (2 * kBodyStep);
    }
    if (g.squaredNorm() > 1e-12) {
      const Eigen::Vector2d dq = -excess * g / g.squaredNorm();
      // At most a tenth of a radian and 5 cm a step: the arm's step shares Δ_or with the flexion,
      // and a large body step would leave the arm none.
      c.v[bb::kTrunkFlexion] = std::clamp(dq(0), -kMaxFlexionStep, kMaxFlexionStep);
      c.v[bb::kPelvisDrop] = std::clamp(dq(1), -kMaxDropStep, kMaxDropStep);
    }
    // The body at the ends of its class's ranges and the point still out of reach: the trunk
    // walks on, nearer than the stand-off, until the shoulder is within a comfortable reach (no
    // nearer than kLeastStandOff: a kneeling mechanic shuffles up to what is under a beam's edge).
    const manikin::BodyLimits lim = manikin::bodyLimits(body.posture);
    const double H = manikin_.stature();
    const double flex = std::clamp(body.trunk_flexion + c.v[bb::kTrunkFlexion],
                                   lim.trunk_flexion_lo, lim.trunk_flexion_hi);
    const double drop = std::clamp(body.pelvis_drop + c.v[bb::kPelvisDrop], lim.pelvis_drop_lo * H,
                                   lim.pelvis_drop_hi * H);
    const bool saturated =
        std::abs(flex - body.trunk_flexion) < 1e-6 && std::abs(drop - body.pelvis_drop) < 1e-6;
    if (saturated && may_walk && horizontal > kLeastStandOff + kWalkMargin) {
      walking = true;
      wanted = std::max(kLeastStandOff, dz * dz < comfortable * comfortable
                                            ? std::sqrt(comfortable * comfortable - dz * dz)
                                            : 0.0);
    }
  }

  // 4. The trunk walks in when the point is beyond a comfortable reach.
  if (walking) {
    // A third of Δ_pos a tick at most, as attraction walks at its rate of 3: with attraction's
    // walk the two stay below repulsion's full step, which keeps the trunk out of what it meets.
    // Along the trunk's line to the point, not the shoulder's: attraction faces the trunk to the
    // point, and a walk aimed from the shoulder drifted the trunk sideways while it turned after
    // it (the shoulder swinging back with every turn).
    const Eigen::Vector2d to(p_WR.x() - s.x, p_WR.y() - s.y);
    const double go = std::min(horizontal - wanted, kWalkShare * s.delta_pos);
    if (to.norm() > 1e-9) {
      c.v[bb::kX] = go * to.x() / to.norm();
      c.v[bb::kY] = go * to.y() / to.norm();
    }
  }
  return c;
}

}  // namespace mkp::agents
