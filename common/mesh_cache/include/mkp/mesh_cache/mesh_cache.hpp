#pragma once
// The bodies of a mesh file as the scene loader uses them (mesh::loadMeshParts, then each body's
// shells classified in the file's frame), cached on disk beside the collision models
// (mkp/model_cache, same folder and size limit): a second load of a mock-up of millions of
// triangles reads one flat file instead of running the importer, the weld and the
// classification again.
//
// An entry "<16 hex>.mkpparts" is named by the hash of the file's bytes, its size, its extension,
// the scale and this format's version, so an edited file, another scale or a new build never
// meets an old entry. It is written atomically (model_cache::storeEntry) and read only after
// every count, index, flag and the payload hash are checked; a refused entry is removed with one
// line saying why and the file is loaded again.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mkp/mesh/mesh_file.hpp"
#include "mkp/mesh/shells.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::mesh_cache {

inline constexpr std::uint64_t kMagic = 0x5354524150504b4dULL;  // "MKPPARTS"
// 2: mesh files read without assimp's vertex joining (the exact weld alone).
inline constexpr std::uint32_t kVersion = 2;

/// One body with its classification (mesh::classifyShells of `part.mesh`).
struct LoadedPart {
  mesh::MeshPart part;
  std::optional<mesh::ShellKind> shell_kind;  // ShellClassification::overall()
  std::string shells;                         // ShellClassification::summary()
  std::vector<std::uint8_t> bounds_solid;     // per triangle
};

struct LoadInfo {
  bool cache_hit = false;
  /// Why an entry was refused or could not be written; empty when all went well.
  std::string note;
  double seconds = 0.0;
};

/// Files of fewer triangles load in well under a second: they are not stored.
inline constexpr std::size_t kMinCachedTriangles = 100'000;

/// The bodies of `file` scaled by `scale`, from the entry in `cache_dir` when there is a good one,
/// else loaded, classified and stored there when they hold at least `min_triangles` (`cache_dir`
/// empty: no cache). Throws mesh::MeshError as mesh::loadMeshParts does.
[[nodiscard]] std::vector<LoadedPart> loadParts(const std::filesystem::path& file, double scale,
                                                const std::filesystem::path& cache_dir,
                                                LoadInfo* info = nullptr,
                                                std::size_t min_triangles = kMinCachedTriangles);

/// The folder the collision models are cached in (model_cache::defaultDir()): empty when none.
[[nodiscard]] std::filesystem::path defaultDir();

/// The entry that holds (or would hold) `file`'s bodies at `scale`; throws mesh::MeshError when
/// the file cannot be read.
[[nodiscard]] std::filesystem::path entryFor(const std::filesystem::path& file, double scale,
                                             const std::filesystem::path& cache_dir);

}  // namespace mkp::mesh_cache
