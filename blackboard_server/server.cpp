// The server's tick loop and its wiring: housekeeping between ticks, the tick itself (collect,
// master tick, publish, trajectory), commands applied through the pure executor, and the run's
// start and end. The concerns it wires live in their own units: slots (the shared records),
// attach (the attach protocol), supervision (processes), collector (a tick's posts),
// command_executor (what a command means) and run_output (trajectory and report).
#include "server.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <csignal>
#include <functional>
#include <optional>
#include <thread>

#include "attach.hpp"
#include "collector.hpp"
#include "command_executor.hpp"
#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "mkp/master/master.hpp"
#include "mkp/task/clearance.hpp"
#include "resume.hpp"
#include "run_output.hpp"
#include "session_model.hpp"
#include "slots.hpp"
#include "supervision.hpp"

namespace mkp::server {

namespace {
volatile std::sig_atomic_t g_stop = 0;
}  // namespace

struct Server::Impl {
  ServerConfig cfg;
  scene::Scene scene;
  std::unique_ptr<SolveCheck> check;
  Log log;
  // Set by createBoard(): a model built here is stored in the cache once the session runs.
  bool model_built = false;
  std::uint64_t model_hash = 0;
  bb::ServerBlackboard board;
  // The session's collision model, a view of the model segment: the solve check and the
  // clearance query it as the agents do.
  std::shared_ptr<const collision::CollisionEnvironment> environment;
  // Writes a model built here to the disk cache while the session runs; joined before the
  // board (declared after it) is unmapped.
  std::jthread cache_writer;
  Slots slots;
  AttachDesk attach;
  Supervisor sup;
  std::vector<EarlyAgents::Started> early;  // started before the server was made (adopt)
  bool agents_shut_down = false;
  Collector collector;
  bb::DynamicState state{};
  master::WorldBounds bounds{};
  master::Limits limits;
  std::optional<task::Clearance> clearance;  // for the automatic Δ_pos (limits.delta_auto_max > 1)
  std::optional<ResumePoint> resume_point;
  std::optional<TrajectoryWriter> trajectory;
  std::vector<std::pair<std::uint64_t, std::string>> answers_on_publish;  // see answerOnPublish
  std::vector<bb::Command> queued;  // commands read from the ring, see processCommands
  bool control_dirty = true;  // the next trajectory line carries the control state (see resume.hpp)
  bool stop_requested = false;
  std::string end_reason;
  bb::RunStatus end_status = bb::RunStatus::kRunning;
  std::uint64_t start_ns = 0;
  std::uint64_t ticks_done = 0;
  // Parallel to the collector's due list: what the master tick answers.
  std::vector<master::AgentBook> books;
  std::vector<master::Verdict> verdicts;
  std::vector<std::string_view> posted_names;

