#include "mkp/runtime/agent_shell.hpp"

#include <fmt/format.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <limits>
#include <optional>
#include <thread>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "mkp/collision/collision_geometry.hpp"
#include "pause_watchdog.hpp"

namespace mkp::runtime {

namespace {

volatile std::sig_atomic_t g_terminate = 0;
void onTerminate(int) { g_terminate = 1; }

struct Options {
  std::string session;
  std::string slot;
  int rate = 1;
  bool paused = false;
  bool successor = false;
  bool wait_server = false;
  pid_t server_pid = 0;  // started by this server, before its session existed
  double attach_timeout_s = 10.0;
  std::vector<std::string> extra;
};

enum class Outcome { kEnded, kServerGone, kRejected };

// Test-only hook: MKP_TEST_STOP_AT=attach-locked|attach-sent|mid-post makes the process stop
// itself (SIGSTOP) once at that point, so a test can SIGKILL it there deterministically:
//   attach-locked  holding the session's attach mutex, its request written but not announced;
//   attach-sent    the request announced, before the server's answer is read;
//   mid-post       between the two stores of a post's seqlock (post_seq left odd).
// Read once at start; unset (the normal case) it costs one string compare per point.
std::string g_stop_at;
void testStopAt(const char* point) {
  if (g_stop_at.empty() || g_stop_at != point) return;
  g_stop_at.clear();
  raise(SIGSTOP);
}

std::string selfExe() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
}

void ringDoorbell(bb::MboxHeader& m) {
  bb::atomicRef(m.doorbell).fetch_add(1, std::memory_order_seq_cst);
  if (bb::atomicRef(m.server_waiting).load(std::memory_order_seq_cst) != 0)
    bb::futexWake(m.doorbell);
}

/// After a post: only the last of the tick's posters wakes the server, which saves a context
/// switch per agent. The count is a hint (agents can write it); the server rechecks mailboxes.
void postDone(bb::MboxHeader& m) {
  const std::uint32_t before = bb::atomicRef(m.outstanding).fetch_sub(1, std::memory_order_seq_cst);
  bb::atomicRef(m.doorbell).fetch_add(1, std::memory_order_seq_cst);
  if ((before <= 1 || before > bb::kMaxChannels) &&
      bb::atomicRef(m.server_waiting).load(std::memory_order_seq_cst) != 0) {
    bb::futexWake(m.doorbell);
  }
}

bool runEnded(const bb::StateHeader& h) {
  const auto s =
      static_cast<bb::RunStatus>(bb::atomicRef(h.run_status).load(std::memory_order_acquire));
  return s != bb::RunStatus::kStarting && s != bb::RunStatus::kRunning;
}

/// Holds a channel for this process: its liveness mutex stays locked until the process ends, so
/// the server sees a SIGKILL at once (the robust mutex reports the owner's death).
class ChannelLease {
 public:
  ChannelLease(bb::MboxHeader& m, std::size_t index) : m_(m), index_(index) {}
  ChannelLease(const ChannelLease&) = delete;
  ChannelLease& operator=(const ChannelLease&) = delete;
  ~ChannelLease() { bb::unlockRobust(m_.channels[index_].liveness); }
  [[nodiscard]] std::size_t index() const { return index_; }

