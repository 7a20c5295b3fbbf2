#pragma once
// The reading proper: OCCT parses the STEP file, transfers its assembly, names the parts and
// tessellates them. OCCT can crash on a broken file, so loadStep runs this in a child process
// (step_reader_process.hpp), never in the caller's.

#include <filesystem>

#include "mkp/cad/step_file.hpp"
#include "step_cache.hpp"

namespace mkp::cad::detail {

/// The parts of `file` and its unit, tessellated with the options' deflections. Throws StepError
/// ("<file>: <problem>") for a file it refuses; OCCT's own exceptions pass through.
CachedModel readAndTessellate(const std::filesystem::path& file, const StepOptions& opt);

}  // namespace mkp::cad::detail
