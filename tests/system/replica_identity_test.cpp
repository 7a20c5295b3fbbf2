// The in-process replica and the real server run the same master tick: on every shipped scene the
// server (lockstep, the real agent processes of the default set) and the replica (the same agents
// in one thread) write byte-identical trajectories.
#include <gtest/gtest.h>

#include "in_process_run.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"

namespace mkp::testing {
namespace {

using namespace std::chrono_literals;

class ReplicaIdentity : public ::testing::TestWithParam<const char*> {};

TEST_P(ReplicaIdentity, ServerAndReplicaWriteTheSameTrajectory) {
  const std::string name = GetParam();
  const auto scene_file = sourceDir() / "scenes" / (name + ".json");
  const std::uint64_t max_ticks = 3000;  // u_trap never solves: bounded
  TempDir dir;
  const auto trajectory = dir.path() / "trajectory.jsonl";
  const std::string session = uniqueSession("rep");
  const auto r = run({(binDir() / "blackboard_server").string(), "--scene", scene_file.string(),
                      "--session", session, "--agents", (binDir() / "default_set.json").string(),
                      "--mode", "lockstep", "--solve", "auto", "--max-ticks",
                      std::to_string(max_ticks), "--trajectory", trajectory.string(), "--quiet"},
                     180s);
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  EXPECT_TRUE(shmLeftovers(session).empty());
  const std::string served = readFile(trajectory);

  const auto sc = scene::loadScene(scene_file);
  auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  auto replica = agents::InProcessRun::defaultSet(sc, model);
  std::string replicated;
  const auto result = replica.run(max_ticks, task::kDefaultStillTicks, &replicated);
  EXPECT_EQ(result.solved, r.code == 0);
  ASSERT_FALSE(served.empty());
  if (served != replicated) {
    std::size_t i = 0;
    while (i < served.size() && i < replicated.size() && served[i] == replicated[i]) ++i;
    const std::size_t line_start =
        served.rfind('\n', i) == std::string::npos ? 0 : served.rfind('\n', i) + 1;
    FAIL() << "trajectories differ from byte " << i << " (server " << served.size()
           << " bytes, replica " << replicated.size() << "); server line:\n"
           << served.substr(line_start, served.find('\n', i) - line_start) << "\nreplica line:\n"
           << replicated.substr(line_start, replicated.find('\n', i) - line_start);
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedScenes, ReplicaIdentity,
                         ::testing::Values("aircraft_trap", "open_room", "shelf_blocks", "u_trap"));

}  // namespace
}  // namespace mkp::testing
