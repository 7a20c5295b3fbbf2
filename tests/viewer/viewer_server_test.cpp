// mkp_viewer against a real session (the real blackboard_server with probe agents): what it
// serves and refuses, the rate of its state frames, commands through the control path, a stuck
// client dropped without touching the tick loop, waiting for and re-attaching to a server.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "mkp/viewer/scene_codec.hpp"
#include "session.hpp"
#include "viewer_support.hpp"

namespace mkp::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

const std::vector<ProbeSpec> kAgents = {{"a1", 1, {"--contrib", "0.001,0,0,0,0,0,0,0"}},
                                        {"a3", 3, {"--contrib", "0,0.001,0,0,0,0,0,0"}}};

class viewer_Server : public ::testing::Test {
 protected:
  void SetUp() override {
    becomeSubreaper();
    session_.emplace(dir_, kAgents,
                     std::vector<std::string>{"--mode", "realtime", "--hz", "100", "--max-ticks",
                                              "0", "--solve", "none"},
                     (sourceDir() / "scenes/aircraft_trap.json").string());
    ASSERT_TRUE(session_->waitAttached({"a1", "a3"})) << session_->serverErr();
  }
  void TearDown() override {
    viewer_.reset();
    const std::string name = session_ ? session_->name() : "";
    session_.reset();
    if (!name.empty()) {
      EXPECT_TRUE(shmLeftovers(name).empty());
    }
  }
  ViewerProcess& startViewer(const std::vector<std::string>& extra = {}) {
    viewer_.emplace(dir_, session_->name(), extra);
    EXPECT_NE(viewer_->port(), 0U) << viewer_->err();
    return *viewer_;
  }
  TempDir dir_;
  std::optional<Session> session_;
  std::optional<ViewerProcess> viewer_;
};

