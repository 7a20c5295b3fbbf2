#include "server.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/master/master.hpp"
#include "resume.hpp"

extern char** environ;

namespace mkp::server {

namespace {

volatile std::sig_atomic_t g_stop = 0;

constexpr std::uint64_t kMs = 1000000ULL;
constexpr std::uint32_t kNoChannel = bb::kMaxChannels;

struct ChannelRt {
  bb::ChannelStatus status = bb::ChannelStatus::kFree;
  std::uint64_t request_seen = 0;
  std::uint64_t post_seen = 0;
  std::int32_t pid = 0;
  std::uint32_t agent = 0;
  std::uint64_t retire_deadline = 0;  // retired: SIGTERM then SIGKILL after this
  int retire_stage = 0;
};

struct AgentRt {
  // For respawn and swaps: the binary and args the slot was declared with.
  std::filesystem::path binary;
  std::vector<std::string> args;
  bool paused_intent = false;  // paused before its process attached (or when it died)
  double total_us = 0;
  master::AgentBook book;  // the master's per-agent memory (proposal rate limit)
  pid_t spawned_pid = 0;   // the process the server last started for this slot at startup
};

/// A swap whose answer waits for the new process: ok once it holds the slot, an error when it
/// exits first or does not attach in time (the old process then keeps the slot).
struct PendingSwap {
  std::uint64_t command_id;
  std::uint32_t agent;
  pid_t pid;
  std::string binary;
  std::uint64_t deadline_ns;
};

}  // namespace

struct Server::Impl {
  ServerConfig cfg;
  scene::Scene scene;
  std::unique_ptr<SolveCheck> check;
  std::optional<bb::ServerBlackboard> board;
  bb::DynamicState state{};
  bb::Registry reg{};
  std::array<ChannelRt, bb::kMaxChannels> ch{};
  std::array<AgentRt, bb::kMaxAgents> art{};
  std::vector<pid_t> children;
  std::vector<std::pair<pid_t, int>> exited;  // reaped children not yet accounted for: exit code
  std::vector<PendingSwap> pending_swaps;
  master::WorldBounds bounds{};
  bool registry_dirty = true;
  std::vector<std::pair<std::uint64_t, std::string>> answers_on_publish;  // see answerOnPublish
  std::uint64_t registry_published_ns = 0;
  std::uint32_t attach_seen = 0;
  bool stop_requested = false;
  std::string end_reason;
  bb::RunStatus end_status = bb::RunStatus::kRunning;
  int trajectory = -1;         // file descriptor, see flushTrajectory
  std::string trajectory_buf;  // whole lines not yet written
  std::uint64_t trajectory_flushed_ns = 0;
  bool control_dirty = true;  // the next trajectory line carries the control state (see resume.hpp)
  std::optional<ResumePoint> resume_point;
  std::uint64_t start_ns = 0;
  std::uint64_t ticks_done = 0;
  std::vector<std::string> warnings;

  // ---------------------------------------------------------------- helpers
  void log(const std::string& line) const {
    if (!cfg.quiet) fmt::print(stderr, "blackboard_server[{}]: {}\n", cfg.session, line);
  }
  bb::AgentEntry& entry(std::uint32_t i) { return reg.agents[i]; }
  bb::StateHeader& header() { return board->state(); }
  bb::MboxHeader& mbox() { return board->mbox(); }

  void answer(std::uint32_t c, bb::ChannelStatus status, std::uint32_t agent,
              std::uint64_t generation, const std::string& message, std::uint64_t seq) {
    auto& a = header().answers[c];
    bb::atomicRef(a.status).store(static_cast<std::uint32_t>(status), std::memory_order_relaxed);
    a.agent = agent;
    bb::atomicRef(a.generation).store(generation, std::memory_order_relaxed);
    bb::copyName(a.message, message.c_str());
    if (seq) bb::atomicRef(a.answered_seq).store(seq, std::memory_order_release);
    std::atomic_thread_fence(std::memory_order_seq_cst);
    wakeChannel(c);
  }
  void setChannelStatus(std::uint32_t c, bb::ChannelStatus s) {
    ch[c].status = s;
    bb::atomicRef(header().answers[c].status)
        .store(static_cast<std::uint32_t>(s), std::memory_order_release);
    wakeChannel(c);
  }
  void wakeChannels(std::uint32_t bits) {
    bb::atomicRef(header().wake_word).fetch_add(1, std::memory_order_seq_cst);
    bb::futexWakeBits(header().wake_word, bits);
  }
  void wakeChannel(std::uint32_t c) { wakeChannels(1U << c); }

  void publishRegistry(bool force) {
    const std::uint64_t now = bb::monotonicNs();
    if (!force && !registry_dirty && now - registry_published_ns < 10 * kMs) return;
    board->publishRegistry(reg);
    registry_dirty = false;
    registry_published_ns = now;
  }

  // ------------------------------------------------------------- processes
  /// The exit code of a reaped child (and forgets it), nullopt while it runs.
  std::optional<int> takeExit(pid_t pid) {
    for (auto it = exited.begin(); it != exited.end(); ++it) {
      if (it->first == pid) {
        const int code = it->second;
        exited.erase(it);
        return code;
      }
    }
    return std::nullopt;
  }

  pid_t spawn(const std::filesystem::path& binary, const std::string& slot,
              const std::vector<std::string>& args, bool successor) {
    std::vector<std::string> argv_s = {binary.string(), "--session", cfg.session, "--slot", slot};
    if (successor) argv_s.emplace_back("--successor");
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, binary.c_str(), nullptr, nullptr, argv.data(), environ);
    if (rc != 0) {
      log(fmt::format("cannot start {}: {}", binary.string(), std::strerror(rc)));
      return 0;
    }
    children.push_back(pid);
    return pid;
  }

  void reapChildren() {
    for (auto it = children.begin(); it != children.end();) {
      int status = 0;
      if (waitpid(*it, &status, WNOHANG) == *it) {
        // Kept for a pending swap or the startup wait; bounded by the number of spawns.
        exited.emplace_back(*it, WIFEXITED(status)     ? WEXITSTATUS(status)
                                 : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                                       : -1);
        it = children.erase(it);
      } else {
        ++it;
      }
    }
  }

