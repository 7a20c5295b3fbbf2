#pragma once
// Visibility agent (Bidault et al., section 3.2, "Visibility agent"): keeps the faceted vision
// cone C free of obstacles, and adapts its half-angle ε_c.
//
// C: apex at the eye E, axis u towards the target G, base shortened in front of G (see
// mkp/task/task_model.hpp). It depends on the manikin through E only, so its vertices v_j are
// functions of q = (x, y, θ, α_b, θ_b): J_j = dv_j/dq = (dv_j/dE)(dE/dq), with dE/dq analytic for
// the trunk (dE/dx = e_x, dE/dy = e_y, dE/dθ = e_z x (E - C)) and by central differences of the
// eye point for the head angles, and dv_j/dE by central differences of the vertex positions with
// the base frame held fixed (a few dozen vector operations, no collision query).
// collisionLineGeneral then gives the collision-line length l of C and dl/dq in one query.
//
// Criterion: J = Σ_i l_i / ρ_i over the collision segments i (length l_i, ρ_i its distance from
// E along u). l alone grows with the distance from the eye to the occluder (the cone's sections
// scale with it), so -grad l would walk the eye towards any occluder without ever uncovering the
// target. J is invariant under that motion (similar sections: l_i and ρ_i scale together), so
// -grad J only acts where a move uncovers part of the cone, across an edge. With A = J and
// B = Σ l_i/ρ_i², dJ/dq ≈ (B/A) dl/dq + B u^T dE/dq: the per-segment derivatives are replaced by
// the query's total dl/dq weighted so that the along-axis motion cancels exactly.
//
// Contributions while C collides (ε shrinks by Δ_or in every case):
//  * only C's flanks collide and ε is above cone_min: nothing else. Narrowing alone frees such a
//    cone; moving the body off the edge as well, against attraction holding it on its spot, and
//    widening again once free, was a to-and-fro of a centimetre that never went still (bench room
//    mix 20240502);
//  * only C's flanks collide (the axis E -> G is free; tested with a needle cone of 1e-3 rad) at
//    ε = cone_min and the manikin is clear: a full steepest-descent step of -grad J in scaled coordinates
//    (task::addDescentStep) on x, y, θ and α_b, θ_b (the head moves the eye too, as the paper
//    notes); a cone contained in an obstacle uses the fallback gradient;
//  * the axis is blocked: -grad J is no guide there (null in the middle of a wide occluder, and
//    near an edge the collision line first GROWS as the cone leaves through a face nearly parallel
//    to its axis, so -grad J points back in). If the manikin is clear the agent posts nothing
//    (attraction keeps approaching, which is what uncovers a target seen through an opening).
//    If a member collides (the manikin is blocked, e.g. pressed against the occluder by
//    attraction: a head-on stall with repulsion), the agent slides the trunk by Δ_pos along the
//    lateral line (horizontal, across the line of sight) toward the nearer end of the occluders'
//    shadow seen from the target (task::lateralShadow), with the component into the contact
//    removed (the contact normal is the repulsion gradient), so it never pushes against the
//    repulsion;
//  * the manikin collides but the axis is free: nothing (contact is the repulsion's business: a
//    full visibility step could cancel the repulsion's, each agent's step being at most Δ).
//  * while C is free: ε widens by Δ_or (up to cone_max) when y_s is inside C and the wider cone
//    would still be free (a look-ahead query, so ε settles instead of oscillating at an edge);
//    ε shrinks by Δ_or when y_s is outside C. (The paper widens whenever y_s is inside C; the
//    look-ahead is our addition so that the agent set can reach a still equilibrium.)
// The server clamps ε to [cone_min, cone_max].
#include <memory>

#include "mkp/agent/agent.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

class VisibilityCore final : public agent::Agent {
 public:
  /// Shares a model already built (in-process use: tests, benchmarks); throws on a null model.
  explicit VisibilityCore(std::shared_ptr<const task::TaskModel> model);
  /// The agent's factory (no options): builds the scene's collision model.
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;

  /// What a computation saw (for tests and tools).
  struct Analysis {
    double length = 0.0;     // l, m
    double criterion = 0.0;  // J
    bool inside = false;
    bool body_contact = false;         // the manikin collided (no gradient step)
    bool shadow_slide = false;         // the shadow slide was posted
    bool axis_blocked = false;         // the axis E -> G itself was blocked
    double grad[5] = {0, 0, 0, 0, 0};  // dJ/d(x, y, θ, α_b, θ_b)
  };
  /// The Δ contribution alone (raw, before the master's normalization), and optionally what the
  /// computation saw.
  [[nodiscard]] bb::Contribution contribution(const bb::DynamicState& s,
                                              Analysis* analysis = nullptr) const;
  [[nodiscard]] Analysis analyze(const bb::DynamicState& s) const {
    Analysis a;
    (void)contribution(s, &a);
    return a;
  }

 private:
  std::shared_ptr<const task::TaskModel> model_;
};

}  // namespace mkp::agents