TEST_F(viewer_Server, ServesThePageAndNothingElse) {
  const unsigned port = startViewer().port();
  const auto index = httpGet(port, "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_NE(index.body.find("Master agent window"), std::string::npos);
  EXPECT_NE(index.headers.find("text/html"), std::string::npos);
  EXPECT_EQ(httpGet(port, "/main.js").status, 200);
  EXPECT_EQ(httpGet(port, "/style.css").status, 200);
  const auto three = httpGet(port, "/vendor/three/three.module.js");
  EXPECT_EQ(three.status, 200) << "three.js from node_modules (npm ci in viewer)";
  EXPECT_EQ(httpGet(port, "/vendor/three/OrbitControls.js").status, 200);
  for (const char* bad :
       {"/../../../../etc/passwd", "/..%2f..%2f..%2fetc%2fpasswd", "/%2e%2e/%2e%2e/etc/passwd",
        "/vendor/three/../../../../../etc/passwd", "//etc/passwd", "/web/main.js",
        "/CMakeLists.txt", "/package.json", "/node_modules/three/package.json", "/etc/passwd"}) {
    const auto r = httpGet(port, bad);
    EXPECT_EQ(r.status, 404) << bad;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << bad;
  }
  EXPECT_EQ(rawHttp(port, "POST / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
                .status,
            405);
  // DNS rebinding: a page served from evil.example resolving to 127.0.0.1 sends its own Host.
  EXPECT_EQ(rawHttp(port, "GET / HTTP/1.1\r\nHost: evil.example:" + std::to_string(port) +
                              "\r\nConnection: close\r\n\r\n")
                .status,
            403);
}

TEST_F(viewer_Server, RefusesWebSocketsFromAForeignOrigin) {
  const unsigned port = startViewer().port();
  const std::string own = "http://127.0.0.1:" + std::to_string(port);
  EXPECT_EQ(wsHandshakeStatus(port, "http://evil.example"), 403);
  EXPECT_EQ(wsHandshakeStatus(port, "http://localhost:1"), 403);
  EXPECT_EQ(wsHandshakeStatus(port, "null"), 403);
  EXPECT_EQ(wsHandshakeStatus(port, own), 101);
  EXPECT_EQ(wsHandshakeStatus(port, "http://localhost:" + std::to_string(port)), 101);
  EXPECT_THROW(WsClient(port, "http://evil.example"), std::runtime_error);
  EXPECT_GE(viewerStats(port).value("origin_refused", 0), 4);
}

TEST_F(viewer_Server, SendsHelloSceneOnceThenStateFramesAtThirtyHertz) {
  const unsigned port = startViewer().port();
  WsClient ws(port, "http://127.0.0.1:" + std::to_string(port));
  const auto hello = ws.readType("hello");
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["session"], session_->name());
  // The scene follows the hello at once, or as soon as the viewer has attached (it may have been
  // started a moment before: then "wait" frames and a second hello come first).
  std::optional<WsClient::Message> scene;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < until && !(scene && scene->binary)) scene = ws.read();
  ASSERT_TRUE(scene && scene->binary) << "no binary scene message";
  const auto decoded = viewer::decodeScene(scene->data);
  EXPECT_EQ(json::parse(decoded.json)["scene"], "aircraft_trap");
  EXPECT_GT(decoded.meshes.size(), 16U);

  // Frames over 3 s: at least 90 % of 30 Hz, no second scene, ticks advancing.
  const auto t0 = std::chrono::steady_clock::now();
  int frames = 0, binaries = 0;
  std::uint64_t first_tick = 0, last_tick = 0;
  json last;
  while (std::chrono::steady_clock::now() - t0 < 3s) {
    auto m = ws.read();
    ASSERT_TRUE(m) << "the stream stopped";
    if (m->binary) {
      ++binaries;
      continue;
    }
    const json j = json::parse(m->data);
    if (j["type"] != "state") continue;
    if (frames++ == 0) first_tick = j["tick"];
    last_tick = j["tick"];
    last = j;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(frames / secs, 27.0) << frames << " frames in " << secs << " s";
  EXPECT_EQ(binaries, 0);
  EXPECT_GT(last_tick, first_tick + 100);
  for (const char* k : {"trunk", "head", "eps", "target", "members", "agents", "comfort", "cone",
                        "colliding", "solve", "waypoints", "delta_pos", "delta_or", "server"}) {
    EXPECT_TRUE(last.contains(k)) << k;
  }
  EXPECT_EQ(last["agents"].size(), 2U);
  EXPECT_TRUE(last["server"]["alive"].get<bool>());
}

TEST_F(viewer_Server, PageCommandsGoThroughTheControlPath) {
  const unsigned port = startViewer().port();
  WsClient ws(port);
  ASSERT_TRUE(ws.readType("hello"));
  ws.send({{"op", "pause"}, {"agent", "a1"}, {"id", 1}});
  auto res = ws.readType("result");
  ASSERT_TRUE(res);
  EXPECT_TRUE((*res)["ok"].get<bool>()) << res->dump();
  EXPECT_EQ((*res)["id"], 1);
  const auto agents = json::parse(session_->ctl({"agents", "--json"}).out);
  EXPECT_EQ(agents[0]["name"], "a1");
  EXPECT_EQ(agents[0]["state"], "paused");

  ws.send({{"op", "rate"}, {"agent", "a3"}, {"rate", 9}, {"id", 2}});
  res = ws.readType("result");
  ASSERT_TRUE(res && (*res)["ok"].get<bool>());
  EXPECT_EQ(json::parse(session_->ctl({"agents", "--json"}).out)[1]["rate"], 9);

  ws.send({{"op", "delta_pos"}, {"value", 0.025}});
  ASSERT_TRUE(ws.readType("result"));
  ws.send({{"op", "waypoint_add"}, {"x", 0.25}, {"y", -0.5}});
  ASSERT_TRUE(ws.readType("result"));
  const auto status = json::parse(session_->ctl({"status", "--json"}).out);
  EXPECT_DOUBLE_EQ(status["delta_pos"].get<double>(), 0.025);
  ASSERT_EQ(status["waypoints"].size(), 1U);
  EXPECT_DOUBLE_EQ(status["waypoints"][0][0].get<double>(), 0.25);

  // The server's own refusals come back verbatim; local validation names the field.
  ws.send({{"op", "rate"}, {"agent", "nobody"}, {"rate", 2}});
  res = ws.readType("result");
  ASSERT_TRUE(res);
  EXPECT_FALSE((*res)["ok"].get<bool>());
  EXPECT_NE((*res)["message"].get<std::string>().find("nobody"), std::string::npos) << res->dump();
  ws.send({{"op", "resume"}, {"agent", "a1"}});
  ASSERT_TRUE(ws.readType("result"));
  EXPECT_EQ(json::parse(session_->ctl({"agents", "--json"}).out)[0]["state"], "working");

  // bbctl's changes show in the viewer's frames: both always agree.
  ASSERT_EQ(session_->ctl({"rate", "a1", "4"}).code, 0);
  EXPECT_TRUE(eventually(
      [&] {
        auto f = ws.readType("state", 500ms);
        return f && (*f)["agents"][0]["rate"] == 4;
      },
      3s));
}

/// Opens a WebSocket by hand with a tiny receive buffer and never reads from it.
int stuckClient(unsigned port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  int small = 2048;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  const std::string req = "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                          "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
                          "dGhlIHNhbXBsZSBub25jZQ==\r\n"
                          "Sec-WebSocket-Version: 13\r\n\r\n";
  (void)!::write(fd, req.data(), req.size());
  return fd;
}

TEST_F(viewer_Server, StuckClientIsDroppedWithoutSlowingTheTickLoopOrOtherClients) {
  const unsigned port = startViewer({"--slow-client-ms", "1000", "--send-buffer-kb", "8"}).port();
  WsClient good(port);
  ASSERT_TRUE(good.readType("hello"));
  std::vector<int> stuck;
  for (int i = 0; i < 3; ++i) stuck.push_back(stuckClient(port));
  ASSERT_TRUE(eventually([&] { return viewerStats(port).value("clients", 0) == 4; }, 3s));

  const std::uint64_t tick0 = session_->tick();
  const auto t0 = std::chrono::steady_clock::now();
  int frames = 0;
  while (std::chrono::steady_clock::now() - t0 < 4s) {
    auto f = good.readType("state", 1s);
    ASSERT_TRUE(f) << "the good client stalled";
    ++frames;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double tick_rate = static_cast<double>(session_->tick() - tick0) / secs;
  EXPECT_GE(frames / secs, 27.0) << "the good client got " << frames << " frames in " << secs
                                 << " s";
  EXPECT_GE(tick_rate, 85.0) << "the server ticked at " << tick_rate << " Hz (100 requested)";
  const auto stats = viewerStats(port);
  EXPECT_EQ(stats.value("clients_dropped", 0), 3) << stats.dump();
  EXPECT_GT(stats.value("frames_dropped", 0), 0) << stats.dump();
  EXPECT_EQ(stats.value("clients", 0), 1) << stats.dump();
  EXPECT_NE(viewer_->err().find("dropped client"), std::string::npos);
  for (int fd : stuck) ::close(fd);
}

TEST(viewer_Reattach, WaitsForTheSessionAndFollowsAServerRestart) {
  becomeSubreaper();
  TempDir dir;
  const std::string session = uniqueSession("vwre");
  const json set = {{"agents",
                     {{{"name", "p"},
                       {"binary", (binDir() / "probe_agent").string()},
                       {"rate", 1},
                       {"args", {"--contrib", "0.001,0,0,0,0,0,0,0"}}}}}};
  const fs::path set_file = dir.path() / "set.json";
  std::ofstream(set_file) << set.dump();
  auto startServer = [&](const std::string& tag) {
    return spawn(
        {(binDir() / "blackboard_server").string(), "--scene",
         (sourceDir() / "tests/data/runtime_scene.json").string(), "--session", session, "--agents",
         set_file.string(), "--mode", "realtime", "--hz", "100", "--max-ticks", "0", "--solve",
         "none", "--report", (dir.path() / (tag + ".report.json")).string()},
        dir.path(), tag);
  };
  ViewerProcess viewer(dir, session);
  ASSERT_NE(viewer.port(), 0U) << viewer.err();
  WsClient ws(viewer.port());
  const auto wait = ws.readType("wait");
  ASSERT_TRUE(wait) << "no wait frame before the session exists";
  EXPECT_NE((*wait)["reason"].get<std::string>().find(session), std::string::npos);

  auto sceneGeneration = [&](std::chrono::milliseconds timeout) -> int {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      auto m = ws.read(1s);
      if (m && m->binary)
        return json::parse(viewer::decodeScene(m->data).json)["generation"].get<int>();
    }
    return -1;
  };
  Child s1 = startServer("s1");
  EXPECT_EQ(sceneGeneration(10s), 1);
  kill(s1.pid, SIGTERM);
  ASSERT_TRUE(waitExit(s1.pid, 10s));
  // The old server is gone: frames say so, then a new server on the same session is followed.
  EXPECT_TRUE(eventually(
      [&] {
        auto f = ws.readType("state", 500ms);
        return f && !(*f)["server"]["alive"].get<bool>();
      },
      5s));
  Child s2 = startServer("s2");
  EXPECT_EQ(sceneGeneration(10s), 2);
  auto f = ws.readType("state");
  ASSERT_TRUE(f);
  EXPECT_TRUE((*f)["server"]["alive"].get<bool>());
  kill(s2.pid, SIGTERM);
  EXPECT_TRUE(waitExit(s2.pid, 10s));
  EXPECT_EQ(viewer.stop(), 0);
  for (const auto& n : shmLeftovers(session)) fs::remove("/dev/shm/" + n);
}

}  // namespace
}  // namespace mkp::testing
