#pragma once
// The one JSON form of the blackboard's dynamic state and registry, written by the server's
// report, `bbctl status/agents --json` and the viewer's state frames, so the three never disagree
// on a field's name or unit (radians and metres, as on the blackboard). The field names are the
// ones the viewer's page (viewer/web/*.js) reads.

#include <nlohmann/json.hpp>

#include "mkp/blackboard/layout.hpp"

namespace mkp::state_json {

/// Decimals kept; kFull keeps every bit (nlohmann prints the shortest round-trip form).
inline constexpr int kFull = -1;

struct Rounding {
  int length = kFull;  // poses, target, waypoints (m, rad)
  int fine = kFull;    // ε, Δ_pos, Δ_or
  int us = kFull;      // compute times (µs)
};

/// `v` rounded to `digits` decimals (non-finite: 0); unchanged for kFull.
double rounded(double v, int digits);

/// {"tick", "trunk": {x, y, theta, z}, "head": {alpha, beta, theta_b}, "eps", "target": [x, y, z],
///  "target_radius", "waypoints": [[x, y], ...], "waypoint_active", "delta_pos", "delta_or",
///  "still_ticks", "status"}. Fields of a new state part go next to "waypoints".
nlohmann::json state(const bb::DynamicState& s, const Rounding& r = {});

/// {"name", "state", "pid", "rate", "generation", "binary", "version", "activations", "late",
///  "rejected", "mean_us", "max_us", "swap_pending"}.
nlohmann::json agent(const bb::AgentEntry& e, const Rounding& r = {});
/// The registry's agents, in registry order.
nlohmann::json agents(const bb::Registry& reg, const Rounding& r = {});

}  // namespace mkp::state_json
