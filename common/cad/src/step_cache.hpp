#pragma once
// The tessellation cache of STEP loads (no OCCT here). It knows parts, not the reader: every
// failure is a reason in `why`, for the caller to report. One binary file per (content,
// deflections):
//   "MKPSTEPC" u32 version, u32 0, u64 content hash, u64 file size, f64 linear, f64 angular,
//   f64 unit_m, char[16] OCCT version, u32 parts; per part: u32 n + name, u32 n + path,
//   u32 n + kind, u64 vertices, u64 triangles, f64[3 v], u32[3 t]; then "MKPSTEND".
// Little-endian, written to a temporary file and renamed, so a reader sees a whole entry or none.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mkp/cad/step_part.hpp"

namespace mkp::cad::detail {

struct CacheKey {
  std::uint64_t content_hash = 0;
  std::uint64_t file_size = 0;
  double linear = 0.0, angular = 0.0;  // in the options' units (m, rad)
};

/// FNV-1a 64 of the file's bytes, or nothing (with the reason in `why`) when the file cannot be
/// read.
std::optional<CacheKey> keyOf(const std::filesystem::path& file, double linear, double angular,
                              std::string& why);

/// "<file name>.<content hash>-<deflection hash>.mkpmesh"
std::string entryName(const std::filesystem::path& file, const CacheKey& key);

struct CachedModel {
  std::vector<StepPart> parts;
  double unit_m = 1.0;
};

/// The model in the entry format (header, parts, end mark): what writeEntry stores, and a whole
/// model in one string for whoever moves models between processes.
std::string encode(const CacheKey& key, const CachedModel& model);

/// The model in `data` (encode's output), or nothing with the reason in `why` (naming `what`)
/// when it is damaged or made for another key.
std::optional<CachedModel> decode(std::string_view data, const CacheKey& key, std::string& why,
                                  const std::string& what);

/// The entry's parts, or nothing (with the reason in `why`) when it is absent, stale or damaged.
std::optional<CachedModel> readEntry(const std::filesystem::path& entry, const CacheKey& key,
                                     std::string& why);

/// Writes the entry into `dir` (created if needed); false with the reason in `why` on failure.
bool writeEntry(const std::filesystem::path& dir, const std::string& name, const CacheKey& key,
                const CachedModel& model, std::string& why);

/// Removes entries of `file` in `dir` made for another content.
void pruneStale(const std::filesystem::path& dir, const std::filesystem::path& file,
                const CacheKey& key);

}  // namespace mkp::cad::detail
