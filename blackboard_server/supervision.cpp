#include "supervision.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <utility>

#include "mkp/blackboard/sync.hpp"

namespace mkp::server {

pid_t spawnAgent(const std::filesystem::path& binary, const std::string& session,
                 const std::string& slot, const std::vector<std::string>& extra,
                 const std::vector<std::string>& args, std::string& error) {
  std::vector<std::string> argv_s = {binary.string(), "--session", session, "--slot", slot};
  argv_s.insert(argv_s.end(), extra.begin(), extra.end());
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_s.size() + 1);
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, binary.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    error = fmt::format("cannot start {}: {}", binary.string(), std::strerror(rc));
    return 0;
  }
  return pid;
}

namespace {

/// Ends the processes (SIGTERM; SIGKILL after 2 s) and reaps them. The agents end at once on
/// SIGTERM, wherever they are.
void endAndReap(std::vector<pid_t> pids) {
  for (const pid_t p : pids) kill(p, SIGTERM);
  const std::uint64_t t0 = bb::monotonicNs();
  bool killed = false;
  while (!pids.empty()) {
    std::erase_if(pids, [](pid_t p) {
      int status = 0;
      return waitpid(p, &status, WNOHANG) != 0;  // reaped, or not ours any more
    });
    if (!killed && bb::monotonicNs() - t0 > 2000 * kMs) {
      for (const pid_t p : pids) kill(p, SIGKILL);
      killed = true;
    }
    if (!pids.empty()) usleep(2000);
  }
}

/// Whether process `pid` runs or waits to run (state R; D, an uninterruptible wait, counts as
/// running too: a load from disk); false once it sleeps, has stopped or ended.
bool running(pid_t pid) {
  std::FILE* f = std::fopen(fmt::format("/proc/{}/stat", pid).c_str(), "r");
  if (f == nullptr) return false;
  char buf[512];
  const std::size_t n = std::fread(buf, 1, sizeof(buf) - 1, f);
  std::fclose(f);
  buf[n] = '\0';
  const char* close = std::strrchr(buf, ')');  // the command name may hold spaces and parens
  return close != nullptr && close[1] == ' ' && (close[2] == 'R' || close[2] == 'D');
}

}  // namespace

EarlyAgents::EarlyAgents(const std::string& session, std::vector<AgentSpec> agents)
    : session_(session), agents_(std::move(agents)) {
  try {
    chain_ = std::jthread([this](const std::stop_token& stop) { startAll(stop); });
  } catch (const std::system_error&) {
    // No thread to spare: the server starts every agent at run time, as it would without this.
  }
}

void EarlyAgents::startAll(const std::stop_token& stop) noexcept try {
  const std::vector<std::string> extra = {"--server-pid", std::to_string(getpid())};
  for (const auto& spec : agents_) {
    if (stop.stop_requested()) return;
    std::string error;
    const pid_t pid = spawnAgent(spec.binary, session_, spec.name, extra, spec.args, error);
    if (pid == 0) continue;  // the server starts it again at run time, and says why it cannot
    started_.push_back({spec.name, pid});
    // Next once this one waits for the session (or is gone): polled every half millisecond.
    while (!stop.stop_requested() && running(pid)) usleep(500);
  }
} catch (...) {
  // Out of memory in the chain: the agents not started yet are started at run time.
}

std::vector<EarlyAgents::Started> EarlyAgents::release() {
  chain_.request_stop();
  if (chain_.joinable()) chain_.join();
  return std::exchange(started_, {});
}

EarlyAgents::~EarlyAgents() {
  std::vector<pid_t> pids;  // those never handed over
  for (const auto& a : release()) pids.push_back(a.pid);
  endAndReap(std::move(pids));
}

void Supervisor::endChildren() { endAndReap(std::exchange(children_, {})); }

