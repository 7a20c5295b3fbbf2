// operator_input in real sessions: blackboard_server + the operator process (+ probes or the
// automatic agents), replayed input with --replay-ticks, a fake spacenavd, the keyboard via stdin.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "operator_test_util.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
using mkp::optest::Child;
using mkp::optest::FakeSpacenavd;
using mkp::optest::waitFor;

namespace {

constexpr double kDeg = M_PI / 180;

/// One far-away box: nothing near the manikin's path.
std::string smallScene(double or_deg = 0.5) {
  return json{{"name", "op_open"},
              {"obstacles", json::array({{{"name", "far_box"},
                                          {"box", {0.5, 0.5, 0.5}},
                                          {"pose", {{"xyz", {40.0, 40.0, 0.25}}}}}})},
              {"target", {{"xyz", {50.0, 50.0, 1.5}}}},
              {"manikin", {{"start", {{"x", 0.0}, {"y", 0.0}, {"theta_deg", 0.0}}}}},
              {"deltas", {{"pos", 0.01}, {"or_deg", or_deg}}}}
      .dump();
}

std::string motionLine(double t, std::array<double, 6> a) {
  return json{{"t", t}, {"type", "motion"}, {"axes", a}}.dump() + "\n";
}
std::string buttonLine(double t, int b, bool pressed) {
  return json{{"t", t}, {"type", "button"}, {"button", b}, {"pressed", pressed}}.dump() + "\n";
}

class OperatorSession : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = mkp::optest::binDir();
    if (bin_.empty() || !fs::exists(fs::path(bin_) / "operator_input") ||
        !fs::exists(fs::path(bin_) / "blackboard_server")) {
      GTEST_SKIP()
          << "MKP_BIN_DIR does not hold operator_input and blackboard_server (run through ctest)";
    }
    session_ = mkp::optest::uniqueName("op_");
  }
  void TearDown() override {
    for (auto& c : children_) c.kill();
    children_.clear();
    if (!session_.empty()) {
      // The server removes its segments when it ends; nothing may be left behind.
      waitFor([&] { return mkp::optest::shmLeftovers(session_).empty(); }, 3.0);
      EXPECT_TRUE(mkp::optest::shmLeftovers(session_).empty())
          << "segments of " << session_ << " left in /dev/shm";
    }
  }

  std::string bin(const std::string& name) const { return (fs::path(bin_) / name).string(); }

  /// Starts the server; returns its index in children_.
  std::size_t startServer(const fs::path& scene, const json& set, std::uint64_t max_ticks,
                          const std::vector<std::string>& extra = {},
                          const std::vector<std::string>& env = {}) {
    const auto set_file = dir_.write("set.json", set.dump(2));
    std::vector<std::string> argv = {bin("blackboard_server"),
                                     "--scene",
                                     scene.string(),
                                     "--session",
                                     session_,
                                     "--agents",
                                     set_file.string(),
                                     "--max-ticks",
                                     std::to_string(max_ticks),
                                     "--report",
                                     report().string(),
                                     "--trajectory",
                                     trajectory().string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    children_.emplace_back(argv, log(), env);
    return children_.size() - 1;
  }
  int waitServer(std::size_t i, double timeout_s) { return children_[i].wait(timeout_s); }

  fs::path report() const { return dir_.path() / "report.json"; }
  fs::path trajectory() const { return dir_.path() / "trajectory.jsonl"; }
  fs::path log() const { return dir_.path() / "run.log"; }
  json readReport() const { return json::parse(mkp::optest::readFile(report())); }
  std::vector<json> readTrajectory() const {
    std::vector<json> rows;
    std::istringstream in(mkp::optest::readFile(trajectory()));
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty()) rows.push_back(json::parse(line));
    }
    return rows;
  }
  std::string logText() const { return mkp::optest::readFile(log()); }

  json operatorEntry(int rate, std::vector<std::string> args) const {
    return json{{"name", "operator"}, {"binary", "operator_input"}, {"rate", rate}, {"args", args}};
  }

  mkp::optest::TempDir dir_;
  std::string bin_;
  std::string session_;
  std::vector<Child> children_;
};

}  // namespace

