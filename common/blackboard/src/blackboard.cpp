#include "mkp/blackboard/blackboard.hpp"

#include <fmt/format.h>
#include <signal.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

#include "mkp/blackboard/sync.hpp"

namespace mkp::bb {

namespace {

std::size_t alignUp(std::size_t n, std::size_t a) { return (n + a - 1) / a * a; }

// The static scene's records after the header; the whole segment in pages.
std::size_t obstaclesOffset() { return alignUp(sizeof(StateHeader), kCacheLine); }
std::size_t stateBytes(std::size_t n_obstacles) {
  return alignUp(obstaclesOffset() + n_obstacles * sizeof(ObstacleRecord), 4096);
}

void writeScene(void* base, StaticScene& out, const SceneImage& image) {
  out = image.params;
  out.obstacle_count = static_cast<std::uint32_t>(image.obstacles.size());
  out.vertex_count = image.vertex_count;
  out.triangle_count = image.triangle_count;
  out.obstacles_offset = obstaclesOffset();
  // An empty vector may hold a null data(): memcpy's arguments must not be null, even for 0.
  if (!image.obstacles.empty()) {
    std::memcpy(static_cast<char*>(base) + out.obstacles_offset, image.obstacles.data(),
                image.obstacles.size() * sizeof(ObstacleRecord));
  }
}

void checkVersion(std::uint32_t theirs, const std::string& session) {
  if (theirs != kLayoutVersion) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          fmt::format("session '{}': layout version {}, server has {} (rebuild "
                                      "this program and the server from the same sources)",
                                      session, kLayoutVersion, theirs));
  }
}

// Magic and version come first in both headers, so they can be read from a segment written by
// any version before its size is trusted.
struct SegmentPrefix {
  std::uint64_t magic;
  std::uint32_t layout_version;
};
static_assert(offsetof(StateHeader, layout_version) == offsetof(SegmentPrefix, layout_version) &&
              offsetof(MboxHeader, layout_version) == offsetof(SegmentPrefix, layout_version));

void checkHeader(const StateHeader& h, const std::string& session) {
  if (h.magic != kStateMagic) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          "session '" + session + "': segment is not a blackboard (bad magic)");
  }
  checkVersion(h.layout_version, session);
}

}  // namespace

SceneView::SceneView(const void* base, const StaticScene& scene) : scene_(&scene) {
  const auto* bytes = static_cast<const char*>(base);
  obstacles_ = {reinterpret_cast<const ObstacleRecord*>(bytes + scene.obstacles_offset),
                scene.obstacle_count};
}

std::size_t stateSegmentSize(const SceneImage& image) { return stateBytes(image.obstacles.size()); }

bool serverAlive(const StateHeader& state, std::uint64_t stale_after_ns) {
  const auto pid = atomicRef(state.server_pid).load(std::memory_order_acquire);
  if (pid <= 0) return false;
  if (kill(pid, 0) != 0 && errno == ESRCH) return false;
  const std::uint64_t beat = atomicRef(state.server_heartbeat_ns).load(std::memory_order_acquire);
  const std::uint64_t now = monotonicNs();
  return now < beat || now - beat < stale_after_ns;
}

ServerBlackboard::ServerBlackboard(std::string session, Segment state, Segment mbox,
                                   std::optional<Segment> model, const ModelImage& image)
    : session_(std::move(session)),
      state_seg_(std::move(state)),
      mbox_seg_(std::move(mbox)),
      model_seg_(std::move(model)),
      model_file_(image.file_fd >= 0 ? image.mapped : std::span<const std::byte>{}),
      model_keep_(image.file_fd >= 0 ? image.keep : nullptr),
      state_(static_cast<StateHeader*>(state_seg_.data())),
      mbox_(static_cast<MboxHeader*>(mbox_seg_.data())) {}

void ServerBlackboard::ensureSessionFree(const std::string& session) {
  validateSessionName(session);
  const std::string state_name = stateSegmentName(session);
  if (Segment::exists(state_name)) {
    bool live = false;
    int pid = 0;
    try {
      Segment old = Segment::open(state_name, Segment::Access::kReadOnly);
      if (old.size() >= sizeof(StateHeader)) {
        const auto& h = *static_cast<const StateHeader*>(old.data());
        pid = h.server_pid;
        live = h.magic == kStateMagic && serverAlive(h, 2000000000ULL);
      }
    } catch (const BlackboardError&) {
      live = false;
    }
    if (live) {
      throw BlackboardError(ErrorCode::kSessionLive,
                            fmt::format("session '{}' is live (server pid {}); stop it first or "
                                        "choose another --session",
                                        session, pid));
    }
    Segment::remove(state_name);  // stale: its server is gone
  }
}