pid_t Supervisor::spawn(const std::filesystem::path& binary, const std::string& slot,
                        const std::vector<std::string>& args, bool successor) {
  std::vector<std::string> extra;
  if (successor) extra.emplace_back("--successor");
  std::string error;
  const pid_t pid = spawnAgent(binary, session_, slot, extra, args, error);
  if (pid == 0) {
    s_.log()(error);
    return 0;
  }
  children_.push_back(pid);
  return pid;
}

void Supervisor::reap() {
  for (auto it = children_.begin(); it != children_.end();) {
    int status = 0;
    if (waitpid(*it, &status, WNOHANG) == *it) {
      // Kept for a pending swap or the startup wait; bounded by the number of spawns.
      exited_.emplace_back(*it, WIFEXITED(status)     ? WEXITSTATUS(status)
                                : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                                      : -1);
      it = children_.erase(it);
    } else {
      ++it;
    }
  }
}

std::optional<int> Supervisor::takeExit(pid_t pid) {
  for (auto it = exited_.begin(); it != exited_.end(); ++it) {
    if (it->first == pid) {
      const int code = it->second;
      exited_.erase(it);
      return code;
    }
  }
  return std::nullopt;
}

void Supervisor::probeLiveness() {
  for (std::uint32_t a = 0; a < s_.reg.count; ++a) {
    auto& e = s_.entry(a);
    for (std::uint32_t* cp : {&e.channel, &e.successor_channel}) {
      const std::uint32_t c = *cp;
      if (c >= kNoChannel) continue;
      auto& lock = s_.mbox().channels[c].liveness;
      const auto r = bb::tryLockRobust(lock);
      if (r == bb::TryLock::kBusy) continue;
      if (r != bb::TryLock::kBroken) bb::unlockRobust(lock);
      if (cp == &e.channel) {
        s_.markDead(a, "exited");
      } else {
        s_.ch[c] = ChannelRt{};
        e.successor_channel = kNoChannel;
        s_.registry_dirty = true;
      }
    }
    const std::uint32_t c = e.channel;
    if (c < kNoChannel) {
      e.heartbeat_ns =
          bb::atomicRef(s_.mbox().channels[c].heartbeat_ns).load(std::memory_order_relaxed);
    }
  }
}

void Supervisor::retire(const std::vector<Retired>& channels) {
  retired_.insert(retired_.end(), channels.begin(), channels.end());
}

void Supervisor::superviseRetired() {
  const std::uint64_t now = bb::monotonicNs();
  for (auto it = retired_.begin(); it != retired_.end();) {
    auto& c = s_.ch[it->channel];
    const auto r = bb::tryLockRobust(s_.mbox().channels[it->channel].liveness);
    if (r == bb::TryLock::kAcquired || r == bb::TryLock::kOwnerDied) {
      bb::unlockRobust(s_.mbox().channels[it->channel].liveness);
      if (c.status == bb::ChannelStatus::kRetired) {
        c = ChannelRt{};
        bb::atomicRef(s_.header().answers[it->channel].status).store(0, std::memory_order_release);
      }
      it = retired_.erase(it);
      continue;
    }
    if (now > c.retire_deadline) {
      kill(it->pid, c.retire_stage == 0 ? SIGTERM : SIGKILL);
      c.retire_stage += 1;
      c.retire_deadline = now + 1000 * kMs;
    }
    ++it;
  }
}

void Supervisor::addPendingSwap(std::uint64_t command_id, std::uint32_t agent, pid_t pid,
                                std::string binary) {
  pending_swaps_.push_back(
      PendingSwap{command_id, agent, pid, std::move(binary),
                  bb::monotonicNs() + static_cast<std::uint64_t>(startup_timeout_s_ * 1e9)});
}

bool Supervisor::swapPending(std::uint32_t agent) const {
  return std::any_of(pending_swaps_.begin(), pending_swaps_.end(),
                     [&](const PendingSwap& p) { return p.agent == agent; });
}

