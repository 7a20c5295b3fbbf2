// The OMPL baseline's goal predicate agrees with mkp::task's solve predicate (minus "still"), and
// a short RRT-Connect query on the open room ends in a pose the task predicate accepts.
#include "ompl_baseline.hpp"

#include <gtest/gtest.h>

#include "mkp/master/master.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"

namespace mkp::bench {
namespace {

struct Fixture {
  scene::Scene sc = scene::loadScene(testing::sourceDir() / "scenes" / "open_room.json");
  std::shared_ptr<const task::TaskModel> model =
      std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  OmplBaseline baseline{master::initialState(sc), model};
};

TEST(bench_OmplBaseline, GoalPredicateAgreesWithTaskOnSolvedAndUnsolvedPoses) {
  Fixture f;
  const auto s0 = master::initialState(f.sc);
  // The start: not a solution for either.
  auto start = f.baseline.stateOf(s0.x, s0.y, s0.theta, 0, 0);
  EXPECT_FALSE(f.baseline.goalSatisfied(start));
  start.still_ticks = task::kDefaultStillTicks;
  EXPECT_FALSE(task::evaluate(*f.model, start, task::kDefaultStillTicks, false).solved);
  // A pose found by the planner: the task predicate (with the still counter satisfied) agrees.
  const auto r = f.baseline.solve(OmplPlanner::kRrtConnect, 2.0, 1);
  ASSERT_TRUE(r.solved) << r.status;
  EXPECT_TRUE(f.baseline.goalSatisfied(r.final_state));
  auto s = r.final_state;
  s.still_ticks = task::kDefaultStillTicks;
  const auto e = task::evaluate(*f.model, s, task::kDefaultStillTicks, false);
  EXPECT_TRUE(e.solved) << e.failed;
  EXPECT_TRUE(e.collision_free && e.target_visible && e.gaze_in_cone && e.head_within_limits);
  // Turning the head away breaks both.
  auto away = r.final_state;
  away.theta_b = f.sc.manikin.head_limits.theta_max;
  away.theta += M_PI / 2;
  EXPECT_FALSE(f.baseline.goalSatisfied(away));
  away.still_ticks = task::kDefaultStillTicks;
  EXPECT_FALSE(task::evaluate(*f.model, away, task::kDefaultStillTicks, false).solved);
}

}  // namespace
}  // namespace mkp::bench
