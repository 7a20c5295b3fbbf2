// mkp_viewer: serves the browser view of a running session (three.js scene and the master agent
// window of Bidault et al., fig. 11) on 127.0.0.1. See viewer/README section in
// the project README, and the headers under include/mkp/viewer/.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "mkp/blackboard/segment.hpp"
#include "mkp/process_main/process_main.hpp"
#include "mkp/viewer/commands.hpp"
#include "mkp/viewer/sampler.hpp"
#include "mkp/viewer/web_server.hpp"

namespace fs = std::filesystem;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }

int run(int argc, char** argv) {
  CLI::App app{
      "mkp_viewer: the browser view of a session (scene, manikin, cone, path) and its master agent "
      "window (pause/work, rates, delta_pos/delta_or, intermediate targets), over HTTP + "
      "WebSocket."};
  std::string session, bind = "127.0.0.1", web_root;
  unsigned port = 8080;
  double hz = 30.0;
  std::size_t max_queue = 8;
  int slow_ms = 5000;
  int send_buffer_kb = 256;
  bool quiet = false;
  std::vector<std::string> allow_origins;
  app.option_defaults()->always_capture_default();
  app.add_option("--session", session, "Session name (the viewer waits for it to start)")
      ->required();
  app.add_option("--port", port, "TCP port (0: any free port, printed at start)")
      ->check(CLI::Range(0u, 65535u));
  app.add_option("--bind", bind,
                 "Address to listen on (anything but loopback exposes the controls)");
  app.add_option("--hz", hz, "State frames per second")->check(CLI::Range(1.0, 240.0));
  app.add_option("--allow-origin", allow_origins,
                 "Further accepted WebSocket Origin, e.g. http://myhost:8080");
  app.add_option("--web-root", web_root,
                 "Folder with index.html, main.js, style.css and node_modules/three");
  app.add_option("--max-queue", max_queue, "Unsent state frames kept per client before skipping")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1024}));
  app.add_option("--slow-client-ms", slow_ms, "Disconnect a client whose write stalls this long")
      ->check(CLI::Range(100, 600000));
  app.add_option("--send-buffer-kb", send_buffer_kb,
                 "Kernel send buffer per client (bounds data in flight)")
      ->check(CLI::Range(4, 65536));
  app.add_flag("--quiet", quiet, "Only errors on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    mkp::bb::validateSessionName(session);
    const fs::path web = web_root.empty() ? fs::path(MKP_VIEWER_WEB_DIR) : fs::path(web_root);
    const fs::path modules =
        web_root.empty() ? fs::path(MKP_VIEWER_NODE_MODULES) : fs::path(web_root) / "node_modules";
    mkp::viewer::ServerOptions so;
    so.bind = bind;
    so.port = port;
    so.allow_origins = allow_origins;
    so.files = mkp::viewer::StaticFiles::page(web, modules);
    so.max_queue = max_queue;
    so.slow_client_timeout = std::chrono::milliseconds(slow_ms);
    so.send_buffer_bytes = send_buffer_kb * 1024;
    for (const auto& m : so.files.missing()) {
      fmt::print(
          stderr, "mkp_viewer: warning: {} is missing{}\n", m.string(),
          m.string().find("node_modules") != std::string::npos ? " (run npm ci in viewer)" : "");
    }

    mkp::viewer::CommandExecutor executor(session);
    mkp::viewer::Sampler* sampler_ptr = nullptr;
    mkp::viewer::WebServer server(
        so, [&executor](const nlohmann::json& req) { return executor.execute(req); },
        [&sampler_ptr]() {
          return sampler_ptr != nullptr ? sampler_ptr->hello()
                                        : std::string("{\"type\":\"hello\"}");
        });
    mkp::viewer::Sampler sampler({session, hz, quiet}, server);
    sampler_ptr = &sampler;

    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    server.start();
    const std::string host = bind.find(':') != std::string::npos ? "[" + bind + "]" : bind;
    fmt::print("mkp_viewer: session '{}' on http://{}:{}/\n", session,
               host == "0.0.0.0" ? "127.0.0.1" : host, server.port());
    std::fflush(stdout);
    sampler.run(g_stop);
    server.stop();
    sampler_ptr = nullptr;
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "mkp_viewer: {}\n", e.what());
    return 2;
  }
}
}  // namespace

int main(int argc, char** argv) {
  return mkp::process_main::guardedMain("mkp_viewer", argc, argv, run);
}
