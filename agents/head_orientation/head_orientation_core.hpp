#pragma once
// Head-orientation agent (Bidault et al., section 3.2, "Head orientation agent"): turns the head
// joint so that the vision axis y_s points at the target, within the joint limits.
//
// With E the eye point, G the target and u_T = R_WT^T (G - E) the direction in the trunk frame,
// the wanted angles are q* = manikin::headAnglesToward(u_T) = (α* = -asin u_z, θ_b* = atan2(-u_x,
// u_y)) with β* = 0 (no lateral bend is needed to aim an axis). Let q_c be q* clamped to the
// limits. Contribution (raw, rad): dα = α_c - α, dβ = -β, dθ_b = θ_b,c - θ_b. The eye moves a
// little with the head, so this is a fixed-point iteration; it converges in a few steps once the
// error is below Δ_or.
//
// Spill-over at the limits (this agent does it, not attraction):
//  * yaw: the part of θ_b* beyond its limit turns the trunk: dθ = θ_b* - θ_b,c (same sense);
//  * pitch: when α* is beyond a pitch limit (target too high overhead, or too low at the feet),
//    the trunk steps back horizontally, away from the target's floor projection (straight back
//    when the target is right above the eyes), by the distance that brings the target's elevation
//    back to the limit: d_back = |h| / tan(limit) - d_eye (h: target height above the eyes,
//    d_eye: current horizontal eye-target distance).
// The attraction agent stops 1 deg short of the same pitch limit, so the two do not fight.
// No spill-over while the trunk walks to a point, or stands on the spot, at a heading given with
// it (a side step, a stance turned from the target: the navigator's narrow-place route): the
// heading and the place are the route's, checked for the body, and a spill pulling the trunk off
// them held it short of its heading, which the walk and the master wait for (bb::kAlignedTurn).
// A task that asks no view (a reach alone, bb::DynamicState::reach_only): nothing need be seen,
// so the head goes to rest (α = β = θ_b = 0, relative to the upper body) rather than crane after
// the hand: the neck's comfort is part of the whole body's (RULA, REBA), and no spill-over.
// The server normalizes the rotation (θ, α, β, θ_b) jointly to Δ_or and the step back to Δ_pos.
#include <memory>

#include "mkp/agent/agent.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

class HeadOrientationCore final : public agent::Agent {
 public:
  explicit HeadOrientationCore(const task::TaskParams& params);
  /// The agent's factory (no options).
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;
  /// The Δ contribution alone (raw, before the master's normalization).
  [[nodiscard]] bb::Contribution contribution(const bb::DynamicState& s) const;

 private:
  task::TaskParams params_;
  manikin::Manikin manikin_;
};

}  // namespace mkp::agents
