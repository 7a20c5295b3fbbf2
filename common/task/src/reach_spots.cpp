#include "mkp/task/reach_spots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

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

/// The arm solve gives one arm among the many that put the hand on the point (the elbow swings
/// round the shoulder-hand line; without an approach the hand turns too), and in a tight hole it
/// is often one that grazes the hole's edge while a neighbour passes clear. So an arm that meets
/// something is slid away from it, the hand kept on the point: a step down the gradient of the
/// arm's collision-line length (the same measure repulsion descends), then reach steps back onto
/// the point, a few times. A pure function of the solved arm: every agent gets the same pose.
constexpr int kRelaxSteps = 4;       // gradient steps at most
constexpr double kRelaxStep = 0.01;  // rad, the joints' change of one gradient step
constexpr int kRelaxReachSteps = 4;  // reach steps back onto the point after each
/// The longest collision line an arm is slid from (m): a graze the slide's 0.04 rad can undo (the
/// arm's capsule, about 4 cm round, cut by an edge to a centimetre or two) leaves 0.1-0.2 m,
/// while an arm through a panel leaves about its girth on each face (0.5 m). Past it, the slide
/// is not tried: most failed settings are of that kind, and each costs the gradient's 14 queries.
constexpr double kRelaxGraze = 0.25;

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

}  // namespace

std::span<const BodySetting> bodySettings() { return kSettings; }

std::optional<manikin::ArmAngles> slideArmClear(const TaskModel& model, bb::DynamicState probe,
                                                manikin::Side side) {
  const ArmContact first = model.armContact(probe, side, false);
  if (!first.collides() || first.inside || first.length > kRelaxGraze) return std::nullopt;
  const Eigen::Vector3d point = reachPointOf(probe);
  const std::optional<Eigen::Vector3d> approach = approachOf(probe);
  const manikin::Manikin& m = model.manikin();
  const manikin::TrunkPose trunk = trunkPose(probe);
  const reach::ReachOptions options = poseReachOptions();
  const manikin::ArmLimits& lim = manikin::armLimits();
  manikin::BodyPose body = bodyPose(probe);
  for (int step = 0; step < kRelaxSteps; ++step) {
    const ArmContact contact = model.armContact(probe, side);
    double norm = 0;
    for (const double g : contact.gradient) norm += g * g;
    norm = std::sqrt(norm);
    if (!(norm > 1e-12)) return std::nullopt;
    manikin::ArmAngles& q = body.armOf(side);
    for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
      q.setValue(j, std::clamp(q.value(j) - kRelaxStep * contact.gradient[j] / norm, lim.lo[j],
                               lim.hi[j]));
    for (int k = 0; k < kRelaxReachSteps; ++k) {
      const reach::ReachStep r = reach::reachStep(m, side, trunk, body, point, approach, options);
      if (r.converged) break;
      for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
        q.setValue(j, q.value(j) + r.delta.value(j));
    }
    setBodyPose(probe, body);
    const ArmContact now = model.armContact(probe, side, false);
    if (now.inside) return std::nullopt;
    if (!now.collides()) return body.armOf(side);
  }
  return std::nullopt;
}

std::optional<ReachPose> reachPoseAt(const TaskModel& model, const bb::DynamicState& s,
                                     std::optional<manikin::Posture> only, ArmSlide slide) {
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
  // The hand well within the tolerances, not at their edge: a hand that only just gets there (a
  // straight arm) steps on its error at the edge and never settles.
  const auto handOn = [&](double distance, double angle) {
    return distance <= kPoseMargin * s.reach_tolerance && angle <= kPoseMargin * kApproachTolerance;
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
  // The poses whose hand is on the point, the body clear, that the task failed, in the order
  // tried: the arm slid clear (ArmSlide) is tried at these.
  std::vector<ReachPose> failed;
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
      if (!handOn(arm.distance, arm.angle)) continue;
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
      pose.setting = i;
      pose.side = side;
      if (evaluate(model, pose.state, 0, true).solved) return pose;
      if (slide == ArmSlide::kWhenNoneHolds) failed.push_back(pose);
    }
  }
  for (ReachPose& pose : failed) {
    const std::optional<manikin::ArmAngles> slid = slideArmClear(model, pose.state, pose.side);
    if (!slid) continue;
    manikin::BodyPose clear = bodyPose(pose.state);
    clear.armOf(pose.side) = *slid;
    setBodyPose(pose.state, clear);
    const reach::ReachStep at = reach::reachStep(m, pose.side, trunk, clear, point, approach);
    if (handOn(at.distance, at.angle) && evaluate(model, pose.state, 0, true).solved) return pose;
  }
  return std::nullopt;
}

std::optional<ReachPose> ReachPoseMemo::lookup(const TaskModel& model, const bb::DynamicState& s,
                                               std::optional<manikin::Posture> only, Way way) {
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
                             way != nullptr ? 1.0 : 0.0};
  const std::vector<double> reach = reachFields(s);
  key.insert(key.end(), reach.begin(), reach.end());
  std::lock_guard lock(mutex_);
  if (key != key_) {
    pose_ = reachPoseAt(model, s, only);
    if (pose_ && way != nullptr) pose_->way_in = way(model, *pose_);
    key_ = key;
  }
  return pose_;
}

