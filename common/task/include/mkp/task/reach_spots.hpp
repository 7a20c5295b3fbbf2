#pragma once
// Whole-body reach poses and the standing spots they give (issue 25): where the manikin can
// stand, in which posture class and with which body, for its hand to be on the task's reach
// point while the whole task holds (the solve predicate apart from stillness: no member in an
// obstacle, the hand at the point, and the target seen when the task asks it).
//
// Three agents take the pose from here, so that a reach spot means the same to each:
//  - the navigator plans its route to the first spot (agents/navigator/navigator_core.hpp);
//  - the posture agent, near a spot on the blackboard, chooses the class of the pose there;
//  - the reach agent, near it, bends the trunk and lowers the pelvis toward the pose's values.
// The pose at a spot is a pure function of the blackboard's spot, heading and task: the arm is
// solved from the resting arm, never from the arm of the moment, so every agent computes the
// same pose from the same snapshot.
//
// The body settings are tried most comfortable first: standing (the trunk upright, then bent by
// 10° and 20°), stooping (30° to 90°), squatting (the pelvis half and fully down, the trunk
// 0-60°), half kneeling (0-80°). RULA scores a trunk of 0-20° 2, 20-60° 3, more 4, and legs
// unsupported 2: a stoop is preferred to a squat only by that order, which says that a mechanic
// bends before he crouches (and a kneel comes last: the knee on the floor).
#include <Eigen/Core>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "mkp/manikin/body.hpp"
#include "mkp/state/state.hpp"
#include "mkp/task/task_model.hpp"
#include "mkp/task/viewing_spots.hpp"

