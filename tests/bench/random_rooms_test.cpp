// The random-room generators: deterministic for (family, seed), start collision-free, a viewing
// pose that the goal predicate accepts, the family's geometry as documented, and the shipped
// family scenes are what the generator writes for their seed. The fuselage family: open meshes
// classified as surfaces, and its scene file (JSON and OBJ, by --write-scene) loads back to the
// generator's room.
#include "random_rooms.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mkp/master/master.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/task/reach_spots.hpp"
#include "mkp/task/viewing_spots.hpp"
#include "navigator_core.hpp"
#include "ompl_baseline.hpp"
#include "process.hpp"

namespace mkp::bench {
namespace {

TEST(bench_RandomRooms, SameSeedSameRoom) {
  const auto a = makeRandomRoom(7), b = makeRandomRoom(7);
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) GTEST_SKIP() << "seed 7 discarded";
  ASSERT_EQ(a->scene.obstacles.size(), b->scene.obstacles.size());
  for (std::size_t i = 0; i < a->scene.obstacles.size(); ++i) {
    const auto& ma = a->scene.obstacles[i].mesh_W;
    const auto& mb = b->scene.obstacles[i].mesh_W;
    ASSERT_EQ(ma.vertices.size(), mb.vertices.size());
    for (std::size_t k = 0; k < ma.vertices.size(); ++k) EXPECT_EQ(ma.vertices[k], mb.vertices[k]);
  }
  EXPECT_EQ(a->scene.target_W, b->scene.target_W);
  EXPECT_EQ(a->scene.manikin.start_x, b->scene.manikin.start_x);
  EXPECT_EQ(a->scene.manikin.start_y, b->scene.manikin.start_y);
}

TEST(bench_RandomRooms, KeptRoomsStartFreeAndTargetInRange) {
  int kept = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const auto r = makeRandomRoom(seed);
    if (!r) continue;
    ++kept;
    EXPECT_TRUE(r->model->collisionFree(master::initialState(r->scene))) << "seed " << seed;
    EXPECT_GE(r->scene.target_W.z(), 1.0) << "seed " << seed;
    EXPECT_LE(r->scene.target_W.z(), 2.2) << "seed " << seed;
    EXPECT_GE(r->scene.obstacles.size(), 9u);  // 4 walls, the carrier, >= 4 items
  }
  EXPECT_GE(kept, 8);
}

TEST(bench_RandomRooms, SeedsDiffer) {
  std::optional<RandomRoom> a, b;
  for (std::uint64_t s = 1; !a; ++s) a = makeRandomRoom(s);
  for (std::uint64_t s = a->seed + 1; !b; ++s) b = makeRandomRoom(s);
  EXPECT_NE(a->scene.target_W, b->scene.target_W);
}

TEST(bench_RandomRooms, FamilyNamesRoundTrip) {
  for (const auto f : kAllFamilies) EXPECT_EQ(familyFromString(toString(f)), f);
  for (const auto f : kReachFamilies) EXPECT_EQ(familyFromString(toString(f)), f);
  EXPECT_FALSE(familyFromString("clutters").has_value());
}

// Same (family, seed): the same scene file to the byte and the same vertices; another seed: not.
TEST(bench_RandomRooms, EveryFamilyIsDeterministic) {
  for (const auto f : kAllFamilies) {
    SCOPED_TRACE(toString(f));
    const auto a = generateRoom(f, 3), b = generateRoom(f, 3);
    EXPECT_EQ(sceneJson(a), sceneJson(b));
    ASSERT_EQ(a.scene.obstacles.size(), b.scene.obstacles.size());
    for (std::size_t i = 0; i < a.scene.obstacles.size(); ++i) {
      EXPECT_EQ(a.scene.obstacles[i].mesh_W.vertices, b.scene.obstacles[i].mesh_W.vertices);
    }
    EXPECT_EQ(a.discard, b.discard);
    EXPECT_NE(sceneJson(a), sceneJson(generateRoom(f, 4)));
  }
}