std::optional<ReachPose> ReachPoseMemo::at(const TaskModel& model, const bb::DynamicState& s,
                                           std::optional<manikin::Posture> only) {
  return lookup(model, s, only, nullptr);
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

namespace {
/// The approach's floor direction (unit) when its floor part is more than 0.3 of it: the trunk
/// faces along it from behind the point.
std::optional<Eigen::Vector2d> approachFloorDirection(const bb::DynamicState& s) {
  const std::optional<Eigen::Vector3d> approach = approachOf(s);
  if (!approach || !(std::hypot(approach->x(), approach->y()) > 0.3)) return std::nullopt;
  return Eigen::Vector2d(approach->x(), approach->y()).normalized();
}

/// Whether q lies within `radius` of a banned place.
bool nearBanned(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& banned,
                double radius) {
  return std::any_of(banned.begin(), banned.end(),
                     [&](const Eigen::Vector2d& b) { return (b - q).norm() <= radius; });
}

/// Nearest to the start first, then by position and heading: deterministic.
void sortSpots(std::vector<ReachSpot>& spots) {
  std::sort(spots.begin(), spots.end(), [](const ReachSpot& a, const ReachSpot& b) {
    if (a.dist != b.dist) return a.dist < b.dist;
    if (a.p.x() != b.p.x()) return a.p.x() < b.p.x();
    if (a.p.y() != b.p.y()) return a.p.y() < b.p.y();
    return a.theta < b.theta;
  });
}
}  // namespace

std::vector<ReachSpot> reachSpotCandidates(const TaskModel& model, const bb::DynamicState& s,
                                           const FloorGrid& grid, const Eigen::Vector2d& start,
                                           const std::vector<Eigen::Vector2d>& banned,
                                           double ban_radius, const std::vector<double>& turns) {
  std::vector<ReachSpot> out;
  if (!s.reach_set) return out;
  const Eigen::Vector2d g(s.reach[0], s.reach[1]);
  const double radius = reachSpotRadius(model.manikin());
  const std::optional<Eigen::Vector2d> along = approachFloorDirection(s);
  const auto [ci, cj] = grid.cellOf(g);
  const int r = static_cast<int>(std::ceil(radius / grid.c)) + 1;
  for (int j = std::max(0, cj - r); j <= std::min(grid.ny - 1, cj + r); ++j) {
    for (int i = std::max(0, ci - r); i <= std::min(grid.nx - 1, ci + r); ++i) {
      const Eigen::Vector2d q = grid.centre(i, j);
      const Eigen::Vector2d to = g - q;
      if (to.norm() > radius || q.x() > grid.hi.x() || q.y() > grid.hi.y() ||
          nearBanned(q, banned, ban_radius))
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
  if (along) {
    const std::vector<ReachSpot> on_line =
        approachLineSpots(model, s, grid, start, banned, ban_radius, turns);
    out.insert(out.end(), on_line.begin(), on_line.end());
  }
  sortSpots(out);
  return out;
}

std::vector<ReachSpot> approachLineSpots(const TaskModel& model, const bb::DynamicState& s,
                                         const FloorGrid& grid, const Eigen::Vector2d& start,
                                         const std::vector<Eigen::Vector2d>& banned,
                                         double ban_radius, const std::vector<double>& turns) {
  std::vector<ReachSpot> out;
  if (!s.reach_set) return out;
  const std::optional<Eigen::Vector2d> floor_direction = approachFloorDirection(s);
  if (!floor_direction) return out;
  const Eigen::Vector2d along = *floor_direction;
  const Eigen::Vector2d g(s.reach[0], s.reach[1]);
  const double radius = reachSpotRadius(model.manikin());
  // With an approach, the places that put the forearm along the approach line, facing along it:
  // for every body setting and side, the elbow on the line a forearm and hand from the point, the
  // shoulder an upper arm from the elbow at its height, round the line's far side. A hole a hand's
  // width across holds from a band of trunk places narrower than the grid's cells, which the grid
  // alone misses.
  const manikin::Manikin& m = model.manikin();
  const Eigen::Vector3d p = reachPointOf(s);
  const Eigen::Vector3d a = approachOf(s)->normalized();
  for (const double turn : turns) {
    manikin::TrunkPose origin;
    origin.theta = headingToward(along.x(), along.y()) + turn;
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
          const Eigen::Vector2d back = -along;
          const Eigen::Vector2d to_shoulder(std::cos(phi) * back.x() - std::sin(phi) * back.y(),
                                            std::sin(phi) * back.x() + std::cos(phi) * back.y());
          const Eigen::Vector2d q = elbow.head<2>() + r * to_shoulder - rest.shoulder.head<2>();
          if ((g - q).norm() > radius || q.x() < grid.lo.x() || q.y() < grid.lo.y() ||
              q.x() > grid.hi.x() || q.y() > grid.hi.y() || nearBanned(q, banned, ban_radius))
            continue;
          out.push_back({q, origin.theta, (q - start).norm()});
        }
      }
    }
  }
  sortSpots(out);
  return out;
}

}  // namespace mkp::task
