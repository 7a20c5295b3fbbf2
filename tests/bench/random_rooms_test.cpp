// The random-room generator: deterministic for a seed, start collision-free, target in range.
#include "random_rooms.hpp"

#include <gtest/gtest.h>

#include "mkp/master/master.hpp"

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
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto r = makeRandomRoom(seed);
    if (!r) continue;
    ++kept;
    EXPECT_TRUE(r->model->collisionFree(master::initialState(r->scene))) << "seed " << seed;
    EXPECT_GE(r->scene.target_W.z(), 1.0) << "seed " << seed;
    EXPECT_LE(r->scene.target_W.z(), 2.2) << "seed " << seed;
    EXPECT_GE(r->scene.obstacles.size(), 9u);  // 4 walls, the carrier, >= 4 items
  }
  EXPECT_GE(kept, 10);
}

TEST(bench_RandomRooms, SeedsDiffer) {
  std::optional<RandomRoom> a, b;
  for (std::uint64_t s = 1; !a; ++s) a = makeRandomRoom(s);
  for (std::uint64_t s = a->seed + 1; !b; ++s) b = makeRandomRoom(s);
  EXPECT_NE(a->scene.target_W, b->scene.target_W);
}

}  // namespace
}  // namespace mkp::bench
