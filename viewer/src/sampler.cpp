#include "mkp/viewer/sampler.hpp"

#include <fmt/format.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <optional>
#include <thread>

#include "mkp/blackboard/sync.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "mkp/viewer/scene_codec.hpp"
#include "mkp/viewer/state_frame.hpp"

namespace mkp::viewer {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kPathStep = 0.005;     // m between two recorded path points
constexpr std::size_t kPathMax = 4000;  // points kept (halved when exceeded)
constexpr auto kReattachEvery = std::chrono::milliseconds(500);
constexpr std::uint64_t kStaleNs = 1'500'000'000ULL;

/// What the derivation depends on: pose, head, cone, target.
std::array<double, 12> keyOf(const bb::DynamicState& s) {
  return {s.x,       s.y,   s.theta,     s.z,         s.alpha,     s.beta,
          s.theta_b, s.eps, s.target[0], s.target[1], s.target[2], s.target_radius};
}

/// Computes Derived for the newest state handed to it, on its own thread.
class Deriver {
 public:
  Deriver() : thread_([this] { loop(); }) {}
  ~Deriver() {
    {
      std::lock_guard lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  /// A new model (or none): forgets every result.
  void reset(std::shared_ptr<const task::TaskModel> model, std::uint32_t still) {
    std::lock_guard lk(m_);
    model_ = std::move(model);
    still_ = still;
    request_.reset();
    result_.reset();
    result_key_.reset();
    ++epoch_;
  }
  /// Asks for the derivation of s unless it is the one already computed or queued.
  void request(const bb::DynamicState& s) {
    const auto key = keyOf(s);
    {
      std::lock_guard lk(m_);
      if (!model_) return;
      if (result_key_ && *result_key_ == key && s.still_ticks == result_still_) return;
      if (request_ && keyOf(*request_) == key && request_->still_ticks == s.still_ticks) return;
      request_ = s;
    }
    cv_.notify_one();
  }
  [[nodiscard]] std::shared_ptr<const Derived> latest() const {
    std::lock_guard lk(m_);
    return result_;
  }

 private:
  void loop() {
    std::unique_lock lk(m_);
    for (;;) {
      cv_.wait(lk, [&] { return stop_ || request_.has_value(); });
      if (stop_) return;
      const bb::DynamicState s = *request_;
      request_.reset();
      const auto model = model_;
      const auto still = still_;
      const auto epoch = epoch_;
      lk.unlock();
      std::shared_ptr<const Derived> d;
      try {
        d = std::make_shared<const Derived>(derive(*model, s, still));
      } catch (const std::exception& e) {
        fmt::print(stderr, "mkp_viewer: derivation failed: {}\n", e.what());
      }
      lk.lock();
      if (epoch == epoch_ && d) {
        result_ = std::move(d);
        result_key_ = keyOf(s);
        result_still_ = s.still_ticks;
      }
    }
  }
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::shared_ptr<const task::TaskModel> model_;
  std::uint32_t still_ = 30;
  std::optional<bb::DynamicState> request_;
  std::shared_ptr<const Derived> result_;
  std::optional<std::array<double, 12>> result_key_;
  std::uint32_t result_still_ = 0;
  std::uint64_t epoch_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace

struct Sampler::Impl {
  SamplerOptions options;
  WebServer& server;
  Deriver deriver;

  // Sampler thread only.
  std::optional<bb::ClientBlackboard> board;
  std::optional<manikin::Manikin> manikin;
  std::int32_t server_pid = 0;
  Clock::time_point last_attach_try{};
  std::string last_wait_reason;

  // Shared with hello() (I/O thread).
  mutable std::mutex m;
  std::vector<std::array<double, 2>> path;
  std::uint64_t generation = 0;
  bool attached = false;
  std::string scene_name;

  Impl(SamplerOptions o, WebServer& s) : options(std::move(o)), server(s) {}

  void log(const std::string& line) const {
    if (!options.quiet) fmt::print(stderr, "mkp_viewer: {}\n", line);
  }

  /// Opens the session if it has a live server; returns the reason when it does not.
  std::optional<std::string> tryAttach() {
    last_attach_try = Clock::now();
    std::optional<bb::ClientBlackboard> b;
    try {
      b.emplace(bb::ClientBlackboard::open(options.session));
    } catch (const bb::BlackboardError& e) {
      return std::string(e.what());
    }
    if (!b->serverAlive(kStaleNs))
      return fmt::format("session '{}': its server is not running", options.session);
    const std::int32_t pid = b->state().server_pid;
    if (board && pid == server_pid) return std::nullopt;  // the same server: nothing to do
    attach(std::move(*b));
    return std::nullopt;
  }

  void attach(bb::ClientBlackboard b) {
    board.emplace(std::move(b));
    server_pid = board->state().server_pid;
    const bb::SceneView scene = board->sceneView();
    std::shared_ptr<const task::TaskModel> model;
    std::shared_ptr<const collision::CollisionEnvironment> environment;
    try {
      // The session's model, mapped, when there is one: no tree of the mock-up is built here,
      // and the obstacles drawn are its triangles.
      environment = bb::sessionEnvironment(*board);
      model = std::make_shared<const task::TaskModel>(
          task::TaskModel::fromScene(bb::sceneOf(scene), environment));
    } catch (const std::exception& e) {
      log(fmt::format(
          "no collision model for this scene ({}): members and cone are drawn unchecked",
          e.what()));
    }
    manikin.emplace(scene.params().stature);
    // The server publishes its solve predicate: the conditions shown are the server's own.
    const auto& h = board->state();
    const auto kind = static_cast<bb::SolveKind>(h.solve_kind);
    deriver.reset(model,
                  kind == bb::SolveKind::kNone ? task::kDefaultStillTicks : h.solve_still_ticks);
    std::uint64_t gen = 0;
    {
      std::lock_guard lk(m);
      gen = ++generation;
      path.clear();
      attached = true;
      scene_name = std::string(bb::fixedString(scene.params().name));
    }
    server.publishScene(encodeScene(scene, environment.get(), *manikin, options.session, gen));
    log(fmt::format("attached to session '{}' (server pid {}, scene '{}', generation {})",
                    options.session, server_pid, scene_name, gen));
  }

  void recordPath(const bb::DynamicState& s) {
    std::lock_guard lk(m);
    if (!path.empty()) {
      const double dx = s.x - path.back()[0], dy = s.y - path.back()[1];
      if (dx * dx + dy * dy < kPathStep * kPathStep) return;
    }
    path.push_back({s.x, s.y});
    if (path.size() > kPathMax) {
      std::vector<std::array<double, 2>> half;
      half.reserve(path.size() / 2 + 1);
      for (std::size_t i = 0; i < path.size(); i += 2) half.push_back(path[i]);
      if (half.back() != path.back()) half.push_back(path.back());
      path = std::move(half);
    }
  }

  void step(std::uint64_t seq, double t) {
    const auto now = Clock::now();
    if (!board) {
      if (now - last_attach_try >= kReattachEvery) {
        if (auto why = tryAttach()) last_wait_reason = *why;
      }
      if (!board) {
        server.publishState(json{
            {"type", "wait"},
            {"seq", seq},
            {"time_s", rounded(t, 3)},
            {"session", options.session},
            {"reason",
             last_wait_reason}}.dump());
        return;
      }
    }
    bool alive = board->serverAlive(kStaleNs);
    // A replaced server (same session, new segments) or a dead one: look for a new one.
    if (now - last_attach_try >= (alive ? std::chrono::milliseconds(1000) : kReattachEvery)) {
      (void)tryAttach();
      alive = board->serverAlive(kStaleNs);
    }
    const bb::DynamicState s = board->snapshot();
    const bb::Registry r = board->registry();
    deriver.request(s);
    recordPath(s);
    const auto derived = deriver.latest();
    FrameInput in;
    in.seq = seq;
    {
      std::lock_guard lk(m);
      in.generation = generation;
    }
    in.time_s = t;
    in.server_alive = alive;
    in.run_status = bb::atomicRef(board->state().run_status).load();
    in.server_pid = server_pid;
    in.state = &s;
    in.registry = &r;
    in.scene = &board->state().scene;
    in.derived = derived.get();
    in.member_poses = memberPoses(*manikin, s);
    json frame = stateFrame(in);
    frame["session"] = options.session;
    server.publishState(frame.dump());
  }
};

Sampler::Sampler(SamplerOptions options, WebServer& server)
    : impl_(std::make_unique<Impl>(std::move(options), server)) {}
Sampler::~Sampler() = default;

void Sampler::run(const std::atomic<bool>& stop) {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / impl_->options.hz));
  const auto t0 = Clock::now();
  auto next = t0;
  std::uint64_t seq = 0;
  while (!stop.load()) {
    try {
      impl_->step(seq++, std::chrono::duration<double>(Clock::now() - t0).count());
    } catch (const std::exception& e) {
      impl_->log(fmt::format("lost the session: {}", e.what()));
      impl_->board.reset();
    }
    next += period;
    const auto now = Clock::now();
    if (next < now - period) next = now;  // fell behind (suspended): do not burst
    std::this_thread::sleep_until(next);
  }
}

std::string Sampler::hello() const {
  std::lock_guard lk(impl_->m);
  json path = json::array();
  for (const auto& p : impl_->path) path.push_back({rounded(p[0], 4), rounded(p[1], 4)});
  return json{{"type", "hello"},
              {"viewer", "mkp_viewer"},
              {"session", impl_->options.session},
              {"hz", impl_->options.hz},
              {"generation", impl_->generation},
              {"attached", impl_->attached},
              {"scene", impl_->scene_name},
              {"path", path}}
      .dump();
}

}  // namespace mkp::viewer
