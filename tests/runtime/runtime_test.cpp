// Multi-process integration tests: the real server, real agent processes (probe_agent posts a
// known contribution and logs the ticks it acted on), the real bbctl.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "mkp/blackboard/sync.hpp"
#include "session.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// Ticks logged by probe agents: (tick, executable name) per line.
std::vector<std::pair<std::uint64_t, std::string>> loggedTicks(const fs::path& log) {
  std::vector<std::pair<std::uint64_t, std::string>> out;
  std::ifstream in(log);
  std::string word, tag;
  std::uint64_t t = 0;
  while (in >> word >> t >> tag) out.emplace_back(t, tag);
  return out;
}

std::vector<std::string> posted(const nlohmann::json& line) {
  return line["posted"].get<std::vector<std::string>>();
}
bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

class Runtime : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { becomeSubreaper(); }
  TempDir dir;
  std::string log(const std::string& name) const { return (dir.path() / (name + ".log")).string(); }
};

TEST_F(Runtime, AgentWithRateThreeContributesOnTicksZeroThreeSix) {
  Session s(dir,
            {{"every", 1, {"--contrib", "0.001,0,0,0,0,0,0,0", "--log", log("every")}},
             {"third", 3, {"--contrib", "0,0.001,0,0,0,0,0,0", "--log", log("third")}}},
            {"--max-ticks", "30", "--solve", "none"});
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();  // ended unsolved at max ticks
  std::vector<std::uint64_t> third;
  for (const auto& [t, tag] : loggedTicks(log("third"))) third.push_back(t);
  std::vector<std::uint64_t> expected;
  for (std::uint64_t t = 0; t < 30; t += 3) expected.push_back(t);
  EXPECT_EQ(third, expected);
  EXPECT_EQ(loggedTicks(log("every")).size(), 30u);
  // The trajectory line of tick t+1 names who contributed to tick t.
  const auto traj = s.trajectory();
  ASSERT_EQ(traj.size(), 30u);
  for (const auto& line : traj) {
    const auto t = line["tick"].get<std::uint64_t>() - 1;
    EXPECT_EQ(contains(posted(line), "third"), t % 3 == 0) << "tick " << t;
    EXPECT_TRUE(contains(posted(line), "every")) << "tick " << t;
  }
  // Contributions are summed: x grew 0.001 per tick, y 0.001 per third tick.
  EXPECT_NEAR(traj.back()["x"].get<double>(), 0.030, 1e-12);
  EXPECT_NEAR(traj.back()["y"].get<double>(), 0.010, 1e-12);
  const auto rep = s.report();
  for (const char* key :
       {"session", "mode", "ticks", "wall_s", "ticks_per_s", "solved", "reason", "agents"}) {
    EXPECT_TRUE(rep.contains(key)) << key;
  }
  EXPECT_EQ(rep["ticks"], 30);
  EXPECT_EQ(rep["solved"], false);
  EXPECT_EQ(rep["mode"], "lockstep");
  ASSERT_EQ(rep["agents"].size(), 2u);
  EXPECT_EQ(rep["agents"][1]["name"], "third");
  EXPECT_EQ(rep["agents"][1]["rate"], 3);
  EXPECT_EQ(rep["agents"][1]["activations"], 10);
  for (const char* key : {"name", "rate", "activations", "late", "rejected", "mean_us", "max_us"}) {
    EXPECT_TRUE(rep["agents"][0].contains(key)) << key;
  }
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

TEST_F(Runtime, LockstepTrajectoryIsBitIdenticalAcrossRuns) {
  std::string first;
  for (int run = 0; run < 2; ++run) {
    Session s(dir,
              {{"a", 1, {"--contrib", "0.3,0.1,0.02,0,0.01,0,-0.01,0.001"}},
               {"b", 2, {"--contrib", "-0.1,0.2,-0.05,0.001,-0.02,0.01,0.02,-0.002"}},
               {"c", 5, {"--contrib", "0.0001,-0.0003,0.0002,0,0,0,0,0", "--sleep-us", "50"}}},
              {"--max-ticks", "400", "--solve", "none"});
    ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
    const std::string traj = readFile(s.trajectoryPath());
    ASSERT_FALSE(traj.empty());
    if (run == 0) {
      first = traj;
    } else {
      EXPECT_TRUE(traj == first) << "trajectories differ";
    }
  }
}

// The agent contract's proposals, end to end: the sample agent (tests/agents/sample_agent, one
// mkp_agent() registration) proposes a route and a cone width through its mailbox at tick 0; the
// server applies them at the tick boundary; a walker passes both intermediate targets. A second
// scout proposing a point far outside the world is refused, and the route stays as it was.
TEST_F(Runtime, AgentProposesIntermediateTargetsThroughItsMailbox) {
  Session s(dir,
            {{"scout", 1, {"--route", "0.5,0;1,0", "--cone", "3"}},
             {"rogue", 1, {"--route", "1e6,0"}},
             {"walker", 1, {"--contrib", "1,0,0,0,0,0,0,0"}}},
            {"--max-ticks", "150", "--solve", "none"}, {},
            {{"scout", "route_scout"}, {"rogue", "route_scout"}});
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  const auto traj = s.trajectory();
  ASSERT_EQ(traj.size(), 150u);
  EXPECT_NEAR(traj[0]["eps"].get<double>(), 3 * M_PI / 180, 1e-12);  // the cone request
  // Walking +x at Δ_pos = 1 cm a tick: within 5 cm of (0.5, 0) at x = 0.45, of (1, 0) at 0.95.
  std::uint64_t first_at = 0, second_at = 0;
  for (const auto& line : traj) {
    const auto w = line["waypoint"].get<std::uint32_t>();
    const auto t = line["tick"].get<std::uint64_t>();
    if (w >= 1 && !first_at) first_at = t;
    if (w >= 2 && !second_at) second_at = t;
  }
  EXPECT_EQ(first_at, 45u);
  EXPECT_EQ(second_at, 95u);
  const std::string err = s.serverErr();
  EXPECT_NE(err.find("refused proposals of 'rogue' at tick 0: intermediate target x = 1000000 m "
                     "is outside"),
            std::string::npos)
      << err;
  const auto rep = s.report();
  EXPECT_EQ(rep["agents"][1]["rejected"], 0);  // its contribution still counted
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

// Commands take effect at tick boundaries only: a Δ change sent while the server waits for a slow
// agent must not renormalize the post that agent computed on the old Δ. Every step equals the Δ_pos
// of the snapshot its contribution was computed on (before: the change landed in the middle of the
// tick, and that tick's step used the new Δ).
TEST_F(Runtime, CommandsTakeEffectAtTickBoundariesOnly) {
  const std::string deltas = (dir.path() / "deltas.log").string();
  Session s(dir,
            {{"slow",
              1,
              {"--contrib", "1,0,0,0,0,0,0,0", "--sleep-us", "150000", "--log-delta", deltas}}},
            {"--max-ticks", "0", "--solve", "still:7", "--deadline-ms", "5000"});
  ASSERT_TRUE(s.waitAttached({"slow"})) << s.serverErr();
  ASSERT_TRUE(eventually([&] { return s.tick() >= 2; }, 10s));
  std::this_thread::sleep_for(50ms);  // well inside a 150 ms tick
  ASSERT_EQ(s.ctl({"delta", "pos", "0.002"}).code, 0);
  const auto status = nlohmann::json::parse(s.ctl({"status", "--json"}).out);
  EXPECT_EQ(status["solve"], (nlohmann::json{{"kind", "still"}, {"still_ticks", 7}}));
  ASSERT_TRUE(eventually([&] { return s.tick() >= 8; }, 10s));
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_TRUE(s.waitEnd().has_value());
  std::map<std::uint64_t, double> seen;  // tick -> Δ_pos of the snapshot computed on
  std::ifstream in(deltas);
  std::uint64_t t = 0;
  double d = 0;
  while (in >> t >> d) seen[t] = d;
  double prev_x = 0;
  int changed = 0;
  for (const auto& line : s.trajectory()) {
    const auto tick = line["tick"].get<std::uint64_t>() - 1;
    const double x = line["x"].get<double>();
    ASSERT_TRUE(seen.count(tick)) << "tick " << tick;
    EXPECT_NEAR(x - prev_x, seen[tick], 1e-12) << "tick " << tick;
    changed += seen[tick] == 0.002;
    prev_x = x;
  }
  EXPECT_GT(changed, 0);
}

TEST_F(Runtime, PauseStopsTheProcessAndResumeContinuesIt) {
  Session s(dir,
            {{"mover", 1, {"--contrib", "0.001,0,0,0,0,0,0,0"}},
             {"other", 1, {"--contrib", "0,0.001,0,0,0,0,0,0"}}},
            {"--mode", "realtime", "--hz", "300", "--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"mover", "other"})) << s.serverErr();
  const pid_t pid = s.agent("other")->pid;
  ASSERT_TRUE(eventually([&] { return s.agent("other")->activations > 5; }, 5s));
  auto r = s.ctl({"pause", "other"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(eventually([&] { return processState(pid) == 'T'; }, 2s))
      << "the OS process is stopped";
  EXPECT_EQ(std::string(bb::toString(static_cast<bb::AgentState>(s.agent("other")->state))),
            "paused");
  const auto frozen = s.agent("other")->activations;
  const auto late_at_pause = s.agent("other")->late;
  const auto tick0 = s.tick();
  std::this_thread::sleep_for(300ms);
  EXPECT_GT(s.tick(), tick0 + 20) << "the server keeps ticking without it";
  EXPECT_LE(s.agent("other")->activations, frozen + 1);
  // At most the tick the SIGSTOP interrupted; a paused agent is never due, so never late.
  EXPECT_LE(s.agent("other")->late, late_at_pause + 1)
      << "the server never waits for a paused agent";
  r = s.ctl({"resume", "other"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(eventually([&] { return processState(pid) != 'T'; }, 2s));
  EXPECT_TRUE(eventually([&] { return s.agent("other")->activations > frozen + 10; }, 5s));
  r = s.ctl({"agents"});
  EXPECT_NE(r.out.find("other"), std::string::npos);
  EXPECT_NE(r.out.find("working"), std::string::npos);
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  EXPECT_EQ(s.waitEnd(), 1);
  EXPECT_EQ(s.report()["reason"], "stopped by command");
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

TEST_F(Runtime, InitiallyPausedAgentStartsStoppedAndLockstepDoesNotWaitForIt) {
  Session s(dir,
            {{"a", 1, {"--contrib", "0.001,0,0,0,0,0,0,0"}},
             {"sleeper", 1, {"--contrib", "0,1,0,0,0,0,0,0"}, true}},
            {"--max-ticks", "200", "--solve", "none"});
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  const auto rep = s.report();
  EXPECT_EQ(rep["agents"][1]["activations"], 0);
  EXPECT_EQ(rep["agents"][1]["late"], 0);
  EXPECT_NEAR(rep["state"]["trunk"]["y"].get<double>(), 0.0, 1e-15);
}

TEST_F(Runtime, RateAndDeltaChangesAreVisibleInTheTrajectory) {
  Session s(dir, {{"a", 1, {"--contrib", "1,0,0,0,0,0,0,0", "--log", log("a")}}},
            {"--mode", "realtime", "--hz", "400", "--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  ASSERT_TRUE(eventually([&] { return s.tick() > 20; }, 5s));
  ASSERT_EQ(s.ctl({"rate", "a", "4"}).code, 0);
  const auto t_rate = s.tick();
  ASSERT_EQ(s.ctl({"delta", "pos", "0.002"}).code, 0);
  const auto t_delta = s.tick();
  ASSERT_TRUE(eventually([&] { return s.tick() > t_delta + 60; }, 5s));
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_TRUE(s.waitEnd().has_value());
  // After the rate change only multiples of 4 are computed.
  for (const auto& [t, tag] : loggedTicks(log("a"))) {
    if (t > t_rate) {
      EXPECT_EQ(t % 4, 0u) << "tick " << t;
    }
  }
  // Before: steps of Δ_pos = 0.01 (the raw 1 m is normalized); after the Δ change: 0.002.
  const auto traj = s.trajectory();
  double prev_x = 0;
  for (const auto& line : traj) {
    const auto t = line["tick"].get<std::uint64_t>() - 1;
    const double x = line["x"].get<double>();
    const double step = x - prev_x;
    prev_x = x;
    if (!contains(posted(line), "a")) {
      EXPECT_DOUBLE_EQ(step, 0.0);
      continue;
    }
    if (t < t_rate && t > 0) {
      EXPECT_NEAR(step, 0.01, 1e-12) << "tick " << t;
    }
    if (t > t_delta) {
      EXPECT_NEAR(step, 0.002, 1e-12) << "tick " << t;
    }
  }
}

// An "ok" from the server means the change is in the snapshot: at 4 Hz a status read right after
// the answer would otherwise see the old state for up to a quarter of a second.
TEST_F(Runtime, StateCommandsAreVisibleAsSoonAsTheyAreAnswered) {
  Session s(dir, {{"a", 1, {"--contrib", "0,0,0,0,0,0,0,0"}}},
            {"--mode", "realtime", "--hz", "4", "--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  for (int round = 0; round < 3; ++round) {
    const double x = 0.5 + round, y = -1.0 - round;
    ASSERT_EQ(s.ctl({"waypoint", "add", std::to_string(x), std::to_string(y)}).code, 0);
    ASSERT_EQ(s.ctl({"delta", "pos", std::to_string(0.01 * (round + 2))}).code, 0);
    ASSERT_EQ(s.ctl({"target", "1", std::to_string(round), "1.5"}).code, 0);
    const auto st = nlohmann::json::parse(s.ctl({"status", "--json"}).out);
    ASSERT_EQ(st["waypoints"].size(), static_cast<std::size_t>(round + 1)) << st.dump();
    EXPECT_DOUBLE_EQ(st["waypoints"][round][0].get<double>(), x);
    EXPECT_DOUBLE_EQ(st["waypoints"][round][1].get<double>(), y);
    EXPECT_NEAR(st["delta_pos"].get<double>(), 0.01 * (round + 2), 1e-12);
    EXPECT_DOUBLE_EQ(st["target"][1].get<double>(), round);
  }
  ASSERT_EQ(s.ctl({"waypoint", "clear"}).code, 0);
  EXPECT_TRUE(nlohmann::json::parse(s.ctl({"status", "--json"}).out)["waypoints"].empty());
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_TRUE(s.waitEnd().has_value());
}

// bbctl reach sets the task's reach live, the status shows it, a bad one is refused by bbctl
// (one line, exit 2) or by the server (outside the scene), and reach clear removes it.
TEST_F(Runtime, ReachIsSetLiveShownAndCleared) {
  Session s(dir, {{"a", 1, {"--contrib", "0,0,0,0,0,0,0,0"}}},
            {"--mode", "realtime", "--hz", "20", "--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  ASSERT_EQ(s.ctl({"reach", "0.5", "1.5", "1.2", "--hand", "left", "--tolerance", "0.03",
                   "--approach", "0", "2", "0"})
                .code,
            0);
  auto st = nlohmann::json::parse(s.ctl({"status", "--json"}).out);
  ASSERT_TRUE(st["reach"].is_object()) << st.dump();
  EXPECT_DOUBLE_EQ(st["reach"]["xyz"][1].get<double>(), 1.5);
  EXPECT_EQ(st["reach"]["hand"], "left");
  EXPECT_DOUBLE_EQ(st["reach"]["tolerance"].get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(st["reach"]["approach"][1].get<double>(), 1.0);  // normalised
  EXPECT_EQ(st["body"]["arms"].size(), 2u);
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"reach", "0.5", "x", "1"},
        std::vector<std::string>{"reach", "0", "0", "1", "--hand", "both"},
        std::vector<std::string>{"reach", "0", "0", "1", "--tolerance", "0"},
        std::vector<std::string>{"reach", "0", "0", "1", "--approach", "0", "0", "0"}}) {
    const auto r = s.ctl(bad);
    EXPECT_EQ(r.code, 2) << bad[2] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const auto far = s.ctl({"reach", "1e6", "0", "1"});
  EXPECT_NE(far.code, 0);
  EXPECT_NE(far.err.find("outside"), std::string::npos) << far.err;
  ASSERT_EQ(s.ctl({"reach", "clear"}).code, 0);
  st = nlohmann::json::parse(s.ctl({"status", "--json"}).out);
  EXPECT_TRUE(st["reach"].is_null()) << st.dump();
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_TRUE(s.waitEnd().has_value());
}

TEST_F(Runtime, SwapHandsTheSlotOverWithoutLosingOrDoublingATick) {
  // A second binary for the slot: a copy of the probe (its log tag is the executable's name).
  const fs::path v2 = dir.path() / "probe_agent_v2";
  fs::copy_file(binDir() / "probe_agent", v2);
  fs::permissions(v2, fs::perms::owner_all);
  Session s(dir,
            {{"a", 1, {"--contrib", "0.001,0,0,0,0,0,0,0", "--log", log("a"), "--sleep-us", "300"}},
             {"b", 2, {"--contrib", "0,0.001,0,0,0,0,0,0"}}},
            {"--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"a", "b"})) << s.serverErr();
  ASSERT_EQ(s.ctl({"rate", "a", "1"}).code, 0);
  ASSERT_TRUE(eventually([&] { return s.tick() > 200; }, 10s));
  const pid_t old_pid = s.agent("a")->pid;
  const auto r = s.ctl({"swap", "a", v2.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(eventually(
      [&] { return s.agent("a")->pid != old_pid && s.agent("a")->generation == 2; }, 10s));
  EXPECT_TRUE(
      eventually([&] { return processState(old_pid) == 0 || processState(old_pid) == 'Z'; }, 5s))
      << "the old process exits";
  const auto t_swap = s.tick();
  ASSERT_TRUE(eventually([&] { return s.tick() > t_swap + 200; }, 10s));
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_EQ(s.waitEnd(), 1);
  // Every tick computed exactly once, first by the old binary, then by the new one.
  const auto ticks = loggedTicks(log("a"));
  ASSERT_GT(ticks.size(), 400u);
  std::size_t switch_at = 0;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    EXPECT_EQ(ticks[i].first, i) << "tick lost or doubled at line " << i;
    if (i > 0 && ticks[i].second != ticks[i - 1].second) {
      EXPECT_EQ(switch_at, 0u) << "more than one switch";
      switch_at = i;
    }
  }
  EXPECT_GT(switch_at, 0u);
  EXPECT_EQ(ticks.front().second, "probe_agent");
  EXPECT_EQ(ticks.back().second, "probe_agent_v2");
  // And the server took exactly one contribution from the slot per tick.
  for (const auto& line : s.trajectory()) {
    const auto p = posted(line);
    EXPECT_EQ(std::count(p.begin(), p.end(), "a"), 1) << "tick " << line["tick"];
  }
  const auto rep = s.report();
  EXPECT_EQ(rep["agents"][0]["rejected"], 0);
  EXPECT_EQ(rep["agents"][0]["late"], 0);
  EXPECT_NE(rep["agents"][0]["binary"].get<std::string>().find("probe_agent_v2"),
            std::string::npos);
}

TEST_F(Runtime, SigkilledAgentIsDetectedWithin100msAndReattaches) {
  Session s(dir,
            {{"victim", 1, {"--contrib", "0.001,0,0,0,0,0,0,0", "--sleep-us", "200"}},
             {"survivor", 1, {"--contrib", "0,0.001,0,0,0,0,0,0"}}},
            {"--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"victim", "survivor"})) << s.serverErr();
  ASSERT_TRUE(eventually([&] { return s.tick() > 100; }, 10s));
  const pid_t victim = s.agent("victim")->pid;
  const auto t0 = std::chrono::steady_clock::now();
  kill(victim, SIGKILL);
  ASSERT_TRUE(eventually(
      [&] {
        return static_cast<bb::AgentState>(s.agent("victim")->state) == bb::AgentState::kDead;
      },
      2s));
  const auto detect_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(detect_ms, 100.0);
  const auto tick_dead = s.tick();
  ASSERT_TRUE(eventually([&] { return s.tick() > tick_dead + 100; }, 5s))
      << "the server keeps ticking";
  // Starting the agent again reattaches it to its slot (same rate, next generation).
  Child again = spawn({(binDir() / "probe_agent").string(), "--session", s.name(), "--slot",
                       "victim", "--", "--contrib", "0.001,0,0,0,0,0,0,0"},
                      dir.path(), "again");
  ASSERT_TRUE(eventually([&] { return s.agent("victim")->pid == again.pid; }, 5s))
      << readFile(again.err);
  EXPECT_EQ(static_cast<bb::AgentState>(s.agent("victim")->state), bb::AgentState::kWorking);
  EXPECT_EQ(s.agent("victim")->generation, 2u);
  const auto acts = s.agent("victim")->activations;
  EXPECT_TRUE(eventually([&] { return s.agent("victim")->activations > acts + 20; }, 5s));
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  EXPECT_EQ(s.waitEnd(), 1);
  EXPECT_EQ(waitExit(again.pid, 5s), 0) << "the reattached agent leaves with the server";
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

TEST_F(Runtime, ProcessKilledWhileHoldingTheAttachAndCommandLocksDoesNotBlockOthers) {
  Session s(dir, {{"a", 1, {"--contrib", "0.001,0,0,0,0,0,0,0"}}},
            {"--mode", "realtime", "--hz", "200", "--max-ticks", "0", "--solve", "none"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  const std::string session = s.name();
  const pid_t holder = fork();
  ASSERT_GE(holder, 0);
  if (holder == 0) {
    auto board = bb::ClientBlackboard::open(session);
    bb::lockRobust(board.mbox().attach_mutex);
    bb::lockRobust(board.mbox().command_mutex);
    for (;;) pause();
  }
  std::this_thread::sleep_for(100ms);
  kill(holder, SIGKILL);
  ASSERT_TRUE(waitExit(holder, 5s).has_value());
  // Both locks were left held by a dead process: attach and commands still work.
  Child late = spawn({(binDir() / "probe_agent").string(), "--session", session, "--slot", "late"},
                     dir.path(), "late");
  EXPECT_TRUE(s.waitAttached({"late"}, 5s)) << readFile(late.err);
  const auto r = s.ctl({"rate", "late", "2"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(s.agent("late")->rate, 2u);
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  EXPECT_TRUE(s.waitEnd().has_value());
  EXPECT_EQ(waitExit(late.pid, 5s), 0);
}

TEST_F(Runtime, AgentsLeaveWhenTheServerDiesAndANewServerCleansUp) {
  TempDir dir2;
  std::string session;
  std::vector<pid_t> agents;
  {
    // No model cache: the model is a segment of its own (a cached one is the cache's file).
    Session s(dir, {{"a", 1, {"--contrib", "0.001,0,0,0,0,0,0,0"}}, {"b", 3, {}}},
              {"--mode", "realtime", "--hz", "200", "--max-ticks", "0", "--solve", "none",
               "--model-cache", "off"});
    ASSERT_TRUE(s.waitAttached({"a", "b"})) << s.serverErr();
    session = s.name();
    agents = {s.agent("a")->pid, s.agent("b")->pid};
    kill(s.serverPid(), SIGKILL);
    ASSERT_TRUE(s.waitEnd(5s).has_value());
    const auto t0 = std::chrono::steady_clock::now();
    for (pid_t p : agents) {
      EXPECT_TRUE(eventually([&] { return processState(p) == 0 || processState(p) == 'Z'; }, 3s))
          << p;
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.5);
    for (pid_t p : agents) EXPECT_EQ(waitExit(p, 1s), 3) << "exit code 3: server gone";
    // State, mailboxes and the collision model.
    EXPECT_EQ(shmLeftovers(session).size(), 3u) << "a SIGKILLed server leaves its segments";
    // A new server on the same session name cleans the stale segments and runs.
    const auto r = run({(binDir() / "blackboard_server").string(), "--scene",
                        (sourceDir() / "tests/data/runtime_scene.json").string(), "--session",
                        session, "--mode", "realtime", "--hz", "1000", "--max-ticks", "10",
                        "--solve", "none", "--quiet"});
    EXPECT_EQ(r.code, 1) << r.err;  // ran to max ticks
  }
  EXPECT_TRUE(shmLeftovers(session).empty());
}

TEST_F(Runtime, NonFiniteContributionIsRejectedAndCounted) {
  Session s(dir, {{"bad", 1, {"--contrib", "0.001,0,0,0,0,0,0,0", "--nan-at", "5"}}},
            {"--max-ticks", "20", "--solve", "none"});
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  const auto rep = s.report();
  EXPECT_EQ(rep["agents"][0]["rejected"], 1);
  EXPECT_EQ(rep["agents"][0]["activations"], 19);
  EXPECT_NEAR(rep["state"]["trunk"]["x"].get<double>(), 0.019, 1e-12);
  EXPECT_NE(
      s.serverErr().find("rejected contribution of 'bad' at tick 5: component x is not finite"),
      std::string::npos)
      << s.serverErr();
}

TEST_F(Runtime, RealtimeCountsLateContributions) {
  Session s(dir, {{"slow", 1, {"--contrib", "0.001,0,0,0,0,0,0,0", "--sleep-us", "12000"}}},
            {"--mode", "realtime", "--hz", "200", "--max-ticks", "100", "--solve", "none"});
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  const auto rep = s.report();
  EXPECT_GT(rep["agents"][0]["late"].get<int>(), 20);
  EXPECT_EQ(rep["mode"], "realtime");
  // The clock kept its period: 100 ticks at 200 Hz take about half a second, not 1.2 s.
  EXPECT_LT(rep["wall_s"].get<double>(), 1.0);
}

}  // namespace
}  // namespace mkp::testing

namespace mkp::testing {
namespace {

TEST(runtime_WaitServer, AgentWaitsForAServerAndReattachesToTheNextOne) {
  using namespace std::chrono_literals;
  becomeSubreaper();
  TempDir dir;
  const std::string session = uniqueSession("wait");
  Child agent =
      spawn({(binDir() / "probe_agent").string(), "--session", session, "--slot", "patient",
             "--rate", "2", "--wait-server", "--", "--contrib", "0.001,0,0,0,0,0,0,0"},
            dir.path(), "agent");
  std::this_thread::sleep_for(300ms);
  ASSERT_NE(processState(agent.pid), 0) << "it waits instead of exiting: " << readFile(agent.err);
  for (int round = 0; round < 2; ++round) {
    Child server =
        spawn({(binDir() / "blackboard_server").string(), "--scene",
               (sourceDir() / "tests/data/runtime_scene.json").string(), "--session", session,
               "--mode", "realtime", "--hz", "200", "--max-ticks", "0", "--solve", "none"},
              dir.path(), "server" + std::to_string(round));
    std::optional<bb::ClientBlackboard> board;
    ASSERT_TRUE(eventually(
        [&] {
          try {
            if (!board) board.emplace(bb::ClientBlackboard::open(session));
            const auto r = board->registry();
            const auto i = bb::findAgent(r, "patient");
            return i < bb::kMaxAgents && r.agents[i].activations > 5 && r.agents[i].rate == 2;
          } catch (const bb::BlackboardError&) {
            board.reset();
            return false;
          }
        },
        10s))
        << readFile(agent.err);
    board.reset();
    kill(server.pid, SIGKILL);  // the agent must survive and wait for the next one
    ASSERT_TRUE(waitExit(server.pid, 5s).has_value());
    std::this_thread::sleep_for(1500ms);
    ASSERT_NE(processState(agent.pid), 0) << readFile(agent.err);
  }
  kill(agent.pid, SIGTERM);
  EXPECT_EQ(waitExit(agent.pid, 5s), 0);
  for (const auto& name : shmLeftovers(session)) std::filesystem::remove("/dev/shm/" + name);
}

}  // namespace
}  // namespace mkp::testing
