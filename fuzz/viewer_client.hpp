#pragma once
// The viewer fuzz targets' side of the wire: one real mkp::viewer::WebServer (port 0, loopback,
// the page's real files, the real command executor on a session that does not exist) started
// once per process; each input is written to a fresh TCP connection, which is then half-closed
// and read until the server closes it. A server that neither answers nor closes within
// kHangSeconds is a finding (abort), as is any crash or sanitizer report in its threads.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "mkp/viewer/commands.hpp"
#include "mkp/viewer/web_server.hpp"

namespace mkp::fuzz {

inline constexpr int kHangSeconds = 20;

class ViewerUnderTest {
 public:
  ViewerUnderTest()
      : executor_("mkp_fuzz_no_such_session", 0.2),
        server_(
            options(), [this](const nlohmann::json& r) { return executor_.execute(r); },
            [] { return std::string(R"({"type":"hello","session":"fuzz"})"); }) {
    std::signal(SIGPIPE, SIG_IGN);
    server_.start();
    server_.publishState(R"({"type":"state","tick":1})");
  }
  [[nodiscard]] unsigned port() const { return server_.port(); }

  /// Sends bytes on a new connection, half-closes, reads until EOF. Returns the bytes received.
  std::string exchange(std::string_view bytes) const {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) die("socket");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port()));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    // libFuzzer's timers interrupt system calls: EINTR is retried (it cut a run short once).
    int rc = 0;
    do {
      rc = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    } while (rc != 0 && (errno == EINTR || errno == EALREADY));
    if (rc != 0 && errno != EISCONN) die("connect");
    std::string got;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kHangSeconds);
    std::size_t sent = 0;
    bool wr_open = true;
    char buf[65536];
    for (;;) {
      if (wr_open && sent == bytes.size()) {
        ::shutdown(fd, SHUT_WR);
        wr_open = false;
      }
      pollfd p{fd, static_cast<short>(POLLIN | (wr_open ? POLLOUT : 0)), 0};
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) {
        std::fprintf(stderr, "viewer neither answered nor closed within %d s (%zu of %zu sent)\n",
                     kHangSeconds, sent, bytes.size());
        std::abort();
      }
      if (::poll(&p, 1, static_cast<int>(left)) < 0) continue;
      if ((p.revents & POLLOUT) != 0 && wr_open) {
        const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
        if (n > 0) {
          sent += static_cast<std::size_t>(n);
        } else {
          wr_open = false;  // the server closed or reset: it may refuse early (limits)
          sent = bytes.size();
        }
      }
      if ((p.revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;  // EOF or reset: the server is done with this connection
        got.append(buf, static_cast<std::size_t>(n));
      }
    }
    ::close(fd);
    return got;
  }

 private:
  static viewer::ServerOptions options() {
    viewer::ServerOptions o;
    o.port = 0;
    o.files = viewer::StaticFiles::page(MKP_VIEWER_WEB_DIR, MKP_VIEWER_NODE_MODULES);
    o.slow_client_timeout = std::chrono::milliseconds(2000);
    return o;
  }
  [[noreturn]] static void die(const char* what) {
    std::perror(what);
    std::abort();
  }
  viewer::CommandExecutor executor_;
  viewer::WebServer server_;
};

/// The one server of this process (never destroyed: libFuzzer exits without unwinding).
inline ViewerUnderTest& viewer() {
  static auto* v = new ViewerUnderTest();
  return *v;
}

}  // namespace mkp::fuzz