  Impl(ServerConfig config, scene::Scene sc, std::unique_ptr<SolveCheck> ch)
      : cfg(std::move(config)),
        scene(std::move(sc)),
        check(ch ? std::move(ch) : std::make_unique<NeverSolved>()),
        log{cfg.session, cfg.quiet},
        board(createBoard()),
        environment(board.model().empty()
                        ? nullptr
                        : std::make_shared<const collision::CollisionEnvironment>(
                              collision::CollisionEnvironment::view(board.model(), nullptr))),
        slots(board, log),
        attach(slots),
        sup(slots, cfg.session, cfg.startup_timeout_s),
        collector(slots, cfg.spin_us),
        bounds(master::worldBounds(scene)) {
    if (cfg.resume) {
      if (cfg.trajectory.empty()) throw std::runtime_error("--resume needs --trajectory");
      resume_point =
          readResumePoint(cfg.trajectory, master::initialState(scene), master::limitsOf(scene));
      // Its control state is in the file already: the resumed lines match an uninterrupted run's.
      control_dirty = resume_point->lines == 0;
    }
    trajectory.emplace(cfg.trajectory, resume_point ? &*resume_point : nullptr, log);
  }
  // A run that failed before its shutdown (a throw in run(): the solve check's or the clearance's
  // model) still ends the agents it started or adopted: they must not outlive their server.
  ~Impl() {
    if (!agents_shut_down) sup.endChildren();
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bb::ServerBlackboard createBoard() {
    if (cfg.agents.size() > bb::kMaxAgents) {
      throw AgentSetError(fmt::format("at most {} agents per session", bb::kMaxAgents));
    }
    bb::ServerBlackboard::ensureSessionFree(cfg.session);
    const SessionModel model = sessionModel(scene, cfg.model_cache, log);
    model_built = model.built;
    model_hash = model.image.hash;
    return bb::ServerBlackboard::create(cfg.session, bb::sceneImage(scene), model.image);
  }

  bb::StateHeader& header() { return slots.header(); }

  // -------------------------------------------------------------- commands
  // State effects (Δ, target, waypoints) are answered once a snapshot carries them, so that an
  // "ok" means every reader can see the change.
  void answerOnPublish(std::uint64_t id, std::string message) {
    answers_on_publish.emplace_back(id, std::move(message));
  }

  void publishState() {
    board.publishState(state);
    for (const auto& [id, message] : answers_on_publish) slots.reply(id, true, message);
    answers_on_publish.clear();
  }

  /// Executes queued commands in order. Inside a tick (`at_boundary` false: the collector's quiet
  /// slice, so that pausing a stuck agent frees the tick) only registry commands run, and none
  /// past the first command that needs a tick boundary, so the order is kept.
  void processCommands(bool at_boundary = true) {
    auto& m = slots.mbox();
    const std::uint64_t write = bb::atomicRef(m.command_write).load(std::memory_order_acquire);
    std::uint64_t read = header().command_read;
    if (write == read) return;
    if (write < read || write - read > bb::kCommandRing)
      read = write > bb::kCommandRing ? write - bb::kCommandRing : 0;
    queued.clear();
    for (std::uint64_t i = read; i < write; ++i) queued.push_back(m.commands[i % bb::kCommandRing]);
    const std::size_t n = runnablePrefix(queued, at_boundary);
    for (std::size_t i = 0; i < n; ++i) execute(queued[i]);
    bb::atomicRef(header().command_read).store(read + n, std::memory_order_release);
  }

  void execute(const bb::Command& cmd) {
    CommandEnv env;
    env.bounds = bounds;
    for (std::uint32_t a = 0; a < slots.reg.count; ++a) env.swap_pending[a] = sup.swapPending(a);
    CommandOutcome out =
        executeCommand(cmd, CommandScope{state, slots.reg, slots.paused_intent}, env);
    for (const auto& s : out.signals) kill(s.pid, s.signal);
    if (out.registry_changed) slots.registry_dirty = true;
    if (out.control_changed) control_dirty = true;
    if (out.stop) {
      stop_requested = true;
      end_reason = "stopped by command";
    }
    switch (out.reply) {
      case Reply::kNow:
        return slots.reply(cmd.id, out.ok, out.message);
      case Reply::kOnPublish:
        return answerOnPublish(cmd.id, std::move(out.message));
      case Reply::kAfterSwap: {
        const SwapRequest& swap = *out.swap;
        const std::uint32_t a = swap.agent;
        const pid_t pid = sup.spawn(swap.binary, std::string(bb::fixedString(slots.entry(a).name)),
                                    slots.art[a].args, swap.successor);
        if (pid == 0) {
          return slots.reply(cmd.id, false, fmt::format("cannot start '{}'", swap.binary.string()));
        }
        // Answered by superviseSwaps once the new process holds the slot, exits, or times out.
        sup.addPendingSwap(cmd.id, a, pid, swap.binary.string());
        return;
      }
    }
  }

  void housekeeping() {
    trajectory->flushIfDue();
    sup.reap();
    attach.processRequests();
    processCommands();
    if (!answers_on_publish.empty()) publishState();  // between ticks: no agent is reading for one
    sup.probeLiveness();
    sup.superviseRetired();
    sup.superviseSwaps();
    board.heartbeat();
  }

  /// The automatic Δ's clearance (its BVHs), built before any agent is spawned: agents that have
  /// attached take a server that does not heartbeat for a second as gone (under ASan and load
  /// the build took that long, and whole agent sets exited).
  void prepareClearance() {
    if (!(scene.deltas.auto_max > 1)) return;
    auto model = check->taskModel();
    if (!model) {
      model =
          std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(scene, environment));
    }
    clearance.emplace(std::move(model));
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
      const std::uint32_t a = slots.findOrAdd(spec.name, error);
      slots.entry(a).rate = static_cast<std::uint32_t>(spec.rate);
      slots.art[a].binary = spec.binary;
      slots.art[a].args = spec.args;
      if (spec.paused) {
        slots.paused_intent[a] = true;
        slots.entry(a).state = static_cast<std::uint32_t>(bb::AgentState::kPaused);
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
        const auto a = static_cast<std::uint32_t>(bb::findAgent(slots.reg, spec.name));
        const auto& e = slots.entry(a);
        if (e.channel < kNoChannel) continue;
        missing.push_back(spec.name);
        // A spawned agent that is already gone will not attach: say so now, not at the timeout.
        const pid_t pid = slots.art[a].spawned_pid;
        if (const auto code = pid > 0 ? sup.takeExit(pid) : std::nullopt) {
          const char* when = e.generation == 0 ? "before attaching" : "during the startup";
          end_reason = fmt::format("agent '{}' exited with code {} {}", spec.name, *code, when);
          log(fmt::format("agent '{}' (pid {}) exited with code {} {}", spec.name, pid, *code,
                          when));
          return false;
        }
      }
      slots.publishRegistry(false);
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
    auto& m = slots.mbox();
    const std::uint32_t seen = bb::atomicRef(m.doorbell).load(std::memory_order_seq_cst);
    bb::atomicRef(m.server_waiting).store(1, std::memory_order_seq_cst);
    bb::futexWait(m.doorbell, seen, ns);
    bb::atomicRef(m.server_waiting).store(0, std::memory_order_relaxed);
  }

