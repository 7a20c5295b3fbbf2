#include "mkp/blackboard/blackboard.hpp"

#include <fmt/format.h>
#include <signal.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

#include "mkp/blackboard/sync.hpp"

namespace mkp::bb {

// The scene library keeps obstacle names short enough for the record (with its terminator).
static_assert(sizeof(ObstacleRecord::name) > scene::kMaxObstacleNameBytes);

namespace {

std::size_t alignUp(std::size_t n, std::size_t a) { return (n + a - 1) / a * a; }

struct SceneLayout {
  std::size_t obstacles, vertices, triangles, total;
};

SceneLayout layoutFor(std::size_t n_obstacles, std::size_t n_vertices, std::size_t n_triangles) {
  SceneLayout l{};
  l.obstacles = alignUp(sizeof(StateHeader), kCacheLine);
  l.vertices = alignUp(l.obstacles + n_obstacles * sizeof(ObstacleRecord), kCacheLine);
  l.triangles = alignUp(l.vertices + n_vertices * sizeof(SceneVertex), kCacheLine);
  l.total = alignUp(l.triangles + n_triangles * sizeof(SceneTriangle), 4096);
  return l;
}

void countScene(const scene::Scene& s, std::size_t& nv, std::size_t& nt) {
  nv = nt = 0;
  for (const auto& o : s.obstacles) {
    nv += o.mesh_W.vertices.size();
    nt += o.mesh_W.triangles.size();
  }
}

void writeScene(void* base, StaticScene& out, const scene::Scene& s) {
  std::size_t nv = 0, nt = 0;
  countScene(s, nv, nt);
  const SceneLayout l = layoutFor(s.obstacles.size(), nv, nt);
  copyName(out.name, s.name.c_str());
  copyName(out.source, s.source.string().c_str());
  out.stature = s.manikin.stature;
  out.start[0] = s.manikin.start_x;
  out.start[1] = s.manikin.start_y;
  out.start[2] = s.manikin.start_theta;
  out.start[3] = s.manikin.start_z;
  const auto& h = s.manikin.head_limits;
  const double limits[6] = {h.alpha_min, h.alpha_max, h.beta_min,
                            h.beta_max,  h.theta_min, h.theta_max};
  std::memcpy(out.head_limits, limits, sizeof(limits));
  out.cone_min = s.cone.min_rad;
  out.cone_max = s.cone.max_rad;
  out.cone_facets = static_cast<std::uint32_t>(s.cone.facets);
  out.standing_distance = s.standing_distance;
  out.viewing_min = s.viewing_min;
  out.viewing_max = s.viewing_max;
  out.obstacle_count = static_cast<std::uint32_t>(s.obstacles.size());
  out.vertex_count = nv;
  out.triangle_count = nt;
  out.obstacles_offset = l.obstacles;
  out.vertices_offset = l.vertices;
  out.triangles_offset = l.triangles;

  auto* bytes = static_cast<char*>(base);
  auto* obstacles = reinterpret_cast<ObstacleRecord*>(bytes + l.obstacles);
  auto* vertices = reinterpret_cast<SceneVertex*>(bytes + l.vertices);
  auto* triangles = reinterpret_cast<SceneTriangle*>(bytes + l.triangles);
  std::size_t v0 = 0, t0 = 0;
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    copyName(obstacles[i].name, o.name.c_str());
    copyName(obstacles[i].kind, o.kind.c_str());
    obstacles[i].first_triangle = t0;
    obstacles[i].triangle_count = o.mesh_W.triangles.size();
    obstacles[i].first_vertex = v0;
    obstacles[i].vertex_count = o.mesh_W.vertices.size();
    for (const auto& p : o.mesh_W.vertices) vertices[v0++] = SceneVertex{{p.x(), p.y(), p.z()}};
    const auto base_vertex = static_cast<std::uint32_t>(v0 - o.mesh_W.vertices.size());
    for (const auto& t : o.mesh_W.triangles) {
      triangles[t0++] = SceneTriangle{{t[0] + base_vertex, t[1] + base_vertex, t[2] + base_vertex},
                                      static_cast<std::uint32_t>(i)};
    }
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
  vertices_ = {reinterpret_cast<const SceneVertex*>(bytes + scene.vertices_offset),
               static_cast<std::size_t>(scene.vertex_count)};
  triangles_ = {reinterpret_cast<const SceneTriangle*>(bytes + scene.triangles_offset),
                static_cast<std::size_t>(scene.triangle_count)};
}

mesh::TriMesh SceneView::environment(std::vector<std::uint32_t>* obstacle_of_triangle) const {
  mesh::TriMesh m;
  m.vertices.reserve(vertices_.size());
  for (const auto& v : vertices_) m.vertices.emplace_back(v.p[0], v.p[1], v.p[2]);
  m.triangles.reserve(triangles_.size());
  if (obstacle_of_triangle) obstacle_of_triangle->clear();
  for (const auto& t : triangles_) {
    m.triangles.push_back({t.v[0], t.v[1], t.v[2]});
    if (obstacle_of_triangle) obstacle_of_triangle->push_back(t.obstacle);
  }
  return m;
}

scene::Scene sceneOf(const SceneView& view) {
  const StaticScene& p = view.params();
  scene::Scene s;
  s.name = std::string(fixedString(p.name));
  s.source = std::string(fixedString(p.source));
  s.manikin.stature = p.stature;
  s.manikin.start_x = p.start[0];
  s.manikin.start_y = p.start[1];
  s.manikin.start_theta = p.start[2];
  s.manikin.start_z = p.start[3];
  s.manikin.head_limits = view.headLimits();
  s.cone.min_rad = p.cone_min;
  s.cone.max_rad = p.cone_max;
  s.cone.facets = static_cast<int>(p.cone_facets);
  s.standing_distance = p.standing_distance;
  s.viewing_min = p.viewing_min;
  s.viewing_max = p.viewing_max;
  const auto vertices = view.vertices();
  const auto triangles = view.triangles();
  for (const auto& r : view.obstacles()) {
    if (r.first_vertex + r.vertex_count > vertices.size() ||
        r.first_triangle + r.triangle_count > triangles.size()) {
      throw BlackboardError(
          ErrorCode::kLayoutMismatch,
          fmt::format("obstacle '{}' lies outside the scene arrays", fixedString(r.name)));
    }
    scene::Obstacle o;
    o.name = std::string(fixedString(r.name));
    o.kind = std::string(fixedString(r.kind));
    o.mesh_W.vertices.reserve(r.vertex_count);
    for (std::uint64_t v = 0; v < r.vertex_count; ++v) {
      const auto& q = vertices[r.first_vertex + v].p;
      o.mesh_W.vertices.emplace_back(q[0], q[1], q[2]);
    }
    o.mesh_W.triangles.reserve(r.triangle_count);
    const auto base = static_cast<std::uint32_t>(r.first_vertex);
    for (std::uint64_t t = 0; t < r.triangle_count; ++t) {
      const auto& v = triangles[r.first_triangle + t].v;
      if (v[0] < base || v[1] < base || v[2] < base || v[0] - base >= r.vertex_count ||
          v[1] - base >= r.vertex_count || v[2] - base >= r.vertex_count) {
        throw BlackboardError(
            ErrorCode::kLayoutMismatch,
            fmt::format("obstacle '{}' has a triangle outside its vertices", fixedString(r.name)));
      }
      o.mesh_W.triangles.push_back({v[0] - base, v[1] - base, v[2] - base});
    }
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

scene::HeadLimits SceneView::headLimits() const {
  const double* l = scene_->head_limits;
  return scene::HeadLimits{l[0], l[1], l[2], l[3], l[4], l[5]};
}

std::size_t stateSegmentSize(const scene::Scene& scene) {
  std::size_t nv = 0, nt = 0;
  countScene(scene, nv, nt);
  return layoutFor(scene.obstacles.size(), nv, nt).total;
}

bool serverAlive(const StateHeader& state, std::uint64_t stale_after_ns) {
  const auto pid = atomicRef(state.server_pid).load(std::memory_order_acquire);
  if (pid <= 0) return false;
  if (kill(pid, 0) != 0 && errno == ESRCH) return false;
  const std::uint64_t beat = atomicRef(state.server_heartbeat_ns).load(std::memory_order_acquire);
  const std::uint64_t now = monotonicNs();
  return now < beat || now - beat < stale_after_ns;
}

ServerBlackboard::ServerBlackboard(std::string session, Segment state, Segment mbox)
    : session_(std::move(session)),
      state_seg_(std::move(state)),
      mbox_seg_(std::move(mbox)),
      state_(static_cast<StateHeader*>(state_seg_.data())),
      mbox_(static_cast<MboxHeader*>(mbox_seg_.data())) {}

ServerBlackboard ServerBlackboard::create(const std::string& session, const scene::Scene& scene) {
  validateSessionName(session);
  const std::string state_name = stateSegmentName(session);
  const std::string mbox_name = mboxSegmentName(session);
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
  Segment::remove(mbox_name);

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

  h->magic = kStateMagic;
  h->layout_version = kLayoutVersion;
  h->total_size = state_seg.size();
  copyName(h->session, session.c_str());
  h->server_pid = getpid();
  h->server_heartbeat_ns = monotonicNs();
  writeScene(h, h->scene, scene);
  Registry empty{};
  for (auto& a : empty.agents) {
    a.channel = kMaxChannels;
    a.successor_channel = kMaxChannels;
  }
  publish(h->registry, empty);
  ServerBlackboard bb(session, std::move(state_seg), std::move(mbox_seg));
  return bb;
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
    if (prefix.magic == kStateMagic) checkVersion(prefix.layout_version, session);
  }
  if (state_seg.size() < sizeof(StateHeader)) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          "session '" + session + "': segment too small");
  }
  const auto& h = *static_cast<const StateHeader*>(state_seg.data());
  checkHeader(h, session);
  if (atomicRef(h.ready).load(std::memory_order_acquire) != 1) {
    throw BlackboardError(ErrorCode::kNoSession, "session '" + session + "' is still starting");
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