 private:
  bb::MboxHeader& m_;
  std::size_t index_;
};

std::unique_ptr<ChannelLease> attach(const bb::ClientBlackboard& bb, const Options& opt,
                                     const agent::Info& info, std::uint64_t& generation) {
  auto& m = bb.mbox();
  if (!bb::lockRobust(m.attach_mutex))
    throw std::runtime_error("attach mutex of the session is unusable");
  std::unique_ptr<ChannelLease> lease;
  std::uint64_t seq = 0;
  for (std::size_t c = 0; c < bb::kMaxChannels && !lease; ++c) {
    auto& ch = m.channels[c];
    const auto r = bb::tryLockRobust(ch.liveness);
    if (r != bb::TryLock::kAcquired && r != bb::TryLock::kOwnerDied) continue;
    lease = std::make_unique<ChannelLease>(m, c);
    bb::AttachRequest req{};
    req.seq = bb::atomicRef(ch.request.seq).load(std::memory_order_relaxed) + 1;
    bb::copyName(req.name, opt.slot.c_str());
    bb::copyName(req.binary, selfExe().c_str());
    bb::copyName(req.version, info.version.c_str());
    req.pid = getpid();
    req.rate = static_cast<std::uint32_t>(opt.rate);
    req.paused = opt.paused ? 1 : 0;
    req.successor = opt.successor ? 1 : 0;
    // The seq goes last (release) so the server never reads a half-written request.
    std::uint64_t new_seq = req.seq;
    req.seq = bb::atomicRef(ch.request.seq).load(std::memory_order_relaxed);
    ch.request = req;
    bb::atomicRef(ch.request.seq).store(new_seq, std::memory_order_release);
    seq = new_seq;
  }
  if (lease) testStopAt("attach-locked");
  if (lease) bb::atomicRef(m.attach_seq).fetch_add(1, std::memory_order_release);
  bb::unlockRobust(m.attach_mutex);
  if (!lease) throw std::runtime_error("all channels of the session are in use");
  ringDoorbell(m);
  testStopAt("attach-sent");

  const auto& answer = bb.state().answers[lease->index()];
  const auto& word = bb.state().wake_word;
  const std::uint32_t bit = 1U << lease->index();
  const auto deadline = bb::monotonicNs() + static_cast<std::uint64_t>(opt.attach_timeout_s * 1e9);
  for (;;) {
    const std::uint32_t seen = bb::atomicRef(word).load(std::memory_order_acquire);
    if (bb::atomicRef(answer.answered_seq).load(std::memory_order_acquire) == seq) break;
    if (g_terminate) return nullptr;
    if (bb::monotonicNs() > deadline || !bb.serverAlive()) {
      throw bb::BlackboardError(bb::ErrorCode::kTimeout,
                                fmt::format("session '{}': the server did not answer the attach of "
                                            "slot '{}'",
                                            bb.session(), opt.slot));
    }
    bb::futexWaitBits(word, seen, 50'000'000, bit);
  }
  const auto status =
      static_cast<bb::ChannelStatus>(bb::atomicRef(answer.status).load(std::memory_order_acquire));
  if (status == bb::ChannelStatus::kRejected) {
    throw bb::BlackboardError(bb::ErrorCode::kRejected,
                              fmt::format("session '{}': slot '{}' refused: {}", bb.session(),
                                          opt.slot, bb::fixedString(answer.message)));
  }
  generation = bb::atomicRef(answer.generation).load(std::memory_order_acquire);
  // The previous holder may have died mid-post (post_seq odd). The server starts the channel's
  // post protocol afresh before it answers; so does this side, in case the server did not: from
  // here on this process is the channel's only writer and nothing was posted yet. (Not earlier:
  // until the server has seen this attach it may still read the dead holder's half-written post.)
  bb::atomicRef(m.channels[lease->index()].post_seq).store(0, std::memory_order_release);
  return lease;
}

Outcome serve(const bb::ClientBlackboard& bb, const agent::Agent& agent,
              const ChannelLease& lease) {
  auto& m = bb.mbox();
  auto& ch = m.channels[lease.index()];
  const auto& wake = bb.state().wake[lease.index()];
  const auto& word = bb.state().wake_word;
  const std::uint32_t bit = 1U << lease.index();
  const auto& answer = bb.state().answers[lease.index()];
  std::uint64_t last_tick = UINT64_MAX;
  agent::Memory memory{};  // the agent's memory between its ticks: zeros before the first
  std::uint64_t last_beat = 0;
  const std::uint64_t spin_ns = std::min<std::uint64_t>(bb.state().spin_ns, 10'000'000);
  for (;;) {
    if (g_terminate) return Outcome::kEnded;
    // Read the wake word before looking at the request, so a wake that lands in between is not
    // lost: the futex wait below returns at once when the word has moved on.
    const std::uint32_t seen = bb::atomicRef(word).load(std::memory_order_acquire);
    const auto status = static_cast<bb::ChannelStatus>(
        bb::atomicRef(answer.status).load(std::memory_order_acquire));
    if (status == bb::ChannelStatus::kRetired || status == bb::ChannelStatus::kFree)
      return Outcome::kEnded;
    if (runEnded(bb.state())) return Outcome::kEnded;
    const std::uint64_t now = bb::monotonicNs();
    if (now - last_beat > 50'000'000) {
      bb::atomicRef(ch.heartbeat_ns).store(now, std::memory_order_relaxed);
      if (!bb.serverAlive()) return Outcome::kServerGone;
      last_beat = now;
    }
    const std::uint64_t due_tick = bb::atomicRef(wake.tick).load(std::memory_order_acquire);
    if (status == bb::ChannelStatus::kActive && due_tick != last_tick) {
      const bb::DynamicState s = bb.snapshot();
      if (s.tick == due_tick) {  // the server is collecting this tick from us
        last_tick = due_tick;
        const std::uint64_t generation =
            bb::atomicRef(answer.generation).load(std::memory_order_acquire);
        const auto t0 = std::chrono::steady_clock::now();
        const agent::Output out = agent.compute(s, memory);
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
                .count();
        memory = out.memory;
        const bb::MailboxPost post{s.tick, generation, out.delta, us, out.proposals};
        if (g_stop_at == "mid-post") {  // the first store of seqlockWrite, then stop (test hook)
          bb::atomicRef(ch.post_seq).fetch_add(1, std::memory_order_seq_cst);
          testStopAt("mid-post");
          bb::atomicRef(ch.post_seq).fetch_sub(1, std::memory_order_seq_cst);
        }
        bb::seqlockWrite(ch.post_seq, ch.post, post);
        postDone(m);
        continue;
      }
    }
    // A short yield-spin before sleeping: at high tick rates the next wake usually comes within
    // microseconds, and a yielding spinner hands its core to whoever is runnable meanwhile.
    const std::uint64_t spin_until = bb::monotonicNs() + spin_ns;
    while (bb::atomicRef(word).load(std::memory_order_acquire) == seen &&
           bb::monotonicNs() < spin_until) {
      sched_yield();
    }
    if (bb::atomicRef(word).load(std::memory_order_acquire) == seen)
      bb::futexWaitBits(word, seen, 100'000'000, bit);
  }
}

}  // namespace

