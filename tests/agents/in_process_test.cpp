// The whole agent set in-process on the shipped scenes (fast; the e2e tests use the processes).
#include <gtest/gtest.h>

#include <cstdio>

#include "in_process_run.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"

namespace mkp::agents {
namespace {

/// The paper's four agents: the default set with the navigator and the comfort agent paused.
const std::vector<std::string> kPaperSet = {"navigator", "comfort"};

void pause(InProcessRun& run, const std::vector<std::string>& paused) {
  for (const auto& name : paused) {
    bool found = false;
    for (auto& a : run.agents()) {
      if (a.name == name) {
        a.paused = true;
        found = true;
      }
    }
    ASSERT_TRUE(found) << name << " is not in the default set";
  }
}

InProcessResult solveScene(const std::string& name, std::uint64_t max_ticks, bool print = true,
                           std::vector<Eigen::Vector2d> waypoints = {},
                           const std::vector<std::string>& paused = {}) {
  auto sc = scene::loadScene(testing::sourceDir() / "scenes" / (name + ".json"));
  for (const auto& w : waypoints) sc.waypoints.push_back(w);
  auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  auto run = InProcessRun::defaultSet(sc, model);
  pause(run, paused);
  const auto r = run.run(max_ticks);
  const auto& s = run.state();
  if (print) {
    std::printf(
        "%s: solved %d ticks %llu failed '%s' pose (%.3f, %.3f) theta %.1f alpha %.1f theta_b %.1f "
        "eps %.2f\n",
        name.c_str(), r.solved, static_cast<unsigned long long>(r.ticks),
        r.evaluation.failed.c_str(), s.x, s.y, s.theta * 180 / M_PI, s.alpha * 180 / M_PI,
        s.theta_b * 180 / M_PI, s.eps * 180 / M_PI);
  }
  return r;
}

TEST(agents_InProcess, OpenRoomSolves) { EXPECT_TRUE(solveScene("open_room", 4000).solved); }
TEST(agents_InProcess, AircraftTrapSolves) {
  EXPECT_TRUE(solveScene("aircraft_trap", 6000).solved);
}
TEST(agents_InProcess, ShelfBlocksSolves) { EXPECT_TRUE(solveScene("shelf_blocks", 6000).solved); }
// The paper's local minimum: without the navigator, only the operator's waypoint gets out.
TEST(agents_InProcess, UTrapIsALocalMinimumWithTheNavigatorPaused) {
  EXPECT_FALSE(solveScene("u_trap", 3000, true, {}, {"navigator"}).solved);
}
TEST(agents_InProcess, UTrapSolvesWithTheWaypointAndTheNavigatorPaused) {
  EXPECT_TRUE(solveScene("u_trap", 8000, true, {Eigen::Vector2d(2.4, 2.9)}, {"navigator"}).solved);
}
TEST(agents_InProcess, UTrapIsSolvedByTheDefaultSet) {
  EXPECT_TRUE(solveScene("u_trap", 8000).solved);
}

// bench_tasks' floor_panel room 20240535: the target 0.4 m from the eye, below it. Facing it by
// the eye's bearing, which turns back by a third of each trunk turn (the eye is ahead of the
// trunk's axis), attraction and the navigator posting that error together turned the trunk to
// and fro by 0.3 deg for ever: not still at 10,000 ticks. Facing by the bearing's fixed point
// (task::eyeFacingHeading), it settles.
TEST(agents_InProcess, SettlesFacingATargetCloseBelowTheEyes) {
  const auto sc =
      scene::loadScene(testing::sourceDir() / "tests/agents/data/close_floor_view.json");
  auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  auto run = InProcessRun::defaultSet(sc, model);
  const auto r = run.run(3000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
  const Eigen::Vector3d eye = model->eye(run.state());
  EXPECT_LT((task::targetOf(run.state()) - eye).norm(), 0.5) << "not the close view it tests";
}

// Bench room mix 20240502: at the spot a cone wider than the least meets an edge with its flank.
// The visibility agent narrowed the cone and moved the body off the edge at once, attraction
// walked it back onto the spot, the cone, free, widened again: a centimetre and half a degree to
// and fro, not still after 10,000 ticks. Now a wider cone is narrowed first, the body left alone.
TEST(agents_InProcess, SettlesWhereAWiderConesFlankMeetsAnEdge) {
  const auto sc = scene::loadScene(testing::sourceDir() / "tests/agents/data/cone_flank_spot.json");
  auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  auto run = InProcessRun::defaultSet(sc, model);
  const auto r = run.run(3000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
  EXPECT_LT(run.state().eps, sc.cone.max_rad) << "the widest cone is free: not the case it tests";
}

// The README's table of results per shipped scene ("Results of scripts/solve.sh"): the replica
// runs the server's own master tick, so these are the real processes' figures too (the
// byte-identical trajectory test in tests/system checks that). A change of any of them is a
// change of behaviour: update the README with it.
struct Pinned {
  const char* scene;
  std::vector<Eigen::Vector2d> waypoints;
  std::vector<std::string> paused;
  bool solved;
  std::uint64_t ticks;
  double x, y, theta_deg;
};
TEST(agents_InProcess, ReadmeTickCountsAndFinalPosesArePinned) {
  const std::vector<Pinned> pinned = {
      // The default set (navigator and comfort agents included).
      {"aircraft_trap", {}, {}, true, 135, -0.50, -0.20, -68},
      {"open_room", {}, {}, true, 50, 0.00, 0.00, 0},
      {"shelf_blocks", {}, {}, true, 65, 0.55, 1.30, 16},
      {"u_trap", {}, {}, true, 287, -0.06, 2.70, -4},
      // The paper's four agents.
      {"aircraft_trap", {}, kPaperSet, true, 654, -0.50, -0.04, -85},
      {"open_room", {}, kPaperSet, true, 480, 0.00, 1.50, 0},
      {"shelf_blocks", {}, kPaperSet, true, 981, 0.18, 2.78, 21},
      {"u_trap", {}, kPaperSet, false, 3000, NAN, NAN, NAN},
      {"u_trap", {Eigen::Vector2d(2.4, 2.9)}, kPaperSet, true, 792, 0.47, 3.44, 72},
  };
  for (const auto& p : pinned) {
    auto sc = scene::loadScene(testing::sourceDir() / "scenes" / (std::string(p.scene) + ".json"));
    for (const auto& w : p.waypoints) sc.waypoints.push_back(w);
    auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
    auto run = InProcessRun::defaultSet(sc, model);
    pause(run, p.paused);
    const auto r = run.run(p.solved ? 20000 : p.ticks);
    SCOPED_TRACE(std::string(p.scene) + (p.paused.empty() ? " (default set)" : " (paper set)"));
    std::printf("%s%s: solved %d ticks %llu pose %.2f %.2f %.0f\n", p.scene,
                p.paused.empty() ? "" : " (paper set)", r.solved,
                static_cast<unsigned long long>(r.ticks), run.state().x, run.state().y,
                run.state().theta * 180 / M_PI);
    EXPECT_EQ(r.solved, p.solved);
    EXPECT_EQ(r.ticks, p.ticks);
    if (!p.solved) continue;
    const auto& s = run.state();
    EXPECT_NEAR(s.x, p.x, 0.005);  // the README gives two decimals
    EXPECT_NEAR(s.y, p.y, 0.005);
    EXPECT_NEAR(s.theta * 180 / M_PI, p.theta_deg, 0.5);
  }
}

}  // namespace
}  // namespace mkp::agents