namespace mkp::task {

/// One body setting: the class, the trunk flexion (rad) and the pelvis drop as a fraction of the
/// class's range (0 its least drop, 1 its most).
struct BodySetting {
  manikin::Posture posture = manikin::Posture::kStand;
  double trunk_flexion = 0.0;
  double pelvis_u = 0.0;
};
/// Every setting tried, most comfortable first (the file comment).
[[nodiscard]] std::span<const BodySetting> bodySettings();

/// The reaching arm's way to a reach pose (wayIn).
struct WayIn {
  std::vector<manikin::ArmAngles> arms;  // about 0.05 rad apart in joint space, each clear
  bool from_rest = false;                // arms.front() is the resting arm
  /// With an approach, a way that walks the trunk in (m, 0: none): the arms are taken with the
  /// trunk this far back along the approach's floor direction (walkInStart), then held while
  /// the trunk walks straight onto the spot, every 2 cm of it clear.
  double walk_in = 0.0;
};

struct ReachPose {
  bb::DynamicState state{};  // the pose: the trunk as asked, the body, the arm on the point
  std::size_t setting = 0;   // its index in bodySettings()
  manikin::Side side = manikin::Side::kRight;
  /// wayIn(), when asked for (ReachPoseMemo::atWithWay).
  WayIn way_in;
  [[nodiscard]] manikin::Posture posture() const { return task::bodyPose(state).posture; }
};

/// Whether reachPoseAt slides a solved arm that meets something clear of it (slideArmClear).
enum class ArmSlide {
  kNo,             ///< the solved arms only: the navigator's screen of hundreds of places
  kWhenNoneHolds,  ///< when no solved arm holds, the settings again with the arm slid clear
};

/// The first body setting (of class `only`, when given) for which the manikin with its trunk at
/// the pose of `s` (x, y, θ, z) reaches the point and the task holds: the reaching arm solved
/// onto the point (reach::solveArm from the resting arm, the approach asked), the other arm at
/// rest, the head aimed at the target (within its limits) when the task asks a view, else
/// straight. With ArmSlide::kWhenNoneHolds and no such setting, the first whose solved arm,
/// slid clear of what it meets, holds. std::nullopt when none holds, or the task asks no reach.
/// For "either" hand, the arm whose shoulder is nearer the point is tried first. A pose found
/// without the slide is the same with it, for the same `only`: the agents, which ask with it at
/// a posted spot, take the pose the navigator found either way. Cost: a shoulder-distance test per
/// setting; for those within the arm's reach, an arm solve and the solve predicate's tests; the
/// slide, at most four arm-contact gradients per failed setting.
[[nodiscard]] std::optional<ReachPose> reachPoseAt(
    const TaskModel& model, const bb::DynamicState& s,
    std::optional<manikin::Posture> only = std::nullopt, ArmSlide slide = ArmSlide::kWhenNoneHolds);

/// The reaching arm of `s` (on the reach point, solved there) slid clear of what it meets: a few
/// steps down the gradient of the arm's collision-line length (TaskModel::armContact), each
/// followed by reach steps back toward the point (the caller checks that the hand is still on
/// it). The arm solve gives one of the many arms that put the hand there, and in a tight hole
/// often one that grazes the edge while a neighbour passes clear (reachPoseAt,
/// ArmSlide::kWhenNoneHolds). std::nullopt when the arm is clear already, lies inside an
/// obstacle, meets more than a graze (a collision line over 0.25 m), has no gradient, or is not
/// clear after the steps. A pure function of `s`.
[[nodiscard]] std::optional<manikin::ArmAngles> slideArmClear(const TaskModel& model,
                                                              bb::DynamicState s,
                                                              manikin::Side side);

/// The trunk pose of `s` moved to the spot on the blackboard (its heading, or facing the reach
/// point) with the other fields of `s`: where reachPoseAt is asked about a posted spot.
[[nodiscard]] bb::DynamicState atSpot(const bb::DynamicState& s);

/// The trunk this near a spot on the blackboard (m), the posture and reach agents take the body
/// of the reach pose there (the navigator's walk settles on the spot from here).
inline constexpr double kNearSpot = 0.3;
/// The task asks a reach, a spot is posted and the trunk stands within kNearSpot of it.
[[nodiscard]] bool nearPostedSpot(const bb::DynamicState& s);

/// The farthest a way walks the trunk in (WayIn::walk_in), m.
inline constexpr double kWalkInMax = 0.6;
/// The unit floor direction a way walks the trunk in along, for an approach direction (any
/// length): its floor part normalised, when that is at least half the approach (a walk along a
/// steeper one would move the hand off its line); std::nullopt otherwise.
[[nodiscard]] std::optional<Eigen::Vector2d> walkInDirection(const Eigen::Vector3d& approach);
/// Where the trunk takes the arm of a way that walks it in: `walk_in` back from the spot of
/// `at` (the pose's state) along the approach's floor direction.
[[nodiscard]] Eigen::Vector2d walkInStart(const bb::DynamicState& at, double walk_in);
/// How far the trunk of `s` stands behind the spot on the blackboard along the approach's floor
/// direction (m; negative past it), when it stands within kNearSpot of that line, no farther
/// back than kWalkInMax + kNearSpot; std::nullopt otherwise, or without a reach, a posted spot or
/// an approach that has a floor direction. Cheap: where the agents ask whether a way that walks
/// the trunk in may be under way before they solve the pose.
[[nodiscard]] std::optional<double> behindSpotOnApproach(const bb::DynamicState& s);
/// nearPostedSpot(s) or behindSpotOnApproach(s): where the agents take the reach pose at the
/// posted spot (its class, its body, its arm's way), a walk in under way included.
[[nodiscard]] bool nearOrBehindPostedSpot(const bb::DynamicState& s);
/// Whether the trunk of `s` stands at the start of a walk of `walk_in` m onto the spot on the
/// blackboard: its route passed, within `tolerance` (m) of walkInStart along the approach's line
/// and across it, and turned to the spot's heading within bb::kAlignedTurn. Where the arm of such
/// a way may leave rest: the way was checked from there.
[[nodiscard]] bool atWalkInStart(const bb::DynamicState& s, double walk_in, double tolerance);
/// The arm distance (joint space, rad) within which the reaching arm holds a way's last arm:
/// the trunk walks in only then.
inline constexpr double kHeldArm = 0.03;

/// reachPoseAt remembered for its last inputs (the agents ask it about the same posted spot tick
/// after tick). Thread-safe; the answer is reachPoseAt's, so a cache miss changes nothing.
class ReachPoseMemo {
 public:
  /// reachPoseAt(model, s, only).
  [[nodiscard]] std::optional<ReachPose> at(const TaskModel& model, const bb::DynamicState& s,
                                            std::optional<manikin::Posture> only);
  /// The same with its way_in filled (wayIn). Beside the ways (reach_ways.cpp): an agent that asks
  /// only at() does not link the arm's search.
  [[nodiscard]] std::optional<ReachPose> atWithWay(const TaskModel& model,
                                                   const bb::DynamicState& s,
                                                   std::optional<manikin::Posture> only);