// The first kept room of each family: start free, and its witness pose passes the goal predicate
// of the OMPL baseline (checked again here, not taken from the generator). Floor rooms are
// discarded while soles on a top face count as a collision: then the room must be solvable with
// the floor left out (it becomes usable once support lands).
TEST(bench_RandomRooms, EveryFamilyGivesSolvableRooms) {
  for (const auto f : kAllFamilies) {
    SCOPED_TRACE(toString(f));
    bool found = false;
    for (std::uint64_t seed = 1; seed <= 8 && !found; ++seed) {
      const auto r = generateRoom(f, seed);
      if (r.discard == Discard::kKept) {
        const auto s0 = master::initialState(r.scene);
        ASSERT_TRUE(r.model->collisionFree(s0)) << seed;
        ASSERT_TRUE(r.viewing_pose.has_value()) << seed;
        EXPECT_TRUE(OmplBaseline(s0, r.model).goalSatisfied(*r.viewing_pose)) << seed;
        EXPECT_FALSE(OmplBaseline(s0, r.model).goalSatisfied(s0)) << seed << ": solved at start";
        found = true;
      } else if (r.has_floor && r.discard == Discard::kStartCollides) {
        found = r.solvable_without_floor;
      }
    }
    EXPECT_TRUE(found) << "no usable room in seeds 1-8";
  }
}

TEST(bench_RandomRooms, FamilyGeometry) {
  for (const auto f : kAllFamilies) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      SCOPED_TRACE(std::string(toString(f)) + " seed " + std::to_string(seed));
      const auto r = generateRoom(f, seed);
      const auto& m = r.scene.manikin;
      if (r.built == RoomFamily::kClutter) {
        EXPECT_EQ(m.stature, 1.75);
      } else {
        EXPECT_GE(m.stature, 1.55);
        EXPECT_LE(m.stature, 1.95);
      }
      EXPECT_EQ(m.start_z, r.floor_z);
      const bool tiles = std::any_of(r.primitives.begin(), r.primitives.end(),
                                     [](const auto& p) { return p.name.starts_with("floor_"); });
      EXPECT_EQ(r.has_floor, tiles);
      if (r.built == RoomFamily::kFloorPanel) {
        EXPECT_TRUE(tiles);
      }
      for (std::size_t i = 0; i < r.primitives.size(); ++i) {
        const auto [lo, hi] = mesh::bounds(r.scene.obstacles[i].mesh_W);
        if (r.primitives[i].name.starts_with("floor_")) {
          EXPECT_EQ(hi.z(), r.floor_z) << r.primitives[i].name << ": top not exactly under soles";
        } else if (r.built == RoomFamily::kFuselage && r.primitives[i].name == "skin") {
          EXPECT_LT(lo.z(), r.floor_z);  // the floor cuts the skin
          EXPECT_GT(hi.z(), r.floor_z + 2.0);
        } else {
          EXPECT_GE(lo.z(), r.floor_z - 1e-12) << r.primitives[i].name;
        }
      }
      if (r.built == RoomFamily::kOverheadHatch) {
        double underside = 1e9;
        for (std::size_t i = 0; i < r.primitives.size(); ++i) {
          if (r.primitives[i].name.starts_with("ceiling_")) {
            underside = std::min(underside, mesh::bounds(r.scene.obstacles[i].mesh_W).first.z());
          }
        }
        const double c = underside - r.floor_z;
        EXPECT_GE(c, std::max(1.9, m.stature + 0.1) - 1e-9);
        EXPECT_LE(c, 2.4 + 1e-9);
        EXPECT_GT(r.scene.target_W.z() - underside, 0.2);
        EXPECT_LT(r.scene.target_W.z() - underside, 0.6 + 0.15 + 1e-9);
      }
    }
  }
}

