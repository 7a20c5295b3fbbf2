#pragma once
// STEP (ISO 10303-21: AP203, AP214, AP242) assemblies as named triangle meshes, through
// OpenCASCADE (kept out of this header). One call reads the file with STEPCAFControl_Reader
// (names and assembly tree), applies the assembly placements, converts the file's length unit
// to metres, tessellates with BRepMesh_IncrementalMesh and returns one part per solid or shell.
//
// Names: a part is named after the product of its leaf in the assembly tree ("panel"). When that
// name occurs more than once in the file, every such part gets its path from the root instead,
// made of product names, with _1, _2 ... for siblings of the same product ("bay/rack_2/panel").
// A leaf with several solids or shells gets "/solid_1", "/shell_2" ... after its name. '/' inside
// a product name becomes '_'. Instance names are not used: CAD systems and OCCT fill them with
// generated identifiers ("Part1.1", "=>[0:1:1:2]").
//
// Cache: the tessellation is stored in a ".mkp_cache" folder beside the file, keyed by the
// file's content hash (FNV-1a 64 and size) and the deflections; when that folder cannot be
// written (read-only checkout) the user cache ($XDG_CACHE_HOME or ~/.cache, "mkp/step") is used.
// A cache that cannot be read or written never fails a load: the file is tessellated again and
// StepLoadInfo::cache_note says why. Entries for an older content of the same file are removed
// from the folder beside it.
//
// Isolation: OCCT reads and tessellates in a forked child process, which sends the parts back
// through a pipe. OCCT 7.6 crashes on some broken files; such a crash is a StepError naming the
// signal, and the caller (server, study, viewer) goes on. The child is killed and reaped on
// every way out, and dies with its parent. After fork the child allocates and runs OCCT: glibc
// keeps malloc usable, but a lock another thread of the caller held at that moment (a sanitizer's,
// the C++ runtime's) would stay held in the child, so a caller that loads beside busy threads
// should set a time limit.
//
// Thread safety: loads are serialised by a mutex inside; any thread may call loadStep. OCCT's
// default console printers are removed in the child (its reader would otherwise write
// statistics to stdout).

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mkp/cad/step_part.hpp"  // StepPart

namespace mkp::cad {

/// Thrown for a STEP file that cannot be used; what() is one line "<file>: <problem>".
class StepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Defaults suit a manikin study: the surface is within 2 mm of the true one, and a curved face
/// is split at least every 20 degrees (so a 10 cm pipe gets 18 sides, a 1 m drum 36).
inline constexpr double kDefaultLinearDeflection = 0.002;               // m
inline constexpr double kDefaultAngularDeflection = 0.349065850398866;  // rad (20 degrees)

inline constexpr double kMaxTimeLimit = 1e6;  // s (11.6 days): StepOptions::time_limit_s

struct StepOptions {
  /// Largest distance (m, in the file's geometry converted to metres) between the triangles and
  /// the true surface; BRepMesh's linear deflection.
  double linear_deflection = kDefaultLinearDeflection;
  /// Largest angle (rad) between the normals of neighbouring triangles on a curved face.
  double angular_deflection = kDefaultAngularDeflection;
  bool use_cache = true;
  /// Longest wall time (s) of the reader and mesher; 0: no limit. Past it the reader's process is
  /// killed and the load is a StepError. (OCCT can loop on a broken file; a large assembly can
  /// also take minutes, hence no limit by default.)
  double time_limit_s = 0.0;  // at most kMaxTimeLimit
  /// Where to cache when the folder beside the file is not writable; empty: the user cache.
  std::filesystem::path fallback_cache_dir;
};

struct StepLoadInfo {
  bool cache_hit = false;
  std::filesystem::path cache_file;  // the entry read or written; empty when none
  std::string cache_note;            // why the cache was not used or not written; empty when fine
  double unit_m = 1.0;               // length of the file's unit in metres (0.001 for mm)
  double seconds = 0.0;              // wall time of the whole load
};

struct StepModel {
  std::vector<StepPart> parts;
  StepLoadInfo info;
};

/// Reads, tessellates (or takes from the cache) a STEP file. Throws StepError naming the file for:
/// a missing or unreadable file, a file that is not STEP, a truncated file, a file without any
/// solid or shell, and a tessellation that leaves a face without triangles.
StepModel loadStep(const std::filesystem::path& file, const StepOptions& options = {});

/// True when the path ends in .step or .stp (any case).
bool isStepPath(const std::filesystem::path& file);

/// The user cache folder used when the folder beside the file is not writable.
std::filesystem::path defaultFallbackCacheDir();

}  // namespace mkp::cad
