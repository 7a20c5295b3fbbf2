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
#include <vector>

#include "attach.hpp"
#include "slots.hpp"

namespace mkp::server {

class Supervisor {
 public:
  /// `startup_timeout_s`: how long a swap's process may take to attach.
  Supervisor(Slots& slots, std::string session, double startup_timeout_s)
      : s_(slots), session_(std::move(session)), startup_timeout_s_(startup_timeout_s) {}

  /// Starts `binary --session S --slot slot [--successor] args...`; 0 (logged) when it cannot.
  pid_t spawn(const std::filesystem::path& binary, const std::string& slot,
              const std::vector<std::string>& args, bool successor);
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