// scenes/<family>.json is what --write-scene writes for the seed named in its description, and
// loads back to the generator's geometry.
TEST(bench_RandomRooms, ShippedFamilyScenesAreTheGeneratorsOutput) {
  const std::vector<std::tuple<const char*, RoomFamily, std::uint64_t>> shipped = {
      {"clutter", RoomFamily::kClutter, 1},
      {"wall_gap", RoomFamily::kWallGap, 1},
      {"pocket", RoomFamily::kPocket, 1},
      {"overhead_hatch", RoomFamily::kOverheadHatch, 1},
      {"floor_panel", RoomFamily::kFloorPanel, 4},
      {"reach_hole", RoomFamily::kReachHole, 3},
      {"reach_deep_hole", RoomFamily::kReachHole, 20240519},
      {"reach_tight_hole", RoomFamily::kReachHole, 20240550},
      {"reach_rail", RoomFamily::kReachRail, 1},
      {"reach_beam", RoomFamily::kReachBeam, 1},
      {"see_reach", RoomFamily::kSeeReach, 1},
      {"reach_mix", RoomFamily::kReachMix, 1}};
  for (const auto& [name, family, seed] : shipped) {
    SCOPED_TRACE(name);
    const auto file = testing::sourceDir() / "scenes" / (std::string(name) + ".json");
    std::ifstream in(file);
    ASSERT_TRUE(in.good()) << file;
    std::stringstream text;
    text << in.rdbuf();
    const auto room = generateRoom(family, seed);
    EXPECT_EQ(text.str(), sceneJson(room, name)) << "regenerate: bench_tasks --write-scene "
                                                 << toString(family) << " " << seed << " " << file;
    const auto sc = scene::loadScene(file);
    EXPECT_EQ(sc.name, name);
    EXPECT_LE((sc.target_W - room.scene.target_W).norm(), 1e-12);
    EXPECT_EQ(sc.see_target, room.scene.see_target);
    ASSERT_EQ(sc.reach.has_value(), room.scene.reach.has_value());
    if (sc.reach) {
      EXPECT_LE((sc.reach->xyz_W - room.scene.reach->xyz_W).norm(), 1e-12);
      EXPECT_EQ(sc.reach->has_approach, room.scene.reach->has_approach);
      EXPECT_LE((sc.reach->approach_W - room.scene.reach->approach_W).norm(), 1e-12);
      EXPECT_EQ(sc.reach->hand, room.scene.reach->hand);
    }
    ASSERT_EQ(sc.obstacles.size(), room.scene.obstacles.size());
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const auto& a = sc.obstacles[i].mesh_W.vertices;
      const auto& b = room.scene.obstacles[i].mesh_W.vertices;
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) EXPECT_LE((a[k] - b[k]).norm(), 1e-9);
    }
  }
}

