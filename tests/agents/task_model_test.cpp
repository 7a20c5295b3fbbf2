// mkp::task: the vision cone, the contact model and the solve predicate.
#include "mkp/task/task_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "agent_fixtures.hpp"
#include "mkp/collision/environment_model.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::task {
namespace {

constexpr double kDeg = M_PI / 180.0;

agents::fixtures::ShippedScene load(const std::string& name) {
  return agents::fixtures::loadShipped(name);
}

// A session finds its cached model by this key before it merges anything: it must be the hash
// of the merged inputs the model was built from, obstacles classified on load or not.
TEST(task_Model, TheEnvironmentsKeyIsTheHashOfItsMergedInputs) {
  scene::Scene sc = load("aircraft_trap").scene;
  scene::Obstacle in_code;  // unclassified: both ways classify it
  in_code.name = "lining";
  in_code.mesh_W = mesh::makeBox(Eigen::Vector3d(3, 3, 3));
  sc.obstacles.push_back(in_code);
  scene::Obstacle empty;
  empty.name = "nothing";
  sc.obstacles.insert(sc.obstacles.begin() + 1, empty);
  const auto in = TaskModel::environmentInputs(sc);
  const auto [key, triangles] = TaskModel::environmentHash(sc);
  EXPECT_EQ(triangles, in.mesh_W.triangles.size());
  EXPECT_EQ(key, collision::geometryHash(in.mesh_W, in.obstacle_of_triangle, in.bounds_solid));
  sc.obstacles.back().mesh_W.vertices[0].x() += 1e-6;
  EXPECT_NE(TaskModel::environmentHash(sc).first, key);
  EXPECT_EQ(TaskModel::environmentHash(scene::Scene{}).second, 0u);
}

// One source of defaults: a TaskParams built in code is the task of a scene that gives nothing.
TEST(task_Model, DefaultParamsAreTheSceneDefaults) {
  const TaskParams code;
  const TaskParams file = TaskModel::paramsOf(scene::Scene{});
  EXPECT_EQ(code.stature, file.stature);
  EXPECT_EQ(code.head_limits.alpha_min, file.head_limits.alpha_min);
  EXPECT_EQ(code.head_limits.alpha_max, file.head_limits.alpha_max);
  EXPECT_EQ(code.head_limits.beta_min, file.head_limits.beta_min);
  EXPECT_EQ(code.head_limits.beta_max, file.head_limits.beta_max);
  EXPECT_EQ(code.head_limits.theta_min, file.head_limits.theta_min);
  EXPECT_EQ(code.head_limits.theta_max, file.head_limits.theta_max);
  EXPECT_EQ(code.cone_min, file.cone_min);
  EXPECT_EQ(code.cone_max, file.cone_max);
  EXPECT_EQ(code.cone_facets, file.cone_facets);
  EXPECT_EQ(code.standing_distance, file.standing_distance);
  EXPECT_EQ(code.viewing_min, file.viewing_min);
  EXPECT_EQ(code.viewing_max, file.viewing_max);
}

TEST(task_Model, ConeIsShortenedInFrontOfTheTarget) {
  const Eigen::Vector3d E(0, 0, 1.6), G(0, 2, 1.6);
  const auto c = makeVisionCone(E, G, 0.005, 2 * kDeg, 8);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.height, 2.0 - kMinConeShortening, 1e-12);  // radius below the 2 cm floor
  const auto c2 = makeVisionCone(E, G, 0.05, 2 * kDeg, 8);
  EXPECT_NEAR(c2.height, 1.95, 1e-12);
  EXPECT_FALSE(makeVisionCone(E, E + Eigen::Vector3d(0, 0.01, 0), 0.03, kDeg, 8).valid);
}

