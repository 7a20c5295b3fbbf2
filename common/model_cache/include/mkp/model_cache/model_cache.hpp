#pragma once
// The environment's collision model (mkp/collision/environment_model.hpp) cached on disk, one
// file per model named by the hash of its inputs ("<16 hex>.mkpenv"): the second load of a
// mock-up, and every study job after the first, maps the file instead of building the tree.
//
// Safety: a file is written under a unique temporary name and renamed into place, so concurrent
// sessions and MPI ranks on one machine never read half a file, and a builder killed midway
// leaves only its temporary, which the next store() removes once its process is gone. A file is
// used only after checkModel(kDeep) (every index and the payload hash) and a match of its
// geometry hash with the key; a damaged, truncated or old-version file is removed and the model
// rebuilt, with one line saying why.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace mkp::model_cache {

/// $MKP_MODEL_CACHE when set ("off": no cache), else $XDG_CACHE_HOME/mkp/models, else
/// $HOME/.cache/mkp/models; empty when there is none.
[[nodiscard]] std::filesystem::path defaultDir();

/// The cache's size limit: $MKP_MODEL_CACHE_MAX_GB (a number of GB) when set, else 8 GB (a
/// 10 M-triangle model is about 0.6 GB).
[[nodiscard]] std::uint64_t defaultMaxBytes();

/// The suffixes of the folder's entries, the files its size limit counts: collision models, and
/// the loaded bodies of mesh files (mkp/mesh_cache).
inline constexpr std::string_view kModelSuffix = ".mkpenv";
inline constexpr std::string_view kMeshPartsSuffix = ".mkpparts";

/// Marks an entry used now: the size limit removes the least recently used entries first.
void markUsed(const std::filesystem::path& entry);

/// The file that holds (or would hold) the model of `hash` in `dir`.
[[nodiscard]] std::filesystem::path fileFor(const std::filesystem::path& dir, std::uint64_t hash);

/// A cached model mapped read-only (shared: its pages are the page cache's); `mapping` keeps
/// `bytes` alive and `fd`, the file it was read from, open. Other processes of the same user
/// map that very file as /proc/<pid>/fd/<fd>, even once its name is replaced or removed.
struct Mapped {
  std::span<const std::byte> bytes;
  std::shared_ptr<const void> mapping;
  std::filesystem::path file;
  int fd = -1;
};

/// The model of `hash` from `dir`, checked in full. nullopt when there is none (note empty) or
/// when the file was refused (note says why in one line; the file is removed).
[[nodiscard]] std::optional<Mapped> find(const std::filesystem::path& dir, std::uint64_t hash,
                                         std::string& note);

/// Drops the pages of `bytes`, a part of a Mapped, from this process's resident memory (the
/// file stays in the page cache and reads back on the next touch). find() releases the whole
/// mapping once it is checked, so a mapped model costs memory only while it is read.
void release(std::span<const std::byte> bytes);

/// Writes `model` as the entry of `hash` atomically. False, and note says why, when it cannot
/// (a cache never fails a load). Removes the temporaries of builders that are gone, then the
/// least recently used entries while the folder's entries exceed `max_bytes` (the new one is
/// kept whatever its size). find() marks an entry used.
bool store(const std::filesystem::path& dir, std::uint64_t hash, std::span<const std::byte> model,
           std::string& note, std::uint64_t max_bytes = defaultMaxBytes());

/// store()'s atomic write and size limit for any entry of the folder: `name` (ending in
/// ".mkpenv" or ".mkpparts", the entries the size limit counts) holds `pieces` one after the
/// other. The loaded mesh files of mkp/mesh_cache share the folder and its limit.
bool storeEntry(const std::filesystem::path& dir, const std::string& name,
                std::span<const std::span<const std::byte>> pieces, std::string& note,
                std::uint64_t max_bytes = defaultMaxBytes());

}  // namespace mkp::model_cache