// ---- The reach families ----
// Deterministic; the first kept room of each: a reach task (see_reach: with a target to see), the
// start free and not solved, the witness pose with the hand at the point and the whole predicate
// holding, in a posture class within its limits; reach_mix builds one of the four.
TEST(bench_RandomRooms, ReachFamiliesGiveReachRooms) {
  // One room per family, of the seed its shipped scene is (kept there): a room's goal search is
  // seconds under ASan, and the same seeds' determinism is ShippedFamilyScenesAreTheGenerators-
  // Output's.
  for (const auto f : kReachFamilies) {
    SCOPED_TRACE(toString(f));
    const std::uint64_t seed = f == RoomFamily::kReachHole ? 3 : 1;
    const auto r = generateRoom(f, seed);
    ASSERT_TRUE(r.scene.reach.has_value());
    EXPECT_EQ(r.scene.see_target, r.built == RoomFamily::kSeeReach);
    if (f == RoomFamily::kReachMix) {
      EXPECT_NE(std::find(kReachFamilies.begin(), kReachFamilies.end(), r.built),
                kReachFamilies.end());
      EXPECT_NE(r.built, RoomFamily::kReachMix);
    } else {
      EXPECT_EQ(r.built, f);
    }
    EXPECT_GE(r.scene.manikin.stature, 1.55);
    EXPECT_LE(r.scene.manikin.stature, 1.95);
    ASSERT_EQ(r.discard, Discard::kKept) << "the shipped seed's room is kept";
    const auto s0 = master::initialState(r.scene);
    EXPECT_EQ(s0.reach_set, 1u);
    EXPECT_EQ(s0.reach_only, r.scene.see_target ? 0u : 1u);
    ASSERT_TRUE(r.model->collisionFree(s0));
    const OmplBaseline base(s0, r.model);
    EXPECT_FALSE(base.goalSatisfied(s0)) << "solved at start";
    ASSERT_TRUE(r.viewing_pose.has_value());
    EXPECT_TRUE(base.goalSatisfied(*r.viewing_pose));
    const auto e = task::evaluate(*r.model, *r.viewing_pose, 0, false);
    EXPECT_TRUE(e.reach_asked && e.hand_at_target);
    EXPECT_LE(e.hand.distance, r.scene.reach->tolerance);
    EXPECT_FALSE(r.model->manikin().checkBody(task::bodyPose(*r.viewing_pose)).has_value());
  }
}

// The OMPL baseline plans in the enlarged space of a reach room: RRT-Connect's last state has the
// hand at the point and passes the task's predicate with the still counter satisfied.
TEST(bench_RandomRooms, RrtConnectReachesInAReachRoom) {
  const auto r = generateRoom(RoomFamily::kReachRail, 1);
  ASSERT_EQ(r.discard, Discard::kKept);
  const OmplBaseline base(master::initialState(r.scene), r.model);
  // RRT-Connect stops at its first solution (well under a second in Release); the limit is only
  // a bound against hanging: at 5 s an ASan build on a loaded machine ran out of it.
  const auto res = base.solve(OmplPlanner::kRrtConnect, 60.0, 1);
  ASSERT_TRUE(res.solved) << res.status;
  auto s = res.final_state;
  s.still_ticks = task::kDefaultStillTicks;
  const auto e = task::evaluate(*r.model, s, task::kDefaultStillTicks, false);
  EXPECT_TRUE(e.solved) << e.failed;
  EXPECT_TRUE(e.hand_at_target);
}

// A hand's-width access hole holds from a narrow band of trunk places: the reach spots facing
// along its axis put the forearm on the line, and one of them gives the arm a clear way from rest
// (the joint-space search where the direct ways meet the panel), each arm of it clear. In the
// bench's first hole room the grid's places alone held two poses, neither with a way.
TEST(bench_RandomRooms, AHoleRoomHasAReachSpotWithAWayFromRest) {
  const auto r = generateRoom(RoomFamily::kReachHole, 20240501);
  ASSERT_EQ(r.discard, Discard::kKept);
  const auto s0 = master::initialState(r.scene);
  const Eigen::Vector2d start(s0.x, s0.y), point(s0.reach[0], s0.reach[1]);
  const auto grid = task::floorGridFor(*r.model, start, point, 0.1);
  const Eigen::Vector3d a = *task::approachOf(s0);
  const double along = task::headingToward(a.x(), a.y());
  std::optional<task::ReachPose> found;
  for (const task::ReachSpot& spot : task::reachSpotCandidates(*r.model, s0, grid, start, {}, 0)) {
    if (std::abs(std::remainder(spot.theta - along, 2 * M_PI)) > 1e-9) continue;
    bb::DynamicState at = s0;
    at.x = spot.p.x();
    at.y = spot.p.y();
    at.theta = spot.theta;
    for (int cls = 0; cls < 4 && !found; ++cls) {
      auto pose = task::reachPoseAt(*r.model, at, static_cast<manikin::Posture>(cls));
      if (pose && task::directWay(*r.model, *pose)) found = pose;
    }
    if (found) break;
  }
  ASSERT_TRUE(found.has_value());
  const task::WayIn way = task::wayIn(*r.model, *found);
  ASSERT_TRUE(way.from_rest);
  EXPECT_EQ(way.arms.back(), task::bodyPose(found->state).armOf(found->side));
  for (const manikin::ArmAngles& q : way.arms) {
    manikin::BodyPose b = task::bodyPose(found->state);
    b.armOf(found->side) = q;
    bb::DynamicState probe = found->state;
    task::setBodyPose(probe, b);
    EXPECT_FALSE(r.model->armContact(probe, found->side).collides());
  }
}