TEST(task_Model, ConeVerticesFollowTheMeshLayout) {
  const Eigen::Vector3d E(0.3, -0.2, 1.6), G(1.0, 2.0, 2.1);
  const auto c = makeVisionCone(E, G, 0.03, 3 * kDeg, 8);
  const auto v = coneVertices(E, G, 0.03, 3 * kDeg, 8, coneHelper(c.u_W));
  ASSERT_EQ(v.size(), c.mesh_W.vertices.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_LT((v[i] - c.mesh_W.vertices[i]).norm(), 1e-12) << i;
}

// Support surfaces: a floor panel whose top is exactly under the soles carries the manikin (no
// collision, no contact gradient); a kerb higher than the support tolerance still meets the feet.
TEST(task_Model, FloorPanelUnderTheSolesIsSupportAKerbIsNot) {
  for (const double z : {0.0, 0.35}) {  // on the floor, and on a platform at the trunk's z
    mesh::TriMesh panel = mesh::transformed(
        mesh::makeBox({6, 6, 0.02}),
        Eigen::Isometry3d(Eigen::Translation3d(0, 0, z - 0.01 + 0.004)));  // top 4 mm up
    const TaskModel m(panel, std::vector<std::uint32_t>(panel.triangles.size(), 0), TaskParams{});
    bb::DynamicState s{};
    s.z = z;
    s.delta_pos = 0.01;
    s.delta_or = 0.01;
    EXPECT_TRUE(m.collisionFree(s)) << "z " << z;
    EXPECT_FALSE(m.contact(s).collides()) << "z " << z;
    // A 5 cm kerb just in front of the toes.
    mesh::TriMesh kerb =
        mesh::transformed(mesh::makeBox({1.0, 0.1, 0.05}),
                          Eigen::Isometry3d(Eigen::Translation3d(0, 0.22, z + 0.025)));
    const TaskModel k(kerb, std::vector<std::uint32_t>(kerb.triangles.size(), 0), TaskParams{});
    EXPECT_FALSE(k.collisionFree(s)) << "z " << z;
    const auto members = k.collidingMembers(s);
    EXPECT_FALSE(members.empty());
    for (const auto& name : members) EXPECT_EQ(name.rfind("foot", 0), 0u) << name;
  }
}

TEST(task_Model, FacingTargetAimsTheHeadAtTheTarget) {
  auto l = load("open_room");
  const auto s0 = master::initialState(l.scene);
  const auto s = facingTarget(*l.model, s0, 0.7, -0.3);
  const Eigen::Vector3d u = (targetOf(s) - l.model->eye(s)).normalized();
  EXPECT_GT(l.model->gaze(s).dot(u), std::cos(0.01 * kDeg));
  EXPECT_EQ(s.eps, l.model->params().cone_min);
  EXPECT_TRUE(headWithinLimits(*l.model, s));
}

// The heading at which the eye faces the target is the fixed point of the eye's bearing, which
// moves with the trunk (the eye sits ahead of its axis); near the target the two differ.
TEST(task_Model, EyeFacingHeadingIsTheFixedPointOfTheEyesBearing) {
  auto l = load("open_room");
  const auto s0 = master::initialState(l.scene);
  const auto& man = l.model->manikin();
  auto bearing = [&](const bb::DynamicState& s) {
    const Eigen::Vector3d u = targetOf(s) - man.p_WE(trunkPose(s), headAngles(s));
    return headingToward(u.x(), u.y());
  };
  for (const double r : {0.25, 0.4, 0.7, 1.5}) {
    for (const double a : {0.0, 1.0, 2.5}) {
      auto s = facingTarget(*l.model, s0, s0.target[0] + r * std::cos(a),
                            s0.target[1] + r * std::sin(a));
      s.theta += 0.3;  // turned away
      const auto h = eyeFacingHeading(man, s, 0.1);
      ASSERT_TRUE(h.has_value()) << "r " << r << " a " << a;
      const double moved_by_turn = std::abs(std::remainder(bearing(s) - *h, 2 * M_PI));
      s.theta = *h;
      EXPECT_NEAR(std::remainder(bearing(s) - *h, 2 * M_PI), 0.0, 1e-9) << "r " << r;
      if (r < 0.5) {
        EXPECT_GT(moved_by_turn, 0.01) << "the bearing does not move: tests nothing";
      }
    }
  }
  // On the target's floor point there is nothing to face.
  auto on = s0;
  on.x = s0.target[0];
  on.y = s0.target[1];
  EXPECT_FALSE(eyeFacingHeading(man, on, 0.5).has_value());
}

TEST(task_Model, StartOfTheOpenRoomIsNotStillButOtherwiseFine) {
  auto l = load("open_room");
  auto s = master::initialState(l.scene);
  const auto e = evaluate(*l.model, s, kDefaultStillTicks, true);
  EXPECT_FALSE(e.solved);
  EXPECT_EQ(e.failed, "not_still");
  EXPECT_FALSE(e.evaluated);  // short-circuit: nothing geometric on a moving state
  s.still_ticks = kDefaultStillTicks;
  // The gaze is level, the target 2 m ahead 14 cm below the eyes: the gaze is off by ~4 deg.
  const auto f = evaluate(*l.model, s, kDefaultStillTicks, false);
  EXPECT_TRUE(f.collision_free);
  EXPECT_TRUE(f.target_visible);
  EXPECT_TRUE(f.head_within_limits);
  EXPECT_FALSE(f.gaze_in_cone);
  EXPECT_EQ(f.failed, "gaze_outside_cone");
  // Aim the head: solved.
  const Eigen::Vector3d u_T = targetOf(s) - l.model->eye(s);
  const auto h = manikin::headAnglesToward(u_T);
  for (int i = 0; i < 5; ++i) {  // the eye moves with the head: iterate
    s.alpha = h.alpha;
    s.theta_b = h.theta_b;
    const auto h2 = manikin::headAnglesToward(targetOf(s) - l.model->eye(s));
    s.alpha = h2.alpha;
  }
  const auto g = evaluate(*l.model, s, kDefaultStillTicks, false);
  EXPECT_TRUE(g.solved) << g.failed;
  EXPECT_LT(g.gaze_error_rad, 0.1 * kDeg);
}

TEST(task_Model, WallContactIsACollisionWithAGradientPointingIntoTheWall) {
  auto l = load("open_room");
  auto s = master::initialState(l.scene);
  s.x = 4.9;  // east wall's inner face at x = 5.0
  const auto k = l.model->contact(s);
  EXPECT_TRUE(k.collides());
  EXPECT_GT(k.gradient.x, 0.0);
  EXPECT_FALSE(l.model->collisionFree(s));
  s.still_ticks = 100;
  EXPECT_FALSE(evaluate(*l.model, s, kDefaultStillTicks, false).collision_free);
  const auto members = l.model->collidingMembers(s);
  EXPECT_FALSE(members.empty());
}

TEST(task_Model, MemberInsideAnObstacleIsACollision) {
  auto l = load("aircraft_trap");
  auto s = master::initialState(l.scene);
  s.x = -2.0;  // cart body x [-2.45, -1.55], y [0.475, 1.025], z [0.15, 0.85]: the legs inside it
  s.y = 0.75;
  EXPECT_FALSE(l.model->collisionFree(s));
  EXPECT_TRUE(l.model->contact(s).collides());
}

TEST(task_Model, TargetBehindTheUBottomIsHidden) {
  auto l = load("u_trap");
  auto s = master::initialState(l.scene);
  s.y = 1.9;  // in the pocket, clear of the walls
  ASSERT_TRUE(l.model->collisionFree(s));
  EXPECT_FALSE(l.model->coneFree(s, l.scene.cone.min_rad));
}

TEST(task_Model, LateralShadowOfTheShelfIsShorterOnThePlusXSide) {
  auto l = load("shelf_blocks");
  auto s = master::initialState(l.scene);
  s.y = 1.1;
  const Eigen::Vector3d E = l.model->eye(s);
  const auto sh = lateralShadow(*l.model, E, targetOf(s), {0});  // obstacle 0: the shelf
  ASSERT_TRUE(sh.in_shadow);
  EXPECT_LT(sh.left, 0.0);
  EXPECT_GT(sh.right, 0.0);
  // lateral = z x (+y) = -x: "right" is toward -x, where the shelf extends 0.65 m.
  EXPECT_NEAR(sh.lateral_W.x(), -1.0, 1e-9);
  EXPECT_LT(-sh.left, sh.right);
}

TEST(task_Model, FootprintIsTheConvexHullOfTheObstacleSeenFromAbove) {
  auto l = load("aircraft_trap");
  const auto& env = l.model->environment();
  for (std::size_t o = 0; o < l.model->obstacleCount(); ++o) {
    const auto& hull = l.model->obstacleFootprint(o);
    ASSERT_GE(hull.size(), 3U) << "obstacle " << o;
    auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
      return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    };
    for (std::size_t i = 0; i < hull.size(); ++i) {  // counter-clockwise and strictly convex
      EXPECT_GT(cross(hull[i], hull[(i + 1) % hull.size()], hull[(i + 2) % hull.size()]), 0.0)
          << "obstacle " << o;
    }
    bool on_hull_extreme = false;
    double max_x = -1e300;
    for (auto t : l.model->obstacleTriangles(o)) {
      for (auto v : env.triangle(t)) {
        const Eigen::Vector2d p(env.vertex(v).x(), env.vertex(v).y());
        max_x = std::max(max_x, p.x());
        for (std::size_t i = 0; i < hull.size(); ++i) {  // every vertex inside or on the hull
          EXPECT_GE(cross(hull[i], hull[(i + 1) % hull.size()], p), -1e-12) << "obstacle " << o;
        }
      }
    }
    for (const auto& h : hull) on_hull_extreme |= h.x() == max_x;
    EXPECT_TRUE(on_hull_extreme) << "obstacle " << o;
  }
}

TEST(task_Model, ComfortOfAnUprightHeadIsNeutral) {
  bb::DynamicState s{};
  const auto c = comfortOf(s);
  EXPECT_EQ(c.rula.score, 1);
  EXPECT_EQ(c.iso.verdict, comfort::Iso11226::acceptable);
}

}  // namespace
}  // namespace mkp::task
