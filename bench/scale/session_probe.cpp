#include "session_probe.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace mkp::bench::scale {

volatile std::sig_atomic_t g_interrupted = 0;

namespace {

// CLOCK_BOOTTIME: the clock of /proc/PID/stat's start times, so that an agent's start can be put
// on the same axis as the server's log lines.
double bootSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_BOOTTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string readSmall(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The "kB" value of `key` in a /proc status-like text, in MB; 0 when absent.
double kbField(const std::string& text, const char* key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return 0;
  return std::strtod(text.c_str() + at + std::strlen(key), nullptr) * 1024.0 / 1e6;
}

struct Stat {
  pid_t ppid = 0;
  double start_boot_s = 0;
};

/// Fields of /proc/PID/stat after the command name (which may hold spaces and parentheses).
bool readStat(pid_t pid, Stat& out) {
  const std::string s = readSmall("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t close = s.rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream in(s.substr(close + 2));
  std::string field;
  // Field 3 is the state; ppid is field 4, starttime field 22.
  for (int k = 3; k <= 22 && in >> field; ++k) {
    if (k == 4) out.ppid = static_cast<pid_t>(std::atol(field.c_str()));
    if (k == 22)
      out.start_boot_s = std::atof(field.c_str()) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  return static_cast<bool>(in) || in.eof();
}

std::vector<pid_t> childrenOf(pid_t parent) {
  std::vector<pid_t> kids;
  DIR* d = opendir("/proc");
  if (d == nullptr) return kids;
  while (const dirent* e = readdir(d)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (pid <= 0 || *end != '\0') continue;
    Stat st;
    if (readStat(static_cast<pid_t>(pid), st) && st.ppid == parent) {
      kids.push_back(static_cast<pid_t>(pid));
    }
  }
  closedir(d);
  return kids;
}

/// One sample of every process of the session; returns the sums of PSS and RSS (MB).
std::pair<double, double> sample(SessionResult& r, double t0_boot) {
  std::vector<pid_t> pids = childrenOf(r.server_pid);
  pids.insert(pids.begin(), r.server_pid);
  double pss_sum = 0, rss_sum = 0;
  for (const pid_t pid : pids) {
    const std::string base = "/proc/" + std::to_string(pid);
    const std::string status = readSmall(base + "/status");
    if (status.empty()) continue;  // gone between the scan and now
    ProcessMemory& m = r.processes[pid];
    if (m.name.empty()) {
      const std::size_t at = status.find("Name:");
      if (at != std::string::npos) {
        const std::size_t b = status.find_first_not_of(" \t", at + 5);
        m.name = status.substr(b, status.find('\n', b) - b);
      }
    }
    if (m.start_s < 0) {  // also for an agent first named by its attach line
      Stat st;
      if (readStat(pid, st)) m.start_s = st.start_boot_s - t0_boot;
    }
    const double rss = kbField(status, "VmRSS:");
    const double pss = kbField(readSmall(base + "/smaps_rollup"), "\nPss:");
    m.hwm_mb = std::max(m.hwm_mb, kbField(status, "VmHWM:"));
    m.anon_mb = std::max(m.anon_mb, kbField(status, "RssAnon:"));
    m.shmem_mb = std::max(m.shmem_mb, kbField(status, "RssShmem:"));
    m.pss_mb = std::max(m.pss_mb, pss);
    pss_sum += pss;
    rss_sum += rss;
  }
  return {pss_sum, rss_sum};
}

/// The number after `key` in `line`, or -1.
double numberAfter(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(key);
  if (at == std::string::npos) return -1;
  return std::strtod(line.c_str() + at + key.size(), nullptr);
}

void parseLine(SessionResult& r, const std::string& line, double t) {
  r.log.push_back(line);
  if (line.find("collision model of ") != std::string::npos && r.model_s < 0) {
    if (line.find(" built in ") != std::string::npos) {
      r.model_s = t;
      r.model_work_s = numberAfter(line, " built in ");
      r.model_mb = numberAfter(line, " s (");
    } else if (line.find(" mapped from the cache ") != std::string::npos) {
      r.model_s = t;
      r.model_cached = true;
      r.model_work_s = numberAfter(line, " in ");
      // The cache file's path may hold " in ": take the last one.
      const std::size_t at = line.rfind(" in ");
      if (at != std::string::npos) r.model_work_s = std::strtod(line.c_str() + at + 4, nullptr);
    }
    return;
  }
  const std::size_t at = line.find("agent '");
  const std::size_t att = line.find("' attached: pid ");
  if (at != std::string::npos && att != std::string::npos && att > at) {
    const std::string name = line.substr(at + 7, att - at - 7);
    r.attached_s[name] = t;
    const auto pid = static_cast<pid_t>(std::atol(line.c_str() + att + 16));
    r.processes[pid].name = name;
  }
}

void killGroup(pid_t pgid) {
  // The agents are in the server's process group: one signal reaches the whole session.
  kill(-pgid, SIGTERM);
  for (int i = 0; i < 100; ++i) {  // 5 s for the server to stop its agents
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(pgid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == pgid) {
      break;
    }
    usleep(50000);
  }
  kill(-pgid, SIGKILL);  // the leader is not reaped yet: the group's id is still ours
}

}  // namespace

SessionResult runSession(const SessionSpec& spec) {
  SessionResult r;
  std::error_code ec;
  std::filesystem::remove(spec.report, ec);
  std::vector<std::string> args = {(spec.bin / "blackboard_server").string(),
                                   "--scene",
                                   spec.scene.string(),
                                   "--session",
                                   spec.session,
                                   "--agents",
                                   (spec.bin / "default_set.json").string(),
                                   "--mode",
                                   "lockstep",
                                   "--max-ticks",
                                   std::to_string(spec.max_ticks),
                                   "--solve",
                                   "auto",
                                   "--report",
                                   spec.report.string(),
                                   "--startup-timeout",
                                   std::to_string(spec.startup_timeout_s),
                                   "--model-cache",
                                   spec.model_cache.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot create a pipe");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);  // dup2 clears close-on-exec on fd 2
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  const double t0_boot = bootSeconds();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw std::runtime_error(std::string("cannot start ") + argv[0] + ": " + std::strerror(rc));
  }
  r.server_pid = pid;
  fcntl(fds[0], F_SETFL, O_NONBLOCK);

  std::string partial;
  bool exited = false, eof = false;
  double exit_at = 0, next_sample = 0;
  while (true) {
    pollfd p{fds[0], POLLIN, 0};
    poll(&p, 1, eof ? 50 : 20);
    const double t = bootSeconds() - t0_boot;
    if (!eof && (p.revents & (POLLIN | POLLHUP)) != 0) {
      char buf[65536];
      for (;;) {
        const ssize_t n = read(fds[0], buf, sizeof(buf));
        if (n > 0) {
          partial.append(buf, static_cast<std::size_t>(n));
          continue;
        }
        if (n == 0) eof = true;  // the server and every agent closed their stderr
        break;
      }
      for (std::size_t nl; (nl = partial.find('\n')) != std::string::npos;) {
        parseLine(r, partial.substr(0, nl), t);
        partial.erase(0, nl + 1);
      }
    }
    if (!exited) {
      siginfo_t info{};
      // WNOWAIT: the exited server stays a zombie, so its pid (the group's id) cannot be reused
      // while the group is killed.
      if (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
          info.si_pid == pid) {
        // Agents the server did not stop (it waits for them; this is a safety net).
        kill(-pid, SIGKILL);
        int status = 0;
        waitpid(pid, &status, 0);
        exited = true;
        exit_at = t;
        r.wall_s = t;
        r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      } else if (t >= next_sample) {
        const auto [pss, rss] = sample(r, t0_boot);
        r.session_pss_mb = std::max(r.session_pss_mb, pss);
        r.session_rss_mb = std::max(r.session_rss_mb, rss);
        next_sample = t + spec.sample_period_s;
      }
      if (!exited && (g_interrupted != 0 || t > spec.wall_timeout_s)) {
        r.failure = g_interrupted != 0
                        ? "interrupted"
                        : "no end within " + std::to_string(static_cast<int>(spec.wall_timeout_s)) +
                              " s (killed)";
        killGroup(pid);
        int status = 0;
        waitpid(pid, &status, 0);
        exited = true;
        exit_at = t;
        r.wall_s = t;
      }
    }
    // A killed agent's orphaned children could hold the pipe: 2 s after the server, stop reading.
    if (exited && (eof || t > exit_at + 2.0)) break;
  }
  close(fds[0]);
  if (!partial.empty()) parseLine(r, partial, bootSeconds() - t0_boot);

  for (const char* kind : {"state", "mbox", "model"}) {
    const std::filesystem::path shm = "/dev/shm/mkp." + spec.session + "." + kind;
    if (std::filesystem::exists(shm, ec)) {
      r.shm_left = true;
      std::filesystem::remove(shm, ec);
    }
  }
  for (const auto& [name, t] : r.attached_s) r.all_attached_s = std::max(r.all_attached_s, t);
  if (std::filesystem::exists(spec.report, ec)) {
    try {
      std::ifstream in(spec.report);
      r.report = nlohmann::json::parse(in);
    } catch (const std::exception&) {
      r.report = nullptr;
    }
  }
  if (r.failure.empty() && r.exit_code != 0 && r.exit_code != 1) {
    r.failure = "the server exited with " + std::to_string(r.exit_code);
  }
  if (r.failure.empty() && r.model_s < 0) r.failure = "no collision-model line in the server's log";
  if (r.failure.empty() && r.report.is_null()) r.failure = "no report";
  return r;
}

}  // namespace mkp::bench::scale