  // ------------------------------------------------------------- registry
  std::uint32_t findOrAdd(std::string_view name, std::string& error, bool* created = nullptr) {
    if (created) *created = false;
    const std::size_t i = bb::findAgent(reg, name);
    if (i < bb::kMaxAgents) return static_cast<std::uint32_t>(i);
    if (created) *created = true;
    if (reg.count >= bb::kMaxAgents) {
      error = fmt::format("the registry is full ({} slots)", bb::kMaxAgents);
      return bb::kMaxAgents;
    }
    const std::uint32_t n = reg.count++;
    auto& e = entry(n);
    e = bb::AgentEntry{};
    bb::copyName(e.name, std::string(name).c_str());
    e.state = static_cast<std::uint32_t>(bb::AgentState::kWaiting);
    e.rate = 1;
    e.channel = kNoChannel;
    e.successor_channel = kNoChannel;
    registry_dirty = true;
    return n;
  }

  /// A dead process may have left its post half-written (post_seq odd): start the channel's post
  /// protocol afresh, so the next process on it posts from an even count. Only while nobody
  /// writes the channel: its holder is dead, or attached but not yet answered.
  void resetPostProtocol(std::uint32_t c) {
    bb::atomicRef(mbox().channels[c].post_seq).store(0, std::memory_order_release);
    ch[c].post_seen = 0;
  }

