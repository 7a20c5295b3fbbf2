#pragma once
// Typed access to a session's two segments. The server side creates them (and owns their names);
// the client side (agents, bbctl, viewers) maps the state read-only and the mailboxes read-write.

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
  [[nodiscard]] std::span<const SceneVertex> vertices() const { return vertices_; }
  [[nodiscard]] std::span<const SceneTriangle> triangles() const { return triangles_; }

 private:
  const StaticScene* scene_;
  std::span<const ObstacleRecord> obstacles_;
  std::span<const SceneVertex> vertices_;
  std::span<const SceneTriangle> triangles_;
};

/// The static scene as the state segment stores it: the parameters (create() fills the counts and
/// offsets), the obstacle records, and all obstacles' vertices and triangles, each triangle with
/// its obstacle's index. mkp/board_scene builds one from a scene and reads a scene back.
struct SceneImage {
  StaticScene params{};
  std::vector<ObstacleRecord> obstacles;
  std::vector<SceneVertex> vertices;
  std::vector<SceneTriangle> triangles;
};

/// Bytes the state segment needs for this scene.
std::size_t stateSegmentSize(const SceneImage& image);

/// The server's handle: move-only; removes both segment names when destroyed.
class ServerBlackboard {
 public:
  /// Creates the session's segments. A stale session (its server gone or silent for 2 s) is
  /// cleaned up first; a live one throws kSessionLive.
  static ServerBlackboard create(const std::string& session, const SceneImage& scene);

  [[nodiscard]] StateHeader& state() { return *state_; }
  [[nodiscard]] MboxHeader& mbox() { return *mbox_; }
  [[nodiscard]] SceneView sceneView() const;
  [[nodiscard]] const std::string& session() const { return session_; }

  void publishState(const DynamicState& s);
  void publishRegistry(const Registry& r);
  void heartbeat();

 private:
  ServerBlackboard(std::string session, Segment state, Segment mbox);
  std::string session_;
  Segment state_seg_, mbox_seg_;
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
