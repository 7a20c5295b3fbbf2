#pragma once
// The viewer's network side: one Boost.Beast HTTP server (the page's files, /stats.json) and
// WebSocket endpoint (/ws) on one I/O thread, plus one worker thread for the page's commands
// (they block up to a tick in control::send, so never on the I/O thread). Beast stays behind the
// pimpl.
//
// Back-pressure: publishState() only swaps a pointer under a mutex and posts one wake-up to the
// I/O thread when none is pending, so the caller (the sampler) never waits for a client. Each
// client has a bounded queue of state frames: when it holds max_queue unsent frames the oldest is
// dropped (skipped); when one write has not completed for slow_client_timeout the client is
// disconnected (dropped). Scene, hello and command results are never dropped.
//
// Move-only? Neither: one WebServer per process, not copyable nor movable. Thread-safe: every
// public member may be called from any thread.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mkp/viewer/web_policy.hpp"

namespace mkp::viewer {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  unsigned port = 8080;                    // 0: an ephemeral port (see WebServer::port())
  std::vector<std::string> allow_origins;  // further accepted WebSocket origins
  StaticFiles files;
  std::size_t max_queue = 8;  // unsent state frames kept per client
  std::chrono::milliseconds slow_client_timeout{5000};
  int send_buffer_bytes = 256 * 1024;  // SO_SNDBUF of each client socket: bounds in-flight data
};

struct ServerStats {
  std::uint64_t clients = 0;           // WebSocket clients now connected
  std::uint64_t connections = 0;       // WebSocket clients accepted so far
  std::uint64_t frames_published = 0;  // frames handed to publishState()
  std::uint64_t frames_sent = 0;       // state frames written to clients (all clients)
  std::uint64_t frames_dropped = 0;    // state frames skipped because a client was behind
  std::uint64_t clients_dropped = 0;   // clients disconnected for being stuck
  std::uint64_t origin_refused = 0;    // upgrades refused for a foreign Origin
  std::uint64_t host_refused = 0;      // requests refused for a foreign Host
  std::uint64_t not_found = 0;         // requests for anything but the page's files
  std::uint64_t commands = 0;          // commands executed for the page
};

/// Runs a page command on the worker thread (may block); returns the reply's fields.
using CommandHandler = std::function<nlohmann::json(const nlohmann::json& request)>;
/// Builds the hello message for a new connection (called on the I/O thread; keep it short).
using HelloProvider = std::function<std::string()>;

class WebServer {
 public:
  /// Binds and listens; throws std::runtime_error "cannot listen on ADDR:PORT: REASON".
  WebServer(ServerOptions options, CommandHandler handler, HelloProvider hello);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /// The port actually bound (useful with port 0).
  [[nodiscard]] unsigned port() const;
  /// Starts the I/O and command threads.
  void start();
  /// Stops both threads and closes every connection; idempotent.
  void stop();

  /// The newest state frame (JSON text); replaces one not yet handed to the clients.
  void publishState(std::string frame_json);
  /// The scene (binary, scene_codec.hpp): sent to every client now, after a fresh hello, and to
  /// every later client on connection.
  void publishScene(std::string scene_bin);
  /// Sends a text message to every connected client (not droppable; rare messages only).
  void broadcast(std::string text);

  [[nodiscard]] ServerStats stats() const;
  [[nodiscard]] nlohmann::json statsJson() const;

  struct Impl;  // defined in web_server.cpp only (named there by the session classes)

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace mkp::viewer
