#pragma once
// A scene as the session's segments store it, and back: the server writes sceneImage(scene) into
// the state segment and its model into the model segment; agents and the viewer read
// sceneOf(view, model).

#include <cstdint>
#include <memory>
#include <vector>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/collision/collision_geometry.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/scene/scene.hpp"

namespace mkp::bb {

/// The state segment's image of a scene: parameters and obstacle records (each with its ranges of
/// the model's vertices and triangles, in obstacle order, as the model's inputs merge them).
[[nodiscard]] SceneImage sceneImage(const scene::Scene& scene);

/// The scene's collision model, built in memory (no cache, no progress): what create() needs
/// beside sceneImage() for a scene with triangles. The server builds its own (with its cache).
[[nodiscard]] ModelImage modelImage(const scene::Scene& scene);

/// The static scene as the scene library's value (obstacles, manikin, cone range, task
/// parameters): exactly what the server wrote. With `meshes` (the session's model, see
/// sessionEnvironment), every obstacle comes with its world mesh and solid flags as the model
/// holds them; without, names, kinds and classification only. Target, Δ values and intermediate
/// targets live in the dynamic state and are left at their defaults. Throws BlackboardError
/// (kLayoutMismatch) on inconsistent records or a model that is not the scene's.
[[nodiscard]] scene::Scene sceneOf(const SceneView& view,
                                   const collision::CollisionEnvironment* meshes = nullptr);

/// The session's collision model (the model segment) as an environment viewed in place, kept
/// alive by the mapping it holds; null when the session has none (model_bytes 0). Every process
/// that needs the environment's geometry (agents, the viewer's sampler) maps this instead of
/// building a tree of its own. Throws BlackboardError (kLayoutMismatch) when the segment holds no
/// model or the model of another scene.
[[nodiscard]] std::shared_ptr<const collision::CollisionEnvironment> sessionEnvironment(
    const ClientBlackboard& board);

}  // namespace mkp::bb