// A valve behind a guard rail that only a body standing between the rail and the machine
// reaches (the bench's rail room 20240508: 1.57 m tall, the valve at 1.67 m, 0.47 m behind the
// rail): the navigator's route ends at the mouth of that slot, where the body can turn, and the
// last leg is a straight side step at the spot's heading with the upright body free all along it
// up to the spot, where the reach pose (its trunk bent away from the rail) holds. Without the
// slot's mouth no route reached any of its reach spots.
TEST(bench_RandomRooms, TheNavigatorSideStepsIntoASlotBehindARail) {
  const auto r = generateRoom(RoomFamily::kReachRail, 20240508);
  ASSERT_EQ(r.discard, Discard::kKept);
  const auto s0 = master::initialState(r.scene);
  const agents::NavigatorCore navigator(r.model);
  auto plan = navigator.plan(s0);
  for (int parts = 0; plan.pending && parts < 1000; ++parts) plan = navigator.plan(s0);
  ASSERT_TRUE(plan.found) << plan.why;
  ASSERT_TRUE(plan.spot_heading.has_value());
  ASSERT_FALSE(plan.route.empty());
  const Eigen::Vector2d mouth = plan.route.back();
  EXPECT_GT((plan.spot - mouth).norm(), 0.2) << "a step, not a corner by the spot";
  const Eigen::Vector2d step = plan.spot - mouth;
  const Eigen::Vector2d facing(-std::sin(*plan.spot_heading), std::cos(*plan.spot_heading));
  EXPECT_LT(std::abs(step.normalized().dot(facing)), 0.1) << "sideways";
  for (int k = 0; k < 20; ++k) {
    bb::DynamicState at = s0;
    at.x = mouth.x() + step.x() * k / 20;
    at.y = mouth.y() + step.y() * k / 20;
    at.theta = *plan.spot_heading;
    at.alpha = at.beta = at.theta_b = 0;
    EXPECT_TRUE(r.model->collisionFree(at)) << "step " << k;
  }
  bb::DynamicState at = s0;
  at.x = plan.spot.x();
  at.y = plan.spot.y();
  at.theta = *plan.spot_heading;
  EXPECT_TRUE(task::reachPoseAt(*r.model, at).has_value());
}

// ---- The fuselage family ----

const scene::Obstacle& obstacleNamed(const scene::Scene& sc, const std::string& name) {
  const auto it = std::find_if(sc.obstacles.begin(), sc.obstacles.end(),
                               [&](const scene::Obstacle& o) { return o.name == name; });
  if (it == sc.obstacles.end()) throw std::runtime_error("no obstacle " + name);
  return *it;
}

