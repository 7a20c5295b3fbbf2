#include "session_model.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <optional>

#include "mkp/collision/environment_model.hpp"
#include "mkp/model_cache/model_cache.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::server {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

void storeSessionModel(std::span<const std::byte> model, std::uint64_t hash,
                       const std::filesystem::path& cache_dir, const Log& log) {
  std::string why;
  if (!cache_dir.empty() && !model.empty() && !model_cache::store(cache_dir, hash, model, why)) {
    log(fmt::format("collision model not cached: {}", why));
  }
}

SessionModel sessionModel(const scene::Scene& scene, const std::filesystem::path& cache_dir,
                          const Log& log) {
  // Everything the image's writer needs lives here until the segment is written.
  struct Held {
    task::TaskModel::EnvironmentInputs inputs;
    std::optional<collision::ModelBuild> build;
    std::optional<model_cache::Mapped> cached;
  };
  auto held = std::make_shared<Held>();
  const auto start = Clock::now();
  // The key without the merged mesh: a cached model needs no inputs at all (a merged copy of
  // the meshes beside the scene and the mapped file was the warm session's peak).
  const auto key = task::TaskModel::environmentHash(scene);
  const std::uint64_t hash = key.first;
  const std::size_t n = key.second;
  if (n == 0) return {};
  SessionModel out;
  std::string note;
  held->cached = model_cache::find(cache_dir, hash, note);
  if (!note.empty()) log(note);
  bb::ModelImage& image = out.image;
  image.hash = hash;
  if (held->cached) {
    image.bytes = held->cached->bytes.size();
    log(fmt::format("collision model of {} triangles mapped from the cache {} in {:.2f} s", n,
                    held->cached->file.string(), secondsSince(start)));
    // No copy: the session maps the checked file itself (a 578 MB model at 10 M triangles
    // took 0.5-0.8 s to copy into a segment before any agent could start).
    image.mapped = held->cached->bytes;
    image.file_fd = held->cached->fd;
    image.keep = held;
    return out;
  }
  held->inputs = task::TaskModel::environmentInputs(scene);
  // Progress: a line at most every second and every 10 %, with the time left.
  collision::ModelBuildOptions options;
  options.geometry_hash = hash;
  double last_fraction = 0.0;
  auto last_line = start;
  bool said = false;
  options.progress = [&](double f) {
    // A build under a second says nothing until its summary line.
    if (f < 1.0 && (f - last_fraction < 0.1 || secondsSince(last_line) < 1.0)) return;
    if (f >= 1.0 && !said) return;
    said = true;
    const double t = secondsSince(start);
    const double left = f > 0.0 ? t * (1.0 - f) / f : 0.0;
    log(
        fmt::format("building the collision model of {} triangles: {:.0f} %, {:.1f} s, about "
                    "{:.1f} s left",
                    n, 100.0 * f, t, left));
    last_fraction = f;
    last_line = Clock::now();
  };
  // The build takes the merged mesh: it is gone before any segment is made, and moveInto()
  // frees the build's arrays as the segment fills.
  held->build.emplace(std::move(held->inputs.mesh_W), std::move(held->inputs.obstacle_of_triangle),
                      held->inputs.bounds_solid, options);
  held->inputs = {};
  image.bytes = held->build->bytes();
  log(
      fmt::format("collision model of {} triangles built in {:.2f} s ({:.1f} MB, {:.0f} bytes a "
                  "triangle)",
                  n, secondsSince(start), static_cast<double>(image.bytes) / 1e6,
                  static_cast<double>(image.bytes) / static_cast<double>(n)));
  image.write = [held](std::span<std::byte> bytes) {
    std::move(*held->build).moveInto(bytes);
    held->build.reset();
  };
  out.built = true;
  return out;
}

}  // namespace mkp::server