  void markDead(std::uint32_t agent, const char* why) {
    auto& e = entry(agent);
    if (e.channel < kNoChannel) {
      const std::uint32_t c = e.channel;
      ch[c] = ChannelRt{};
      ch[c].status = bb::ChannelStatus::kFree;
      resetPostProtocol(c);
      bb::atomicRef(header().answers[c].status).store(0, std::memory_order_release);
    }
    // A paused slot stays paused for the next process (the registry shows it dead meanwhile).
    if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused)
      art[agent].paused_intent = true;
    e.channel = kNoChannel;
    e.state = static_cast<std::uint32_t>(bb::AgentState::kDead);
    registry_dirty = true;
    log(fmt::format("agent '{}' (pid {}) {}; slot marked dead", bb::fixedString(e.name), e.pid,
                    why));
  }

  // ---------------------------------------------------------------- attach
  void processAttachRequests() {
    const std::uint32_t seq = bb::atomicRef(mbox().attach_seq).load(std::memory_order_acquire);
    if (seq == attach_seen) return;
    attach_seen = seq;
    for (std::uint32_t c = 0; c < bb::kMaxChannels; ++c) {
      auto& channel = mbox().channels[c];
      const std::uint64_t rseq = bb::atomicRef(channel.request.seq).load(std::memory_order_acquire);
      if (rseq == ch[c].request_seen) continue;
      const bb::AttachRequest req = channel.request;  // copied once, then validated
      handleAttach(c, req, rseq);
    }
  }

  void handleAttach(std::uint32_t c, const bb::AttachRequest& req, std::uint64_t rseq) {
    // A new request on a channel means its previous holder is gone (the lease is exclusive).
    if (ch[c].status == bb::ChannelStatus::kActive)
      markDead(ch[c].agent, "was replaced on its channel");
    if (ch[c].status == bb::ChannelStatus::kStandby) {
      entry(ch[c].agent).successor_channel = kNoChannel;
    }
    ch[c] = ChannelRt{};
    ch[c].request_seen = rseq;
    const std::string name(bb::fixedString(req.name));
    auto reject = [&](const std::string& why) {
      log(fmt::format("attach of '{}' (pid {}) refused: {}", name, req.pid, why));
      answer(c, bb::ChannelStatus::kRejected, 0, 0, why, rseq);
    };
    if (name.empty() || name.size() >= bb::kNameLen) return reject("bad slot name");
    try {
      validateSlotName(name, "slot");
    } catch (const AgentSetError& e) {
      return reject(e.what());
    }
    if (req.pid <= 0 || kill(req.pid, 0) != 0) return reject("bad pid");
    if (req.rate < bb::kRateMin || req.rate > bb::kRateMax)
      return reject(fmt::format("rate must be from {} to {}", bb::kRateMin, bb::kRateMax));
    std::string error;
    bool created = false;
    const std::uint32_t a = findOrAdd(name, error, &created);
    if (a >= bb::kMaxAgents) return reject(error);
    auto& e = entry(a);
    if (created) {  // a slot nobody declared: the process brings its own rate and pause state
      e.rate = req.rate;
      art[a].paused_intent = req.paused != 0;
    }
    const auto state = static_cast<bb::AgentState>(e.state);
    const bool live = e.channel < kNoChannel;
    ch[c].pid = req.pid;
    ch[c].agent = a;
    if (live) {
      if (!req.successor) {
        return reject(
            fmt::format("slot '{}' is held by live pid {}; use swap to replace it", name, e.pid));
      }
      if (e.successor_channel < kNoChannel)
        return reject(fmt::format("slot '{}' already has a swap pending", name));
      e.successor_channel = c;
      ch[c].status = bb::ChannelStatus::kStandby;
      resetPostProtocol(c);
      registry_dirty = true;
      log(fmt::format("agent '{}' successor pid {} on standby", name, req.pid));
      answer(c, bb::ChannelStatus::kStandby, a, e.generation + 1, "standby", rseq);
      return;
    }
    // First attach, or reattach after death: rate and pause state of the slot carry over.
    const bool paused = state == bb::AgentState::kPaused || art[a].paused_intent;
    e.generation += 1;
    e.pid = req.pid;
    e.channel = c;
    bb::copyName(e.binary, bb::fixedString(req.binary).data());
    bb::copyName(e.version, std::string(bb::fixedString(req.version)).c_str());
    e.state =
        static_cast<std::uint32_t>(paused ? bb::AgentState::kPaused : bb::AgentState::kWorking);
    art[a].paused_intent = false;
    ch[c].status = bb::ChannelStatus::kActive;
    resetPostProtocol(c);
    registry_dirty = true;
    if (paused) kill(req.pid, SIGSTOP);
    log(fmt::format("agent '{}' attached: pid {}, rate {}, generation {}{}", name, req.pid, e.rate,
                    e.generation, paused ? ", paused" : ""));
    answer(c, bb::ChannelStatus::kActive, a, e.generation, "active", rseq);
  }

  /// Swaps pending successors in, at a tick boundary (called between ticks only).
  void handOver() {
    for (std::uint32_t a = 0; a < reg.count; ++a) {
      auto& e = entry(a);
      if (e.successor_channel >= kNoChannel) continue;
      const std::uint32_t nc = e.successor_channel;
      const std::uint32_t oc = e.channel;
      e.successor_channel = kNoChannel;
      if (oc < kNoChannel) {
        ch[oc].status = bb::ChannelStatus::kRetired;
        ch[oc].retire_deadline = bb::monotonicNs() + 1000 * kMs;
        retired.push_back({oc, ch[oc].pid});
        setChannelStatus(oc, bb::ChannelStatus::kRetired);
        if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused)
          kill(ch[oc].pid, SIGCONT);
      }
      const bool paused = static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused;
      e.channel = nc;
      e.generation += 1;
      e.pid = ch[nc].pid;
      const auto& req = mbox().channels[nc].request;
      bb::copyName(e.binary, std::string(bb::fixedString(req.binary)).c_str());
      bb::copyName(e.version, std::string(bb::fixedString(req.version)).c_str());
      if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kDead ||
          static_cast<bb::AgentState>(e.state) == bb::AgentState::kWaiting) {
        e.state = static_cast<std::uint32_t>(bb::AgentState::kWorking);
      }
      ch[nc].status = bb::ChannelStatus::kActive;
      if (paused) kill(e.pid, SIGSTOP);
      answer(nc, bb::ChannelStatus::kActive, a, e.generation, "active", 0);
      registry_dirty = true;
      log(fmt::format("agent '{}' swapped to pid {} at tick {} (generation {})",
                      bb::fixedString(e.name), e.pid, state.tick, e.generation));
    }
  }

  struct Retired {
    std::uint32_t channel;
    std::int32_t pid;
  };
  std::vector<Retired> retired;

  void superviseRetired() {
    const std::uint64_t now = bb::monotonicNs();
    for (auto it = retired.begin(); it != retired.end();) {
      auto& c = ch[it->channel];
      const auto r = bb::tryLockRobust(mbox().channels[it->channel].liveness);
      if (r == bb::TryLock::kAcquired || r == bb::TryLock::kOwnerDied) {
        bb::unlockRobust(mbox().channels[it->channel].liveness);
        if (c.status == bb::ChannelStatus::kRetired) {
          c = ChannelRt{};
          bb::atomicRef(header().answers[it->channel].status).store(0, std::memory_order_release);
        }
        it = retired.erase(it);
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

  /// Liveness of every attached process, through its channel's robust mutex.
  void probeLiveness() {
    for (std::uint32_t a = 0; a < reg.count; ++a) {
      auto& e = entry(a);
      for (std::uint32_t* cp : {&e.channel, &e.successor_channel}) {
        const std::uint32_t c = *cp;
        if (c >= kNoChannel) continue;
        auto& lock = mbox().channels[c].liveness;
        const auto r = bb::tryLockRobust(lock);
        if (r == bb::TryLock::kBusy) continue;
        if (r != bb::TryLock::kBroken) bb::unlockRobust(lock);
        if (cp == &e.channel) {
          markDead(a, "exited");
        } else {
          ch[c] = ChannelRt{};
          e.successor_channel = kNoChannel;
          registry_dirty = true;
        }
      }
      const std::uint32_t c = e.channel;
      if (c < kNoChannel) {
        e.heartbeat_ns =
            bb::atomicRef(mbox().channels[c].heartbeat_ns).load(std::memory_order_relaxed);
      }
    }
  }

  // -------------------------------------------------------------- commands
  void result(std::uint64_t id, bool ok, const std::string& message) {
    // Registry effects (pause, rate) are visible before the answer; state effects go through
    // answerOnPublish.
    publishRegistry(false);
    auto& r = header().results[id % bb::kResultRing];
    r.ok = ok ? 1 : 0;
    bb::copyName(r.message, message.c_str());
    bb::atomicRef(r.id).store(id, std::memory_order_release);
    bb::atomicRef(header().result_seq).fetch_add(1, std::memory_order_release);
    bb::futexWake(header().result_seq);
    if (!ok) log("command refused: " + message);
  }

  // State effects (Δ, target, waypoints) are answered once a snapshot carries them, so that an
  // "ok" means every reader can see the change.
  void answerOnPublish(std::uint64_t id, std::string message) {
    answers_on_publish.emplace_back(id, std::move(message));
  }

  void publishState() {
    board->publishState(state);
    for (const auto& [id, message] : answers_on_publish) result(id, true, message);
    answers_on_publish.clear();
  }

  /// Commands that change the dynamic state (Δ, target, intermediate targets), the run (stop)
  /// or the registry's membership at a tick (swap) wait for a tick boundary: posts computed on a
  /// snapshot are always normalized with that snapshot's Δ values.
  static bool needsTickBoundary(const bb::Command& cmd) {
    switch (static_cast<bb::CommandKind>(cmd.kind)) {
      case bb::CommandKind::kPause:
      case bb::CommandKind::kResume:
      case bb::CommandKind::kPauseAll:
      case bb::CommandKind::kResumeAll:
      case bb::CommandKind::kRate:
        return false;
      default:
        return true;
    }
  }

  /// Executes queued commands in order. Inside a tick (`at_boundary` false: the collector's quiet
  /// slice, so that pausing a stuck agent frees the tick) only registry commands run, and none
  /// past the first command that needs a tick boundary, so the order is kept.
  void processCommands(bool at_boundary = true) {
    const std::uint64_t write = bb::atomicRef(mbox().command_write).load(std::memory_order_acquire);
    std::uint64_t read = header().command_read;
    if (write == read) return;
    if (write < read || write - read > bb::kCommandRing)
      read = write > bb::kCommandRing ? write - bb::kCommandRing : 0;
    for (; read < write; ++read) {
      const bb::Command cmd = mbox().commands[read % bb::kCommandRing];
      if (!at_boundary && needsTickBoundary(cmd)) break;
      execute(cmd);
    }
    bb::atomicRef(header().command_read).store(read, std::memory_order_release);
  }

  std::uint32_t agentByName(const bb::Command& cmd, std::string& error) {
    const std::string name(bb::fixedString(cmd.agent));
    const std::size_t i = bb::findAgent(reg, name);
    if (i >= bb::kMaxAgents) {
      error = fmt::format("unknown agent '{}'", name);
      return bb::kMaxAgents;
    }
    return static_cast<std::uint32_t>(i);
  }

  void setPaused(std::uint32_t a, bool paused) {
    auto& e = entry(a);
    const auto s = static_cast<bb::AgentState>(e.state);
    if (paused && s == bb::AgentState::kWorking) {
      e.state = static_cast<std::uint32_t>(bb::AgentState::kPaused);
      if (e.pid > 0) kill(e.pid, SIGSTOP);
    } else if (!paused && s == bb::AgentState::kPaused) {
      e.state = static_cast<std::uint32_t>(e.channel < kNoChannel ? bb::AgentState::kWorking
                                                                  : bb::AgentState::kWaiting);
      if (e.pid > 0 && e.channel < kNoChannel) kill(e.pid, SIGCONT);
    } else if (s == bb::AgentState::kWaiting || s == bb::AgentState::kDead) {
      art[a].paused_intent = paused;
      if (paused) e.state = static_cast<std::uint32_t>(bb::AgentState::kPaused);
    }
    registry_dirty = true;
  }

  void execute(const bb::Command& cmd) {
    std::string error;
    const auto kind = static_cast<bb::CommandKind>(cmd.kind);
    auto finite = [&](int n) {
      for (int i = 0; i < n; ++i) {
        if (!std::isfinite(cmd.args[i])) return false;
      }
      return true;
    };
    switch (kind) {
      case bb::CommandKind::kPause:
      case bb::CommandKind::kResume: {
        const std::uint32_t a = agentByName(cmd, error);
        if (a >= bb::kMaxAgents) return result(cmd.id, false, error);
        setPaused(a, kind == bb::CommandKind::kPause);
        return result(cmd.id, true,
                      fmt::format("{} {}", bb::fixedString(entry(a).name),
                                  toString(static_cast<bb::AgentState>(entry(a).state))));
      }
      case bb::CommandKind::kPauseAll:
      case bb::CommandKind::kResumeAll: {
        const std::string except(bb::fixedString(cmd.agent));
        int n = 0;
        for (std::uint32_t a = 0; a < reg.count; ++a) {
          if (bb::fixedString(entry(a).name) == except) continue;
          setPaused(a, kind == bb::CommandKind::kPauseAll);
          ++n;
        }
        return result(cmd.id, true,
                      fmt::format("{} agents {}", n,
                                  kind == bb::CommandKind::kPauseAll ? "paused" : "resumed"));
      }
      case bb::CommandKind::kRate: {
        const std::uint32_t a = agentByName(cmd, error);
        if (a >= bb::kMaxAgents) return result(cmd.id, false, error);
        const double r = cmd.args[0];
        if (!finite(1) || r < bb::kRateMin || r > bb::kRateMax || r != std::floor(r)) {
          return result(cmd.id, false,
                        fmt::format("rate must be an integer from {} to {}, got {}", bb::kRateMin,
                                    bb::kRateMax, r));
        }
        entry(a).rate = static_cast<std::uint32_t>(r);
        registry_dirty = true;
        return result(cmd.id, true,
                      fmt::format("{} rate {}", bb::fixedString(entry(a).name), entry(a).rate));
      }
      case bb::CommandKind::kDeltaPos:
      case bb::CommandKind::kDeltaOr: {
        const double v = cmd.args[0];
        const double limit = kind == bb::CommandKind::kDeltaPos ? 1.0 : M_PI / 4;
        if (!finite(1) || v <= 0 || v > limit) {
          return result(cmd.id, false,
                        fmt::format("delta must be finite and in (0, {}], got {}", limit, v));
        }
        (kind == bb::CommandKind::kDeltaPos ? state.delta_pos : state.delta_or) = v;
        control_dirty = true;
        return answerOnPublish(cmd.id, "ok");
      }
      case bb::CommandKind::kTarget: {
        const std::string why =
            master::validateTarget(bounds, cmd.args[0], cmd.args[1], cmd.args[2]);
        if (!why.empty()) return result(cmd.id, false, why);
        std::copy(cmd.args, cmd.args + 3, state.target);
        state.still_ticks = 0;
        control_dirty = true;
        return answerOnPublish(cmd.id, "ok");
      }
      case bb::CommandKind::kWaypointAdd: {
        const std::string why = master::validateFloorPoint(bounds, cmd.args[0], cmd.args[1]);
        if (!why.empty()) return result(cmd.id, false, why);
        if (state.waypoint_count >= bb::kMaxWaypoints) {
          return result(cmd.id, false, fmt::format("at most {} waypoints", bb::kMaxWaypoints));
        }
        state.waypoints[state.waypoint_count][0] = cmd.args[0];
        state.waypoints[state.waypoint_count][1] = cmd.args[1];
        state.waypoint_count += 1;
        state.still_ticks = 0;
        control_dirty = true;
        return answerOnPublish(cmd.id, fmt::format("waypoint {} added", state.waypoint_count));
      }
      case bb::CommandKind::kWaypointClear:
        state.waypoint_count = 0;
        state.waypoint_active = 0;
        control_dirty = true;
        return answerOnPublish(cmd.id, "waypoints cleared");
      case bb::CommandKind::kSwap: {
        const std::uint32_t a = agentByName(cmd, error);
        if (a >= bb::kMaxAgents) return result(cmd.id, false, error);
        const std::filesystem::path bin(std::string(bb::fixedString(cmd.path)));
        if (!bin.is_absolute() || access(bin.c_str(), X_OK) != 0) {
          return result(cmd.id, false, fmt::format("'{}' is not an executable file", bin.string()));
        }
        const bool pending = std::any_of(pending_swaps.begin(), pending_swaps.end(),
                                         [&](const PendingSwap& p) { return p.agent == a; });
        if (entry(a).successor_channel < kNoChannel || pending) {
          return result(cmd.id, false, "a swap is already pending for this agent");
        }
        const pid_t pid = spawn(bin, std::string(bb::fixedString(entry(a).name)), art[a].args,
                                entry(a).channel < kNoChannel);
        if (pid == 0) return result(cmd.id, false, fmt::format("cannot start '{}'", bin.string()));
        // Answered by superviseSwaps once the new process holds the slot, exits, or times out.
        pending_swaps.push_back(PendingSwap{
            cmd.id, a, pid, bin.string(),
            bb::monotonicNs() + static_cast<std::uint64_t>(cfg.startup_timeout_s * 1e9)});
        return;
      }
      case bb::CommandKind::kStop:
        stop_requested = true;
        end_reason = "stopped by command";
        return result(cmd.id, true, "stopping");
      case bb::CommandKind::kNone:
        break;
    }
    result(cmd.id, false, fmt::format("unknown command kind {}", cmd.kind));
  }

  void superviseSwaps() {
    for (auto it = pending_swaps.begin(); it != pending_swaps.end();) {
      auto& e = entry(it->agent);
      const std::string name(bb::fixedString(e.name));
      std::string failure;
      if (e.pid == it->pid && e.channel < kNoChannel) {
        art[it->agent].binary = it->binary;
        result(it->command_id, true,
               fmt::format("{} swapped to pid {} (generation {})", name, e.pid, e.generation));
        it = pending_swaps.erase(it);
        continue;
      }
      if (const auto code = takeExit(it->pid)) {
        failure = fmt::format("{} exited with code {} before attaching", it->binary, *code);
      } else if (bb::monotonicNs() > it->deadline_ns) {
        failure = fmt::format("{} did not attach within {} s", it->binary, cfg.startup_timeout_s);
        kill(it->pid, SIGKILL);  // reaped by reapChildren
        if (e.successor_channel < kNoChannel && ch[e.successor_channel].pid == it->pid) {
          ch[e.successor_channel] = ChannelRt{};
          e.successor_channel = kNoChannel;
        }
      }
      if (failure.empty()) {
        ++it;
        continue;
      }
      const std::string keeper = e.channel < kNoChannel
                                     ? fmt::format("pid {} keeps the slot", e.pid)
                                     : std::string("the slot stays empty");
      result(it->command_id, false,
             fmt::format("swap of '{}' failed: {}; {}", name, failure, keeper));
      registry_dirty = true;
      it = pending_swaps.erase(it);
    }
  }

  /// Writes the buffered lines. Lines are only ever written whole, in one write(2) per flush, so
  /// a crash loses at most the last half second and leaves no torn line (except the rare write
  /// the kernel cuts short at a page boundary when the process is killed during it:
  /// mkp::report::readCompleteLines drops such a tail).
  void flushTrajectory() {
    std::size_t done = 0;
    while (trajectory >= 0 && done < trajectory_buf.size()) {
      const ssize_t n =
          ::write(trajectory, trajectory_buf.data() + done, trajectory_buf.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        log(fmt::format("cannot write the trajectory {}: {}", cfg.trajectory.string(),
                        std::strerror(errno)));
        ::close(trajectory);
        trajectory = -1;
        break;
      }
      done += static_cast<std::size_t>(n);
    }
    trajectory_buf.clear();
    trajectory_flushed_ns = bb::monotonicNs();
  }

  void flushTrajectoryIfDue() {
    // Half a second at most, and at most ~1 MiB held (at 100,000 ticks/s that is 20 ms).
    if (trajectory >= 0 && (bb::monotonicNs() - trajectory_flushed_ns > 500 * kMs ||
                            trajectory_buf.size() > (1U << 20)))
      flushTrajectory();
  }

  void housekeeping() {
    flushTrajectoryIfDue();
    reapChildren();
    processAttachRequests();
    processCommands();
    if (!answers_on_publish.empty()) publishState();  // between ticks: no agent is reading for one
    probeLiveness();
    superviseRetired();
    superviseSwaps();
    board->heartbeat();
  }

  // -------------------------------------------------------------- tick loop
  void initState() {
    state = master::initialState(scene);
    if (!resume_point) return;
    state = resume_point->state;
    log(fmt::format("resumed at tick {} from {} lines of {}", state.tick, resume_point->lines,
                    cfg.trajectory.string()));
  }

  void declareAgents() {
    for (const auto& spec : cfg.agents) {
      std::string error;
      const std::uint32_t a = findOrAdd(spec.name, error);
      entry(a).rate = static_cast<std::uint32_t>(spec.rate);
      art[a].binary = spec.binary;
      art[a].args = spec.args;
      if (spec.paused) {
        art[a].paused_intent = true;
        entry(a).state = static_cast<std::uint32_t>(bb::AgentState::kPaused);
      }
    }
  }

  bool waitForStartup() {
    const std::uint64_t deadline =
        bb::monotonicNs() + static_cast<std::uint64_t>(cfg.startup_timeout_s * 1e9);
    for (;;) {
      housekeeping();
      if (g_stop || stop_requested) return true;
      std::vector<std::string> missing;
      for (const auto& spec : cfg.agents) {
        const auto a = static_cast<std::uint32_t>(bb::findAgent(reg, spec.name));
        const auto& e = entry(a);
        if (e.channel < kNoChannel) continue;
        missing.push_back(spec.name);
        // A spawned agent that is already gone will not attach: say so now, not at the timeout.
        const pid_t pid = art[a].spawned_pid;
        if (const auto code = pid > 0 ? takeExit(pid) : std::nullopt) {
          const char* when = e.generation == 0 ? "before attaching" : "during the startup";
          end_reason = fmt::format("agent '{}' exited with code {} {}", spec.name, *code, when);
          log(fmt::format("agent '{}' (pid {}) exited with code {} {}", spec.name, pid, *code,
                          when));
          return false;
        }
      }
      publishRegistry(false);
      if (missing.empty()) return true;
      if (bb::monotonicNs() > deadline) {
        std::string names;
        for (const auto& n : missing) names += (names.empty() ? "" : ", ") + n;
        log(fmt::format("agents did not attach within {} s: {}", cfg.startup_timeout_s, names));
        end_reason = "agents did not attach: " + names;
        return false;
      }
      idleWait(5 * kMs);
    }
  }

  void idleWait(std::uint64_t ns) {
    auto& m = mbox();
    const std::uint32_t seen = bb::atomicRef(m.doorbell).load(std::memory_order_seq_cst);
    bb::atomicRef(m.server_waiting).store(1, std::memory_order_seq_cst);
    bb::futexWait(m.doorbell, seen, ns);
    bb::atomicRef(m.server_waiting).store(0, std::memory_order_relaxed);
  }

  struct Due {
    std::uint32_t agent;
    std::uint32_t channel;
    bool done = false;
  };
  std::vector<Due> due_;  // the agents due this tick, in registry order
  // Parallel to `due_`: what the master tick reads and answers.
  std::vector<master::Post> posts;
  std::vector<master::AgentBook> books;
  std::vector<master::Verdict> verdicts;
  master::Limits limits;

  /// Reads the mailbox of due agent i; true when a new post for this tick was taken (the master
  /// tick validates it).
  bool takePost(std::size_t i) {
    Due& d = due_[i];
    auto& channel = mbox().channels[d.channel];
    const std::uint64_t seq = bb::atomicRef(channel.post_seq).load(std::memory_order_acquire);
    if (seq == ch[d.channel].post_seen || (seq & 1U)) return false;
    bb::MailboxPost post{};
    if (!bb::seqlockTryRead(channel.post_seq, channel.post, post)) return false;
    ch[d.channel].post_seen = seq;
    if (post.tick < state.tick)
      return false;  // a late post for an earlier tick: already counted late
    d.done = true;
    posts[i].arrived = true;
    posts[i].post = post;
    return true;
  }

  void collect(std::vector<Due>& due, std::uint64_t deadline) {
    auto& m = mbox();
    const auto take = [&](Due& d) { return takePost(static_cast<std::size_t>(&d - due.data())); };
    std::size_t remaining = due.size();
    const std::uint64_t spin_until =
        bb::monotonicNs() + static_cast<std::uint64_t>(cfg.spin_us * 1000);
    for (;;) {
      for (auto& d : due) {
        if (!d.done && take(d)) --remaining;
      }
      if (remaining == 0) return;
      std::uint64_t now = bb::monotonicNs();
      if (now >= deadline) break;
      // Yield-spin first: posts usually land within microseconds, and yielding lets the agents
      // run on this core meanwhile; only then sleep on the doorbell.
      if (now < spin_until) {
        sched_yield();
        continue;
      }
      // Sleep on the doorbell; the flag lets posting agents skip the wake syscall when we spin.
      const std::uint32_t seen = bb::atomicRef(m.doorbell).load(std::memory_order_seq_cst);
      bb::atomicRef(m.server_waiting).store(1, std::memory_order_seq_cst);
      bool any = false;
      for (auto& d : due) {
        if (!d.done && take(d)) {
          --remaining;
          any = true;
        }
      }
      if (!any && remaining > 0) {
        const bool woken =
            bb::futexWait(m.doorbell, seen, std::min<std::uint64_t>(deadline - now, 5 * kMs));
        if (!woken) {
          // A quiet slice: look for deaths, pauses and commands so that nobody waits on a corpse.
          bb::atomicRef(m.server_waiting).store(0, std::memory_order_relaxed);
          probeLiveness();
          processCommands(/*at_boundary=*/false);
          reapChildren();
          board->heartbeat();
          for (auto& d : due) {
            const auto& e = entry(d.agent);
            if (!d.done && (e.channel != d.channel ||
                            static_cast<bb::AgentState>(e.state) != bb::AgentState::kWorking)) {
              d.done = true;
              --remaining;
            }
          }
        }
      }
      bb::atomicRef(m.server_waiting).store(0, std::memory_order_relaxed);
      if (remaining == 0) return;
    }
    for (auto& d : due) {
      if (!d.done) {
        entry(d.agent).late += 1;
        d.done = true;
      }
    }
  }

  /// The master tick over the collected posts (state t -> t+1), then the registry statistics.
  void masterTick(const std::vector<Due>& due) {
    books.resize(due.size());
    verdicts.resize(due.size());
    for (std::size_t i = 0; i < due.size(); ++i) books[i] = art[due[i].agent].book;
    master::tick(state, posts, books, verdicts, limits);
    for (std::size_t i = 0; i < due.size(); ++i) {
      const std::uint32_t a = due[i].agent;
      auto& e = entry(a);
      const master::Verdict& v = verdicts[i];
      art[a].book = books[i];
      if (!v.rejected.empty()) {
        e.rejected += 1;
        if (e.rejected <= 5 || e.rejected % 1000 == 0) {
          log(fmt::format("rejected contribution of '{}' at tick {}: {} ({} so far)",
                          bb::fixedString(e.name), state.tick - 1, v.rejected, e.rejected));
        }
      }
      if (!v.proposals_refused.empty()) {
        log(fmt::format("refused proposals of '{}' at tick {}: {}", bb::fixedString(e.name),
                        state.tick - 1, v.proposals_refused));
      }
      if (v.proposals_applied) control_dirty = true;  // the trajectory carries the new route
      if (!v.accepted) continue;
      const double us = posts[i].post.compute_us;
      e.activations += 1;
      art[a].total_us += us;
      e.mean_us = art[a].total_us / static_cast<double>(e.activations);
      e.max_us = std::max(e.max_us, us);
    }
  }

  void writeTrajectory(const std::vector<Due>& due) {
    if (trajectory < 0) return;
    posted_names.clear();
    for (std::size_t i = 0; i < due.size(); ++i) {
      if (verdicts[i].accepted) posted_names.push_back(bb::fixedString(entry(due[i].agent).name));
    }
    trajectory_buf += master::trajectoryLine(state, posted_names, control_dirty);
    control_dirty = false;
    flushTrajectoryIfDue();
  }
  std::vector<std::string_view> posted_names;

  bool anyWorking() const {
    for (std::uint32_t a = 0; a < reg.count; ++a) {
      const auto& e = reg.agents[a];
      if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kWorking &&
          e.channel < kNoChannel)
        return true;
    }
    return false;
  }

  void loop() {
    const bool realtime = cfg.mode == Mode::kRealtime;
    const std::uint64_t period = realtime ? static_cast<std::uint64_t>(1e9 / cfg.hz) : 0;
    std::uint64_t next_tick_ns = bb::monotonicNs();
    std::vector<Due>& due = due_;
    due.reserve(bb::kMaxAgents);
    limits = master::limitsOf(scene);
    for (;;) {
      housekeeping();
      handOver();
      if (g_stop) {
        stop_requested = true;
        if (end_reason.empty()) end_reason = "interrupted by signal";
      }
      if (stop_requested) {
        end_status = bb::RunStatus::kStopped;
        return;
      }
      if (!realtime && !anyWorking()) {  // lockstep with nobody working: hold the clock still
        publishRegistry(false);
        publishState();
        idleWait(10 * kMs);
        continue;
      }
      due.clear();
      for (std::uint32_t a = 0; a < reg.count; ++a) {
        const auto& e = reg.agents[a];
        if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kWorking &&
            e.channel < kNoChannel && master::isDue(state.tick, e.rate)) {
          due.push_back(Due{a, e.channel});
        }
      }
      posts.assign(due.size(), master::Post{});
      for (std::size_t i = 0; i < due.size(); ++i)
        posts[i].expected_generation = entry(due[i].agent).generation;
      std::uint32_t bits = 0;
      for (const auto& d : due) {
        bb::atomicRef(header().wake[d.channel].tick).store(state.tick, std::memory_order_release);
        bits |= 1U << d.channel;
      }
      bb::atomicRef(mbox().outstanding)
          .store(static_cast<std::uint32_t>(due.size()), std::memory_order_seq_cst);
      if (bits) wakeChannels(bits);
      const std::uint64_t deadline =
          realtime ? next_tick_ns + period
                   : bb::monotonicNs() + static_cast<std::uint64_t>(cfg.deadline_s * 1e9);
      collect(due, deadline);
      if (realtime) {
        next_tick_ns += period;
        const std::uint64_t now = bb::monotonicNs();
        if (next_tick_ns > now) {
          timespec ts{static_cast<time_t>(next_tick_ns / 1000000000ULL),
                      static_cast<long>(next_tick_ns % 1000000000ULL)};
          clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        } else if (now - next_tick_ns > 10 * period) {
          next_tick_ns = now;  // far behind (e.g. the machine was suspended): do not burst
        }
      }
      masterTick(due);
      ticks_done += 1;
      publishState();
      publishRegistry(false);
      writeTrajectory(due);
      if (check->solved(state)) {
        end_status = bb::RunStatus::kSolved;
        end_reason = "solved";
        return;
      }
      if (cfg.max_ticks > 0 && state.tick >= cfg.max_ticks) {
        end_status = bb::RunStatus::kMaxTicks;
        end_reason = fmt::format("max ticks ({}) reached", cfg.max_ticks);
        return;
      }
    }
  }

  void shutdownAgents() {
    for (const auto& p : pending_swaps) {
      result(p.command_id, false,
             fmt::format("swap of '{}' failed: the run ended before {} attached",
                         bb::fixedString(entry(p.agent).name), p.binary));
    }
    pending_swaps.clear();
    state.status = static_cast<std::uint32_t>(end_status);
    publishState();
    bb::atomicRef(header().run_status)
        .store(static_cast<std::uint32_t>(end_status), std::memory_order_release);
    for (std::uint32_t a = 0; a < reg.count; ++a) {
      const auto& e = entry(a);
      if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused && e.pid > 0)
        kill(e.pid, SIGCONT);
    }
    wakeChannels(~0U);
    auto attached = [&] {
      std::vector<std::pair<std::uint32_t, pid_t>> out;
      for (std::uint32_t c = 0; c < bb::kMaxChannels; ++c) {
        if (ch[c].status == bb::ChannelStatus::kFree ||
            ch[c].status == bb::ChannelStatus::kRejected)
          continue;
        auto& lock = mbox().channels[c].liveness;
        const auto r = bb::tryLockRobust(lock);
        if (r == bb::TryLock::kBusy) {
          out.emplace_back(c, ch[c].pid);
        } else if (r != bb::TryLock::kBroken) {
          bb::unlockRobust(lock);
          ch[c].status = bb::ChannelStatus::kFree;
        }
      }
      return out;
    };
    const std::uint64_t t0 = bb::monotonicNs();
    int stage = 0;
    for (;;) {
      reapChildren();
      const auto left = attached();
      if (left.empty() && children.empty()) break;
      const std::uint64_t waited = bb::monotonicNs() - t0;
      if (stage == 0 && waited > 1000 * kMs) {
        for (const auto& [c, pid] : left) kill(pid, SIGTERM);
        for (pid_t p : children) kill(p, SIGTERM);
        stage = 1;
      } else if (stage == 1 && waited > 2000 * kMs) {
        for (const auto& [c, pid] : left) kill(pid, SIGKILL);
        for (pid_t p : children) kill(p, SIGKILL);
        stage = 2;
      } else if (stage == 2 && waited > 4000 * kMs) {
        log("some agent processes did not exit");
        break;
      }
      usleep(2000);
    }
    for (std::uint32_t a = 0; a < reg.count; ++a) {
      auto& e = entry(a);
      if (e.channel < kNoChannel) {
        e.channel = kNoChannel;
        e.state = static_cast<std::uint32_t>(bb::AgentState::kDead);
      }
    }
    publishRegistry(true);
  }

  void writeReport(double wall_s) {
    const bool solved = end_status == bb::RunStatus::kSolved;
    nlohmann::json agents = nlohmann::json::array();
    for (std::uint32_t a = 0; a < reg.count; ++a) {
      const auto& e = entry(a);
      agents.push_back({{"name", std::string(bb::fixedString(e.name))},
                        {"binary", std::string(bb::fixedString(e.binary))},
                        {"version", std::string(bb::fixedString(e.version))},
                        {"rate", e.rate},
                        {"generation", e.generation},
                        {"activations", e.activations},
                        {"late", e.late},
                        {"rejected", e.rejected},
                        {"mean_us", e.mean_us},
                        {"max_us", e.max_us}});
    }
    nlohmann::json report = {
        {"session", cfg.session},
        {"scene", scene.name},
        {"scene_file", scene.source.string()},
        {"mode", cfg.mode == Mode::kLockstep ? "lockstep" : "realtime"},
        {"ticks", state.tick},
        {"wall_s", wall_s},
        {"ticks_per_s", wall_s > 0 ? static_cast<double>(ticks_done) / wall_s : 0.0},
        {"solved", solved},
        {"reason", end_reason},
        {"status", bb::toString(end_status)},
        {"agents", agents},
        {"state",
         {{"x", state.x},
          {"y", state.y},
          {"theta", state.theta},
          {"z", state.z},
          {"alpha", state.alpha},
          {"beta", state.beta},
          {"theta_b", state.theta_b},
          {"eps", state.eps}}}};
    if (cfg.mode == Mode::kRealtime) report["hz"] = cfg.hz;
    report.update(check->report(state));
    if (!cfg.report.empty()) {
      std::ofstream out(cfg.report);
      out << report.dump(2) << "\n";
      if (!out) log("cannot write the report to " + cfg.report.string());
    }
    if (!cfg.quiet) {
      fmt::print("session {}: {} after {} ticks in {:.3f} s ({:.0f} ticks/s)\n", cfg.session,
                 end_reason, state.tick, wall_s,
                 wall_s > 0 ? static_cast<double>(ticks_done) / wall_s : 0.0);
      const std::string extra = check->summary(state);
      if (!extra.empty()) fmt::print("{}", extra);
      for (std::uint32_t a = 0; a < reg.count; ++a) {
        const auto& e = entry(a);
        fmt::print(
            "  {:<18} rate {:>3}  activations {:>8}  late {:>4}  rejected {:>4}  mean {:>8.1f} us  "
            "max {:>8.1f} us\n",
            bb::fixedString(e.name), e.rate, e.activations, e.late, e.rejected, e.mean_us,
            e.max_us);
      }
      std::fflush(stdout);
    }
  }
};

