// Visibility agent: cone width adaptation, gradient steps off an occluder, the shadow slide.
#include <gtest/gtest.h>

#include <cmath>

#include "agent_fixtures.hpp"
#include "mkp/master/master.hpp"
#include "mkp/task/task_model.hpp"
#include "process.hpp"
#include "visibility_core.hpp"

namespace mkp::agents {
namespace {

using fixtures::kDeg;

fixtures::ShippedScene load(const std::string& name) { return fixtures::loadShipped(name); }

// Head aimed at the target.
void aim(const task::TaskModel& m, bb::DynamicState& s) {
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d u_T = manikin::Manikin::X_WT(task::trunkPose(s)).linear().transpose() *
                                (task::targetOf(s) - m.eye(s));
    const auto h = manikin::headAnglesToward(u_T);
    s.alpha = h.alpha;
    s.theta_b = h.theta_b;
  }
}

TEST(agents_Visibility, WidensTheConeWhileTheGazeIsInsideAndTheConeFree) {
  auto f = load("open_room");
  VisibilityCore v(f.model);
  auto s = master::initialState(f.scene);
  aim(*f.model, s);
  const auto c = v.contribution(s);
  EXPECT_NEAR(c.v[bb::kEps], s.delta_or, 1e-12);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  s.eps = f.scene.cone.max_rad;  // at the maximum: hold
  EXPECT_EQ(v.contribution(s).v[bb::kEps], 0.0);
}

TEST(agents_Visibility, ShrinksTheConeWhenTheGazeIsOutside) {
  auto f = load("open_room");
  VisibilityCore v(f.model);
  auto s = master::initialState(f.scene);
  s.eps = 4 * kDeg;
  s.theta_b = 20 * kDeg;  // looking away
  EXPECT_NEAR(v.contribution(s).v[bb::kEps], -s.delta_or, 1e-12);
}

// The eye beside the shelf's +x edge, the axis free, the cone's flank inside the shelf.
TEST(agents_Visibility, ConeWiderThanItsLeastIsNarrowedWithoutMovingTheBody) {
  auto f = load("shelf_blocks");
  VisibilityCore v(f.model);
  auto s = master::initialState(f.scene);
  s.x = 0.45;
  s.y = 1.0;
  aim(*f.model, s);
  s.eps = 6 * kDeg;
  ASSERT_TRUE(f.model->collisionFree(s));
  ASSERT_FALSE(f.model->coneFree(s, s.eps));
  VisibilityCore::Analysis seen;
  const auto c = v.contribution(s, &seen);
  EXPECT_FALSE(seen.axis_blocked);
  EXPECT_NEAR(c.v[bb::kEps], -s.delta_or, 1e-12);
  for (const auto dof : {bb::kX, bb::kY, bb::kTheta, bb::kAlpha, bb::kThetaB})
    EXPECT_EQ(c.v[dof], 0.0) << "dof " << dof;
}

TEST(agents_Visibility, ConeGrazingAnEdgeAtItsLeastMovesOffTheOccluder) {
  auto f = load("shelf_blocks");
  VisibilityCore v(f.model);
  auto s = master::initialState(f.scene);
  s.y = 1.0;
  s.eps = f.scene.cone.min_rad;
  // Nearer the edge than above, where even the narrowest cone's flank enters the shelf.
  bool grazing = false;
  for (double x = 0.45; x > 0.2 && !grazing; x -= 0.001) {
    s.x = x;
    aim(*f.model, s);
    grazing =
        f.model->collisionFree(s) && !f.model->coneFree(s, s.eps) && f.model->coneFree(s, 1e-4);
  }
  ASSERT_TRUE(grazing) << "no pose where only the narrowest cone's flank meets the shelf";
  VisibilityCore::Analysis seen;
  const auto c = v.contribution(s, &seen);
  EXPECT_FALSE(seen.axis_blocked);
  // Moving by the step lowers the criterion (the cone leaves the shelf).
  auto s2 = s;
  s2.x += c.v[bb::kX];
  s2.y += c.v[bb::kY];
  s2.theta += c.v[bb::kTheta];
  s2.alpha += c.v[bb::kAlpha];
  s2.theta_b += c.v[bb::kThetaB];
  VisibilityCore v2(f.model);
  EXPECT_LT(v2.analyze(s2).criterion, seen.criterion);
  EXPECT_GT(c.v[bb::kX], 0.0);  // off the +x edge
}

TEST(agents_Visibility, BlockedAgainstTheOccluderSlidesTowardTheNearerEndOfItsShadow) {
  auto f = load("shelf_blocks");
  VisibilityCore v(f.model);
  auto s = master::initialState(f.scene);
  s.y = 1.2;  // the feet against the shelf's front face
  aim(*f.model, s);
  ASSERT_FALSE(f.model->collisionFree(s));
  VisibilityCore::Analysis seen;
  const auto c = v.contribution(s, &seen);
  EXPECT_TRUE(seen.axis_blocked);
  EXPECT_TRUE(seen.shadow_slide);
  EXPECT_GT(c.v[bb::kX], 0.0);    // the +x end is nearer
  EXPECT_LE(c.v[bb::kY], 1e-12);  // never into the contact
  EXPECT_EQ(c.v[bb::kAlpha], 0.0);
}

TEST(agents_Visibility, HiddenBehindAWideOccluderWhileClearPostsNoMotion) {
  auto f = load("u_trap");
  VisibilityCore v(f.model);
  auto s = master::initialState(f.scene);
  s.y = 1.9;
  aim(*f.model, s);
  VisibilityCore::Analysis seen;
  const auto c = v.contribution(s, &seen);
  EXPECT_TRUE(seen.axis_blocked);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  EXPECT_EQ(c.v[bb::kY], 0.0);
  EXPECT_LT(c.v[bb::kEps], 0.0);
}

}  // namespace
}  // namespace mkp::agents