// An open skin (a surface: nothing is inside it), single-face floor panels at z = 0 inside its
// section, frames above the floor, solid boxes, a small target on a rack at 1.0-1.9 m, a free
// start at least 1.5 m from it; the same room and files for the same seed. And the start is free
// because the skin is a surface: the same room with the skin taken as a solid contains the
// manikin (what every fuselage did before the classification).
TEST(bench_RandomRooms, FuselageRoomsAreOpenSkinsAroundAFreeStart) {
  int kept = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("fuselage seed " + std::to_string(seed));
    const auto r = generateRoom(RoomFamily::kFuselage, seed);
    const auto again = generateRoom(RoomFamily::kFuselage, seed);
    EXPECT_EQ(sceneJson(r), sceneJson(again));
    EXPECT_EQ(sceneObj(r), sceneObj(again));
    EXPECT_FALSE(sceneObj(r).empty());
    EXPECT_EQ(sceneMeshFile(r), r.scene.name + ".obj");
    EXPECT_EQ(r.built, RoomFamily::kFuselage);
    EXPECT_TRUE(r.has_floor);
    EXPECT_EQ(r.floor_z, 0.0);
    const auto& sc = r.scene;
    ASSERT_EQ(sc.obstacles.size(), r.primitives.size());

    const auto& skin = obstacleNamed(sc, "skin");
    EXPECT_EQ(skin.kind, "mesh");
    ASSERT_TRUE(skin.shell_kind.has_value());
    EXPECT_EQ(*skin.shell_kind, mesh::ShellKind::kSurface) << skin.shells;
    EXPECT_EQ(mesh::classifyShells(skin.mesh_W).component_kind.size(), 1u);
    EXPECT_GE(skin.mesh_W.triangles.size(), 2u * 64 * 8);
    EXPECT_LE(skin.mesh_W.triangles.size(), 2u * 128 * 16);
    const auto [lo, hi] = mesh::bounds(skin.mesh_W);
    const double radius = hi.y(), axis_z = 0.5 * (lo.z() + hi.z()), length = hi.x();
    EXPECT_NEAR(-lo.y(), radius, 1e-9);
    EXPECT_GE(radius, 1.9);
    EXPECT_LE(radius, 2.3);
    EXPECT_GE(axis_z, 0.6);
    EXPECT_LE(axis_z, 1.0);
    EXPECT_EQ(lo.x(), 0.0);
    EXPECT_GE(length, 5.0);
    EXPECT_LE(length, 8.0);
    const double half_width = std::sqrt(radius * radius - axis_z * axis_z);  // at z = 0

    int panels = 0;
    for (const auto& o : sc.obstacles) {
      SCOPED_TRACE(o.name);
      ASSERT_TRUE(o.shell_kind.has_value());
      if (o.name.starts_with("floor_")) {
        ++panels;
        EXPECT_EQ(o.kind, "mesh");
        EXPECT_EQ(*o.shell_kind, mesh::ShellKind::kSurface);
        EXPECT_EQ(o.mesh_W.triangles.size(), 2u);
        for (const auto& v : o.mesh_W.vertices) {
          EXPECT_EQ(v.z(), 0.0);
          EXPECT_LT(std::abs(v.y()), half_width - 0.01);
          EXPECT_GE(v.x(), 0.0);
          EXPECT_LE(v.x(), length);
        }
      } else if (o.name.starts_with("frame_")) {
        EXPECT_EQ(*o.shell_kind, mesh::ShellKind::kSurface);
        EXPECT_GE(mesh::bounds(o.mesh_W).first.z(), 0.05 - 1e-9);
      } else if (o.name != "skin") {
        EXPECT_EQ(o.kind, "box");
        EXPECT_EQ(*o.shell_kind, mesh::ShellKind::kSolid);
        for (const auto& v : o.mesh_W.vertices) {  // inside the skin
          EXPECT_LT(std::hypot(v.y(), v.z() - axis_z), radius - 0.1);
        }
      }
    }
    EXPECT_GE(panels, 6);
    EXPECT_LE(panels, 15);
    const std::size_t boxes = static_cast<std::size_t>(std::count_if(
        sc.obstacles.begin(), sc.obstacles.end(), [](const auto& o) { return o.kind == "box"; }));
    EXPECT_GE(boxes, 1u);  // the carrier, and up to five more
    EXPECT_LE(boxes, 6u);

    EXPECT_GE(sc.target_radius, 0.010);
    EXPECT_LE(sc.target_radius, 0.030);
    EXPECT_GE(sc.target_W.z(), 1.0);
    EXPECT_LE(sc.target_W.z(), 1.9);
    EXPECT_GE(sc.manikin.stature, 1.55);
    EXPECT_LE(sc.manikin.stature, 1.95);
    if (r.discard == Discard::kNoStart) continue;
    const Eigen::Vector2d start(sc.manikin.start_x, sc.manikin.start_y);
    EXPECT_GE((start - sc.target_W.head<2>()).norm(), 1.5);
    if (r.discard != Discard::kKept) continue;
    ++kept;
    const auto s0 = master::initialState(sc);
    EXPECT_TRUE(r.model->collisionFree(s0));

    scene::Scene solid_skin = sc;
    for (auto& o : solid_skin.obstacles) {
      if (o.name == "skin") {
        o.solid = true;
        scene::classify(o);
      }
    }
    EXPECT_FALSE(task::TaskModel::fromScene(solid_skin).collisionFree(s0))
        << "a skin taken as a solid should contain the manikin";
  }
  EXPECT_GE(kept, 2);
}