Server::Server(ServerConfig config, scene::Scene scene, std::unique_ptr<SolveCheck> check)
    : impl_(std::make_unique<Impl>()) {
  impl_->cfg = std::move(config);
  impl_->scene = std::move(scene);
  impl_->check = check ? std::move(check) : std::make_unique<NeverSolved>();
  if (impl_->cfg.agents.size() > bb::kMaxAgents) {
    throw AgentSetError(fmt::format("at most {} agents per session", bb::kMaxAgents));
  }
  impl_->board.emplace(bb::ServerBlackboard::create(impl_->cfg.session, impl_->scene));
  impl_->bounds = master::worldBounds(impl_->scene);
  if (impl_->cfg.resume) {
    if (impl_->cfg.trajectory.empty()) throw std::runtime_error("--resume needs --trajectory");
    impl_->resume_point =
        readResumePoint(impl_->cfg.trajectory, master::initialState(impl_->scene));
    // Its control state is in the file already: the resumed lines match an uninterrupted run's.
    impl_->control_dirty = impl_->resume_point->lines == 0;
  }
  if (!impl_->cfg.trajectory.empty()) {
    // Resuming appends after the last complete line (a torn tail is cut off first).
    impl_->trajectory =
        ::open(impl_->cfg.trajectory.c_str(),
               O_WRONLY | O_CREAT | O_CLOEXEC | (impl_->cfg.resume ? 0 : O_TRUNC), 0644);
    if (impl_->trajectory >= 0 && impl_->resume_point &&
        (::ftruncate(impl_->trajectory, static_cast<off_t>(impl_->resume_point->bytes)) != 0 ||
         ::lseek(impl_->trajectory, 0, SEEK_END) < 0)) {
      ::close(impl_->trajectory);
      impl_->trajectory = -1;
    }
    if (impl_->trajectory < 0) {
      throw std::runtime_error(
          fmt::format("cannot write the trajectory file {}", impl_->cfg.trajectory.string()));
    }
  }
}