void Supervisor::superviseSwaps() {
  for (auto it = pending_swaps_.begin(); it != pending_swaps_.end();) {
    auto& e = s_.entry(it->agent);
    const std::string name(bb::fixedString(e.name));
    std::string failure;
    if (e.pid == it->pid && e.channel < kNoChannel) {
      s_.art[it->agent].binary = it->binary;
      s_.reply(it->command_id, true,
               fmt::format("{} swapped to pid {} (generation {})", name, e.pid, e.generation));
      it = pending_swaps_.erase(it);
      continue;
    }
    if (const auto code = takeExit(it->pid)) {
      failure = fmt::format("{} exited with code {} before attaching", it->binary, *code);
    } else if (bb::monotonicNs() > it->deadline_ns) {
      failure = fmt::format("{} did not attach within {} s", it->binary, startup_timeout_s_);
      kill(it->pid, SIGKILL);  // reaped by reap()
      if (e.successor_channel < kNoChannel && s_.ch[e.successor_channel].pid == it->pid) {
        s_.ch[e.successor_channel] = ChannelRt{};
        e.successor_channel = kNoChannel;
      }
    }
    if (failure.empty()) {
      ++it;
      continue;
    }
    const std::string keeper = e.channel < kNoChannel ? fmt::format("pid {} keeps the slot", e.pid)
                                                      : std::string("the slot stays empty");
    s_.reply(it->command_id, false,
             fmt::format("swap of '{}' failed: {}; {}", name, failure, keeper));
    s_.registry_dirty = true;
    it = pending_swaps_.erase(it);
  }
}

void Supervisor::failPendingSwaps() {
  for (const auto& p : pending_swaps_) {
    s_.reply(p.command_id, false,
             fmt::format("swap of '{}' failed: the run ended before {} attached",
                         bb::fixedString(s_.entry(p.agent).name), p.binary));
  }
  pending_swaps_.clear();
}

void Supervisor::waitForExits() {
  for (std::uint32_t a = 0; a < s_.reg.count; ++a) {
    const auto& e = s_.entry(a);
    if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused && e.pid > 0)
      kill(e.pid, SIGCONT);
  }
  s_.wakeChannels(~0U);
  auto attached = [&] {
    std::vector<std::pair<std::uint32_t, pid_t>> out;
    for (std::uint32_t c = 0; c < bb::kMaxChannels; ++c) {
      auto& ch = s_.ch[c];
      if (ch.status == bb::ChannelStatus::kFree || ch.status == bb::ChannelStatus::kRejected)
        continue;
      auto& lock = s_.mbox().channels[c].liveness;
      const auto r = bb::tryLockRobust(lock);
      if (r == bb::TryLock::kBusy) {
        out.emplace_back(c, ch.pid);
      } else if (r != bb::TryLock::kBroken) {
        bb::unlockRobust(lock);
        ch.status = bb::ChannelStatus::kFree;
      }
    }
    return out;
  };
  const std::uint64_t t0 = bb::monotonicNs();
  int stage = 0;
  for (;;) {
    reap();
    const auto left = attached();
    if (left.empty() && children_.empty()) break;
    const std::uint64_t waited = bb::monotonicNs() - t0;
    if (stage == 0 && waited > 1000 * kMs) {
      for (const auto& [c, pid] : left) kill(pid, SIGTERM);
      for (pid_t p : children_) kill(p, SIGTERM);
      stage = 1;
    } else if (stage == 1 && waited > 2000 * kMs) {
      for (const auto& [c, pid] : left) kill(pid, SIGKILL);
      for (pid_t p : children_) kill(p, SIGKILL);
      stage = 2;
    } else if (stage == 2 && waited > 4000 * kMs) {
      s_.log()("some agent processes did not exit");
      break;
    }
    usleep(2000);
  }
  for (std::uint32_t a = 0; a < s_.reg.count; ++a) {
    auto& e = s_.entry(a);
    if (e.channel < kNoChannel) {
      e.channel = kNoChannel;
      e.state = static_cast<std::uint32_t>(bb::AgentState::kDead);
    }
  }
  s_.publishRegistry(true);
}

}  // namespace mkp::server
