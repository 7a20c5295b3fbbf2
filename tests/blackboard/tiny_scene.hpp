#pragma once
// The smallest valid scene for blackboard tests: one unit box, a target, default limits.
#include <string>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/scene/scene.hpp"

namespace mkp::bb {

inline scene::Scene tinyScene() {
  scene::Scene s;
  s.name = "tiny";
  scene::Obstacle o;
  o.name = "box";
  o.kind = "box";
  o.mesh_W = mesh::makeBox(Eigen::Vector3d(1, 1, 1));
  s.obstacles.push_back(o);
  s.target_W = Eigen::Vector3d(1, 2, 3);
  s.cone = {0.01, 0.1, 8};
  s.deltas = {0.01, 0.01};
  s.manikin.head_limits = scene::defaultHeadLimits();
  return s;
}

// A session's segments for a scene, as the server makes them (state, mailboxes, model).
inline ServerBlackboard createSession(const std::string& session,
                                      const scene::Scene& scene = tinyScene()) {
  return ServerBlackboard::create(session, sceneImage(scene), modelImage(scene));
}

}  // namespace mkp::bb
