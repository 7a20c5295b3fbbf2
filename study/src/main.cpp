// mkp_study: every (target x manikin) job of a study file, each a real lockstep session, on a
// local pool of concurrent sessions or under MPI; journal, --resume, results and report.html.
#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <climits>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#include "mkp/process_main/process_main.hpp"
#include "mkp/study/results.hpp"
#include "pictures.hpp"
#include "runner.hpp"

namespace fs = std::filesystem;
using namespace mkp::study;

namespace {

void onSignal(int) { g_interrupted.store(true); }

fs::path selfDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return fs::current_path();
  return fs::path(std::string(buf, static_cast<std::size_t>(n))).parent_path();
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

/// Removes the private directories of attempts that did not end (a killed study, a lost rank):
/// DIR/jobs/<target>/<manikin>.part-<session>.
void removeAttemptDirs(const fs::path& out) {
  std::error_code ec;
  std::vector<fs::path> parts;
  for (auto it = fs::recursive_directory_iterator(out / "jobs", ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->path().filename().string().find(".part-") != std::string::npos) {
      parts.push_back(it->path());
      it.disable_recursion_pending();
    }
  }
  for (const auto& p : parts) fs::remove_all(p, ec);
}

/// Where rank 0 writes its exit code (--exit-code-file): mpirun --enable-recovery exits 0 whatever
/// its processes return, so a script learns the study's code from this file.
std::string g_exit_code_file;

/// Ends MPI (when it was started) and returns the exit code. After a lost rank MPI_Finalize is
/// skipped: OpenMPI 4.1's finalize fence can wait for the dead rank for ever (seen here); under
/// mpirun --enable-recovery an exit without it is accepted and mpirun still exits 0.
int finish(bool mpi, int code, int rank, bool lost_rank = false) {
  if (rank == 0 && !g_exit_code_file.empty()) {
    std::ofstream(g_exit_code_file) << code << "\n";
  }
  if (mpi && lost_rank) {
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(code);
  }
  if (mpi) MPI_Finalize();
  return code;
}

int run(int argc, char** argv) {
  CLI::App app{
      "mkp_study: runs every (target x manikin) job of a study file, each a real lockstep session "
      "(blackboard_server and one process per agent, as scripts/solve.sh), and writes "
      "results.csv, results.json, report.html and jobs/<target>/<manikin>/ in the output "
      "directory. Exit 0: every job ran (solved or not); 1: some job could not run (or the study "
      "was interrupted: --resume finishes it); 2: bad input."};
  std::string study_file, out_dir, session_prefix = "st";
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  bool resume = false, mpi = false, quiet = false, no_gltf = false, no_pictures = false;
  double job_timeout = 600, lost_after = 10;
  app.add_option("STUDY", study_file, "Study file (JSON)")->required();
  app.add_option("--out", out_dir, "Output directory (default: runs/<study file name>)");
  app.add_option("--jobs,-j", jobs, "Concurrent sessions of the local pool (default: the cores)")
      ->check(CLI::Range(1u, 1024u));
  app.add_flag("--resume", resume,
               "Finish the study whose journal is in the output directory: each job it lacks "
               "runs once");
  app.add_flag("--mpi", mpi,
               "Run under mpirun/srun: rank 0 coordinates, the other ranks run the jobs");
  app.add_option("--job-timeout", job_timeout, "Seconds one job may take before it is stopped")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  app.add_option("--lost-after", lost_after,
                 "MPI: seconds of silence after which a rank holding a job is taken as dead")
      ->check(CLI::Range(0.5, 3600.0))
      ->capture_default_str();
  app.add_option("--session-prefix", session_prefix,
                 "Session names are <prefix><pid>_<job>_<attempt> (letters, digits, _ . -)")
      ->capture_default_str();
  app.add_flag("--quiet", quiet, "No progress lines");
  app.add_flag("--no-gltf", no_gltf,
               "No jobs/<target>/<manikin>/posture.glb (the job's scene and final posture as "
               "glTF 2.0: parts named as the scene's obstacles, the manikin's members, target, "
               "vision cone; z up turned y up). scenes/lower_fuselage.json (1.14 M triangles) "
               "makes each 21 MB");
  app.add_flag("--no-pictures", no_pictures,
               "No eye_view.png / side_view.png per job (drawn from posture.glb by "
               "scripts/pictures.sh: three.js in headless Chromium, one browser for the study, "
               "fed each job as it ends; skipped with one line when Chromium is missing)");
  app.add_option("--exit-code-file", g_exit_code_file,
                 "Rank 0 writes its exit code here (mpirun --enable-recovery always exits 0)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  int rank = 0, size = 1;
  if (mpi) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
  // Every rank reads the study (the file system is shared). Under MPI the ranks agree on whether
  // the input is good before any of them goes on (a rank that left alone would hang the others);
  // rank 0 says what is wrong, or names the first rank that could not read it.
  std::string error;

  Context ctx;
  try {
    if (!validName(session_prefix) || session_prefix.size() > 16) {
      throw std::runtime_error(
          fmt::format("--session-prefix '{}' is invalid: use 1 to 16 characters among "
                      "A-Z a-z 0-9 _ . -",
                      session_prefix));
    }
    ctx.session_prefix = rank > 0 ? fmt::format("{}r{}_", session_prefix, rank) : session_prefix;
    ctx.study = loadStudy(study_file);
    const char* env_bin = std::getenv("MKP_BIN_DIR");
    ctx.cfg.bin_dir = env_bin && *env_bin ? fs::path(env_bin) : selfDir();
    for (const char* b : {"blackboard_server", "mkp_topview"}) {
      if (access((ctx.cfg.bin_dir / b).c_str(), X_OK) != 0) {
        throw std::runtime_error(
            fmt::format("{} is missing: build the project first (or set MKP_BIN_DIR)",
                        (ctx.cfg.bin_dir / b).string()));
      }
    }
    if (ctx.study.agents.empty()) ctx.study.agents = MKP_DEFAULT_AGENT_SET;
    if (!fs::is_regular_file(ctx.study.agents)) {
      throw std::runtime_error(
          fmt::format("{}: agents: the default agent set {} is not there; name one in the "
                      "study",
                      ctx.study.source.string(), ctx.study.agents.string()));
    }
    ctx.cfg.agents = ctx.study.agents;
    ctx.cfg.max_ticks = ctx.study.max_ticks;
    ctx.cfg.startup_timeout_s = ctx.study.startup_timeout_s;
    ctx.cfg.timeout_s = job_timeout;
    ctx.cfg.gltf = !no_gltf;
    ctx.out = fs::absolute(out_dir.empty() ? fs::path("runs") / fs::path(study_file).stem()
                                           : fs::path(out_dir))
                  .lexically_normal();
    if (rank == 0) {
      std::error_code ec;
      fs::create_directories(ctx.out / "jobs", ec);
      if (ec)
        throw std::runtime_error(
            fmt::format("cannot create {}: {}", ctx.out.string(), ec.message()));
      ctx.journal =
          Journal::open(ctx.out, ctx.study.name, fingerprint(ctx.study), ctx.jobCount(), resume);
      // A killed study leaves the private directory of the job it was running: that job is not
      // in the journal and runs again, in a directory of its own.
      removeAttemptDirs(ctx.out);
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  int first_bad = error.empty() ? size : rank;
  if (mpi) MPI_Allreduce(MPI_IN_PLACE, &first_bad, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first_bad < size) {
    if (rank == 0) {
      fmt::print(
          stderr, "mkp_study: {}\n",
          !error.empty() ? error : fmt::format("rank {} could not read the study", first_bad));
    }
    return finish(mpi, 2, rank);
  }

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  if (mpi) MPI_Barrier(MPI_COMM_WORLD);  // rank 0 made the directories before anyone runs a job
  int code = 0;
  bool lost_rank = false;
  std::optional<Pictures> pictures;  // rank 0
  try {
    if (rank == 0) {
      const std::size_t total = ctx.jobCount(), before = ctx.journal->done().size();
      fmt::print("study '{}': {} target(s) x {} manikin(s) = {} jobs{}; output {}\n",
                 ctx.study.name, ctx.study.targets.size(), ctx.study.manikins.size(), total,
                 before ? fmt::format(" ({} already done, resuming)", before) : "",
                 ctx.out.string());
      std::fflush(stdout);
      ctx.progress.emplace(total, before, quiet, mpi);
      if (!no_pictures && !no_gltf) {
        const char* env = std::getenv("MKP_PICTURES_SCRIPT");
        pictures.emplace(env != nullptr ? fs::path(env) : fs::path(MKP_PICTURES_SCRIPT),
                         ctx.out / "pictures.log");
        const auto draw = [&](std::size_t index) {
          const fs::path dir = ctx.spec(index, 0).dir;
          if (fs::exists(dir / "posture.glb")) pictures->add(dir);
        };
        // Jobs done by an earlier run (--resume) whose pictures were not drawn yet.
        for (const auto& [index, entry] : ctx.journal->done()) {
          if (entry.value("ran", false) && !fs::exists(ctx.spec(index, 0).dir / "eye_view.png"))
            draw(index);
        }
        ctx.on_recorded = draw;
      }
    }
    if (mpi) {
      lost_rank = runMpi(ctx, rank, size, lost_after);
    } else {
      runPool(ctx, jobs);
    }
    if (rank == 0) {
      ctx.progress->finish();
      if (pictures) {
        {
          std::lock_guard lock(ctx.mu);
          ctx.on_recorded = nullptr;
        }
        // The renderer draws a job in about 0.3 s; the margin covers a loaded machine.
        const double limit =
            g_interrupted.load() ? 5.0 : 60.0 + 5.0 * static_cast<double>(pictures->queued());
        fmt::print("{}\n", pictures->finish(limit));
      } else if (no_gltf && !no_pictures) {
        fmt::print("pictures skipped: --no-gltf (they are drawn from posture.glb)\n");
      }
      removeAttemptDirs(ctx.out);  // of attempts whose rank was lost
      const Summary sum = writeResults(ctx.study, ctx.out, ctx.journal->done(), utcNow());
      for (const auto& line : sum.lines) fmt::print("{}\n", line);
      fmt::print("results: {}\nreport: {}\n", (ctx.out / "results.csv").string(),
                 (ctx.out / "report.html").string());
      if (sum.done < sum.jobs) {
        fmt::print("interrupted: {} of {} jobs done; run again with --resume to finish\n", sum.done,
                   sum.jobs);
      }
      code = (sum.done == sum.jobs && sum.not_run == 0) ? 0 : 1;
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "mkp_study: {}\n", e.what());
    code = 1;
  }
  return finish(mpi, code, rank, lost_rank);
}
}  // namespace

int main(int argc, char** argv) {
  return mkp::process_main::guardedMain("mkp_study", argc, argv, run);
}