 private:
  using Way = WayIn (*)(const TaskModel&, const ReachPose&);
  [[nodiscard]] std::optional<ReachPose> lookup(const TaskModel& model, const bb::DynamicState& s,
                                                std::optional<manikin::Posture> only, Way way);
  std::mutex mutex_;
  std::vector<double> key_;
  std::optional<ReachPose> pose_;
};

/// The reaching arm's way to the pose, arms about 0.05 rad apart in joint space, each clear, and
/// the straight legs between them clear where the search slid past an edge:
///  - with an approach, its way in, from outside (the hand the staging distance out along the
///    approach line, task::approachStage, or as far as it comes out, the arm clear) to the pose's
///    arm, found backwards by withdrawing the hand along the line out of what it reaches into,
///    the arm sliding off the edges it meets (its collision-line gradient); empty when the arm
///    cannot get clear. It starts from rest (`from_rest`) when the resting arm has a way of the
///    two direct kinds below to its outermost arm; else it starts outside, and the arm must be
///    brought there otherwise. Cost: up to 600 arm steps with an arm-contact gradient each;
///  - without one, from the resting arm: straight in joint space when that is clear, else with
///    the arm raised and the elbow folded first (the hand up near the body, then out over a rail
///    or an edge), else found backwards from the pose's arm toward rest, sliding off what the arm
///    meets; empty when the arm stalls on the way.
[[nodiscard]] WayIn wayIn(const TaskModel& model, const ReachPose& pose);
/// Without an approach, whether the arm has a way from rest to the pose of the first two kinds
/// (straight, or raised with the elbow folded): a few dozen arm queries, then, where those meet
/// something, a search in joint space (arm_path, a few thousand arm queries at most); with an
/// approach, whether its way in exists from rest (the withdrawal along the line, a few hundred
/// arm queries at most, then the direct way to its outermost arm, else the walk in). The way's
/// walk-in distance (0: the trunk stands on the spot), or std::nullopt without a way.
[[nodiscard]] std::optional<double> directWay(const TaskModel& model, const ReachPose& pose);

/// Farther than this from the reach point's floor point, no trunk place can reach it (a bent
/// trunk's shoulder ahead of the hips plus a straight arm, with a margin): the radius the
/// candidate spots are sought within.
[[nodiscard]] double reachSpotRadius(const manikin::Manikin& m);

/// A candidate trunk place for the reach: on a grid cell's centre, facing the reach point, or
/// with an approach also facing along it (from behind the point).
struct ReachSpot {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double theta = 0.0;
  double dist = 0.0;  // from the query's start
};
/// The candidates within reachSpotRadius of the reach point's floor point, nearest to `start`
/// first (then by position and heading: deterministic); the banned places (within ban_radius)
/// left out. Each heading turned by every one of `turns` (rad; {0}: as above). No geometric
/// test: reachPoseAt says which hold.
[[nodiscard]] std::vector<ReachSpot> reachSpotCandidates(
    const TaskModel& model, const bb::DynamicState& s, const FloorGrid& grid,
    const Eigen::Vector2d& start, const std::vector<Eigen::Vector2d>& banned, double ban_radius,
    const std::vector<double>& turns = {0.0});
/// Of those, with an approach that has a floor direction, the places that put the forearm along
/// the approach line, facing along it (each turned by `turns`): for every body setting and side,
/// the elbow on the line a forearm and hand from the point, the shoulder an upper arm from the
/// elbow round the line's far side. Empty without such an approach.
[[nodiscard]] std::vector<ReachSpot> approachLineSpots(
    const TaskModel& model, const bb::DynamicState& s, const FloorGrid& grid,
    const Eigen::Vector2d& start, const std::vector<Eigen::Vector2d>& banned, double ban_radius,
    const std::vector<double>& turns = {0.0});

}  // namespace mkp::task
