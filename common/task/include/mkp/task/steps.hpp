#pragma once
// Turning a gradient into a contribution that the server's normalization keeps as it is.
//
// The server scales each agent's translation (x, y, z) to Δ_pos and its rotation (θ, α, β, θ_b)
// to Δ_or separately, so the direction of a mixed gradient in (x, y, θ, ...) would be bent by the
// normalization. `descentStep` works in the scaled coordinates q̃_i = q_i / Δ_i, where one Δ of
// translation and one Δ of rotation weigh the same: it returns the steepest-descent step of unit
// length in q̃, i.e. c_i = -Δ_i (g_i Δ_i) / |g̃|, g̃_i = g_i Δ_i. Every part of it is within its Δ,
// so the server applies exactly this step ("a full step of Δ along -grad").

#include <array>
#include <cmath>
#include <cstddef>

#include "mkp/state/state.hpp"

namespace mkp::task {

/// One degree of freedom of a gradient: its blackboard component and its partial derivative.
struct Partial {
  bb::Dof dof;
  double d;  // dJ/dq (per m or per rad)
};

using bb::deltaOf;  // Δ_pos for x, y, z, Δ_or for the angles

/// Norm of the gradient in scaled coordinates (the change of J per Δ step).
template <std::size_t N>
double scaledNorm(const std::array<Partial, N>& g, double delta_pos, double delta_or) {
  double s = 0.0;
  for (const auto& p : g) {
    const double gi = p.d * deltaOf(p.dof, delta_pos, delta_or);
    s += gi * gi;
  }
  return std::sqrt(s);
}

/// Adds the unit steepest-descent step (scaled coordinates) times `gain` to c; nothing when the
/// scaled gradient norm is <= min_norm.
template <std::size_t N>
void addDescentStep(bb::Contribution& c, const std::array<Partial, N>& g, double delta_pos,
                    double delta_or, double gain = 1.0, double min_norm = 0.0) {
  const double n = scaledNorm(g, delta_pos, delta_or);
  if (!(n > min_norm) || !std::isfinite(n)) return;
  for (const auto& p : g) {
    const double di = deltaOf(p.dof, delta_pos, delta_or);
    c.v[p.dof] += -gain * di * (p.d * di) / n;
  }
}

}  // namespace mkp::task
