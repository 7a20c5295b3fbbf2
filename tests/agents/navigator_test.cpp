// The navigator agent: its body envelope, its plans and when it replans.
#include <gtest/gtest.h>

#include <map>

#include "agent_fixtures.hpp"
#include "in_process_run.hpp"
#include "mkp/scene/scene_file.hpp"
#include "navigator_core.hpp"

namespace mkp::agents {
namespace {

using fixtures::loadShipped;

/// A bench room kept under tests/agents/data, with its task model and start state.
struct DataRoom {
  scene::Scene scene;
  std::shared_ptr<const task::TaskModel> model;
  bb::DynamicState start;
  explicit DataRoom(const std::string& file)
      : scene(scene::loadScene(testing::sourceDir() / "tests/agents/data" / file)),
        model(std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(scene))),
        start(master::initialState(scene)) {}
  /// The default agent set's run from the start.
  [[nodiscard]] InProcessResult solve(std::uint64_t max_ticks) const {
    auto run = InProcessRun::defaultSet(scene, model);
    return run.run(max_ticks);
  }
};

/// A plan from `s` to its end: the narrow-place search runs in parts, one per call (the agent's
/// activations); `calls` counts them.
NavigatorCore::Plan planToTheEnd(const NavigatorCore& nav, const bb::DynamicState& s,
                                 int* calls = nullptr) {
  auto p = nav.plan(s);
  int n = 1;
  for (; p.pending && n < 100000; ++n) p = nav.plan(s);
  if (calls) *calls = n;
  return p;
}

TEST(agents_Navigator, EnvelopeIsClosedAndHoldsTheBodyTurnedAnyWay) {
  const auto l = loadShipped("open_room");
  const NavigatorCore nav(l.model);
  const auto& env = nav.envelope();
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : env.triangles) {
    for (int e = 0; e < 3; ++e) edges[{t[e], t[(e + 1) % 3]}] += 1;
  }
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1) << "directed edge used twice";
    EXPECT_EQ(edges.count({e.second, e.first}), 1u) << "open edge";
  }
  // Every member vertex, the trunk turned by any angle, lies inside the envelope's radius at its
  // height. The envelope's vertices are: the bottom centre, then per layer of constant radius its
  // bottom and top rings (16 vertices each), then the top centre.
  struct Run {
    double z0, z1, r;
  };
  std::vector<Run> runs;
  for (std::size_t v = 1; v + 32 < env.vertices.size(); v += 32) {
    const auto& b = env.vertices[v];
    runs.push_back({b.z(), env.vertices[v + 16].z(), std::hypot(b.x(), b.y())});
  }
  ASSERT_FALSE(runs.empty());
  const auto& man = l.model->manikin();
  EXPECT_GE(runs.back().z1, man.stature());
  for (std::size_t i = 0; i < man.members().size(); ++i) {
    const Eigen::Isometry3d X = man.X_WM(i, {}, {});
    for (const auto& v_M : man.members()[i].mesh_M.vertices) {
      const Eigen::Vector3d p = X * v_M;
      if (p.z() < task::kSupportTolerance) continue;
      double r_env = -1;
      for (const auto& run : runs) {
        if (p.z() >= run.z0 - 1e-9 && p.z() <= run.z1 + 1e-9) r_env = std::max(r_env, run.r);
      }
      EXPECT_LE(std::hypot(p.x(), p.y()), r_env) << man.members()[i].name << " z " << p.z();
    }
  }
}

TEST(agents_Navigator, PlansOutOfTheUTrapToAValidViewingSpot) {
  const auto l = loadShipped("u_trap");
  const NavigatorCore nav(l.model);
  const auto s = master::initialState(l.scene);
  const auto p = nav.plan(s);
  ASSERT_TRUE(p.found) << p.why;
  EXPECT_FALSE(p.route.empty());  // out of the pocket: not a straight line
  const auto at = task::facingTarget(*l.model, s, p.spot.x(), p.spot.y());
  EXPECT_TRUE(task::evaluate(*l.model, at, 0, false).solved)
      << task::evaluate(*l.model, at, 0, false).failed;
  // Pure: the same snapshot gives the same plan (lockstep runs and the replica rely on it).
  const NavigatorCore again(l.model);
  const auto q = again.plan(s);
  ASSERT_EQ(q.route.size(), p.route.size());
  for (std::size_t i = 0; i < p.route.size(); ++i) EXPECT_EQ(q.route[i], p.route[i]);
  EXPECT_EQ(q.spot, p.spot);
}

