#pragma once
// Supervision of the agent processes: starting them, reaping them, finding out through each
// channel's robust mutex that one is gone, making retired ones exit, following a swap's new process
// until it holds its slot, and the end-of-run shutdown. Separate from the attach protocol (what a
// process asks for) and from the tick loop: this is the only unit that sends SIGTERM/SIGKILL.

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "agent_set.hpp"
#include "attach.hpp"
#include "slots.hpp"

namespace mkp::server {

/// Starts `binary --session S --slot slot extra... args...` (posix_spawn); 0 when it cannot, with
/// the reason in `error`.
pid_t spawnAgent(const std::filesystem::path& binary, const std::string& session,
                 const std::string& slot, const std::vector<std::string>& extra,
                 const std::vector<std::string>& args, std::string& error);

/// The agent set started with the server, before its scene is loaded (`--server-pid`: each waits
/// for the session this server makes, and for no other). Their start, the dynamic loader's work
/// most of all (about 13 ms of CPU an agent), then overlaps the scene's load and the model's build
/// instead of following the model: the agents are ready sooner after it. They are started one at
/// a time, each once the one before sleeps in its wait (or has ended), so that at most one loads
/// beside the server: eight at once took the server's core from it (its scene load came 60-110
/// ms later on two cores). Until `release`, these processes are this object's: if the server
/// fails before it runs (a bad scene, a session in use), the destructor ends them (SIGTERM, then
/// SIGKILL) and reaps them. Each also ends by itself once its server is gone (it watches its
/// parent).
class EarlyAgents {
 public:
  struct Started {
    std::string name;
    pid_t pid;
  };
  EarlyAgents(const std::string& session, std::vector<AgentSpec> agents);
  ~EarlyAgents();
  EarlyAgents(const EarlyAgents&) = delete;
  EarlyAgents& operator=(const EarlyAgents&) = delete;
  /// Stops the chain and hands over those started (to the Server, which supervises and reaps
  /// them from then on, and starts the others itself).
  std::vector<Started> release();

 private:
  void startAll(const std::stop_token& stop) noexcept;
  std::string session_;
  std::vector<AgentSpec> agents_;
  std::vector<Started> started_;  // the chain's, until it is joined
  std::jthread chain_;
};

class Supervisor {
 public:
  /// `startup_timeout_s`: how long a swap's process may take to attach.
  Supervisor(Slots& slots, std::string session, double startup_timeout_s)
      : s_(slots), session_(std::move(session)), startup_timeout_s_(startup_timeout_s) {}

  /// Starts `binary --session S --slot slot [--successor] args...`; 0 (logged) when it cannot.
  pid_t spawn(const std::filesystem::path& binary, const std::string& slot,
              const std::vector<std::string>& args, bool successor);
  /// Supervises a child started before the server ran (EarlyAgents), as if spawned here.
  void adopt(pid_t pid) { children_.push_back(pid); }
  /// Reaps exited children (their exit codes are kept for takeExit).
  void reap();
  /// The exit code of a reaped child (and forgets it), nullopt while it runs.
  std::optional<int> takeExit(pid_t pid);

  /// Liveness of every attached process, through its channel's robust mutex; refreshes heartbeats.
  void probeLiveness();
  /// Follows processes that lost their slot in a hand-over until they exit (SIGTERM, SIGKILL).
  void retire(const std::vector<Retired>& channels);
  void superviseRetired();

  /// A swap whose answer waits for the new process: ok once it holds the slot, an error when it
  /// exits first or does not attach in time (the old process then keeps the slot).
  void addPendingSwap(std::uint64_t command_id, std::uint32_t agent, pid_t pid, std::string binary);
  bool swapPending(std::uint32_t agent) const;
  void superviseSwaps();

  /// End of the run: fails the pending swaps, then waits for every attached process and child to
  /// exit (SIGTERM after 1 s, SIGKILL after 2 s, gives up after 4 s) and marks the slots dead.
  void failPendingSwaps();
  void waitForExits();
  /// When the run failed before its shutdown: ends every child (SIGTERM, SIGKILL after 2 s) and
  /// reaps it.
  void endChildren();

 private:
  struct PendingSwap {
    std::uint64_t command_id;
    std::uint32_t agent;
    pid_t pid;
    std::string binary;
    std::uint64_t deadline_ns;
  };

  Slots& s_;
  std::string session_;
  double startup_timeout_s_;
  std::vector<pid_t> children_;
  std::vector<std::pair<pid_t, int>> exited_;  // reaped children not yet accounted for
  std::vector<Retired> retired_;
  std::vector<PendingSwap> pending_swaps_;
};

}  // namespace mkp::server
