#pragma once
// Reading scene files (scenes/README.md): JSON, the primitives, mesh files and STEP assemblies
// they name, into a Scene. A library of its own so that the agents, which read the scene from the
// blackboard, do not load the CAD and mesh readers (OpenCASCADE, assimp) at every start.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mkp/json_reader/json_reader.hpp"
#include "mkp/scene/scene.hpp"

namespace mkp::scene {

/// The scene format's reach object (xyz, hand, tolerance, approach, part), checked with `rd`'s
/// errors at JSON path `path` (the study reader checks its targets' reaches with it). `part`
/// names one of `obstacles` as the target's part does; without xyz, the point is the target's
/// rule (targetOnPart). The approach is normalised.
ReachTask readReach(const json_reader::Reader& rd, const json_reader::json& v,
                    const std::string& path, const std::vector<Obstacle>& obstacles);

struct LoadOptions {
  /// Where mesh files' bodies are cached once loaded (mkp/mesh_cache): nullopt takes
  /// mesh_cache::defaultDir(), an empty path none.
  std::optional<std::filesystem::path> mesh_cache;
};

/// Reads and validates a scene file. Throws SceneError (one line naming file and field).
Scene loadScene(const std::filesystem::path& path, const LoadOptions& options = {});

/// The scene format's manikin object (stature, start, head_limits_deg), checked by the scene's
/// rules with `rd`'s errors (the study reader checks its manikins with it). Fields left out keep
/// `base`'s values; `named`: a "name" key is allowed too (left to the caller).
ManikinParams readManikin(const json_reader::Reader& rd, const json_reader::json& v,
                          const std::string& path, ManikinParams base = {}, bool named = false);

}  // namespace mkp::scene