ServerBlackboard ServerBlackboard::create(const std::string& session, const SceneImage& scene,
                                          const ModelImage& model) {
  if (scene.triangle_count > 0 && model.bytes == 0) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          fmt::format("session '{}': a scene of {} triangles needs its model",
                                      session, scene.triangle_count));
  }
  ensureSessionFree(session);  // validates the name, removes a stale state segment
  const std::string state_name = stateSegmentName(session);
  const std::string mbox_name = mboxSegmentName(session);
  const std::string model_name = modelSegmentName(session);
  Segment::remove(mbox_name);
  Segment::remove(model_name);

  if (model.file_fd >= 0 && (model.mapped.size() != model.bytes || !model.keep)) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          fmt::format("session '{}': the mapped model has {} bytes, not {}",
                                      session, model.mapped.size(), model.bytes));
  }
  // The model first: the state's publication is what tells agents the session is there.
  std::optional<Segment> model_seg;
  if (model.bytes > 0 && model.file_fd < 0) {
    model_seg.emplace(Segment::create(model_name, model.bytes));
    model.write(std::span<std::byte>(static_cast<std::byte*>(model_seg->data()), model.bytes));
  }
  Segment state_seg = Segment::create(state_name, stateSegmentSize(scene));
  Segment mbox_seg = Segment::create(mbox_name, sizeof(MboxHeader));
  auto* h = static_cast<StateHeader*>(state_seg.data());
  auto* m = static_cast<MboxHeader*>(mbox_seg.data());

  m->magic = kMboxMagic;
  m->layout_version = kLayoutVersion;
  m->total_size = mbox_seg.size();
  initRobustMutex(m->attach_mutex);
  initRobustMutex(m->command_mutex);
  for (auto& c : m->channels) initRobustMutex(c.liveness);
  atomicRef(m->ready).store(1, std::memory_order_release);

  h->layout_version = kLayoutVersion;
  h->total_size = state_seg.size();
  copyName(h->session, session.c_str());
  h->server_pid = getpid();
  h->server_heartbeat_ns = monotonicNs();
  writeScene(h, h->scene, scene);
  h->scene.model_bytes = model.bytes;
  h->scene.model_hash = model.hash;
  h->scene.model_file_fd = model.file_fd;
  Registry empty{};
  for (auto& a : empty.agents) {
    a.channel = kMaxChannels;
    a.successor_channel = kMaxChannels;
  }
  publish(h->registry, empty);
  // Last, so that a client that sees the magic sees the header written (see open()).
  atomicRef(h->magic).store(kStateMagic, std::memory_order_release);
  ServerBlackboard bb(session, std::move(state_seg), std::move(mbox_seg), std::move(model_seg),
                      model);
  return bb;
}

std::span<const std::byte> ServerBlackboard::model() const {
  if (!model_seg_) return model_file_;
  return {static_cast<const std::byte*>(model_seg_->data()), model_seg_->size()};
}

SceneView ServerBlackboard::sceneView() const { return SceneView(state_, state_->scene); }

void ServerBlackboard::publishState(const DynamicState& s) { publish(state_->state, s); }
void ServerBlackboard::publishRegistry(const Registry& r) { publish(state_->registry, r); }
void ServerBlackboard::heartbeat() {
  atomicRef(state_->server_heartbeat_ns).store(monotonicNs(), std::memory_order_release);
}

ClientBlackboard::ClientBlackboard(std::string session, Segment state, Segment mbox)
    : session_(std::move(session)),
      state_seg_(std::move(state)),
      mbox_seg_(std::move(mbox)),
      state_(static_cast<const StateHeader*>(state_seg_.data())),
      mbox_(static_cast<MboxHeader*>(mbox_seg_.data())) {}