using operator_session = OperatorSession;

TEST_F(operator_session, ReplayDrivesKnownPathInWorldFrame) {
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  // 100 ticks per second: 50 ticks forward, 50 right, 20 twisting left, then idle.
  const auto replay = dir_.write(
      "path.jsonl", motionLine(0, {0, 1, 0, 0, 0, 0}) + motionLine(0.5, {1, 0, 0, 0, 0, 0}) +
                        motionLine(1.0, {0, 0, 0, 0, 0, 1}) + motionLine(1.2, {0, 0, 0, 0, 0, 0}));
  const json set = {
      {"agents", json::array({operatorEntry(1, {"--replay", replay.string(), "--replay-ticks",
                                                "--tick-hz", "100", "--frame", "world"})})}};
  const auto s = startServer(scene, set, 200, {"--mode", "lockstep", "--solve", "none", "--quiet"});
  ASSERT_EQ(waitServer(s, 60), 1) << logText();  // 1: unsolved (max ticks), as asked
  const auto st = readReport()["state"]["trunk"];
  EXPECT_NEAR(st["x"].get<double>(), 0.5, 1e-9) << logText();
  EXPECT_NEAR(st["y"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(st["theta"].get<double>(), 20 * 0.5 * kDeg, 1e-9);
  // The path: straight up first, then right.
  const auto rows = readTrajectory();
  ASSERT_GE(rows.size(), 100u);
  for (const auto& r : rows) {
    if (r["tick"].get<int>() < 50) {
      EXPECT_NEAR(r["x"].get<double>(), 0.0, 1e-12);
    }
  }
}

TEST_F(operator_session, ReplayInManikinFrameAtRate3) {
  const auto scene = dir_.write("scene.json", smallScene(1.0));
  // Rate 3: acts at ticks 0, 3, 6, ... Twist left for 270 ticks (90 activations x 1 deg), then
  // push forward for 90 ticks (30 activations x 1 cm) along the manikin's forward axis, now -x.
  const auto replay = dir_.write("turn.jsonl", motionLine(0, {0, 0, 0, 0, 0, 1}) +
                                                   motionLine(2.7, {0, 1, 0, 0, 0, 0}) +
                                                   motionLine(3.6, {0, 0, 0, 0, 0, 0}));
  const json set = {
      {"agents", json::array({operatorEntry(
                     3, {"--replay", replay.string(), "--replay-ticks", "--frame", "manikin"})})}};
  const auto s = startServer(scene, set, 450, {"--solve", "none", "--quiet"});
  ASSERT_EQ(waitServer(s, 60), 1) << logText();
  const auto st = readReport()["state"]["trunk"];
  EXPECT_NEAR(st["theta"].get<double>(), M_PI / 2, 1e-9) << logText();
  EXPECT_NEAR(st["x"].get<double>(), -0.3, 1e-9);
  EXPECT_NEAR(st["y"].get<double>(), 0.0, 1e-9);
}

TEST_F(operator_session, ButtonsDropWaypointAndPauseTheOthers) {
  if (!fs::exists(bin("probe_agent"))) GTEST_SKIP() << "probe_agent is not built in " << bin_;
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  // Realtime at 200 Hz (the control commands take effect within a tick): button 0 at the start
  // (head level: the gaze misses the floor, so the target is 1 m ahead: (0, 1)); push forward
  // 1.5 m; button 1 at tick 200 pauses the probe, again at tick 400 resumes it.
  const auto replay = dir_.write(
      "buttons.jsonl", buttonLine(0, 0, true) + motionLine(0.0, {0, 1, 0, 0, 0, 0}) +
                           buttonLine(0.01, 0, false) + motionLine(0.75, {0, 0, 0, 0, 0, 0}) +
                           buttonLine(1.0, 1, true) + buttonLine(1.05, 1, false) +
                           buttonLine(2.0, 1, true) + buttonLine(2.05, 1, false));
  const json set = {
      {"agents", json::array({operatorEntry(1, {"--replay", replay.string(), "--replay-ticks",
                                                "--tick-hz", "200", "--frame", "world"}),
                              {{"name", "probe"},
                               {"binary", "probe_agent"},
                               {"rate", 1},
                               {"args", {"--contrib", "0,0,0.001,0,0,0,0,0"}}}})}};
  const auto s =
      startServer(scene, set, 600, {"--mode", "realtime", "--hz", "200", "--solve", "none"});
  ASSERT_EQ(waitServer(s, 60), 1) << logText();
  const auto rows = readTrajectory();
  ASSERT_FALSE(rows.empty());
  // The waypoint at (0, 1) was passed once the trunk stood on it.
  EXPECT_EQ(rows.back()["waypoint"].get<int>(), 1) << logText();
  EXPECT_NE(logText().find("gaze misses the floor"), std::string::npos);
  // The probe (turning only, so the trunk path stays on the waypoint) was paused for about 200 of
  // the 600 ticks; the operator never.
  int probe_acts = -1, op_acts = -1;
  const json report = readReport();
  for (const auto& a : report["agents"]) {
    if (a["name"] == "probe") probe_acts = a["activations"].get<int>();
    if (a["name"] == "operator") op_acts = a["activations"].get<int>();
  }
  // Never paused: near 600 (546 seen under ASan with a loaded machine missing realtime ticks),
  // where a pause like the probe's would leave about 400.
  EXPECT_GT(op_acts, 500);
  EXPECT_GT(probe_acts, 300) << logText();
  EXPECT_LT(probe_acts, 480) << logText();
  EXPECT_NE(logText().find("pause all: 1 agents paused"), std::string::npos) << logText();
  EXPECT_NE(logText().find("resume all: 1 agents resumed"), std::string::npos);
}

// Two presses five ticks apart, the trunk turned between them: the server takes one proposal per
// agent every 10 ticks and refuses the second, which is proposed again until the blackboard shows
// it; no press is lost (nor one whose post came late in a realtime session, which the server drops
// the same way).
TEST_F(operator_session, ARefusedProposalIsProposedAgain) {
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  const auto replay =
      dir_.write("presses.jsonl", buttonLine(0.0, 0, true) + buttonLine(0.01, 0, false) +
                                      motionLine(0.01, {0, 0, 0, 0, 0, 1}) +
                                      motionLine(0.04, {0, 0, 0, 0, 0, 0}) +
                                      buttonLine(0.05, 0, true) + buttonLine(0.06, 0, false));
  const json set = {
      {"agents", json::array({operatorEntry(1, {"--replay", replay.string(), "--replay-ticks",
                                                "--tick-hz", "100", "--frame", "world"})})}};
  const auto s = startServer(scene, set, 60, {"--mode", "lockstep", "--solve", "none"});
  ASSERT_EQ(waitServer(s, 60), 1) << logText();
  const auto waypoints = readReport()["state"]["waypoints"];
  ASSERT_EQ(waypoints.size(), 2U) << logText();
  EXPECT_NE(waypoints[0], waypoints[1]) << logText();  // the trunk turned between the presses
  EXPECT_NE(logText().find("proposed again"), std::string::npos) << logText();
}

TEST_F(operator_session, BadReplayFileIsReportedAndTheRunGoesOn) {
  if (!fs::exists(bin("probe_agent"))) GTEST_SKIP() << "probe_agent is not built in " << bin_;
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  const auto replay =
      dir_.write("bad.jsonl", "this is not json\n" + motionLine(0, {0, 450, 0, 0, 0, 0}) +
                                  "{\"t\": 0.2, \"type\": \"motion\", \"axes\": [1, 2]}\n" +
                                  motionLine(0.3, {0, 0, 0, 0, 0, 0}) +
                                  "{\"t\": 0.4, \"type\": \"motion\", \"axes\": [1, 0,");
  const json set = {
      {"agents", json::array({operatorEntry(1, {"--replay", replay.string(), "--replay-ticks",
                                                "--frame", "world"}),
                              {{"name", "probe"},
                               {"binary", "probe_agent"},
                               {"rate", 1},
                               {"args", {"--contrib", "0.001,0,0,0,0,0,0,0"}}}})}};
  const auto s = startServer(scene, set, 100, {"--solve", "none"});
  ASSERT_EQ(waitServer(s, 60), 1) << logText();
  const std::string text = logText();
  const std::string f = replay.string();
  EXPECT_NE(text.find(f + ":1: not a JSON object"), std::string::npos) << text;
  EXPECT_NE(text.find(f + ":2: axis values beyond [-1, 1] clamped"), std::string::npos) << text;
  EXPECT_NE(text.find(f + ":3: \"axes\" must be an array of 6"), std::string::npos) << text;
  EXPECT_NE(text.find(f + ":5: truncated last line"), std::string::npos) << text;
  const auto st = readReport()["state"]["trunk"];
  EXPECT_NEAR(st["y"].get<double>(), 0.30, 1e-9);   // 30 ticks of the clamped push
  EXPECT_NEAR(st["x"].get<double>(), 0.100, 1e-9);  // the probe kept working every tick
  const json report = readReport();
  for (const auto& a : report["agents"]) EXPECT_EQ(a["activations"].get<int>(), 100) << a.dump();
}

TEST_F(operator_session, BadOptionsExitWithOneLine) {
  const auto r = dir_.path() / "opt.log";
  Child c({bin("operator_input"), "--session", session_, "--", "--frame", "sideways"}, r);
  EXPECT_EQ(c.wait(10), 2);
  EXPECT_NE(mkp::optest::readFile(r).find("--frame"), std::string::npos)
      << mkp::optest::readFile(r);
  Child d({bin("operator_input"), "--session", session_, "--config", "/nonexistent/op.json"}, r);
  EXPECT_EQ(d.wait(10), 2);
  EXPECT_NE(mkp::optest::readFile(r).find("/nonexistent/op.json: file: cannot be read"),
            std::string::npos)
      << mkp::optest::readFile(r);
  session_.clear();  // no server was started
}

TEST_F(operator_session, SpacenavdVanishesMidRunAndComesBack) {
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  const std::string sock = (dir_.path() / "spnav.sock").string();
  auto fake = std::make_unique<FakeSpacenavd>(sock);
  const auto cfg = dir_.write("op.json", R"({"devices": {"reconnect_s": 0.1}})");
  const json set = {
      {"agents", json::array({operatorEntry(
                     1, {"--device", "spnav", "--config", cfg.string(), "--frame", "world"})})}};
  const auto s =
      startServer(scene, set, 100000, {"--mode", "realtime", "--hz", "100", "--solve", "none"},
                  {"SPNAV_SOCKET=" + sock});
  ASSERT_TRUE(fake->waitReady(10)) << logText();
  // Push forward (spacenavd z) for a while.
  ASSERT_TRUE(fake->sendMotion(0, 0, 350, 0, 0, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  fake->stop();  // the daemon dies with the cap still deflected
  ASSERT_TRUE(waitFor([&] { return logText().find("connection lost") != std::string::npos; }, 5))
      << logText();
  std::this_thread::sleep_for(
      std::chrono::milliseconds(400));  // the operator keeps posting (zeros)
  fake->start();
  ASSERT_TRUE(fake->waitReady(10)) << logText();
  ASSERT_TRUE(fake->sendMotion(350, 0, 0, 0, 0, 0));  // now push right
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_TRUE(fake->sendMotion(0, 0, 0, 0, 0, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  children_[s].terminate();
  ASSERT_GE(waitServer(s, 20), 0) << logText();
  const auto rows = readTrajectory();
  ASSERT_FALSE(rows.empty());
  const auto& last = rows.back();
  EXPECT_GT(last["y"].get<double>(), 0.1) << logText();
  EXPECT_GT(last["x"].get<double>(), 0.1) << logText();
  // While the daemon was away and after it came back the forward push did not continue: every
  // row with x > 0 has the y of the moment the daemon vanished.
  double y_at_loss = -1;
  for (const auto& r : rows) {
    if (r["x"].get<double>() > 0) {
      if (y_at_loss < 0) y_at_loss = r["y"].get<double>();
      EXPECT_NEAR(r["y"].get<double>(), y_at_loss, 1e-12);
    }
  }
  // The operator process never left (one generation) and kept posting while the daemon was away
  // (about 40 of some 130 ticks). Realtime ticks do not wait for a late post, so on a loaded
  // machine it may miss a few of them: 90 % of the ticks, not all.
  const json report = readReport();
  for (const auto& a : report["agents"]) {
    EXPECT_EQ(a["generation"].get<int>(), 1);
    EXPECT_GE(a["activations"].get<std::uint64_t>() * 10, report["ticks"].get<std::uint64_t>() * 9)
        << a.dump() << "\n"
        << logText();
  }
}

// Issue 25: button 2 on the (stand-in) spacenavd hands the puck to the right hand; a push forward
// then raises the right arm forward through its joints on the blackboard, the trunk and the left
// arm stay where they are.
TEST_F(operator_session, HandButtonThenPushMovesTheRightArm) {
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  const std::string sock = (dir_.path() / "spnav.sock").string();
  FakeSpacenavd fake(sock);
  const json set = {
      {"agents", json::array({operatorEntry(1, {"--device", "spnav", "--frame", "world"})})}};
  // The task check never solves (100000 still ticks) but writes the body into the report.
  const auto s =
      startServer(scene, set, 100000,
                  {"--mode", "realtime", "--hz", "100", "--solve", "task:100000", "--quiet"},
                  {"SPNAV_SOCKET=" + sock});
  ASSERT_TRUE(fake.waitReady(10)) << logText();
  ASSERT_TRUE(fake.sendButton(2, true));
  ASSERT_TRUE(fake.sendButton(2, false));
  ASSERT_TRUE(waitFor(
      [&] { return logText().find("the puck leads the right hand") != std::string::npos; }, 10))
      << logText();
  ASSERT_TRUE(fake.sendMotion(0, 0, 350, 0, 0, 0));  // spacenavd z: push forward
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_TRUE(fake.sendMotion(0, 0, 0, 0, 0, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  children_[s].terminate();
  ASSERT_GE(waitServer(s, 20), 0) << logText();
  const json report = readReport();
  ASSERT_TRUE(report.contains("final")) << report.dump(2);
  const json& f = report["final"];
  // The hanging arm rose forward: some 40 ticks at up to Δ_or of joint motion a tick.
  EXPECT_GT(f["arm_right"]["shoulder_flexion_deg"].get<double>(), 5.0) << f.dump(2) << logText();
  EXPECT_NEAR(f["arm_left"]["shoulder_flexion_deg"].get<double>(), 0.0, 1e-9) << f.dump(2);
  ASSERT_EQ(f["arm_xyz"]["side"], "right");
  EXPECT_GT(f["arm_xyz"]["hand"][1].get<double>(), 0.05) << f.dump(2);  // the palm went +y
  EXPECT_NEAR(f["x"].get<double>(), 0.0, 1e-12);                        // the trunk was not led
  EXPECT_NEAR(f["y"].get<double>(), 0.0, 1e-12);
}

TEST_F(operator_session, KeyboardFromStdin) {
  const auto scene = dir_.write("scene.json", smallScene(0.5));
  const json set = {{"agents", json::array({operatorEntry(1, {})})}};
  const auto s = startServer(
      scene, set, 400, {"--mode", "realtime", "--hz", "100", "--solve", "none", "--no-spawn"});
  ASSERT_TRUE(waitFor([&] { return !mkp::optest::shmLeftovers(session_).empty(); }, 10));
  children_.emplace_back(
      std::vector<std::string>{bin("operator_input"), "--session", session_, "--slot", "operator",
                               "--keyboard", "--frame", "world"},
      log(), std::vector<std::string>{}, true);
  auto& op = children_.back();
  ASSERT_TRUE(
      waitFor([&] { return logText().find("attached to session") != std::string::npos; }, 10))
      << logText();
  for (int i = 0; i < 10; ++i) {  // hold W (auto-repeat) for ~0.5 s, then Q and an arrow
    op.writeStdin("w");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  op.writeStdin("q\x1b[A");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  op.writeStdin("x");
  ASSERT_EQ(waitServer(s, 30), 1) << logText();
  EXPECT_EQ(op.wait(10), 0) << logText();
  const auto st = readReport()["state"]["trunk"];
  EXPECT_GT(st["y"].get<double>(), 0.2) << logText();
  EXPECT_NEAR(st["x"].get<double>(), 0.0, 1e-12);
  EXPECT_GT(st["theta"].get<double>(), 0.0);
}

TEST_F(operator_session, UTrapSolvedWithTheOperatorsHelp) {
  // The build's default set and its binaries (the test target depends on them).
  const fs::path set_file = bin("default_set.json");
  ASSERT_TRUE(fs::exists(set_file)) << set_file;
  json set = json::parse(mkp::optest::readFile(set_file));
  bool navigator = false;
  for (auto& a : set["agents"]) {
    if (a["name"] == "navigator") {
      a["paused"] = true;
      navigator = true;
    }
    const std::string b = a["binary"].get<std::string>();
    if (b.find('/') == std::string::npos) {
      ASSERT_TRUE(fs::exists(bin(b))) << "automatic agent binary " << b << " missing in " << bin_;
    } else if (fs::path(b).is_relative()) {
      a["binary"] = (set_file.parent_path() / b)
                        .lexically_normal()
                        .string();  // the set moves to the temp dir
    }
  }
  ASSERT_TRUE(navigator) << "no navigator in the default set";
  // The paper's situation: the navigator (global perception as an agent) is paused, so the
  // automatic agents alone walk into the U's pocket and stall (scenes/README.md). The
  // operator (rate 1, world frame, 100 ticks per replay second) then: pauses them (button 1),
  // backs out of the U, moves right past its side wall and forward beside it to about (2.4, 1.9),
  // drops an intermediate target there (button 0: the gaze toward the target at 1.5 m never meets
  // the floor within 10 m, so it lands 1 m ahead of the trunk, about (2.4, 2.9)), and resumes them.
  const double t0 = 8.0;  // ticks 0..800: the automatic agents stall in the pocket
  std::string r = buttonLine(t0, 1, true) + buttonLine(t0 + 0.01, 1, false);
  r += motionLine(t0 + 0.1, {0, -1, 0, 0, 0, 0});  // back 1.5 m
  r += motionLine(t0 + 1.6, {1, 0, 0, 0, 0, 0});   // right 2.4 m
  r += motionLine(t0 + 4.0, {0, 0, 0, 0, 0, 0});
  r += motionLine(t0 + 4.1, {0, 1, 0, 0, 0, 0});  // forward 1.4 m: the trunk ends near y = 1.9
  r += motionLine(t0 + 5.5, {0, 0, 0, 0, 0, 0});
  r += buttonLine(t0 + 5.6, 0, true) + buttonLine(t0 + 5.61, 0, false);
  r += buttonLine(t0 + 5.8, 1, true) + buttonLine(t0 + 5.81, 1, false);
  const auto replay = dir_.write("u_trap_operator.jsonl", r);
  set["agents"].push_back(
      operatorEntry(1, {"--replay", replay.string(), "--replay-ticks", "--frame", "world"}));
  const auto s = startServer(fs::path(mkp::optest::sourceDir()) / "scenes" / "u_trap.json", set,
                             20000, {"--mode", "lockstep", "--solve", "auto"});
  const int rc = waitServer(s, 110);
  ASSERT_EQ(rc, 0) << "u_trap not solved with the operator's help:\n" << logText();
  // Solved only after the operator acted: at tick 800 the automatic agents stood still in the
  // pocket, inside the U (|x| < 0.8, y < 2.45), and the solution came after the replay's moves.
  const json report = readReport();
  EXPECT_GT(report["ticks"].get<std::uint64_t>(), 800u + 560u);
  bool checked = false;
  for (const auto& line : readTrajectory()) {
    if (line["tick"].get<std::uint64_t>() != 800) continue;
    EXPECT_LT(std::abs(line["x"].get<double>()), 0.8) << line.dump();
    EXPECT_GT(line["y"].get<double>(), 1.2) << line.dump();
    EXPECT_LT(line["y"].get<double>(), 2.45) << line.dump();
    checked = true;
  }
  EXPECT_TRUE(checked);
}
