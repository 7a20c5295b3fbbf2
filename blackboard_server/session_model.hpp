#pragma once
// The session's collision model of the scene's environment: loaded from the disk cache when an
// entry for the same geometry is there, else built on the machine's cores (with progress in the
// log) and stored for the next session. A built model is written into the model segment once;
// a cached one is not copied: the session maps the checked file. Every agent maps it read-only
// (mkp/collision/environment_model.hpp).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/scene/scene.hpp"
#include "slots.hpp"

namespace mkp::server {

/// What sessionModel() found: the image for ServerBlackboard::create (bytes == 0 when the scene
/// has no triangles) and whether the model was built here (then it is worth caching).
struct SessionModel {
  bb::ModelImage image;
  bool built = false;
};

/// `cache_dir` empty: no cache. Throws std::invalid_argument on bad geometry (the message
/// names it).
[[nodiscard]] SessionModel sessionModel(const scene::Scene& scene,
                                        const std::filesystem::path& cache_dir, const Log& log);

/// Writes a model just built into the cache, logging why when it cannot (never fails).
void storeSessionModel(std::span<const std::byte> model, std::uint64_t hash,
                       const std::filesystem::path& cache_dir, const Log& log);

}  // namespace mkp::server