ClientBlackboard ClientBlackboard::open(const std::string& session) {
  validateSessionName(session);
  Segment state_seg = [&] {
    try {
      return Segment::open(stateSegmentName(session), Segment::Access::kReadOnly);
    } catch (const BlackboardError& e) {
      if (e.code() == ErrorCode::kNoSession) {
        throw BlackboardError(ErrorCode::kNoSession,
                              "no blackboard server runs session '" + session + "'");
      }
      throw;
    }
  }();
  if (state_seg.size() >= sizeof(SegmentPrefix)) {
    const auto& prefix = *static_cast<const SegmentPrefix*>(state_seg.data());
    // The server writes the magic last, over zero pages: no magic yet is a session being made,
    // which an agent started with its server (or waiting for the next one) waits for.
    const std::uint64_t magic = atomicRef(prefix.magic).load(std::memory_order_acquire);
    if (magic == 0) {
      throw BlackboardError(ErrorCode::kStarting, "session '" + session + "' is still starting");
    }
    if (magic == kStateMagic) checkVersion(prefix.layout_version, session);
  }
  if (state_seg.size() < sizeof(StateHeader)) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          "session '" + session + "': segment too small");
  }
  const auto& h = *static_cast<const StateHeader*>(state_seg.data());
  checkHeader(h, session);
  if (atomicRef(h.ready).load(std::memory_order_acquire) != 1) {
    throw BlackboardError(ErrorCode::kStarting, "session '" + session + "' is still starting");
  }
  Segment mbox_seg = Segment::open(mboxSegmentName(session), Segment::Access::kReadWrite);
  if (mbox_seg.size() < sizeof(MboxHeader) ||
      static_cast<const MboxHeader*>(mbox_seg.data())->magic != kMboxMagic) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          "session '" + session + "': bad mailbox segment");
  }
  checkVersion(static_cast<const MboxHeader*>(mbox_seg.data())->layout_version, session);
  return ClientBlackboard(session, std::move(state_seg), std::move(mbox_seg));
}

SceneView ClientBlackboard::sceneView() const { return SceneView(state_, state_->scene); }

Segment ClientBlackboard::openModel() const {
  const std::uint64_t bytes = state_->scene.model_bytes;
  if (bytes == 0) {
    throw BlackboardError(ErrorCode::kNoSession,
                          fmt::format("session '{}' has no collision model segment", session_));
  }
  // A cached model is the server's open file, whatever has become of its name since; it goes
  // with its server (a killed one leaves a state segment whose model cannot be mapped).
  const std::int32_t fd = state_->scene.model_file_fd;
  const pid_t pid = state_->server_pid;
  if (fd >= 0 && !bb::serverAlive(*state_, std::numeric_limits<std::uint64_t>::max())) {
    throw BlackboardError(ErrorCode::kNoSession,
                          fmt::format("the server of session '{}' (pid {}) is gone, and the "
                                      "collision model it mapped with it",
                                      session_, pid));
  }
  Segment seg = fd >= 0 ? Segment::mapFile(fmt::format("/proc/{}/fd/{}", pid, fd))
                        : Segment::open(modelSegmentName(session_), Segment::Access::kReadOnly);
  if (seg.size() != bytes) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          fmt::format("{} has {} bytes, the session's scene says {}", seg.where(),
                                      seg.size(), bytes));
  }
  return seg;
}

DynamicState ClientBlackboard::snapshot() const {
  DynamicState s{};
  if (!readLatest(state_->state, s)) {
    throw BlackboardError(ErrorCode::kTimeout,
                          "session '" + session_ + "': no consistent snapshot");
  }
  return s;
}

Registry ClientBlackboard::registry() const {
  Registry r{};
  if (!readLatest(state_->registry, r)) {
    throw BlackboardError(ErrorCode::kTimeout,
                          "session '" + session_ + "': no consistent registry");
  }
  return r;
}

bool ClientBlackboard::serverAlive(std::uint64_t stale_after_ns) const {
  return bb::serverAlive(*state_, stale_after_ns);
}

std::size_t findAgent(const Registry& r, std::string_view name) {
  for (std::size_t i = 0; i < r.count && i < kMaxAgents; ++i) {
    if (fixedString(r.agents[i].name) == name) return i;
  }
  return kMaxAgents;
}

const char* toString(AgentState s) {
  switch (s) {
    case AgentState::kEmpty:
      return "empty";
    case AgentState::kWaiting:
      return "waiting";
    case AgentState::kWorking:
      return "working";
    case AgentState::kPaused:
      return "paused";
    case AgentState::kDead:
      return "dead";
  }
  return "?";
}

const char* toString(RunStatus s) {
  switch (s) {
    case RunStatus::kStarting:
      return "starting";
    case RunStatus::kRunning:
      return "running";
    case RunStatus::kSolved:
      return "solved";
    case RunStatus::kMaxTicks:
      return "max_ticks";
    case RunStatus::kStopped:
      return "stopped";
    case RunStatus::kFailed:
      return "failed";
  }
  return "?";
}

}  // namespace mkp::bb