int runAgent(int argc, char** argv, const agent::Info& info, const agent::Factory& factory) {
  Options opt;
  opt.slot = info.default_slot;
  CLI::App app{info.description};
  app.set_version_flag("--version", info.version);
  app.add_option("--session", opt.session, "Blackboard session to join")->required();
  app.add_option("--slot", opt.slot, "Registry slot name")->capture_default_str();
  app.add_option("--rate", opt.rate, "Rate of activity λ for a slot the server does not know yet")
      ->check(CLI::Range(bb::kRateMin, bb::kRateMax))
      ->capture_default_str();
  app.add_flag("--paused", opt.paused, "Start paused (for a new slot)");
  app.add_flag("--successor", opt.successor, "Take the slot over from its live process (swap)");
  app.add_flag("--wait-server", opt.wait_server,
               "Wait for a server when none runs or when it dies");
  app.add_option("--attach-timeout", opt.attach_timeout_s, "Seconds to wait for the attach answer")
      ->check(CLI::PositiveNumber);
  app.add_option("--server-pid", opt.server_pid,
                 "Started by this server process (which passes it): wait for the session it is "
                 "making for as long as it runs, and join only that server's")
      ->check(CLI::PositiveNumber);
  app.allow_extras();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  opt.extra = app.remaining();
  const std::string who = fmt::format("{} [{}]", opt.slot, getpid());
  if (const char* stop_at = std::getenv("MKP_TEST_STOP_AT")) g_stop_at = stop_at;
  startPauseWatchdog(opt.session, who);  // before the core exists: still single-threaded

  std::signal(SIGTERM, onTerminate);
  std::signal(SIGINT, onTerminate);
  std::signal(SIGPIPE, SIG_IGN);

  if (info.check_options) {
    try {
      info.check_options(opt.extra);
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}: {}\n", who, e.what());
      return 2;
    }
  }
  for (;;) {
    std::optional<bb::ClientBlackboard> bb;
    // A session still starting (its server builds the scene's geometry before it publishes the
    // first state) has a server: it is waited for, as long as an attach answer, even without
    // --wait-server.
    const std::uint64_t starting_deadline =
        bb::monotonicNs() + static_cast<std::uint64_t>(opt.attach_timeout_s * 1e9);
    // Started by its server (--server-pid) while the server loads the scene and builds the
    // model: the dynamic loader's work (about 13 ms of CPU an agent, most of it FCL's and OMPL's
    // relocations) is done by then, and the session is polled often, so that the agents are
    // ready soon after the session is. Only a session that server made after this agent started
    // is joined: another server's (a live one of the same name, or a stale one, even of a dead
    // server that had the same pid, as a container's servers often do) is not this agent's.
    const bool with_server = opt.server_pid > 0;
    const std::uint64_t started_ns = bb::monotonicNs();
    bool said_layout = false;  // a layout mismatch seen while waiting is said once
    while (!bb) {
      try {
        bb.emplace(bb::ClientBlackboard::open(opt.session));
        // A killed server's segments stay until the next server cleans them up: no session.
        const bb::StateHeader& h = bb->state();
        if (!bb->serverAlive(std::numeric_limits<std::uint64_t>::max()) ||
            (with_server && (h.server_pid != opt.server_pid ||
                             bb::atomicRef(h.server_heartbeat_ns).load() < started_ns))) {
          bb.reset();
          throw bb::BlackboardError(bb::ErrorCode::kNoSession,
                                    fmt::format("the server of session '{}' is gone", opt.session));
        }
      } catch (const bb::BlackboardError& e) {
        // Started by its server: anything but a bad name may be what another server left, which
        // this one removes before it makes the session. A layout mismatch is said once, in case
        // it is this server's own session (an agent built from other sources): the server then
        // fails the run when the agent does not attach.
        if (with_server && e.code() != bb::ErrorCode::kBadSessionName) {
          if (e.code() == bb::ErrorCode::kLayoutMismatch && !said_layout) {
            said_layout = true;
            fmt::print(stderr, "{}: {} (waiting for the session its server makes)\n", who,
                       e.what());
          }
          if (g_terminate) return 0;
          if (getppid() != opt.server_pid) {
            fmt::print(stderr, "{}: its server (pid {}) ended before session '{}' was ready\n", who,
                       opt.server_pid, opt.session);
            return 3;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        const bool starting =
            e.code() == bb::ErrorCode::kStarting && bb::monotonicNs() < starting_deadline;
        if (e.code() == bb::ErrorCode::kBadSessionName ||
            e.code() == bb::ErrorCode::kLayoutMismatch || (!opt.wait_server && !starting)) {
          fmt::print(stderr, "{}: {}\n", who, e.what());
          return e.code() == bb::ErrorCode::kBadSessionName ? 2 : 3;
        }
        if (g_terminate) return 0;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    Outcome outcome;
    try {
      // Build before attaching: the server starts ticking (and a swap hands over) only once the
      // agent can answer, however long its geometry takes to build. Each server gets an agent
      // built from its own scene.
      std::unique_ptr<const agent::Agent> agent;
      try {
        // The scene comes without its meshes: the session's model, mapped, holds them once for
        // every process.
        auto environment = bb::sessionEnvironment(*bb);
        const scene::Scene scene = bb::sceneOf(bb->sceneView());
        agent = factory(agent::Context{scene, opt.extra, opt.session, opt.slot, environment});
      } catch (const std::invalid_argument& e) {
        fmt::print(stderr, "{}: {}\n", who, e.what());
        return 2;
      }
      std::uint64_t generation = 0;
      auto lease = attach(*bb, opt, info, generation);
      if (!lease) return 0;
      outcome = serve(*bb, *agent, *lease);
    } catch (const bb::BlackboardError& e) {
      fmt::print(stderr, "{}: {}\n", who, e.what());
      if (e.code() == bb::ErrorCode::kRejected) return 2;
      outcome = Outcome::kServerGone;
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}: {}\n", who, e.what());
      return 3;
    }
    if (outcome == Outcome::kEnded) return 0;
    if (!opt.wait_server) {
      fmt::print(stderr, "{}: the server of session '{}' is gone; exiting\n", who, opt.session);
      return 3;
    }
    fmt::print(stderr, "{}: the server of session '{}' is gone; waiting for a new one\n", who,
               opt.session);
    opt.successor = false;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (g_terminate) return 0;
  }
}

}  // namespace mkp::runtime
