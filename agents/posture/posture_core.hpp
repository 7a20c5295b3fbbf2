#pragma once
// Posture agent (issue 25): chooses the posture class, stand, stoop, squat or kneel, and proposes
// it (bb::PostureOp); the reach agent then bends and lowers the body within that class's ranges.
//
// The class the point asks for, from its height h above the floor the manikin stands on, with
// S the standing shoulder height and R the arm's reach (manikin::Manikin::armReach):
//   stand  h >= S - kStandReach R     (a standing arm, slightly lowered, gets there);
//   stoop  h >= kStoopFloor H         (H the stature: the upper body bends toward it);
//   squat  h >= kSquatFloor H;
//   kneel  below.
// Then, because a stooped trunk meets what hangs over the point (a floor beam over a bolt): while
// a low point (below stand) is not reached and a member of the upper body (trunk, neck, head)
// collides, the class
// goes one lower, at most once every kHoldTicks ticks (memory: the escalation and the last change),
// down to kneel. When no reach is asked, or the point no longer asks for a low class, the body
// comes back up to the class the point asks for (stand without a reach); the escalation is then
// forgotten. And when the reach stalls (the hand no nearer at all for kStallTicks while it
// is not there: a standing body held back by a rail or a machine's edge), the class goes one lower
// too: a stoop leans over what holds the trunk back, a squat gets under it (for a point the
// standing class is asked for, no lower than the stoop).
//
// Near a standing spot on the blackboard (task::nearPostedSpot: the navigator's reach spot), the
// class is that of the reach pose at the spot (task::reachPoseAt, the navigator's own test), in
// place of all the above: the spot was chosen with that class, and the rules above guess it.

#include <memory>

#include "mkp/agent/agent.hpp"
#include "mkp/task/reach_spots.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

class PostureCore final : public agent::Agent {
 public:
  explicit PostureCore(std::shared_ptr<const task::TaskModel> model);
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;
  /// The class the reach point asks for before any collision (see the header).
  [[nodiscard]] manikin::Posture askedPosture(const bb::DynamicState& s) const;

  static constexpr double kStandReach = 0.85;
  static constexpr double kStoopFloor = 0.30;
  static constexpr double kSquatFloor = 0.12;
  static constexpr std::uint64_t kHoldTicks = 25;

  /// The hand must come nearer within this many ticks, else the reach has stalled.
  static constexpr std::uint64_t kStallTicks = 150;

  struct Memory {
    std::uint32_t escalation;  // classes below the asked one, for collisions and stalls
    std::uint32_t changed;     // 1 once a class was proposed
    std::uint64_t last_change_tick;
    double best_distance;     // the hand's nearest to its point since best_tick
    std::uint64_t best_tick;  // tick + 1 of that (0: not started)
  };

 private:
  std::shared_ptr<const task::TaskModel> model_;
  mutable task::ReachPoseMemo spot_pose_;
};

}  // namespace mkp::agents