// `bench_tasks --write-scene fuselage SEED FILE` writes FILE and FILE's stem + .obj, byte for
// byte the generator's, and loadScene reads them back to the generator's obstacles (the OBJ
// reader keeps single precision: 1e-6 m), classified alike, with the same target and start.
TEST(bench_RandomRooms, FuselageSceneFileLoadsBackToTheSameRoom) {
  const std::uint64_t seed = 1;
  const testing::TempDir dir;
  const auto file = dir.path() / "cabin.json";
  const auto r = testing::run({(testing::binDir() / "bench_tasks").string(), "--write-scene",
                               "fuselage", std::to_string(seed), file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cabin.obj"), std::string::npos) << r.out;
  const auto room = generateRoom(RoomFamily::kFuselage, seed);
  ASSERT_EQ(room.discard, Discard::kKept);
  EXPECT_EQ(sceneMeshFile(room, "cabin"), "cabin.obj");
  EXPECT_EQ(testing::readFile(file), sceneJson(room, "cabin"));
  EXPECT_EQ(testing::readFile(dir.path() / "cabin.obj"), sceneObj(room));

  const auto sc = scene::loadScene(file);
  EXPECT_EQ(sc.name, "cabin");
  ASSERT_EQ(sc.obstacles.size(), room.scene.obstacles.size());
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const auto& a = sc.obstacles[i];
    const auto& b = room.scene.obstacles[i];
    SCOPED_TRACE(b.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.shell_kind, b.shell_kind) << a.shells << " vs " << b.shells;
    EXPECT_EQ(a.mesh_W.triangles, b.mesh_W.triangles);
    ASSERT_EQ(a.mesh_W.vertices.size(), b.mesh_W.vertices.size());
    double worst = 0;
    for (std::size_t k = 0; k < a.mesh_W.vertices.size(); ++k) {
      worst = std::max(worst, (a.mesh_W.vertices[k] - b.mesh_W.vertices[k]).norm());
    }
    EXPECT_LE(worst, b.kind == "mesh" ? 1e-6 : 1e-9);
  }
  EXPECT_EQ(*obstacleNamed(sc, "skin").shell_kind, mesh::ShellKind::kSurface);
  EXPECT_LE((sc.target_W - room.scene.target_W).norm(), 1e-12);
  EXPECT_EQ(sc.target_radius, room.scene.target_radius);
  EXPECT_EQ(sc.manikin.stature, room.scene.manikin.stature);
  EXPECT_EQ(sc.manikin.start_x, room.scene.manikin.start_x);
  EXPECT_EQ(sc.manikin.start_y, room.scene.manikin.start_y);
  EXPECT_NEAR(sc.manikin.start_theta, room.scene.manikin.start_theta, 1e-12);
  EXPECT_TRUE(task::TaskModel::fromScene(sc).collisionFree(master::initialState(sc)));
}

}  // namespace
}  // namespace mkp::bench
