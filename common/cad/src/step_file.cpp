// STEP -> named, tessellated parts (see step_file.hpp for the contract): the checks of the
// options and of the file, the cache, and the reader process. The reading proper is in
// step_tessellate.cpp, its isolation in step_reader_process.cpp.

#include "mkp/cad/step_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>

#include "step_cache.hpp"
#include "step_error_line.hpp"
#include "step_reader_process.hpp"

namespace mkp::cad {

namespace fs = std::filesystem;

namespace {

using detail::fail;

std::mutex& occtMutex() {
  static std::mutex m;
  return m;
}

/// The file's first and last statements: cheap checks that give better messages than the parser.
void checkEnvelope(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot open the STEP file");
  std::string head(256, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.starts_with("\xEF\xBB\xBF")) head.erase(0, 3);  // a UTF-8 byte-order mark
  const auto start = head.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) fail(file, "STEP file is empty");
  if (head.compare(start, 13, "ISO-10303-21;") != 0) {
    fail(file, "not a STEP file (it does not start with ISO-10303-21;)");
  }
  in.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail_len = std::min<std::streamoff>(size, 4096);
  std::string tail(static_cast<std::size_t>(tail_len), '\0');
  in.seekg(size - tail_len);
  in.read(tail.data(), tail_len);
  if (tail.find("END-ISO-10303-21;") == std::string::npos) {
    fail(file, "truncated STEP file (no END-ISO-10303-21; at the end)");
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool writable(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;  // created when needed
  return ::access(dir.c_str(), W_OK) == 0;
}

}  // namespace

bool isStepPath(const fs::path& file) {
  const std::string ext = lower(file.extension().string());
  return ext == ".step" || ext == ".stp";
}

fs::path defaultFallbackCacheDir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && x[0] == '/') {
    return fs::path(x) / "mkp" / "step";
  }
  if (const char* h = std::getenv("HOME"); h != nullptr && h[0] != '\0') {
    return fs::path(h) / ".cache" / "mkp" / "step";
  }
  return fs::temp_directory_path() / "mkp-step-cache";
}

StepModel loadStep(const fs::path& file, const StepOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(std::isfinite(opt.linear_deflection) && opt.linear_deflection > 0.0)) {
    fail(file, fmt::format("linear deflection must be > 0, got {}", opt.linear_deflection));
  }
  if (!(std::isfinite(opt.angular_deflection) && opt.angular_deflection > 0.0)) {
    fail(file, fmt::format("angular deflection must be > 0, got {}", opt.angular_deflection));
  }
  if (!(std::isfinite(opt.time_limit_s) && opt.time_limit_s >= 0.0 &&
        opt.time_limit_s <= kMaxTimeLimit)) {
    fail(file, fmt::format("time limit must be in [0, {:.0f}] s (0: none), got {}", kMaxTimeLimit,
                           opt.time_limit_s));
  }
  std::error_code ec;
  const auto st = fs::status(file, ec);
  if (ec || !fs::exists(st)) fail(file, "STEP file not found");
  if (!fs::is_regular_file(st)) fail(file, "not a regular file");
  if (fs::file_size(file, ec) == 0 || ec) fail(file, "STEP file is empty");
  checkEnvelope(file);

  StepModel out;
  std::string why_key;
  const std::optional<detail::CacheKey> keyed =
      detail::keyOf(file, opt.linear_deflection, opt.angular_deflection, why_key);
  // Not fail(): the message stays what it was when the cache threw it (the path as it is).
  if (!keyed) throw StepError(fmt::format("{}: {}", file.string(), why_key));
  const detail::CacheKey& key = *keyed;
  const std::string entry = detail::entryName(file, key);
  const fs::path beside = fs::absolute(file, ec).parent_path() / ".mkp_cache";
  const fs::path fallback =
      opt.fallback_cache_dir.empty() ? defaultFallbackCacheDir() : opt.fallback_cache_dir;
  if (opt.use_cache) {
    std::string why;
    for (const fs::path& dir : {beside, fallback}) {
      if (auto cached = detail::readEntry(dir / entry, key, why)) {
        out.parts = std::move(cached->parts);
        out.info.cache_hit = true;
        out.info.cache_file = dir / entry;
        out.info.unit_m = cached->unit_m;
        out.info.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return out;
      }
    }
  }

  detail::CachedModel model;
  {
    // One reader at a time: each holds a whole model in memory, and the parent a copy.
    const std::lock_guard lock(occtMutex());
    model = readInChild(file, opt, key);
  }
  if (opt.use_cache) {
    std::string why_beside, why_fallback;
    if (writable(beside) && detail::writeEntry(beside, entry, key, model, why_beside)) {
      out.info.cache_file = beside / entry;
      detail::pruneStale(beside, file, key);
    } else if (detail::writeEntry(fallback, entry, key, model, why_fallback)) {
      out.info.cache_file = fallback / entry;
    } else {
      out.info.cache_note = fmt::format(
          "tessellation not cached: {}; {}",
          why_beside.empty() ? beside.string() + " is not writable" : why_beside, why_fallback);
    }
  }
  out.parts = std::move(model.parts);
  out.info.unit_m = model.unit_m;
  out.info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}
}  // namespace mkp::cad
