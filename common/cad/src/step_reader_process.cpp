// loadStep's reader process: readAndTessellate in a forked child, its parts back through a pipe
// (see step_file.hpp, "Isolation").

#include "step_reader_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <optional>
#include <string_view>

// OCCT
#include <Standard_Failure.hxx>

#include "step_error_line.hpp"
#include "step_tessellate.hpp"

namespace mkp::cad::detail {

namespace fs = std::filesystem;

namespace {

/// Writes all of `data` to `fd`; false when the pipe broke.
bool writeAll(int fd, const std::string& data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

/// The forked reader, from the parent's side: the read end of its pipe and its pid. Whatever way
/// the parent leaves (an exception included), the fd is closed and a child still running is
/// killed and reaped: no zombie, and no child blocked on a full pipe holding a model in memory.
class ReaderChild {
 public:
  ReaderChild(pid_t pid, int fd) : pid_(pid), fd_(fd) {}
  ReaderChild(const ReaderChild&) = delete;
  ReaderChild& operator=(const ReaderChild&) = delete;
  ~ReaderChild() {
    closeFd();
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  [[nodiscard]] int fd() const { return fd_; }
  void closeFd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void kill() const { ::kill(pid_, SIGKILL); }
  /// Waits for the child; its wait status, or nothing when it was reaped by someone else (an
  /// inherited SIGCHLD = SIG_IGN makes the kernel reap it: ECHILD).
  std::optional<int> wait(const fs::path& file) {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      pid_ = -1;
      if (err == ECHILD) return std::nullopt;
      fail(file, fmt::format("lost the STEP reader: waitpid: {}", std::strerror(err)));
    }
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_;
  int fd_;
};

}  // namespace

/// readAndTessellate in a forked child. OCCT 7.6 dereferences null or mistyped entities of some
/// broken files (SIGSEGV in StepToGeom, found three times by fuzz/fuzz_mesh.cpp, each past the
/// checks made before the transfer), and a crash must not take the server, a study or the
/// viewer down with it: here it is a StepError. What OCCT leaks on a broken file ends with the
/// child too. The child sends a u64 length, then 'M' and the parts in the cache's encoding, or
/// 'E' and the error; the parent reads that many bytes rather than up to end-of-file, so a
/// process that another thread forks meanwhile and that inherits the write end cannot hold the
/// load (the pipe is also close-on-exec).
CachedModel readInChild(const fs::path& file, const StepOptions& opt, const CacheKey& key) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    fail(file, fmt::format("cannot start the STEP reader: pipe: {}", std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    fail(file, fmt::format("cannot start the STEP reader: fork: {}", std::strerror(err)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    // The child ends with its parent (a killed server or a fuzzer's timeout), not later.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(4);
    // A crash dies by its signal, not through the handlers of a sanitizer or of libFuzzer
    // inherited from the parent (they would report the parent's input as the culprit).
    for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP}) {
      std::signal(sig, SIG_DFL);
    }
    std::string reply;
    try {
      reply = 'M' + encode(key, readAndTessellate(file, opt));
    } catch (const StepError& e) {
      reply = std::string("E") + e.what();
    } catch (const Standard_Failure& e) {
      reply =
          'E' + errorLine(file, fmt::format("OpenCASCADE failed: {} {}", e.DynamicType()->Name(),
                                            e.GetMessageString() ? e.GetMessageString() : ""));
    } catch (const std::exception& e) {
      reply = 'E' + errorLine(file, fmt::format("reading the STEP file failed: {}", e.what()));
    } catch (...) {
      reply = 'E' + errorLine(file, "reading the STEP file failed (unknown exception)");
    }
    const auto size = static_cast<std::uint64_t>(reply.size());
    const std::string framed =
        std::string(reinterpret_cast<const char*>(&size), sizeof size) + reply;
    // _exit: no atexit handlers, no stdio flush, no leak check of what OCCT left behind.
    ::_exit(writeAll(fds[1], framed) ? 0 : 3);
  }
  ::close(fds[1]);
  ReaderChild child(pid, fds[0]);

  // The limit covers the reading and meshing: the clock stops when the length arrives.
  const bool limited = opt.time_limit_s > 0.0;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(limited ? opt.time_limit_s : 0.0));
  std::string reply;
  std::uint64_t size = 0;
  bool have_size = false, timed_out = false;
  char buf[1 << 16];
  for (;;) {
    const std::size_t want =
        have_size ? static_cast<std::size_t>(size) - reply.size() : sizeof size - reply.size();
    if (have_size && want == 0) break;
    if (limited && !have_size) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        timed_out = true;
        break;
      }
      pollfd pfd{child.fd(), POLLIN, 0};
      // At most an hour per wait: a limit of days stays within poll's int milliseconds.
      const auto wait_ms = std::min<std::int64_t>(left.count() + 1, 3'600'000);
      const int ready = ::poll(&pfd, 1, static_cast<int>(wait_ms));
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) continue;  // the loop's top sees whether the deadline passed
    }
    const ssize_t n = ::read(child.fd(), buf, std::min(sizeof buf, want));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child ended (or died) before the whole reply
    reply.append(buf, static_cast<std::size_t>(n));
    if (!have_size && reply.size() == sizeof size) {
      std::memcpy(&size, reply.data(), sizeof size);
      reply.clear();
      have_size = true;
      if (size == 0 || size > (std::uint64_t{1} << 40)) break;  // not a reply of ours
      reply.reserve(static_cast<std::size_t>(size));
    }
  }
  child.closeFd();
  if (timed_out) {
    child.kill();
    (void)child.wait(file);
    fail(file, fmt::format("the STEP reader did not finish within the time limit of {} s",
                           opt.time_limit_s));
  }
  const bool complete = have_size && size > 0 && reply.size() == size;
  const std::optional<int> status = child.wait(file);
  if (status && WIFSIGNALED(*status)) {
    const int sig = WTERMSIG(*status);
    const char* name = sigdescr_np(sig) ? sigdescr_np(sig) : "unknown";
    if (sig == SIGKILL) {
      fail(file, fmt::format("the STEP reader was killed (signal 9, {}): out of memory, or "
                             "stopped from outside",
                             name));
    }
    fail(file, fmt::format("OpenCASCADE's STEP reader crashed on this file (signal {}, {}): the "
                           "file is broken in a way the reader does not check",
                           sig, name));
  }
  // Reaped by someone else (no status): a whole reply is still a reply.
  if (!complete || (status && (!WIFEXITED(*status) || WEXITSTATUS(*status) != 0))) {
    fail(file, fmt::format("the STEP reader's process failed (exit status {})",
                           status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1));
  }
  if (reply[0] == 'E') throw StepError(reply.substr(1));
  if (reply[0] != 'M') fail(file, "the STEP reader sent back something that is not a model");
  std::string why;
  auto model = decode(std::string_view(reply).substr(1), key, why, "from the STEP reader");
  if (!model) fail(file, "the STEP reader sent back a damaged model: " + why);
  return std::move(*model);
}

}  // namespace mkp::cad::detail
