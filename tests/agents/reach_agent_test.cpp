// Reach and posture agents: their contributions on their own, and a few ticks of the master with
// them alone (no process, no environment but what the test gives).
#include <gtest/gtest.h>

#include <cmath>

#include "agent_fixtures.hpp"
#include "mkp/master/master.hpp"
#include "mkp/task/reach_task.hpp"
#include "posture_core.hpp"
#include "reach_core.hpp"

namespace mkp::agents {
namespace {

using fixtures::kDeg;

using fixtures::reaching;

/// The open room's task model (a floor and far walls: nothing in reach of the tests' points).
std::shared_ptr<const task::TaskModel> openRoom() {
  return fixtures::loadShipped("open_room").model;
}

const manikin::Manikin& openRoomManikin() {
  static const manikin::Manikin m(scene::kDefaultStature);
  return m;
}

/// The master's limits of a default scene (the arms' and the body's ranges of the manikin).
master::Limits sceneLimits() {
  scene::Scene sc;
  return master::limitsOf(sc);
}

/// Runs the reach agent alone through the master for `ticks` ticks.
void run(const ReachCore& agent, bb::DynamicState& s, int ticks) {
  const master::Limits limits = sceneLimits();
  ASSERT_TRUE(agent.bodyClear(s, task::reachingSide(openRoomManikin(), s)));
  for (int i = 0; i < ticks; ++i) {
    master::Post p;
    p.expected_generation = 1;
    p.arrived = true;
    p.post.tick = s.tick;
    p.post.generation = 1;
    p.post.c = agent.contribution(s);
    master::AgentBook book;
    master::Verdict v;
    master::tick(s, std::span<const master::Post>(&p, 1), std::span<master::AgentBook>(&book, 1),
                 std::span<master::Verdict>(&v, 1), limits);
    ASSERT_TRUE(v.accepted) << v.rejected;
  }
}

TEST(agents_Reach, NothingWithoutAReach) {
  ReachCore agent(openRoom());
  const bb::DynamicState s = fixtures::stateWithTarget(0, 1, 1.5);
  const auto c = agent.contribution(s);
  for (double v : c.v) EXPECT_EQ(v, 0.0);
}

TEST(agents_Reach, TheNearerHandReachesAPointInFrontAtShoulderHeight) {
  ReachCore agent(openRoom());
  const manikin::Manikin m(scene::kDefaultStature);
  // Half an arm ahead of the right shoulder, a little inward.
  const Eigen::Vector3d shoulder =
      m.armPoints_W(manikin::Side::kRight, {0, 0, 0, 0}, manikin::BodyPose{}).shoulder;
  const Eigen::Vector3d p = shoulder + Eigen::Vector3d(-0.05, 0.45, -0.05);
  bb::DynamicState s = reaching(p);
  const auto first = agent.contribution(s);
  // The right arm moves, forward (flexion), the left does not; no walk: the point is in reach.
  EXPECT_GT(first.v[bb::armDof(1, 0)], 0.0);
  for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j) EXPECT_EQ(first.v[bb::armDof(0, j)], 0.0);
  EXPECT_EQ(first.v[bb::kX], 0.0);
  EXPECT_EQ(first.v[bb::kY], 0.0);
  run(agent, s, 400);
  const task::HandReach r = task::handReach(m, s);
  EXPECT_EQ(r.side, manikin::Side::kRight);
  EXPECT_LT(r.distance, 0.005) << "grasp point " << r.distance << " m from the point";
  EXPECT_TRUE(r.reached);
  EXPECT_NEAR(s.x, 0.0, 1e-12);  // the trunk did not move
  EXPECT_NEAR(s.y, 0.0, 1e-12);
  EXPECT_EQ(master::checkBody(s, sceneLimits()), "");
}

TEST(agents_Reach, TheNamedHandReachesEvenOnTheFarSide) {
  ReachCore agent(openRoom());
  const manikin::Manikin m(scene::kDefaultStature);
  bb::DynamicState s = reaching({0.15, 0.45, 1.3}, /*hand=*/1);  // right of the body, left hand
  run(agent, s, 600);
  const task::HandReach r = task::handReach(m, s);
  EXPECT_EQ(r.side, manikin::Side::kLeft);
  EXPECT_TRUE(r.reached) << r.distance;
}

TEST(agents_Reach, BeyondTheArmTheTrunkWalksInTowardThePoint) {
  ReachCore agent(openRoom());
  bb::DynamicState s = reaching({0.2, 2.0, 1.2});
  const auto c = agent.contribution(s);
  // A third of Δ_pos a tick, toward the point.
  EXPECT_NEAR(std::hypot(c.v[bb::kX], c.v[bb::kY]), s.delta_pos / 3, 1e-12);
  EXPECT_GT(c.v[bb::kY], 0.0);
  EXPECT_GT(c.v[bb::kX], 0.0);
  const manikin::Manikin m(scene::kDefaultStature);
  run(agent, s, 1500);
  EXPECT_TRUE(task::handReached(m, s)) << task::handReach(m, s).distance;
  EXPECT_GT(s.y, 1.0);
}

TEST(agents_Reach, ALowPointBendsTheTrunkOnceStoopingIsAllowed) {
  ReachCore agent(openRoom());
  const manikin::Manikin m(scene::kDefaultStature);
  bb::DynamicState s = reaching({0.2, 0.35, 0.45});  // in front: no walk
  s.posture = static_cast<std::uint32_t>(manikin::Posture::kStoop);
  const auto c = agent.contribution(s);
  EXPECT_GT(c.v[bb::kTrunkFlexion], 0.0);
  run(agent, s, 800);
  EXPECT_GT(s.trunk_flexion, 20 * kDeg);
  EXPECT_TRUE(task::handReached(m, s)) << task::handReach(m, s).distance;
  EXPECT_EQ(master::checkBody(s, sceneLimits()), "");
}

TEST(agents_Posture, TheClassFollowsTheHeightOfThePoint) {
  auto f = fixtures::loadShipped("open_room");
  PostureCore agent(f.model);
  const double H = f.model->manikin().stature();
  EXPECT_EQ(agent.askedPosture(fixtures::stateWithTarget(0, 1, 1.2)), manikin::Posture::kStand);
  EXPECT_EQ(agent.askedPosture(reaching({0, 0.5, 1.2})), manikin::Posture::kStand);
  EXPECT_EQ(agent.askedPosture(reaching({0, 0.5, 0.5 * H})), manikin::Posture::kStoop);
  EXPECT_EQ(agent.askedPosture(reaching({0, 0.5, 0.2 * H})), manikin::Posture::kSquat);
  EXPECT_EQ(agent.askedPosture(reaching({0, 0.5, 0.05 * H})), manikin::Posture::kKneel);
}

TEST(agents_Posture, ProposesTheClassAndComesBackUpWithoutAReach) {
  auto f = fixtures::loadShipped("open_room");
  PostureCore agent(f.model);
  bb::DynamicState s = reaching({0, 0.5, 0.3});
  s.tick = 100;
  agent::Output out = agent.compute(s, agent::Memory{});
  EXPECT_EQ(out.proposals.posture_op, static_cast<std::uint32_t>(bb::PostureOp::kSet));
  EXPECT_EQ(out.proposals.posture, static_cast<std::uint32_t>(manikin::Posture::kSquat));
  // Held: no other change for kHoldTicks.
  s.posture = out.proposals.posture;
  s.reach_set = 0;
  s.tick += 1;
  agent::Output held = agent.compute(s, out.memory);
  EXPECT_EQ(held.proposals.posture_op, 0u);
  s.tick += PostureCore::kHoldTicks;
  agent::Output up = agent.compute(s, held.memory);
  EXPECT_EQ(up.proposals.posture_op, static_cast<std::uint32_t>(bb::PostureOp::kSet));
  EXPECT_EQ(up.proposals.posture, static_cast<std::uint32_t>(manikin::Posture::kStand));
}

}  // namespace
}  // namespace mkp::agents
