// The study's picture renderer: scripts/pictures.sh --stdin as a child process fed one job
// directory a line (pictures.hpp says why one process for the whole study).
#include "pictures.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

namespace mkp::study {
namespace {

namespace fs = std::filesystem;

/// The renderer's last line that starts with `prefix`, or its last line (its output is short:
/// --quiet gives one summary line plus a line per job it could not draw).
std::string logLine(const fs::path& log, const std::string& prefix) {
  std::ifstream in(log);
  std::string line, last, hit;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind(prefix, 0) == 0) hit = line;
  }
  return hit.empty() ? last : hit;
}

}  // namespace

Pictures::Pictures(const fs::path& script, const fs::path& log) : log_(log) {
  if (script.empty()) {
    off_ = "pictures skipped: turned off";
    return;
  }
  if (access(script.c_str(), X_OK) != 0) {
    off_ = fmt::format("pictures skipped: {} is missing", script.string());
    return;
  }
  int p[2];
  if (pipe2(p, O_CLOEXEC) != 0) {
    off_ = fmt::format("pictures skipped: pipe: {}", std::strerror(errno));
    return;
  }
  const std::string s = script.string(), l = log.string();
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ == 0) {
    // As the sessions: SIGTERM when the study dies, its own process group (a Ctrl-C reaches
    // the study, which ends the renderer's input itself).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    setpgid(0, 0);
    // Pictures are not urgent: the sessions' agents get the cores first.
    setpriority(PRIO_PROCESS, 0, 10);
    const int o = open(l.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (o < 0) _exit(127);
    dup2(p[0], 0);
    dup2(o, 1);
    dup2(o, 2);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execl(s.c_str(), s.c_str(), "--stdin", "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(p[0]);
  if (pid_ < 0) {
    close(p[1]);
    off_ = fmt::format("pictures skipped: fork: {}", std::strerror(errno));
    return;
  }
  fd_ = p[1];
}

Pictures::~Pictures() {
  if (pid_ > 0) finish(5);
}

void Pictures::add(const fs::path& job_dir) {
  if (fd_ < 0) return;
  const std::string line = job_dir.string() + "\n";
  // A line is far below PIPE_BUF, so it is written whole or not at all; the renderer reads as
  // it draws, and a full pipe (64 kB: hundreds of jobs ahead of it) only waits for it.
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // EPIPE (SIGPIPE is ignored): the renderer ended, skipped or failed
      close(fd_);
      fd_ = -1;
      return;
    }
    done += static_cast<std::size_t>(n);
  }
  ++queued_;
}

std::string Pictures::finish(double timeout_s) {
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
  if (pid_ <= 0) {
    pid_ = -1;
    return off_;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  int status = 0;
  bool termed = false, killed = false;
  for (;;) {
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_ || r < 0) break;
    if (!termed && elapsed() > timeout_s) {
      kill(-pid_, SIGTERM);  // the group: node and its Chromium
      termed = true;
    } else if (termed && !killed && elapsed() > timeout_s + 5) {
      kill(-pid_, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pid_ = -1;
  if (termed) {
    return fmt::format("pictures: stopped after {:.0f} s, some are missing (see {})", timeout_s,
                       log_.string());
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (code == 77) return logLine(log_, "pictures skipped");
  const std::string summary = logLine(log_, "pictures: ");
  if (code == 0) return summary;
  return fmt::format("pictures: some could not be drawn (exit {}, see {}){}", code,
                     log_.string(), summary.rfind("pictures: ", 0) == 0 ? "; " + summary : "");
}

}  // namespace mkp::study
