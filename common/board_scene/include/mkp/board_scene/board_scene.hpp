#pragma once
// A scene as the state segment stores it, and back: the server writes sceneImage(scene) into the
// segment; agents, the viewer and the solve check read sceneOf(view).

#include <cstdint>
#include <memory>
#include <vector>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/collision/collision_geometry.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/scene/scene.hpp"

namespace mkp::bb {

/// The segment's image of a scene: parameters, obstacle records, world-frame vertices and
/// triangles (vertex indices global, each triangle with its obstacle's index).
[[nodiscard]] SceneImage sceneImage(const scene::Scene& scene);

enum class SceneMeshes {
  kWith,     ///< every obstacle with its world mesh and solid flags
  kWithout,  ///< names, kinds and classification only: for a process that maps the session's
             ///< collision model, which holds the mesh once for everyone
};

/// The static scene as the scene library's value (obstacles with their world meshes, manikin,
/// cone range, task parameters): exactly what the server wrote. Target, Δ values and intermediate
/// targets live in the dynamic state and are left at their defaults. Throws BlackboardError
/// (kLayoutMismatch) on inconsistent records.
[[nodiscard]] scene::Scene sceneOf(const SceneView& view, SceneMeshes meshes = SceneMeshes::kWith);

/// The session's collision model (the model segment) as an environment viewed in place, kept
/// alive by the mapping it holds; null when the session has none (model_bytes 0). Every process
/// that needs the environment's geometry (agents, the viewer's sampler) maps this instead of
/// building a tree of its own. Throws BlackboardError (kLayoutMismatch) when the segment holds no
/// model or the model of another scene.
[[nodiscard]] std::shared_ptr<const collision::CollisionEnvironment> sessionEnvironment(
    const ClientBlackboard& board);

/// All obstacles merged in one world-frame mesh, with the obstacle index of each triangle.
[[nodiscard]] mesh::TriMesh environmentOf(const SceneView& view,
                                          std::vector<std::uint32_t>* obstacle_of_triangle);

}  // namespace mkp::bb
