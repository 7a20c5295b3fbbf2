// blackboard_server: owns a session's blackboard and runs the master tick loop.
#include <fmt/format.h>
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <climits>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "agent_set.hpp"
#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/segment.hpp"
#include "mkp/gltf_export/gltf_export.hpp"
#include "mkp/model_cache/model_cache.hpp"
#include "mkp/process_main/process_main.hpp"
#include "mkp/scene/scene_file.hpp"
#include "server.hpp"
#include "solve_factory.hpp"

namespace fs = std::filesystem;

namespace {
void onSignal(int) { mkp::server::Server::requestStop(); }

fs::path selfDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return fs::current_path();
  return fs::path(std::string(buf, static_cast<std::size_t>(n))).parent_path();
}
}  // namespace

static int run(int argc, char** argv) {
  // A mock-up's big arrays (the meshes as merged, the model's build) are freed as they are
  // copied into the segments: with a fixed threshold each gets a mapping of its own, given back
  // when freed. glibc's default threshold rises to 32 MB after the first such free, and later
  // arrays below it stay in the heap until the end of the build (+50 MB at 3 M triangles).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  CLI::App app{
      "blackboard_server: the master process of a manikin-positioning session. It loads a scene "
      "into a shared-memory blackboard, starts the agent set, runs the tick loop (agent i acts "
      "when tick mod rate_i = 0), applies the normalized contributions and writes a JSON report "
      "and a JSON-lines trajectory. Control it live with bbctl."};
  std::string scene_file, session, agents_file, mode = "lockstep", report, trajectory, gltf,
                                                solve = "auto";
  std::string model_cache = mkp::model_cache::defaultDir().string();
  double hz = 100, deadline_ms = 2000, startup_timeout = 15,
         spin_us = mkp::server::ServerConfig{}.spin_us;
  std::uint64_t max_ticks = 100000;
  bool no_spawn = false, quiet = false, resume = false;
  app.add_option("--scene", scene_file, "Scene file (JSON)")->required();
  app.add_option("--session", session, "Session name (names the shared-memory segments)")
      ->required();
  app.add_option("--agents", agents_file, "Agent-set file (JSON) declaring slots to start");
  app.add_option("--mode", mode, "lockstep: wait for every due agent; realtime: fixed tick period")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--hz", hz, "Tick rate in realtime mode")
      ->check(CLI::Range(0.1, 100000.0))
      ->capture_default_str();
  app.add_option("--max-ticks", max_ticks, "End the run after this many ticks (0: no limit)")
      ->capture_default_str();
  app.add_option("--deadline-ms", deadline_ms, "Lockstep: longest wait for a due agent per tick")
      ->check(CLI::Range(1.0, 600000.0))
      ->capture_default_str();
  app.add_option("--startup-timeout", startup_timeout,
                 "Seconds to wait for the declared agents to attach")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  app.add_option("--spin-us", spin_us,
                 "Server and agents yield-spin this long before sleeping (trades CPU for latency)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  app.add_option("--report", report, "Write the JSON run report here");
  app.add_option("--trajectory", trajectory, "Write the JSON-lines trajectory here");
  app.add_option("--gltf", gltf,
                 "At the end, after the report, write the scene and the final posture as glTF 2.0 "
                 "here: .glb (binary) or .gltf (JSON, with FILE's .bin beside it). Nodes: the "
                 "parts under 'parts' named as the scene's obstacles, the members under "
                 "'manikin', 'target', 'vision_cone'; metres, z up turned y up by the root's -90 "
                 "deg rotation about x. Failing to write it exits 3 (the report is kept)");
  app.add_option(
         "--solve", solve,
         "Solve predicate: auto (the task predicate), none (never), still:K (still for K ticks)")
      ->capture_default_str();
  app.add_option("--model-cache", model_cache,
                 "Folder of the collision-model and mesh-file caches, keyed by the content's hash "
                 "(\"off\": none; default $MKP_MODEL_CACHE, else $XDG_CACHE_HOME/mkp/models or "
                 "~/.cache/mkp/models)")
      ->capture_default_str();
  app.add_flag("--no-spawn", no_spawn,
               "Declare the agent set's slots but do not start the processes");
  app.add_flag("--quiet", quiet, "No log lines and no summary");
  app.add_flag("--resume", resume,
               "Continue from the last complete line of --trajectory (tick, pose, head, cone, "
               "waypoints, target, deltas; e.g. after a crash) and append to it");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    mkp::bb::validateSessionName(session);
    mkp::server::ServerConfig cfg;
    cfg.session = session;
    cfg.mode = mode == "realtime" ? mkp::server::Mode::kRealtime : mkp::server::Mode::kLockstep;
    cfg.hz = hz;
    cfg.max_ticks = max_ticks;
    cfg.deadline_s = deadline_ms / 1000.0;
    cfg.startup_timeout_s = startup_timeout;
    cfg.report = report;
    cfg.trajectory = trajectory;
    cfg.gltf = gltf;
    cfg.no_spawn = no_spawn;
    cfg.spin_us = spin_us;
    cfg.quiet = quiet;
    cfg.resume = resume;
    if (model_cache != "off") cfg.model_cache = model_cache;
    // The cheap checks first: nothing is started for a run that bad input would end.
    if (!agents_file.empty()) cfg.agents = mkp::server::loadAgentSet(agents_file, selfDir());
    for (const auto& out : {cfg.report, cfg.trajectory}) {
      if (!out.empty() && out.has_parent_path() && !fs::is_directory(out.parent_path())) {
        throw std::runtime_error(
            fmt::format("output directory {} does not exist", out.parent_path().string()));
      }
    }
    // Before the run: a path it could not write is bad input, not a failure after the solve.
    if (!cfg.gltf.empty()) mkp::gltf_export::checkWritable(cfg.gltf);
    // A live session of this name is refused before anything is loaded or started (the server
    // checks again when it makes the segments).
    mkp::bb::ServerBlackboard::ensureSessionFree(cfg.session);
    // The agents start now and wait for the session while the scene loads and the model is
    // built or mapped (EarlyAgents); a failure before the run ends them.
    std::optional<mkp::server::EarlyAgents> early;
    if (!cfg.no_spawn) early.emplace(cfg.session, cfg.agents);
    // Mesh files' bodies are cached beside the collision models (and not at all with "off").
    mkp::scene::LoadOptions load;
    load.mesh_cache = cfg.model_cache;
    auto scene = mkp::scene::loadScene(scene_file, load);
    // STEP loads (parts, triangles, cache, time) go to the log, not to the summary on stdout.
    for (const auto& note : scene.notes) fmt::print(stderr, "blackboard_server: {}\n", note);
    auto check = mkp::server::makeSolveCheck(solve, scene);
    // Before the server makes its segments (with the model, seconds for a large mock-up): a
    // signal from then on ends the run through its cleanup, where the default action left the
    // segments in /dev/shm. During the scene's load there is nothing to clean up yet (the early
    // agents end by themselves when their server is gone).
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGPIPE, SIG_IGN);
    mkp::server::Server server(std::move(cfg), std::move(scene), std::move(check));
    if (early) server.adopt(early->release());
    return server.run();
  } catch (const std::exception& e) {
    fmt::print(stderr, "blackboard_server: {}\n", e.what());
    return 2;
  }
}

int main(int argc, char** argv) {
  return mkp::process_main::guardedMain("blackboard_server", argc, argv, run);
}
