// The user-facing scripts: launch a session with an agent set, pause/resume/swap one agent, stop
// everything leaving nothing in /dev/shm.
#include <gtest/gtest.h>

#include <fstream>

#include "mkp/blackboard/blackboard.hpp"
#include "process.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(runtime_Scripts, LaunchPauseResumeSwapStop) {
  becomeSubreaper();
  setenv("MKP_BIN_DIR", binDir().c_str(), 1);  // the scripts use this build, not build/release
  TempDir dir;
  const std::string session = uniqueSession("scr");
  const fs::path set = dir.path() / "set.json";
  std::ofstream(set) << R"({"agents": [
    {"name": "mover", "binary": ")"
                     << (binDir() / "probe_agent").string() << R"(", "rate": 2,
     "args": ["--contrib", "0.001,0,0,0,0,0,0,0"]},
    {"name": "idle", "binary": ")"
                     << (binDir() / "probe_agent").string() << R"(", "paused": true}]})";
  const fs::path scripts = sourceDir() / "scripts";
  auto r = run({(scripts / "launch.sh").string(), "--scene",
                (sourceDir() / "tests/data/runtime_scene.json").string(), "--agents", set.string(),
                "--session", session, "--hz", "200"},
               30s);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("session " + session + " running"), std::string::npos);
  auto board = bb::ClientBlackboard::open(session);
  auto entry = [&](const char* name) {
    return board.registry().agents[bb::findAgent(board.registry(), name)];
  };
  ASSERT_TRUE(eventually([&] { return entry("mover").activations > 3; }, 10s));
  EXPECT_EQ(static_cast<bb::AgentState>(entry("idle").state), bb::AgentState::kPaused);
  EXPECT_EQ(processState(entry("idle").pid), 'T');

  r = run({(scripts / "agent.sh").string(), session, "resume", "idle"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(eventually([&] { return entry("idle").activations > 3; }, 5s));
  r = run({(scripts / "agent.sh").string(), session, "pause", "mover"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(eventually([&] { return processState(entry("mover").pid) == 'T'; }, 5s));
  r = run({(scripts / "agent.sh").string(), session, "rate", "mover", "5"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(entry("mover").rate, 5u);
  const pid_t old_pid = entry("idle").pid;
  r = run({(scripts / "agent.sh").string(), session, "swap", "idle",
           (binDir() / "probe_agent").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(eventually(
      [&] { return entry("idle").pid != old_pid && entry("idle").generation == 2; }, 5s));
  r = run({(scripts / "agent.sh").string(), session, "pause", "nobody"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("unknown agent 'nobody'"), std::string::npos) << r.err;

  const std::vector<pid_t> pids = {entry("mover").pid, entry("idle").pid};
  r = run({(scripts / "stop.sh").string(), session}, 30s);
  EXPECT_EQ(r.code, 0) << r.err;
  for (pid_t p : pids) {
    EXPECT_TRUE(eventually([&] { return processState(p) == 0 || processState(p) == 'Z'; }, 5s))
        << p;
    waitExit(p, 1s);
  }
  EXPECT_TRUE(shmLeftovers(session).empty());
  const fs::path report = sourceDir() / "runs" / session / "report.json";
  EXPECT_TRUE(fs::exists(report));
  fs::remove_all(sourceDir() / "runs" / session);
}

// The README's recipe: a realtime launch runs until stopped, also once the pose is solved (the
// default agents solve open_room in about 500 ticks; with --solve auto the server ended there).
TEST(runtime_Scripts, RealtimeLaunchRunsUntilStoppedEvenOnceSolved) {
  becomeSubreaper();
  setenv("MKP_BIN_DIR", binDir().c_str(), 1);
  const std::string session = uniqueSession("scr");
  const fs::path scripts = sourceDir() / "scripts";
  auto r =
      run({(scripts / "launch.sh").string(), "--scene",
           (sourceDir() / "scenes/open_room.json").string(), "--session", session, "--hz", "1000"},
          60s);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  auto board = bb::ClientBlackboard::open(session);
  const bool ran_on =
      eventually([&] { return board.snapshot().tick > 2000 && board.serverAlive(); }, 20s);
  EXPECT_TRUE(ran_on) << "tick " << board.snapshot().tick << "\n"
                      << readFile(sourceDir() / "runs" / session / "server.log");
  r = run({(scripts / "stop.sh").string(), session}, 30s);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(shmLeftovers(session).empty());
  fs::remove_all(sourceDir() / "runs" / session);
}

}  // namespace
}  // namespace mkp::testing