  /// In a tick's quiet slice: deaths, pauses and registry commands, so nobody waits on a corpse.
  void quietSlice() {
    sup.probeLiveness();
    processCommands(/*at_boundary=*/false);
    sup.reap();
    board.heartbeat();
  }

  /// The master tick over the collected posts (state t -> t+1), then the registry statistics.
  void masterTick() {
    const auto& due = collector.due();
    auto& posts = collector.posts();
    books.resize(due.size());
    verdicts.resize(due.size());
    for (std::size_t i = 0; i < due.size(); ++i) books[i] = slots.art[due[i].agent].book;
    const double clear =
        clearance ? clearance->at(state, master::clearanceEnough(state, posts.size(), limits))
                  : 0.0;
    master::tick(state, posts, books, verdicts, limits, clear);
    for (std::size_t i = 0; i < due.size(); ++i) {
      const std::uint32_t a = due[i].agent;
      auto& e = slots.entry(a);
      auto& art = slots.art[a];
      const master::Verdict& v = verdicts[i];
      art.book = books[i];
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
      art.total_us += us;
      e.mean_us = art.total_us / static_cast<double>(e.activations);
      e.max_us = std::max(e.max_us, us);
    }
  }

  void writeTrajectory() {
    if (!trajectory->open()) return;
    const auto& due = collector.due();
    posted_names.clear();
    for (std::size_t i = 0; i < due.size(); ++i) {
      if (verdicts[i].accepted)
        posted_names.push_back(bb::fixedString(slots.entry(due[i].agent).name));
    }
    trajectory->append(master::trajectoryLine(state, posted_names, control_dirty));
    control_dirty = false;
  }

