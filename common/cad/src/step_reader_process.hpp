#pragma once
// The isolation of the reader: readAndTessellate (step_tessellate.hpp) runs in a forked child,
// which sends the parts back in the cache's encoding (step_cache.hpp). A crash, a time-out or a
// lost child is a StepError here; the caller's process goes on.

#include <filesystem>

#include "mkp/cad/step_file.hpp"
#include "step_cache.hpp"

namespace mkp::cad::detail {

/// The parts of `file`, read and tessellated in a child process; `key` is the file's cache key
/// (the reply is checked against it). Throws StepError ("<file>: <problem>").
CachedModel readInChild(const std::filesystem::path& file, const StepOptions& opt,
                        const CacheKey& key);

}  // namespace mkp::cad::detail
