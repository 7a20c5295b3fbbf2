// The random-room generators: deterministic for (family, seed), start collision-free, a viewing
// pose that the goal predicate accepts, the family's geometry as documented, and the shipped
// family scenes are what the generator writes for their seed.
#include "random_rooms.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "mkp/master/master.hpp"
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
      {"floor_panel", RoomFamily::kFloorPanel, 4}};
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
    ASSERT_EQ(sc.obstacles.size(), room.scene.obstacles.size());
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const auto& a = sc.obstacles[i].mesh_W.vertices;
      const auto& b = room.scene.obstacles[i].mesh_W.vertices;
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) EXPECT_LE((a[k] - b[k]).norm(), 1e-9);
    }
  }
}

}  // namespace
}  // namespace mkp::bench