  void loop() {
    const bool realtime = cfg.mode == Mode::kRealtime;
    const std::uint64_t period = realtime ? static_cast<std::uint64_t>(1e9 / cfg.hz) : 0;
    std::uint64_t next_tick_ns = bb::monotonicNs();
    limits = master::limitsOf(scene);
    const std::function<void()> quiet = [this] { quietSlice(); };
    for (;;) {
      housekeeping();
      sup.retire(attach.handOver(state.tick));
      if (g_stop) {
        stop_requested = true;
        if (end_reason.empty()) end_reason = "interrupted by signal";
      }
      if (stop_requested) {
        end_status = bb::RunStatus::kStopped;
        return;
      }
      if (!realtime && !slots.anyWorking()) {  // lockstep with nobody working: hold the clock
        slots.publishRegistry(false);
        publishState();
        idleWait(10 * kMs);
        continue;
      }
      collector.begin(state.tick);
      const std::uint64_t deadline =
          realtime ? next_tick_ns + period
                   : bb::monotonicNs() + static_cast<std::uint64_t>(cfg.deadline_s * 1e9);
      collector.collect(deadline, quiet);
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
      masterTick();
      ticks_done += 1;
      publishState();
      slots.publishRegistry(false);
      writeTrajectory();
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
    agents_shut_down = true;
    sup.failPendingSwaps();
    state.status = static_cast<std::uint32_t>(end_status);
    publishState();
    bb::atomicRef(header().run_status)
        .store(static_cast<std::uint32_t>(end_status), std::memory_order_release);
    sup.waitForExits();
  }
};

Server::Server(ServerConfig config, scene::Scene scene, std::unique_ptr<SolveCheck> check)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(scene), std::move(check))) {}

Server::~Server() = default;

void Server::requestStop() { g_stop = 1; }

void Server::adopt(std::vector<EarlyAgents::Started> started) {
  for (const auto& a : started) impl_->sup.adopt(a.pid);
  impl_->early = std::move(started);
}

int Server::run() {
  auto& s = *impl_;
  s.initState();
  s.check->prepare(s.scene, s.environment);
  s.prepareClearance();
  auto& h = s.header();
  h.mode = s.cfg.mode == Mode::kLockstep ? 0 : 1;
  h.hz = static_cast<std::uint32_t>(s.cfg.hz);
  h.spin_ns = static_cast<std::uint64_t>(s.cfg.spin_us * 1000);
  h.solve_kind = static_cast<std::uint32_t>(s.check->kind());
  h.solve_still_ticks = s.check->stillTicks();
  s.declareAgents();
  s.board.publishState(s.state);
  s.slots.publishRegistry(true);
  bb::atomicRef(h.run_status)
      .store(static_cast<std::uint32_t>(bb::RunStatus::kRunning), std::memory_order_release);
  // The early agents attach as soon as `ready` shows, and take a server silent for a second as
  // gone: the prepare steps above can take that long (a large model, ASan).
  s.board.heartbeat();
  bb::atomicRef(h.ready).store(1, std::memory_order_release);
  if (!s.cfg.no_spawn) {
    for (const auto& spec : s.cfg.agents) {
      const auto early = std::find_if(s.early.begin(), s.early.end(),
                                      [&](const auto& a) { return a.name == spec.name; });
      pid_t pid = 0;
      if (early != s.early.end()) {
        pid = early->pid;
      } else {
        pid = s.sup.spawn(spec.binary, spec.name, spec.args, false);
        s.board.heartbeat();  // each spawn waits for the new process's exec
      }
      if (pid == 0) s.end_reason = "cannot start agent " + spec.name;
      s.slots.art[bb::findAgent(s.slots.reg, spec.name)].spawned_pid = pid;
    }
  }
  // A model built here goes to the disk cache beside the session, not before it: writing and
  // syncing half a gigabyte held the agents' start back by seconds at 10 M triangles.
  if (s.model_built && !s.cfg.model_cache.empty()) {
    s.cache_writer = std::jthread(
        [&s] { storeSessionModel(s.board.model(), s.model_hash, s.cfg.model_cache, s.log); });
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
  s.trajectory->flush();
  writeReport(RunSummary{s.cfg.session, s.cfg.mode == Mode::kRealtime, s.cfg.hz, s.scene, s.state,
                         s.slots.reg, *s.check, s.end_status, s.end_reason, s.ticks_done, wall},
              s.cfg.report, s.cfg.quiet, s.log);
  // After the report, so that a failed export never costs the run's result.
  const bool exported = s.cfg.gltf.empty() || exportGltf(s.cfg.gltf, s.scene, s.state, s.log);
  if (s.end_status == bb::RunStatus::kFailed || !exported) return 3;
  return s.end_status == bb::RunStatus::kSolved ? 0 : 1;
}

}  // namespace mkp::server
