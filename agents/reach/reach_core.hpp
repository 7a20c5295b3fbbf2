#pragma once
// Reach agent (issue 25; the paper's conclusion couples "agents enabling accessibility" with
// the visibility agents): brings a hand's grasp point onto the task's reach point.
//
// Only when the task asks a reach (bb::DynamicState::reach_set); otherwise it posts nothing, so a
// visibility task runs as without it. Each activation:
//  1. the hand: the one the task names, or for "either" the one whose shoulder is nearer the point
//     (the hand already nearer its target keeps it within 5 cm, so the choice does not flip);
//  2. the arm: one damped-least-squares step of mkp::reach on the grasp point (and the hand's
//     direction when an approach is asked), within the joint limits: the arm joints' components;
//  3. the body, for what the arm cannot close: while the point is beyond a comfortable reach of
//     the shoulder (kComfortReach of the arm's reach), a Newton step on that distance in the trunk
//     flexion and the pelvis drop, within the posture class the posture agent chose;
//  4. the trunk walks in when the point is beyond that reach horizontally: toward the point's
//     floor projection, until the shoulder is within it (no nearer than a fifth of the stature for
//     a point far below or above: the body bends toward it from there), and only while no member
//     but the reaching arm meets anything: the trunk does not push into what stands in front of
//     it (repulsion would slide it along, away from the point). The heading stays the
//     attraction agent's (it faces the target, which is the reach point for a reach alone).
// Near a standing spot on the blackboard (task::nearPostedSpot: the navigator's reach spot), it
// takes the reach pose there in the current class (task::reachPoseAt, the navigator's own test):
// the trunk flexion and pelvis drop step toward the pose's (in place of step 3), and the arm moves
// in joint space along the pose's way (task::wayIn: from rest, or with an approach from outside
// the hole once the hand is in its funnel), the last 5 cm by step 2; where the hand comes no
// nearer for kArmStallTicks on the way, by step 2 until the spot changes (Memory). A way that
// walks the trunk in (task::WayIn::walk_in) is taken on the approach's line behind the spot too:
// the arm leaves rest only with the trunk at the walk's start, and holds the way's last arm while
// the navigator walks the trunk in. While a spot is posted the trunk does not walk (the
// navigator walks it there). Anywhere, a hand within a quarter of the tolerances stays: steps on
// a residual error near a straight arm only jitter.
// The master normalizes the joints to Δ_or and the pelvis drop and the walk to Δ_pos.

#include <memory>

#include "mkp/agent/agent.hpp"
#include "mkp/manikin/manikin.hpp"
#include "mkp/task/reach_spots.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

class ReachCore final : public agent::Agent {
 public:
  /// Shares a model already built (in-process use: tests, benchmarks); throws on a null model.
  explicit ReachCore(std::shared_ptr<const task::TaskModel> model);
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;
  /// The Δ contribution alone (raw, before the master's normalization). `by_steps`: near a spot,
  /// steps on the hand's error rather than the joint-space way (compute() switches to them when
  /// the way stalls, see Memory).
  [[nodiscard]] bb::Contribution contribution(const bb::DynamicState& s,
                                              bool by_steps = false) const;

  /// What compute() keeps between ticks: near a spot, the hand's nearest to its point and when;
  /// the arm moving by joints that has not come kArmProgress nearer for kArmStallTicks switches
  /// to steps on the hand's error (a straight way in joint space held on a rail by the arm's
  /// repulsion), until the spot changes.
  struct Memory {
    double spot[2];
    double best_distance;
    std::uint64_t best_tick;  // tick + 1 (0: not started)
    std::uint32_t by_steps;
    std::uint32_t pad;
  };
  static constexpr std::uint64_t kArmStallTicks = 600;
  static constexpr double kArmProgress = 0.01;  // m
  /// No member but arm `side`'s meets an obstacle.
  [[nodiscard]] bool bodyClear(const bb::DynamicState& s, manikin::Side side) const;

  /// The fraction of the arm's reach the trunk walks in to (a straight arm is at its limit).
  static constexpr double kComfortReach = 0.9;

 private:
  std::shared_ptr<const task::TaskModel> model_;
  const manikin::Manikin& manikin_;
  mutable task::ReachPoseMemo spot_pose_;
};

}  // namespace mkp::agents
