#pragma once
// The agent contract: what every elementary agent is, for its process shell (mkp::runtime), for the
// in-process replica of the master (mkp::agents::InProcessRun) and for tests and benchmarks.
//
// An agent is built ready by its factory from the scene and its options (no two-step set-up), and
// is then a const function of the snapshot and of its memory:
//
//     Output compute(const bb::DynamicState& snapshot, const Memory& memory) const
//
// It never sees shared memory. What it keeps between ticks is the Memory value it returns: the
// shell hands it back at the next due tick (zeros before the first), so the state is explicit,
// can be inspected, and a test can drive an agent tick by tick. The Output carries the Δ
// contribution (raw: the master normalizes it to Δ_pos / Δ_or) and, optionally, proposals (the
// intermediate targets, the standing spot, a cone width), which the master validates and applies at
// the tick boundary like the contribution.
//
// Thread safety: compute() may be called from any thread, one call at a time per agent object.

#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "mkp/scene/scene.hpp"
#include "mkp/state/state.hpp"

namespace mkp::collision {
class CollisionEnvironment;
}  // namespace mkp::collision

namespace mkp::agent {

/// An agent's memory between two of its ticks: a fixed-size value (it could live in a mailbox).
struct Memory {
  static constexpr std::size_t kBytes = 256;
  alignas(8) unsigned char bytes[kBytes];

  /// The memory as the agent's own trivially copyable struct (zeros at the first tick).
  template <class T>
  [[nodiscard]] T as() const {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= kBytes);
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }
  template <class T>
  static Memory of(const T& value) {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= kBytes);
    Memory m{};
    std::memcpy(m.bytes, &value, sizeof(T));
    return m;
  }
};
static_assert(std::is_trivially_copyable_v<Memory>);

struct Output {
  bb::Contribution delta{};
  bb::Proposals proposals{};
  Memory memory{};

  /// Proposal helpers.
  void replaceWaypoints(const std::vector<std::pair<double, double>>& points);
  void addWaypoint(double x, double y);
  void clearWaypoints();
  /// After replaceWaypoints / addWaypoint: the trunk walks to point i at this heading (sideways
  /// through a gap) instead of facing it.
  void setWaypointHeading(std::size_t i, double heading_rad);
  /// The standing spot (bb::DynamicState::spot): where the trunk should end up.
  void setSpot(double x, double y);
  /// After setSpot: the trunk stands there at this heading instead of facing the target.
  void setSpotHeading(double heading_rad);
  void clearSpot();
  void requestCone(double eps_rad);
};

class Agent {
 public:
  virtual ~Agent() = default;
  [[nodiscard]] virtual Output compute(const bb::DynamicState& snapshot,
                                       const Memory& memory) const = 0;
};

/// What the factory gets: the scene (static part: obstacles, manikin, cone range, task
/// parameters), the agent's own options (after the shell's), where it runs (for logging and
/// for the operator's control requests; empty in-process), and the session's collision model of
/// the scene's environment when there is one (mapped from the server's model segment; null
/// in-process: an agent that needs one builds it).
struct Context {
  const scene::Scene& scene;
  std::vector<std::string> args;
  std::string session;
  std::string slot;
  std::shared_ptr<const collision::CollisionEnvironment> environment;
};

/// Builds a ready agent; throws std::invalid_argument on bad options (message names the option).
using Factory = std::function<std::unique_ptr<const Agent>(const Context&)>;

/// For agents without options: throws std::invalid_argument naming the first one given.
void rejectOptions(const std::string& agent_name, const std::vector<std::string>& args);

/// Validates the agent's options before any server is reached (throws std::invalid_argument), so
/// that a bad command line fails at once; the factory sees the same options again.
using OptionsCheck = std::function<void(const std::vector<std::string>& args)>;

/// The identity of an agent binary.
struct Info {
  std::string default_slot;  // slot name when --slot is not given
  std::string version;       // reported in the registry
  std::string description;   // for --help
  OptionsCheck check_options = {};
};

/// The early options check of an agent class: its static `checkOptions(args)` when it has one.
template <class AgentClass>
OptionsCheck optionsCheckOf() {
  if constexpr (requires(const std::vector<std::string>& a) { AgentClass::checkOptions(a); }) {
    return [](const std::vector<std::string>& a) { AgentClass::checkOptions(a); };
  } else {
    return {};
  }
}

}  // namespace mkp::agent
