#pragma once
// The meaning of every control command, as a pure function: the command and the session's state
// and registry in, the changed state and registry and the reply out. Separate from the server
// because it touches neither shared memory nor processes (signals and spawns come back as effects
// the server performs), so every command kind, and the tick-boundary rule, is unit-tested without
// a segment (tests/server/command_executor_test.cpp).

#include <bitset>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mkp/blackboard/layout.hpp"
#include "mkp/master/world_bounds.hpp"

namespace mkp::server {

/// What a command may read and change.
struct CommandScope {
  bb::DynamicState& state;
  bb::Registry& reg;
  /// Per agent: pause it when its next process attaches (its slot has no live process now).
  std::bitset<bb::kMaxAgents>& paused_intent;
};

/// True when `path` names an executable file (access(2) X_OK).
bool isExecutableFile(const std::filesystem::path& path);

/// What a command reads but never changes.
struct CommandEnv {
  master::WorldBounds bounds{};
  std::bitset<bb::kMaxAgents> swap_pending;  // agents whose swap process has not attached yet
  bool (*executable)(const std::filesystem::path&) = isExecutableFile;
};

struct Signal {
  std::int32_t pid;
  int signal;  // SIGSTOP or SIGCONT
  bool operator==(const Signal&) const = default;
};

struct SwapRequest {
  std::uint32_t agent;
  std::filesystem::path binary;
  bool successor;  // the slot has a live process: the new one attaches as its successor
};

enum class Reply {
  kNow,        // answer at once (`ok`, `message`)
  kOnPublish,  // a state change: answer ok once a published snapshot carries it
  kAfterSwap,  // answered when the swap's process holds the slot, exits, or times out
};

struct CommandOutcome {
  Reply reply = Reply::kNow;
  bool ok = false;
  std::string message;
  bool registry_changed = false;  // the registry must be published again
  bool control_changed = false;   // the next trajectory line carries the control state
  bool stop = false;              // end the run ("stopped by command")
  std::vector<Signal> signals;    // to send, in this order
  std::optional<SwapRequest> swap;
};

/// Executes one command on `scope`. Never throws for a bad command: the outcome says why.
CommandOutcome executeCommand(const bb::Command& cmd, const CommandScope& scope,
                              const CommandEnv& env);

/// Commands that change the dynamic state (Δ, target, intermediate targets), the run (stop) or
/// the registry's membership at a tick (swap) wait for a tick boundary, so that posts computed on
/// a snapshot are always normalized with that snapshot's Δ values. Pause, resume and rate may act
/// inside a tick (to free it from a stuck agent).
bool needsTickBoundary(const bb::Command& cmd);

/// How many of the queued commands run now, in order: all of them at a tick boundary; inside a
/// tick only those before the first one that needs a boundary (the order is kept).
std::size_t runnablePrefix(std::span<const bb::Command> queued, bool at_boundary);

}  // namespace mkp::server
