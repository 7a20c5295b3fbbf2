#pragma once
// Typed access to a session's two segments. The server side creates them (and owns their names);
// the client side (agents, bbctl, viewers) maps the state read-only and the mailboxes read-write.

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mkp/blackboard/layout.hpp"
#include "mkp/blackboard/segment.hpp"

namespace mkp::bb {

/// Read-only view of the static scene inside the state segment.
class SceneView {
 public:
  SceneView(const void* base, const StaticScene& scene);
  [[nodiscard]] const StaticScene& params() const { return *scene_; }
  [[nodiscard]] std::span<const ObstacleRecord> obstacles() const { return obstacles_; }

 private:
  const StaticScene* scene_;
  std::span<const ObstacleRecord> obstacles_;
};

/// The static scene as the state segment stores it: the parameters (create() fills the counts and
/// offsets) and the obstacle records. The vertices and triangles are the model's (ModelImage):
/// a mock-up of millions of triangles is held once in shared memory, not once per segment.
/// mkp/board_scene builds both from a scene and reads a scene back.
struct SceneImage {
  StaticScene params{};
  std::vector<ObstacleRecord> obstacles;
  std::uint64_t vertex_count = 0;
  std::uint64_t triangle_count = 0;
};

/// The session's collision model, as the server hands it to create(): its size, its geometry
/// hash, and either what writes it into a new segment (bytes long, zeroed, page-aligned), or,
/// for a model this process has mapped from a file (the disk cache's), that mapping and the
/// descriptor it holds open. A mapped model gets no segment: clients map the same file as
/// /proc/<server pid>/fd/<file_fd>, so a warm start copies nothing and its pages are the page
/// cache's (clean, evictable) rather than /dev/shm's.
struct ModelImage {
  std::uint64_t bytes = 0;
  std::uint64_t hash = 0;
  std::function<void(std::span<std::byte>)> write;
  std::span<const std::byte> mapped;
  std::shared_ptr<const void> keep;  // keeps `mapped` and `file_fd` valid
  int file_fd = -1;
};

/// Bytes the state segment needs for this scene.
std::size_t stateSegmentSize(const SceneImage& image);

/// The server's handle: move-only; removes both segment names when destroyed.
class ServerBlackboard {
 public:
  /// Creates the session's segments. A stale session (its server gone or silent for 2 s) is
  /// cleaned up first; a live one throws kSessionLive. The model segment is written before the
  /// state is published, so an agent that sees the state finds the model; without a model
  /// (model.bytes == 0) there is no model segment, and the scene may have no triangles
  /// (kLayoutMismatch otherwise: the model holds the scene's meshes).
  static ServerBlackboard create(const std::string& session, const SceneImage& scene,
                                 const ModelImage& model = {});
  /// create()'s first step on its own: throws kSessionLive when the session's server is alive,
  /// removes a stale session's state segment. Lets a server refuse a live session before it
  /// spends time on the collision model.
  static void ensureSessionFree(const std::string& session);

  [[nodiscard]] StateHeader& state() { return *state_; }
  [[nodiscard]] MboxHeader& mbox() { return *mbox_; }
  [[nodiscard]] SceneView sceneView() const;
  [[nodiscard]] const std::string& session() const { return session_; }
  /// The model's bytes, in its segment or its mapped file (empty without a model).
  [[nodiscard]] std::span<const std::byte> model() const;

  void publishState(const DynamicState& s);
  void publishRegistry(const Registry& r);
  void heartbeat();

 private:
  ServerBlackboard(std::string session, Segment state, Segment mbox, std::optional<Segment> model,
                   const ModelImage& image);
  std::string session_;
  Segment state_seg_, mbox_seg_;
  std::optional<Segment> model_seg_;
  std::span<const std::byte> model_file_;
  std::shared_ptr<const void> model_keep_;
  StateHeader* state_;
  MboxHeader* mbox_;
};

/// Liveness of the server recorded in a state segment.
bool serverAlive(const StateHeader& state, std::uint64_t stale_after_ns);

/// A client's handle (agent, control, viewer): move-only, never removes anything.
class ClientBlackboard {
 public:
  /// Opens both segments and checks magic and layout version; throws kNoSession, kLayoutMismatch.
  static ClientBlackboard open(const std::string& session);

  [[nodiscard]] const StateHeader& state() const { return *state_; }
  [[nodiscard]] MboxHeader& mbox() const { return *mbox_; }
  [[nodiscard]] SceneView sceneView() const;
  [[nodiscard]] const std::string& session() const { return session_; }

  /// A consistent copy of the dynamic state (retries while the server writes).
  [[nodiscard]] DynamicState snapshot() const;
  /// Maps the session's model segment read-only; throws kNoSession when the session has none and
  /// kLayoutMismatch when its size is not the one the static scene records.
  [[nodiscard]] Segment openModel() const;
  [[nodiscard]] Registry registry() const;
  [[nodiscard]] bool serverAlive(std::uint64_t stale_after_ns = 1000000000ULL) const;

 private:
  ClientBlackboard(std::string session, Segment state, Segment mbox);
  std::string session_;
  Segment state_seg_, mbox_seg_;
  const StateHeader* state_;
  MboxHeader* mbox_;
};

/// Finds a registry entry by name; returns kMaxAgents when absent.
std::size_t findAgent(const Registry& r, std::string_view name);

const char* toString(AgentState s);
const char* toString(RunStatus s);

}  // namespace mkp::bb
