#include "run_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "mkp/blackboard/sync.hpp"
#include "mkp/gltf_export/gltf_export.hpp"
#include "mkp/state_json/state_json.hpp"
#include "mkp/task/reach_task.hpp"
#include "slots.hpp"

namespace mkp::server {

TrajectoryWriter::TrajectoryWriter(std::filesystem::path path, const ResumePoint* resume,
                                   const Log& log)
    : path_(std::move(path)), log_(log) {
  if (path_.empty()) return;
  // Resuming appends after the last complete line (a torn tail is cut off first).
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (resume ? 0 : O_TRUNC), 0644);
  if (fd_ >= 0 && resume &&
      (::ftruncate(fd_, static_cast<off_t>(resume->bytes)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0)) {
    ::close(fd_);
    fd_ = -1;
  }
  if (fd_ < 0) {
    throw std::runtime_error(fmt::format("cannot write the trajectory file {}", path_.string()));
  }
}

TrajectoryWriter::~TrajectoryWriter() {
  flush();
  if (fd_ >= 0) ::close(fd_);
}

void TrajectoryWriter::append(const std::string& line) {
  if (fd_ < 0) return;
  buf_ += line;
  flushIfDue();
}

void TrajectoryWriter::flushIfDue() {
  // Half a second at most, and at most ~1 MiB held (at 100,000 ticks/s that is 20 ms).
  if (fd_ >= 0 && (bb::monotonicNs() - flushed_ns_ > 500 * kMs || buf_.size() > (1U << 20)))
    flush();
}

void TrajectoryWriter::flush() {
  std::size_t done = 0;
  while (fd_ >= 0 && done < buf_.size()) {
    const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      log_(fmt::format("cannot write the trajectory {}: {}", path_.string(), std::strerror(errno)));
      ::close(fd_);
      fd_ = -1;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  buf_.clear();
  flushed_ns_ = bb::monotonicNs();
}

namespace {
// What containment saw of the obstacles (scenes/README.md, "Solids, surfaces and hollows"):
// the names of those taken as surfaces, hollows or a mix, so that a user can check the rule
// against their mock-up (and override it with "solid").
nlohmann::json geometryOf(const scene::Scene& scene) {
  nlohmann::json surfaces = nlohmann::json::array(), hollows = nlohmann::json::array(),
                 mixed = nlohmann::json::array();
  std::size_t solids = 0;
  for (const auto& o : scene.obstacles) {
    if (!o.shell_kind) {
      mixed.push_back(o.name);
    } else if (*o.shell_kind == mesh::ShellKind::kSurface) {
      surfaces.push_back(o.name);
    } else if (*o.shell_kind == mesh::ShellKind::kHollow) {
      hollows.push_back(o.name);
    } else {
      ++solids;
    }
  }
  return {{"obstacles", scene.obstacles.size()},
          {"solids", solids},
          {"surfaces", surfaces},
          {"hollows", hollows},
          {"mixed", mixed}};
}
// The part the scene's target lies on, while the target is still the scene's (a control command
// that moved it left the part); null otherwise.
nlohmann::json targetPartOf(const scene::Scene& scene, const bb::DynamicState& state) {
  const bool scene_target = state.target[0] == scene.target_W.x() &&
                            state.target[1] == scene.target_W.y() &&
                            state.target[2] == scene.target_W.z();
  if (scene.target_part.empty() || !scene_target) return nullptr;
  return scene.target_part;
}
}  // namespace

void writeReport(const RunSummary& run, const std::filesystem::path& path, bool quiet,
                 const Log& log) {
  const auto& state = run.state;
  const auto& reg = run.reg;
  const bool solved = run.status == bb::RunStatus::kSolved;
  const double ticks_per_s =
      run.wall_s > 0 ? static_cast<double>(run.ticks_done) / run.wall_s : 0.0;
  nlohmann::json report = {{"session", run.session},
                           {"scene", run.scene.name},
                           {"scene_file", run.scene.source.string()},
                           {"mode", run.realtime ? "realtime" : "lockstep"},
                           {"ticks", state.tick},
                           {"wall_s", run.wall_s},
                           {"ticks_per_s", ticks_per_s},
                           {"solved", solved},
                           {"reason", run.reason},
                           {"status", bb::toString(run.status)},
                           {"agents", state_json::agents(reg)},
                           {"state", state_json::state(state)},
                           {"geometry", geometryOf(run.scene)},
                           {"target_part", targetPartOf(run.scene, state)}};
  if (run.realtime) report["hz"] = run.hz;
  report.update(run.check.report(state));
  if (!path.empty()) {
    std::ofstream out(path);
    out << report.dump(2) << "\n";
    if (!out) log("cannot write the report to " + path.string());
  }
  if (quiet) return;
  fmt::print("session {}: {} after {} ticks in {:.3f} s ({:.0f} ticks/s)\n", run.session,
             run.reason, state.tick, run.wall_s, ticks_per_s);
  if (const auto part = targetPartOf(run.scene, state); !part.is_null())
    fmt::print("  target on part '{}'\n", part.get<std::string>());
  const std::string extra = run.check.summary(state);
  if (!extra.empty()) fmt::print("{}", extra);
  for (std::uint32_t a = 0; a < reg.count; ++a) {
    const auto& e = reg.agents[a];
    fmt::print(
        "  {:<18} rate {:>3}  activations {:>8}  late {:>4}  rejected {:>4}  mean {:>8.1f} us  "
        "max {:>8.1f} us\n",
        bb::fixedString(e.name), e.rate, e.activations, e.late, e.rejected, e.mean_us, e.max_us);
  }
  std::fflush(stdout);
}

bool exportGltf(const std::filesystem::path& path, const scene::Scene& scene,
                const bb::DynamicState& state, const Log& log) {
  gltf_export::Posture p;
  p.pose = {state.x, state.y, state.theta, state.z};
  p.head = {state.alpha, state.beta, state.theta_b};
  p.body = task::bodyPose(state);
  if (state.reach_set != 0) {
    p.reach_W = task::reachPointOf(state);
    p.reach_tolerance = state.reach_tolerance;
  }
  p.cone_half_angle = state.eps;
  p.target_W = Eigen::Vector3d(state.target[0], state.target[1], state.target[2]);
  p.target_radius = state.target_radius;
  p.see_target = state.reach_only == 0;
  try {
    const auto w = gltf_export::writeGltf(path, scene, p);
    log(fmt::format("glTF {}: {} nodes, {} triangles, {} bytes", path.string(), w.nodes,
                    w.triangles, w.bytes));
    return true;
  } catch (const std::exception& e) {
    fmt::print(stderr, "blackboard_server[{}]: {}\n", log.session, e.what());
    return false;
  }
}

}  // namespace mkp::server
