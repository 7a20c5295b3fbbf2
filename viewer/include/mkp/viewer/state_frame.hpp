#pragma once
// The per-frame state the viewer streams (a JSON text message, >= 30 Hz) and the derived values
// it needs: member poses, members in collision, the vision cone and whether it is clear, the
// head's comfort and the solve conditions. Everything here is pure: the sampler feeds it
// snapshots and the registry, the tests feed it hand-made ones.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::viewer {

/// Geometry derived from one state; expensive (collision queries), cached by the sampler.
struct Derived {
  std::vector<std::array<double, 7>> members;  // per member: x, y, z, qx, qy, qz, qw of X_WM
  std::vector<std::uint32_t> colliding;        // indices of members in collision
  bool cone_valid = false;
  bool cone_free = false;
  std::vector<std::array<double, 3>> cone_vertices;  // apex, base centre, ring (makeFacetedCone)
  std::array<double, 3> eye{}, gaze{};
  task::Evaluation evaluation;
  double compute_ms = 0.0;
};

/// Computes the derived geometry for `s` with the task model (collision of each member,
/// visibility cone at max(eps, cone_min), solve conditions with still_ticks_needed).
[[nodiscard]] Derived derive(const task::TaskModel& model, const bb::DynamicState& s,
                             std::uint32_t still_ticks_needed);

/// Poses of the members only (cheap): for frames between two derivations.
[[nodiscard]] std::vector<std::array<double, 7>> memberPoses(const manikin::Manikin& manikin,
                                                             const bb::DynamicState& s);

struct FrameInput {
  std::uint64_t seq = 0;         // frame counter of this viewer
  std::uint64_t generation = 0;  // attachments to a server so far (see scene_codec.hpp)
  double time_s = 0.0;           // viewer clock (monotonic, s)
  bool server_alive = true;
  std::uint32_t run_status = 0;  // bb::RunStatus, from the server's header
  std::int32_t server_pid = 0;
  const bb::DynamicState* state = nullptr;
  const bb::Registry* registry = nullptr;
  const bb::StaticScene* scene = nullptr;           // head limits, cone range
  const Derived* derived = nullptr;                 // may be null (no task model)
  std::vector<std::array<double, 7>> member_poses;  // used when derived is null or stale
};

/// The JSON state frame (see the README section of the viewer for the field list).
[[nodiscard]] nlohmann::json stateFrame(const FrameInput& in);

/// One registry entry as the page and bbctl name its fields.
[[nodiscard]] nlohmann::json agentJson(const bb::AgentEntry& e);

/// Rounds to `digits` decimals, so frames stay short (nlohmann prints the shortest form).
[[nodiscard]] double rounded(double v, int digits = 5);

}  // namespace mkp::viewer