TEST(agents_Navigator, FirstTickProposesTheRouteAndTheSpotThenStaysQuiet) {
  const auto l = loadShipped("u_trap");
  const NavigatorCore nav(l.model);
  auto s = master::initialState(l.scene);
  const auto out = nav.compute(s, agent::Memory{});
  EXPECT_EQ(out.proposals.waypoint_op, static_cast<std::uint32_t>(bb::WaypointOp::kReplace));
  EXPECT_GT(out.proposals.waypoint_count, 0u);
  EXPECT_EQ(out.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  // Apply the proposals as the master would, and tick on: nothing more to say.
  s.waypoint_count = out.proposals.waypoint_count;
  for (std::uint32_t i = 0; i < s.waypoint_count; ++i) {
    s.waypoints[i][0] = out.proposals.waypoints[i][0];
    s.waypoints[i][1] = out.proposals.waypoints[i][1];
  }
  s.spot[0] = out.proposals.spot[0];
  s.spot[1] = out.proposals.spot[1];
  s.spot_set = 1;
  s.tick = 5;
  const auto next = nav.compute(s, out.memory);
  EXPECT_EQ(next.proposals.waypoint_op, 0u);
  EXPECT_EQ(next.proposals.spot_op, 0u);
  // The operator carries the manikin two metres off the route: a new plan from there.
  s.tick = 10;
  s.x += 2.0;
  const auto moved = nav.compute(s, next.memory);
  EXPECT_EQ(moved.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
}

// A proposal that never shows on the blackboard (refused as late in a realtime session, say) is
// posted again: the same plan, from the pose it was made for, whatever the manikin did meanwhile.
TEST(agents_Navigator, RepostsALostProposalUnchanged) {
  const auto l = loadShipped("u_trap");
  const NavigatorCore nav(l.model);
  auto s = master::initialState(l.scene);
  const auto first = nav.compute(s, agent::Memory{});
  ASSERT_EQ(first.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  s.tick = 30;  // nothing applied; the manikin moved and turned a little
  s.x += 0.05;
  s.theta += 0.2;
  const auto again = nav.compute(s, first.memory);
  ASSERT_EQ(again.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  EXPECT_EQ(again.proposals.spot[0], first.proposals.spot[0]);
  EXPECT_EQ(again.proposals.spot[1], first.proposals.spot[1]);
  ASSERT_EQ(again.proposals.waypoint_count, first.proposals.waypoint_count);
  for (std::uint32_t i = 0; i < first.proposals.waypoint_count; ++i) {
    EXPECT_EQ(again.proposals.waypoints[i][0], first.proposals.waypoints[i][0]);
    EXPECT_EQ(again.proposals.waypoints[i][1], first.proposals.waypoints[i][1]);
  }
}

TEST(agents_Navigator, FollowsSomeoneElsesIntermediateTargetsFirst) {
  const auto l = loadShipped("u_trap");
  const NavigatorCore nav(l.model);
  auto s = master::initialState(l.scene);
  s.waypoint_count = 1;  // the operator's
  s.waypoints[0][0] = 2.4;
  s.waypoints[0][1] = 2.9;
  const auto out = nav.compute(s, agent::Memory{});
  EXPECT_EQ(out.proposals.waypoint_op, 0u);
  EXPECT_EQ(out.proposals.spot_op, 0u);
  s.waypoint_active = 1;  // passed: now the navigator plans
  s.tick = 100;
  const auto after = nav.compute(s, out.memory);
  EXPECT_EQ(after.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
}

// A replan (after a stall the spot is banned; the manikin stands elsewhere) reuses what the
// first plan learnt at the candidates, and gives what a fresh agent gives; a moved target or
// another trunk height is learnt anew.
TEST(agents_Navigator, ReplansReuseTheViewsAtTheirCandidatesAndPlanAsAFreshAgent) {
  const auto l = loadShipped("u_trap");
  const NavigatorCore nav(l.model);
  auto s = master::initialState(l.scene);
  const auto first = nav.plan(s);
  ASSERT_TRUE(first.found) << first.why;
  EXPECT_GT(first.views_queried, 0u);

  auto expectAsFresh = [&](const bb::DynamicState& at, const std::vector<Eigen::Vector2d>& banned,
                           const char* what) {
    const auto again = nav.plan(at, banned);
    const auto fresh = NavigatorCore(l.model).plan(at, banned);
    EXPECT_EQ(again.found, fresh.found) << what;
    EXPECT_EQ(again.spot, fresh.spot) << what;
    EXPECT_EQ(again.route, fresh.route) << what;
    EXPECT_EQ(again.spots_tested, fresh.spots_tested) << what;
    return std::pair{again.views_queried, fresh.views_queried};
  };
  s.x += 0.3;
  s.theta += 0.4;
  const auto [replan, fresh] = expectAsFresh(s, {first.spot}, "stalled, spot banned");
  EXPECT_LT(replan, fresh / 4) << "the candidates' views were queried again";

  auto moved = s;
  moved.target[0] += 0.4;
  moved.target[2] -= 0.3;
  const auto [after_move, fresh_move] = expectAsFresh(moved, {}, "target moved");
  EXPECT_EQ(after_move, fresh_move) << "views at the old target were reused";
  auto raised = moved;
  raised.z += 0.05;
  const auto [after_raise, fresh_raise] = expectAsFresh(raised, {}, "trunk raised");
  EXPECT_EQ(after_raise, fresh_raise) << "views at the old height were reused";
}

TEST(agents_Navigator, SaysWhyWhenNoSpotExistsAndDoesNotRetryEveryTick) {
  // The target sealed inside a closed box: no view anywhere.
  scene::Scene sc = loadShipped("open_room").scene;
  const Eigen::Vector3d g = sc.target_W;
  scene::Obstacle vault;
  vault.name = "vault";
  vault.kind = "box";
  vault.mesh_W =
      mesh::transformed(mesh::makeBox({0.6, 0.6, 0.6}), Eigen::Isometry3d(Eigen::Translation3d(g)));
  sc.obstacles.push_back(std::move(vault));
  const auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  const NavigatorCore nav(model);
  auto s = master::initialState(sc);
  const auto p = nav.plan(s);
  EXPECT_FALSE(p.found);
  EXPECT_FALSE(p.why.empty());
  const auto first = nav.compute(s, agent::Memory{});
  EXPECT_EQ(first.proposals.spot_op, 0u);
  s.tick = 5;
  const auto second = nav.compute(s, first.memory);
  EXPECT_EQ(second.proposals.spot_op, 0u);
  struct Head {  // the first words of the navigator's memory: started, plans
    std::uint32_t started, plans;
  };
  EXPECT_EQ(second.memory.as<Head>().plans, first.memory.as<Head>().plans)
      << "planned again at once";
}

// A target 0.4 m above a ceiling hatch, where the views lie in a band narrower than the grid
// between the neck's extension limit (nearer, the head cannot look up enough) and the hatch edge
// (further, the ceiling hides the target): bench room mix 20240506. The grid alone found no spot
// there and the manikin stood still with the target hidden until the tick limit.
TEST(agents_Navigator, FindsAViewInABandNarrowerThanItsGrid) {
  const DataRoom room("narrow_hatch.json");
  const auto& s = room.start;
  // The band, measured along the ray from the target's floor point through the spot found.
  const NavigatorCore nav(room.model);
  const auto p = nav.plan(s);
  ASSERT_TRUE(p.found) << p.why;
  const Eigen::Vector2d g(room.scene.target_W.x(), room.scene.target_W.y());
  const Eigen::Vector2d dir = (p.spot - g).normalized();
  auto seen = [&](double r) {
    const Eigen::Vector2d q = g + r * dir;
    auto at = task::facingTarget(*room.model, s, q.x(), q.y());
    at.eps = room.scene.cone.min_rad;
    return task::evaluate(*room.model, at, 0, false).solved;
  };
  const double r_spot = (p.spot - g).norm();
  ASSERT_TRUE(seen(r_spot));
  double band = 0;
  for (double r = r_spot - 0.2; r < r_spot + 0.2; r += 0.001) band += seen(r) ? 0.001 : 0.0;
  EXPECT_LT(band, 0.10) << "the view band is as wide as a grid cell: this scene tests nothing";
  // And the default agent set stands there and sees the target.
  const auto r = room.solve(5000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
}

// Bench room clutter 20240535: the manikin starts where the clutter leaves no room to turn round
// in, and none of the seeing spots lies in the region its rotation envelope can reach from there.
// The envelope's grid found no route ("no viewing spot reachable") and the manikin stood still,
// the target hidden, until the tick limit (10,000 ticks).
TEST(agents_Navigator, WalksOutOfAPlaceTooNarrowToTurnRoundIn) {
  const DataRoom room("narrow_start.json");
  const NavigatorCore nav(room.model);
  // Only the narrow-place search runs in parts (a budget of body checks per call: the agent's
  // activations), for the same inputs; then the route.
  int calls = 0;
  const auto p = planToTheEnd(nav, room.start, &calls);
  EXPECT_GT(calls, 1) << "the envelope's grid found a route: this scene tests nothing";
  ASSERT_TRUE(p.found) << p.why;
  EXPECT_FALSE(p.route.empty());
  EXPECT_TRUE(p.route_headings.empty()) << "walking forward sufficed: no heading to give";
  EXPECT_FALSE(p.spot_heading);
  const auto at = task::facingTarget(*room.model, room.start, p.spot.x(), p.spot.y());
  EXPECT_TRUE(task::evaluate(*room.model, at, 0, false).solved)
      << task::evaluate(*room.model, at, 0, false).failed;
  // The default agent set walks the route and sees the target.
  const auto r = room.solve(3000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
}

// Bench room clutter 20240544: walking forward only (the first narrow-place round) the manikin
// reaches no seeing spot, and with side steps but facing the target, or turned spots but walking
// forward, neither (measured). The second round gives a route with a side step and a spot turned
// from the target, with the trunk heading of every leg, and the agents walk it.
TEST(agents_Navigator, SideStepsAndStandsTurnedWhereNeitherAloneReachesAView) {
  const DataRoom room("side_step.json");
  const auto& model = *room.model;
  const NavigatorCore nav(room.model);
  const auto p = planToTheEnd(nav, room.start);
  ASSERT_TRUE(p.found) << p.why;
  ASSERT_EQ(p.route_headings.size(), p.route.size());
  ASSERT_FALSE(p.route.empty());
  bool side_step = false;  // a leg walked with the trunk across its direction
  Eigen::Vector2d from(room.start.x, room.start.y);
  for (std::size_t i = 0; i < p.route.size(); ++i) {
    const Eigen::Vector2d leg = p.route[i] - from;
    const Eigen::Vector2d forward(-std::sin(p.route_headings[i]), std::cos(p.route_headings[i]));
    if (leg.norm() > 0.3 && std::abs(forward.dot(leg.normalized())) < 0.5) side_step = true;
    from = p.route[i];
  }
  EXPECT_TRUE(side_step);
  ASSERT_TRUE(p.spot_heading);
  const auto facing = task::facingTarget(model, room.start, p.spot.x(), p.spot.y());
  EXPECT_GT(std::abs(std::remainder(*p.spot_heading - facing.theta, 2 * M_PI)), 10 * M_PI / 180);
  EXPECT_FALSE(task::evaluate(model, facing, 0, false).solved) << "facing the target would do";
  const auto turned = task::aimedFrom(model, room.start, p.spot.x(), p.spot.y(), *p.spot_heading);
  EXPECT_TRUE(task::evaluate(model, turned, 0, false).solved)
      << task::evaluate(model, turned, 0, false).failed;
  // The default agent set walks it: attraction and the navigator keep the headings given.
  const auto r = room.solve(3000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
}

// Bench room clutter 20250011: once its route is walked, the navigator plans again with no
// intermediate target and the comfort agent moves the spot. The default set comes to rest.
TEST(agents_Navigator, LeavesTheComfortSpotAloneOnceItsRouteIsWalked) {
  const DataRoom room("route_then_comfort.json");
  const NavigatorCore nav(room.model);
  ASSERT_FALSE(nav.plan(room.start).route.empty()) << "this scene tests nothing";
  const auto r = room.solve(3000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
}

// Bench room overhead_hatch 20250049: the neck's pitch limit keeps every aim beyond the task's
// viewing distance; the navigator seeks its spots from where the neck can first aim.
TEST(agents_Navigator, SeeksSpotsBeyondTheViewingDistanceWhereTheNeckCannotAimWithinIt) {
  const DataRoom room("high_hatch.json");
  const auto& model = *room.model;
  const NavigatorCore nav(room.model);
  const auto p = planToTheEnd(nav, room.start);
  ASSERT_TRUE(p.found) << p.why;
  EXPECT_TRUE(p.beyond_viewing_distance);
  const auto at = task::facingTarget(model, room.start, p.spot.x(), p.spot.y());
  EXPECT_GT((task::targetOf(at) - model.eye(at)).norm(), model.params().viewing_max);
  EXPECT_TRUE(task::evaluate(model, at, 0, false).solved)
      << task::evaluate(model, at, 0, false).failed;
  const auto r = room.solve(3000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
  // Where a spot lies within the distance, it is not sought beyond (the shipped hatch).
  const scene::Scene hatch = loadShipped("overhead_hatch").scene;
  const NavigatorCore within(
      std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(hatch)));
  EXPECT_FALSE(within.plan(master::initialState(hatch)).beyond_viewing_distance);
}

// Bench room overhead_hatch 20261227 (seed 20261223): the target, 1.4 m above the eyes, shows
// through the hatch only from nearer than the neck's 45-degree extension can aim at it; there the
// head held at its limit leaves the gaze a fraction of a degree off the target, within the cone.
// No spot the head aims at within its limits sees it, so the navigator takes those (its last
// resort); RRT-Connect found them by sampling.
TEST(agents_Navigator, SeesPastThePitchLimitWhereNothingWithinItDoes) {
  const DataRoom room("limit_hatch.json");
  const auto& model = *room.model;
  const NavigatorCore nav(room.model);
  const auto p = planToTheEnd(nav, room.start);
  // The view the bench's discard check found needs 45.5 degrees of extension: past the limit.
  EXPECT_FALSE(task::headWithinLimits(model, task::facingTarget(model, room.start, 1.028, 4.049)));
  ASSERT_TRUE(p.found) << p.why << " (" << p.spots_tested << " spots)";
  EXPECT_TRUE(p.at_limit);
  const bb::DynamicState at = task::facingTarget(model, room.start, p.spot.x(), p.spot.y());
  EXPECT_FALSE(task::headWithinLimits(model, at)) << "a spot the head can aim at: not the resort";
  const auto r = room.solve(4000);
  EXPECT_TRUE(r.solved) << r.evaluation.failed << " after " << r.ticks << " ticks";
}

TEST(agents_Navigator, BadOptionsAreNamed) {
  auto error = [](const std::vector<std::string>& args) {
    try {
      NavigatorCore::checkOptions(args);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error({"--cell", "0"}).find("--cell must be in [0.02, 1] m, got 0"), std::string::npos);
  EXPECT_NE(error({"--cell", "abc"}).find("--cell needs a number, got 'abc'"), std::string::npos);
  EXPECT_NE(error({"--stall-ticks", "2.5"}).find("--stall-ticks must be an integer"),
            std::string::npos);
  EXPECT_NE(error({"--bogus", "1"}).find("unknown option --bogus"), std::string::npos);
  EXPECT_NE(error({"--off-route"}).find("--off-route needs a value"), std::string::npos);
  EXPECT_EQ(error({"--cell", "0.2", "--stall-ticks", "100", "--off-route", "1"}), "");
}

}  // namespace
}  // namespace mkp::agents
