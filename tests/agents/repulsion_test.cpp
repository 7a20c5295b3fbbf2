// Repulsion agent: pushes out of a wall, nothing when clear, full normalized step.
#include <gtest/gtest.h>

#include <cmath>

#include "agent_fixtures.hpp"
#include "mkp/master/master.hpp"
#include "process.hpp"
#include "repulsion_core.hpp"

namespace mkp::agents {
namespace {

fixtures::ShippedScene load(const std::string& name) { return fixtures::loadShipped(name); }

TEST(agents_Repulsion, NothingWhenClear) {
  auto f = load("open_room");
  RepulsionCore r(f.model);
  const auto c = r.contribution(master::initialState(f.scene));
  for (double v : c.v) EXPECT_EQ(v, 0.0);
}

TEST(agents_Repulsion, PushesOutOfTheEastWall) {
  auto f = load("open_room");
  RepulsionCore r(f.model);
  auto s = master::initialState(f.scene);
  s.x = 4.9;
  const auto c = r.contribution(s);
  EXPECT_LT(c.v[bb::kX], 0.0);
  // Along the wall at most as much as out of it (the slide toward the nearer end is 45 deg).
  EXPECT_LE(std::abs(c.v[bb::kY]), std::abs(c.v[bb::kX]) + 1e-12);
  // The step is within Δ: the server applies it as it is.
  const auto n = master::normalize(c, s.delta_pos, s.delta_or);
  for (std::uint32_t i = 0; i < bb::kDofCount; ++i) EXPECT_NEAR(n.v[i], c.v[i], 1e-15);
  EXPECT_GT(std::hypot(c.v[bb::kX], c.v[bb::kY]), 0.5 * s.delta_pos);
  // Only trunk components.
  EXPECT_EQ(c.v[bb::kAlpha], 0.0);
  EXPECT_EQ(c.v[bb::kEps], 0.0);
}

TEST(agents_Repulsion, PushesBackFromTheShelfAndSlidesTowardItsNearerEnd) {
  auto f = load("shelf_blocks");
  RepulsionCore r(f.model);
  auto s = master::initialState(f.scene);
  s.x = 0.1;   // shelf x [-0.65, 0.25]: the +x end is nearer
  s.y = 1.25;  // front face at y = 1.4: the feet and chest cross it
  ASSERT_FALSE(f.model->collisionFree(s));
  const auto c = r.contribution(s);
  EXPECT_LT(c.v[bb::kY], 0.0);
  EXPECT_GT(c.v[bb::kX], 0.0);
}

TEST(agents_Repulsion, NoSlideIntoACorner) {
  auto f = load("u_trap");
  RepulsionCore r(f.model);
  auto s = master::initialState(f.scene);
  s.x = -0.50;  // the left arm 3 cm into the left wall (x = -0.75), the toes into the bottom (y
                // = 2.45)
  s.y = 2.27;
  const auto k = f.model->contact(s);
  ASSERT_TRUE(k.collides());
  const auto c = r.contribution(s);
  // Out of the corner: +x and -y (never further into either wall).
  EXPECT_GE(c.v[bb::kX], -1e-12);
  EXPECT_LE(c.v[bb::kY], 1e-12);
}

}  // namespace
}  // namespace mkp::agents