Server::~Server() {
  if (impl_->trajectory >= 0) ::close(impl_->trajectory);
}

void Server::requestStop() { g_stop = 1; }

int Server::run() {
  auto& s = *impl_;
  s.initState();
  s.check->prepare(s.board->sceneView());
  auto& h = s.header();
  h.mode = s.cfg.mode == Mode::kLockstep ? 0 : 1;
  h.hz = static_cast<std::uint32_t>(s.cfg.hz);
  h.spin_ns = static_cast<std::uint64_t>(s.cfg.spin_us * 1000);
  h.solve_kind = static_cast<std::uint32_t>(s.check->kind());
  h.solve_still_ticks = s.check->stillTicks();
  s.declareAgents();
  s.board->publishState(s.state);
  s.publishRegistry(true);
  bb::atomicRef(h.run_status)
      .store(static_cast<std::uint32_t>(bb::RunStatus::kRunning), std::memory_order_release);
  bb::atomicRef(h.ready).store(1, std::memory_order_release);
  if (!s.cfg.no_spawn) {
    for (const auto& spec : s.cfg.agents) {
      const pid_t pid = s.spawn(spec.binary, spec.name, spec.args, false);
      if (pid == 0) s.end_reason = "cannot start agent " + spec.name;
      s.art[bb::findAgent(s.reg, spec.name)].spawned_pid = pid;
    }
  }
  bool ok = s.end_reason.empty() && s.waitForStartup();
  s.start_ns = bb::monotonicNs();
  if (ok) {
    s.loop();
  } else {
    s.end_status = bb::RunStatus::kFailed;
  }
  const double wall = static_cast<double>(bb::monotonicNs() - s.start_ns) / 1e9;
  s.shutdownAgents();
  s.flushTrajectory();
  s.writeReport(wall);
  if (s.end_status == bb::RunStatus::kFailed) return 3;
  return s.end_status == bb::RunStatus::kSolved ? 0 : 1;
}

}  // namespace mkp::server
