#pragma once
// One study job: a real lockstep session, exactly what scripts/solve.sh runs (blackboard_server
// --mode lockstep --solve auto with the agent set, which spawns one process per agent, and
// --gltf; then mkp_topview), on the job's own copy of the scene, with its outputs in the job's
// directory; only the lockstep deadline and the agents' start-up time are longer (RunConfig).

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace mkp::study {

struct RunConfig {
  std::filesystem::path bin_dir;  // blackboard_server, the agents, mkp_topview
  std::filesystem::path agents;   // agent-set file
  std::uint64_t max_ticks = 20000;
  double timeout_s = 600;  // whole job; then the server is stopped (SIGTERM, then SIGKILL)
  // Longer than the server's defaults (2 s, 15 s): lockstep waits at most deadline_ms for a due
  // agent and then ticks without it, which would make a result depend on the load of the machine
  // (two cores shared by many sessions under a sanitizer, say). A study promises the same result
  // whatever runs beside it.
  double deadline_ms = 60000;
  double startup_timeout_s = 120;  // the study file's startup_timeout_s
  // The server writes the job's scene and final posture as glTF (posture.glb beside report.json);
  // mkp_study --no-gltf leaves it out (scenes/lower_fuselage.json, 1.14 M triangles: 21 MB each).
  bool gltf = true;
};

// nlohmann::json's noexcept move runs its invariant assertion, which clang-tidy 14
// counts as a possible throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct JobSpec {
  std::size_t index = 0;  // in the study's order: target-major
  std::string target, manikin;
  double stature = 0;
  nlohmann::json scene;       // the job's scene (jobScene)
  std::filesystem::path dir;  // DIR/jobs/<target>/<manikin>
  std::string session;        // unique per host, rank, job and attempt
};

/// What became of a job. ran: the session ran to its end (solved or not); otherwise reason says
/// why it could not run (bad input, crash, timeout, interrupted).
// nlohmann::json's noexcept move runs its invariant assertion, which clang-tidy 14
// counts as a possible throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct JobOutcome {
  bool ran = false;
  std::string reason;
  double wall_s = 0;      // the whole job: session start, solve, stop, top view
  nlohmann::json report;  // the server's report (null when none was written)
};

/// Runs one job. The outputs are written in a private directory beside spec.dir and moved into
/// place at the end, so two attempts never mix their files. `poll` is called about every 20 ms
/// while the session runs (an MPI worker sends its heartbeat from it); when `cancel` becomes true
/// the session is stopped and the outcome says "interrupted". Never throws for a job's failure.
JobOutcome runJob(const RunConfig& cfg, const JobSpec& spec, const std::atomic<bool>& cancel,
                  const std::function<void()>& poll = {});

/// The job's session name: "<prefix><pid>_<index>_<attempt>" (valid, at most 48 characters).
std::string sessionName(const std::string& prefix, std::size_t index, int attempt);

}  // namespace mkp::study
