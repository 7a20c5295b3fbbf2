// The agents a server starts before its scene is loaded (blackboard_server's EarlyAgents, the
// agent shell's --server-pid): each waits for that server's session and no other's, and none
// outlives a server that fails before it runs. Real server, real agent processes.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <optional>
#include <thread>

#include "session.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// The processes whose command line holds `a` immediately followed by `b` (two arguments).
std::vector<pid_t> processesWithArgs(const std::string& a, const std::string& b) {
  const std::string needle = a + '\0' + b + '\0';
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string cmdline = readFile(e.path() / "cmdline");
    if (cmdline.find(needle) != std::string::npos) out.push_back(std::stoi(name));
  }
  return out;
}

class runtime_EarlyStart : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { becomeSubreaper(); }
  TempDir dir;
};

/// Sees, while `server` runs (polling every millisecond), whether any agent it started with
/// --server-pid runs; returns the server's exit code (nullopt on timeout).
std::optional<int> runWatchingAgents(const Child& server, bool& saw_agent) {
  const std::string pid = std::to_string(server.pid);
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < until) {
    if (!processesWithArgs("--server-pid", pid).empty()) saw_agent = true;
    if (const auto code = waitExit(server.pid, 1ms)) return code;
  }
  killAndReap(server.pid);
  return std::nullopt;
}

/// Kills (SIGKILL) and reaps the processes at the end of a test, whatever it asserted.
struct KillAtEnd {
  std::vector<pid_t> pids;
  ~KillAtEnd() {
    for (const pid_t p : pids)
      if (p > 0) killAndReap(p);
  }
};

// A second server of a live session's name is refused before it loads or starts anything; the
// live session keeps its agent.
TEST_F(runtime_EarlyStart, ASecondServerOfALiveSessionStartsNothing) {
  Session s(dir, {{"a", 1, {}}}, {"--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  const pid_t first = s.agent("a")->pid;

  Child second = spawn({(binDir() / "blackboard_server").string(), "--scene",
                        (sourceDir() / "scenes/aircraft_trap.json").string(), "--session", s.name(),
                        "--agents", s.agentSetPath().string(), "--model-cache", "off"},
                       dir.path(), "second");
  bool saw_agent = false;
  const auto code = runWatchingAgents(second, saw_agent);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2) << readFile(second.err);
  EXPECT_FALSE(saw_agent) << "the refused server started its agents";
  const std::string err = readFile(second.err);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;

  const auto a = s.agent("a");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->pid, first);
  EXPECT_EQ(a->generation, 1U);
  const std::string log = s.serverErr();
  EXPECT_EQ(log.find("agent 'a' attached"), log.rfind("agent 'a' attached")) << log;
  EXPECT_EQ(log.find("refused"), std::string::npos) << log;
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  EXPECT_EQ(s.waitEnd(), 1);
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

// An agent started by a process that makes no session (a shell standing in for a server that
// is still loading): it waits while its parent lives, does not join a live session of the same
// name that another server runs, and ends saying why once its parent is gone.
TEST_F(runtime_EarlyStart, AnAgentWaitsWhileItsServerLivesAndEndsWhenItIsGone) {
  Session s(dir, {{"a", 1, {}}}, {"--max-ticks", "0", "--solve", "none", "--no-spawn"});
  ASSERT_TRUE(s.waitAttached({})) << s.serverErr();  // it runs, the slot declared and empty
  const fs::path pid_file = dir.path() / "agent.pid";
  const fs::path agent_err = dir.path() / "agent.err";
  // The shell is the agent's parent and the --server-pid it names.
  Child shell = spawn({"/bin/sh", "-c",
                       "\"$0\" --session \"$1\" --slot a --server-pid $$ 2>\"$2\" & "
                       "echo $! > \"$3\"; while [ ! -e \"$4\" ]; do sleep 0.05; done",
                       (binDir() / "probe_agent").string(), s.name(), agent_err.string(),
                       pid_file.string(), (dir.path() / "go").string()},
                      dir.path(), "shell");
  KillAtEnd guard{{shell.pid}};
  ASSERT_TRUE(eventually([&] { return fs::exists(pid_file) && fs::file_size(pid_file) > 0; }, 20s));
  pid_t agent = 0;
  std::ifstream(pid_file) >> agent;
  ASSERT_GT(agent, 0);
  guard.pids.push_back(agent);
  // It waits, not attached to the session the test's server runs.
  std::this_thread::sleep_for(500ms);
  EXPECT_NE(processState(agent), 0);
  EXPECT_NE(processState(agent), 'Z');
  const auto a = s.agent("a");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->pid, 0) << "it joined a session its server does not run";

  std::ofstream(dir.path() / "go") << "";
  ASSERT_EQ(waitExit(shell.pid, 20s), 0);
  // Reparented to this test (a subreaper): its exit is ours to see.
  EXPECT_EQ(waitExit(agent, 20s), 3);
  const std::string err = readFile(agent_err);
  EXPECT_NE(err.find("ended before session '" + s.name() + "' was ready"), std::string::npos)
      << err;
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  EXPECT_EQ(s.waitEnd(), 1);
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

// A scene that fails to load after the agents were started (a 100k-triangle mesh is read before
// the missing one): one line, exit 2, and no agent left behind.
TEST_F(runtime_EarlyStart, ABadSceneLeavesNoAgentBehind) {
  const fs::path scene = dir.path() / "bad.json";
  std::ofstream(scene) << R"({"obstacles": [{"name": "skin", "mesh": ")"
                       << (sourceDir() / "scenes/meshes/belly_skin.obj").string() << R"("},
    {"name": "m", "mesh": "no_such_mesh.obj"}],
    "target": {"xyz": [0, 2, 1.5]}, "manikin": {"stature": 1.75}})";
  const fs::path set = dir.path() / "set.json";
  std::ofstream(set) << R"({"agents": [{"name": "a", "binary": ")"
                     << (binDir() / "probe_agent").string() << R"(", "rate": 1},
    {"name": "b", "binary": ")"
                     << (binDir() / "probe_agent").string() << R"(", "rate": 1}]})";
  const std::string session = uniqueSession("early_bad");
  Child server = spawn({(binDir() / "blackboard_server").string(), "--scene", scene.string(),
                        "--session", session, "--agents", set.string(), "--model-cache", "off"},
                       dir.path(), "server");
  bool saw_agent = false;
  const auto code = runWatchingAgents(server, saw_agent);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  EXPECT_TRUE(saw_agent) << "no agent was started before the scene failed";
  const std::string err = readFile(server.err);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("no_such_mesh.obj"), std::string::npos) << err;
  EXPECT_TRUE(processesWithArgs("--server-pid", std::to_string(server.pid)).empty());
  EXPECT_TRUE(shmLeftovers(session).empty());
}

}  // namespace
}  // namespace mkp::testing
