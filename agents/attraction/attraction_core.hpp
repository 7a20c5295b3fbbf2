#pragma once
// Attraction agent (Bidault et al., section 3.2, "Attraction agent for the manikin"): brings the
// trunk to the target with the best trunk posture, ignoring obstacles.
//
// Let E be the eye point, G the target, P = (x, y) the trunk axis on the floor, y_m = y_T the
// trunk's forward axis, and u = G - E.
//  * Heading:  θ* = atan2(-u_x, u_y) makes the floor projection of y_m collinear with the floor
//    projection of u; contribution dθ = remainder(θ* - θ). When the eye is within 10 cm of the
//    target horizontally (u's projection is ill-defined) the trunk-to-target direction is used;
//    at the fixed point both coincide, because the eye then lies on the trunk's forward ray.
//  * Position: with d = |G_xy - P| and the stop distance d_stop (below), (dx, dy) =
//    (d - d_stop) (G_xy - P)/d when d > d_stop, else 0 (it approaches; it never pushes back).
//    d_stop = max(standing_distance, d_pitch): d_pitch is the trunk-target distance at which the
//    target's elevation seen from the eye equals the head's pitch limit less 1 deg
//    (extension limit for a target above the eyes, flexion limit below), so that attraction never
//    parks the manikin where the head cannot look at the target; the head-orientation agent still
//    steps back when the manikin is closer than that for another reason (see its header).
//  * Intermediate target: while waypoint_active < waypoint_count the goal is that waypoint on the
//    floor: the trunk heads for it (θ* from P to the waypoint) and walks onto it (d_stop = 0); the
//    server moves to the next one once the trunk is within max(2Δ_pos, 5 cm).
//  * Standing spot: once the intermediate targets are passed, a standing spot on the blackboard
//    (proposed by the navigator or the comfort agent, who know where the target can be seen from)
//    replaces the standing distance: the trunk walks onto the spot (d_stop = 0) while it turns to
//    face the target as above.
// Magnitudes are the raw errors (m, rad): the server scales them to Δ_pos and Δ_or when larger,
// so the agent walks at full speed and lands exactly on its goal.
#include <memory>

#include "mkp/agent/agent.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

/// Copyable value; needs only the manikin and the task parameters (no collision geometry).
class AttractionCore final : public agent::Agent {
 public:
  explicit AttractionCore(const task::TaskParams& params);
  /// The agent's factory (no options).
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;
  /// The Δ contribution alone (raw, before the master's normalization).
  [[nodiscard]] bb::Contribution contribution(const bb::DynamicState& s) const;

  /// The stop distance d_stop for this state (see the header comment).
  [[nodiscard]] double stopDistance(const bb::DynamicState& s) const;

 private:
  task::TaskParams params_;
  manikin::Manikin manikin_;
};

}  // namespace mkp::agents
