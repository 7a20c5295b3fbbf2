#include "pause_watchdog.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "mkp/blackboard/blackboard.hpp"

namespace mkp::runtime {

namespace {

/// 'T' when stopped by a signal, 0 when the process is gone; read from /proc/PID/stat.
char stateOf(pid_t pid) {
  char path[64];
  std::snprintf(path, sizeof(path), "/proc/%d/stat", static_cast<int>(pid));
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char buf[512];
  const ssize_t n = ::read(fd, buf, sizeof(buf) - 1);
  ::close(fd);
  if (n <= 0) return 0;
  buf[n] = 0;
  const char* close = std::strrchr(buf, ')');  // the command name may contain spaces
  return close && close[1] == ' ' ? close[2] : 0;
}

bool serverAlive(const std::string& session) {
  try {
    return bb::ClientBlackboard::open(session).serverAlive();
  } catch (const std::exception&) {
    return false;  // no segments (or unreadable ones): no server
  }
}

[[noreturn]] void watch(pid_t parent, const std::string& session) {
  for (;;) {
    const timespec period{0, 100'000'000};  // a tenth of the promised second
    nanosleep(&period, nullptr);
    if (getppid() != parent) _exit(0);
    if (stateOf(parent) == 'T' && !serverAlive(session)) kill(parent, SIGCONT);
  }
}

}  // namespace

void startPauseWatchdog(const std::string& session, const std::string& who) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    fmt::print(stderr, "{}: cannot start the pause watchdog: {}\n", who, std::strerror(errno));
    return;
  }
  if (pid > 0) return;
  // The child: die with the parent, keep no terminal or output open, ignore the group's Ctrl-C.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(0);  // the parent died before prctl
  prctl(PR_SET_NAME, "mkp-watchdog");
  signal(SIGINT, SIG_IGN);
  const int null = ::open("/dev/null", O_RDWR);
  if (null >= 0) {
    for (int fd = 0; fd <= 2; ++fd) dup2(null, fd);
    if (null > 2) ::close(null);
  }
  watch(parent, session);  // never returns; _exit skips the parent's atexit handlers
}

}  // namespace mkp::runtime
