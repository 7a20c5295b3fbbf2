// One job as a real session: fork/exec of blackboard_server (which spawns the agent processes),
// bounded wait, stop on timeout or cancel, then mkp_topview. Mirrors scripts/solve.sh, with a
// longer lockstep deadline and agent start-up time (RunConfig says why).

#include "mkp/study/job.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <thread>
#include <vector>

namespace mkp::study {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// fork + exec with stdout/stderr to files. The child gets SIGTERM when the forking thread's
/// process dies (PR_SET_PDEATHSIG), so a killed study or MPI rank leaves no session behind: the
/// server stops its agents and removes its segments on SIGTERM.
pid_t spawn(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;  // parent (or -1)
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(127);  // the parent died before prctl
  // Its own process group: a Ctrl-C on the terminal reaches the study only, which then stops the
  // session itself and does not journal it (a server that saw the SIGINT would report "not
  // solved" for a job that was merely interrupted).
  setpgid(0, 0);
  const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int in = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (o < 0 || e < 0 || in < 0) _exit(127);
  dup2(in, 0);
  dup2(o, 1);
  dup2(e, 2);
  // Not the study's signal mask or handlers: the server installs its own.
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  execv(args[0], args.data());
  _exit(127);
}

/// Waits for pid; on timeout or cancel sends SIGTERM, then SIGKILL after a grace period.
/// Returns the wait status and why it was stopped ("" when it ended by itself).
std::pair<int, std::string> waitChild(pid_t pid, double timeout_s, const std::atomic<bool>& cancel,
                                      const std::function<void()>& poll) {
  const auto t0 = Clock::now();
  std::string stopped;
  std::optional<Clock::time_point> term_at;
  constexpr double kGraceS = 10;  // the server writes its report and stops its agents
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return {status, stopped};
    if (r < 0) return {-1, stopped.empty() ? "lost its process" : stopped};
    if (poll) poll();
    if (!term_at) {
      if (cancel.load())
        stopped = "interrupted";
      else if (since(t0) > timeout_s)
        stopped = fmt::format("timeout after {:.0f} s", timeout_s);
      if (!stopped.empty()) {
        kill(pid, SIGTERM);
        term_at = Clock::now();
      }
    } else if (since(*term_at) > kGraceS) {
      kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string lastLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t") != std::string::npos) last = line;
  }
  return last;
}

std::string describeStatus(int status) {
  if (status == -1) return "lost its process";
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return fmt::format("exit {}", WEXITSTATUS(status));
}

}  // namespace

std::string sessionName(const std::string& prefix, std::size_t index, int attempt) {
  return fmt::format("{}{}_{}_{}", prefix, getpid(), index, attempt);
}

JobOutcome runJob(const RunConfig& cfg, const JobSpec& spec, const std::atomic<bool>& cancel,
                  const std::function<void()>& poll) {
  const auto t0 = Clock::now();
  JobOutcome out;
  const fs::path work =
      spec.dir.parent_path() / (spec.dir.filename().string() + ".part-" + spec.session);
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::create_directories(work, ec);
  if (ec) {
    out.reason = fmt::format("cannot create {}: {}", work.string(), ec.message());
    return out;
  }
  const fs::path scene = work / "scene.json", report = work / "report.json",
                 trajectory = work / "trajectory.jsonl", log = work / "server.log",
                 summary = work / "server.out";
  {
    std::ofstream f(scene);
    f << spec.scene.dump(1) << '\n';
    if (!f) {
      out.reason = "cannot write " + scene.string();
      return out;
    }
  }

  const std::vector<std::string> server = {(cfg.bin_dir / "blackboard_server").string(),
                                           "--scene",
                                           scene.string(),
                                           "--session",
                                           spec.session,
                                           "--agents",
                                           cfg.agents.string(),
                                           "--mode",
                                           "lockstep",
                                           "--max-ticks",
                                           std::to_string(cfg.max_ticks),
                                           "--report",
                                           report.string(),
                                           "--trajectory",
                                           trajectory.string(),
                                           "--solve",
                                           "auto",
                                           "--deadline-ms",
                                           fmt::format("{}", cfg.deadline_ms),
                                           "--startup-timeout",
                                           fmt::format("{}", cfg.startup_timeout_s)};
  std::vector<std::string> argv = server;
  if (cfg.gltf) argv.insert(argv.end(), {"--gltf", (work / "posture.glb").string()});
  const pid_t pid = spawn(argv, summary, log);
  if (pid < 0) {
    out.reason = "cannot start blackboard_server (fork failed)";
  } else {
    const auto [status, stopped] = waitChild(pid, cfg.timeout_s, cancel, poll);
    const bool exited = status != -1 && WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -1;
    if (!stopped.empty()) {
      out.reason = stopped;
    } else if (exited && (code == 0 || code == 1)) {
      out.ran = true;
    } else if (exited && code == 2) {
      out.reason = "the server rejected the input: " + lastLine(log);
    } else {
      out.reason = fmt::format("the server failed ({})", describeStatus(status));
      const std::string last = lastLine(log);
      if (!last.empty()) out.reason += ": " + last;
    }
  }
  // Whatever happened, no segment of this session stays behind (the server removes them itself
  // unless it was killed).
  for (const char* suffix : {".state", ".mbox"}) {
    fs::remove(fs::path("/dev/shm") / ("mkp." + spec.session + suffix), ec);
  }

  if (out.ran) {
    std::ifstream in(report);
    out.report = nlohmann::json::parse(in, nullptr, false);
    if (out.report.is_discarded() || !out.report.is_object()) {
      out.ran = false;
      out.report = nullptr;
      out.reason = "the server wrote no readable report";
    }
  }
  if (out.ran) {
    const pid_t tv =
        spawn({(cfg.bin_dir / "mkp_topview").string(), "--scene", scene.string(), "--trajectory",
               trajectory.string(), "--out", (work / "topview.svg").string()},
              "/dev/null", work / "topview.log");
    if (tv > 0) waitChild(tv, 120, cancel, poll);  // a missing top view does not fail the job
  }

  // Into place: DIR/jobs/<target>/<manikin>.
  fs::remove_all(spec.dir, ec);
  fs::rename(work, spec.dir, ec);
  if (ec) {
    out.ran = false;
    out.reason =
        fmt::format("cannot move {} to {}: {}", work.string(), spec.dir.string(), ec.message());
  }
  out.wall_s = since(t0);
  return out;
}

}  // namespace mkp::study
