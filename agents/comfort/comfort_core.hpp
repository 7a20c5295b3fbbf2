#pragma once
// Comfort agent: the paper's stated future work, "the optimum distance to see the target
// according to the task" (Bidault et al., conclusion), as one more elementary agent.
//
// Once the target is seen (the solve predicate holds apart from stillness), the intermediate
// targets are passed and the posture has settled (a few still ticks, the trunk facing the target
// within 5 deg of head rotation), it looks round the trunk's
// position for a standing spot from which the posture is more comfortable while the target stays
// visible, and proposes it (the standing spot of the blackboard, which attraction walks onto; head
// orientation re-aims the head there).
//
// Candidates: steps of 0.1, 0.2 and 0.4 m toward and away from the target and round it (along
// the circle through the trunk), the trunk facing the target and the head aimed at it. A
// candidate counts when the body is collision-free and the cone free at its widest (cone_max:
// the visibility agent widens ε wherever the cone is free and steps away from whatever its flanks
// touch, so only such a spot is a rest point), there and every 5 cm of the straight walk there,
// and the aim is within the head's joint limits; candidates are compared by, in this order:
//  1. the task's viewing distance (eye to target, scene `task.viewing_distance`): inside the
//     range before outside it, then the smaller excess;
//  2. ISO 11226:2000, 4.2 (head and neck): acceptable, then conditional, then not acceptable
//     (head inclination 0-25 deg acceptable, extension not acceptable without head support,
//     lateral bending within ±10 deg, axial rotation within ±45 deg: mkp::comfort);
//  3. the joint-range discomfort of Yang, Marler, Kim, Arora & Abdel-Malek (2004): each head
//     angle's deviation from neutral normalised by its range, plus their penalty near the limits
//     (mkp::comfort::jointDiscomfort).
// The candidates are ranked four per activation (the search's state in the agent's memory, so
// that no activation overruns a realtime period), and the search goes on while the manikin stays
// within 1 cm and 1 deg of where it started; a search that found nothing is not repeated from
// the same place. The best candidate is proposed when it is strictly better than the current
// posture, so the sequence of spots improves monotonically and ends; then the agent is silent and
// the agent set comes to rest. A proposed spot the manikin has not reached after 12 ticks per Δ_pos
// of its distance (300 at least) is given up: the agents have found a balance on the way (the
// cone's flank against an edge, say) where they would move to and fro for ever. The agent then
// proposes the spot it started from, where the posture held, and never that spot again; after four
// such spots it stays silent. Where no ISO-acceptable posture exists (a target above the eyes needs
// neck extension) it still finds the least uncomfortable one; the run report gives the ISO rule.
//
// With a reach in the task (issue 25) it weighs the whole body instead, once the whole task holds
// (the hand on the point, the target seen when also asked) and the manikin has settled on its
// standing spot: the candidates as above, round the reach point's floor point, each holding the
// reach pose the posture and reach agents take at a posted spot (task::reachPoseAt: its body
// setting and arm are a pure function of the spot; without the arm's slide, task::ArmSlide,
// which would cost a few arm-contact gradients at every candidate whose solved arm meets
// something: a pose found without it is the one the agents take with it), and ranked by
//  1. the whole body's RULA grand score (McAtamney & Corlett 1993, task::bodyComfortOf);
//  2. REBA's (Hignett & McAtamney 2000);
//  3. the neck as above (ISO 11226, then the joint-range discomfort).
// A candidate is proposed only when it lowers RULA's action level, REBA's risk level or the ISO
// class (a point within a level, or the joint-range discomfort alone, is not worth the walk and
// the reach again), when the arm has a way from rest to its pose (task::directWay: the agents'
// usual way there) and when the pose holds every 5 cm of the walk there in the body setting of
// the current one (the class, the trunk's flexion and the pelvis's drop), so that the hand can
// stay on the point while the trunk steps over and only the arm changes: a body that bends or
// lowers on the way met the rail it was checked clear of in its final setting, in the first
// trials. Where the agents hold the task in a pose other than the spot's, it proposes nothing. Not
// with an approach direction: an arm in an access hole does not walk sideways with the trunk (the
// navigator's spot, chosen along the hole's axis, stays). A proposed spot where the whole task does
// not hold again in time (as above, plus π/Δ_or ticks for the arm to go back to rest and out again
// along the pose's way) is given up as above, and one that someone else replaces before it is
// reached counts as given up too (the navigator took its own spot back).
//
// Not modelled: Hill & Kroemer's preferred line of sight (-29 deg ± 11.6 deg below the
// horizontal) mixes eye and head rotation, while this manikin's vision axis is the head's own
// axis (the solve predicate needs y_s within the cone), so it has no eye-in-head angle to give.
#include <cstdint>
#include <memory>

#include "mkp/agent/agent.hpp"
#include "mkp/comfort/comfort.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

class ComfortCore final : public agent::Agent {
 public:
  /// Shares a model already built (tests, benchmarks); throws on a null model.
  explicit ComfortCore(std::shared_ptr<const task::TaskModel> model);
  /// The agent's factory (no options).
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;

  /// How a standing position ranks (lower is better), see the header comment.
  struct Rank {
    bool valid = false;          // the target is visible from there with the head within limits
    double distance_excess = 0;  // m outside the viewing distance range
    std::int32_t rula = 0;       // with a reach: the whole body's RULA grand score (else 0)
    std::int32_t reba = 0;       // with a reach: REBA's final score (else 0)
    std::int32_t setting = -1;   // with a reach: the pose's body setting (task::bodySettings)
    comfort::PostureRank posture;
    [[nodiscard]] bool betterThan(const Rank& o) const;
    /// With a reach: a lower RULA action level, REBA risk level or ISO class than the current
    /// posture's (`current`: its RULA grand and REBA scores and ISO class), compared in that
    /// order. A score within the same level, or the joint-range discomfort alone, moves no
    /// mechanic (they break ties among the candidates that are worth it).
    [[nodiscard]] bool worthMovingFrom(const std::int32_t (&current)[3]) const;
  };
  /// The rank of standing at (x, y) facing the target, the head aimed at it.
  [[nodiscard]] Rank rankAt(const bb::DynamicState& s, double x, double y) const;
  /// With a reach: the rank of the reach pose at a spot posted at (x, y) (the spot's heading on
  /// the blackboard kept, else facing the reach point); invalid where no pose holds.
  [[nodiscard]] Rank reachRankAt(const bb::DynamicState& s, double x, double y) const;
  /// With a reach: the arm has a way from rest to the pose at `to`, and the pose holds in body
  /// setting `setting` there and every 5 cm of the straight walk there from `from`.
  [[nodiscard]] bool clearReachWalk(const bb::DynamicState& s, const Eigen::Vector2d& from,
                                    const Eigen::Vector2d& to, std::int32_t setting) const;
  /// The body, facing the target, is collision-free and the widest cone free every 5 cm on the
  /// straight walk there.
  [[nodiscard]] bool clearWalk(const bb::DynamicState& s, const Eigen::Vector2d& from,
                               const Eigen::Vector2d& to) const;

 private:
  std::shared_ptr<const task::TaskModel> model_;
  comfort::HeadRanges ranges_;
};

}  // namespace mkp::agents
