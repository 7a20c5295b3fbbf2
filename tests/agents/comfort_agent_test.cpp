// The comfort agent and the discomfort measure it ranks by.
#include <gtest/gtest.h>

#include "agent_fixtures.hpp"
#include "comfort_core.hpp"
#include "mkp/comfort/reba.hpp"
#include "mkp/comfort/rula.hpp"
#include "mkp/task/body_comfort.hpp"
#include "mkp/task/reach_spots.hpp"

namespace mkp::agents {
namespace {

using fixtures::kDeg;
using fixtures::loadShipped;

const comfort::HeadRanges kRanges{
    {-60 * kDeg, 45 * kDeg}, {-45 * kDeg, 45 * kDeg}, {-80 * kDeg, 80 * kDeg}};

TEST(comfort_JointDiscomfort, ZeroAtNeutralGrowsWithDeviationExplodesAtTheLimits) {
  EXPECT_NEAR(comfort::jointDiscomfort({0, 0, 0}, kRanges).total, 0.0, 1e-12);
  const double a = comfort::jointDiscomfort({10 * kDeg, 0, 0}, kRanges).total;
  const double b = comfort::jointDiscomfort({20 * kDeg, 0, 0}, kRanges).total;
  EXPECT_GT(a, 0);
  EXPECT_NEAR(b / a, 4.0, 1e-6);  // quadratic in the normalised deviation (limit terms ~0)
  EXPECT_NEAR(a, std::pow(10.0 / 105.0, 2), 1e-9);
  const auto near_limit = comfort::jointDiscomfort({44 * kDeg, 0, 0}, kRanges);
  EXPECT_GT(near_limit.limits, 1e-3);
  EXPECT_GT(near_limit.total, 1e3 * b);
  EXPECT_THROW((void)comfort::jointDiscomfort({0, 0, 0}, {{1, -1}, {-1, 1}, {-1, 1}}),
               std::invalid_argument);
}

TEST(comfort_RankPosture, IsoClassComesBeforeDiscomfort) {
  // 20 deg flexion (acceptable) beats 5 deg of extension (not acceptable unsupported), although
  // its joint-range discomfort is larger.
  const auto flex = comfort::rankPosture({20 * kDeg, 0, 0}, kRanges);
  const auto ext = comfort::rankPosture({-5 * kDeg, 0, 0}, kRanges);
  EXPECT_GT(flex.discomfort, ext.discomfort);
  EXPECT_TRUE(flex.betterThan(ext));
  EXPECT_FALSE(ext.betterThan(flex));
  EXPECT_TRUE(comfort::rankPosture({5 * kDeg, 0, 0}, kRanges).betterThan(flex));
}

/// Standing 0.7 m in front of open_room's target, facing it, the head aimed and settled: the
/// target is seen, but the neck is bent.
struct Settled {
  bb::DynamicState s0, s;
  Eigen::Vector2d p;
};
Settled settledInFront(const fixtures::ShippedScene& l) {
  Settled out;
  out.s0 = master::initialState(l.scene);
  out.p = Eigen::Vector2d(out.s0.target[0], out.s0.target[1]) + Eigen::Vector2d(0, -0.7);
  out.s = task::facingTarget(*l.model, out.s0, out.p.x(), out.p.y());
  out.s.still_ticks = 10;
  return out;
}

/// The agent's activations on one state until it proposes a spot (the search is spread over a
/// few activations) or has searched without finding one; the last output.
agent::Output search(const ComfortCore& agent, bb::DynamicState s, agent::Memory memory = {}) {
  agent::Output out;
  for (int k = 0; k < 8; ++k, ++s.tick) {
    out = agent.compute(s, memory);
    if (out.proposals.spot_op != 0) break;
    memory = out.memory;
  }
  return out;
}

TEST(agents_Comfort, ProposesAMoreComfortableSpotOnlyOnceTheTargetIsSeen) {
  const auto l = loadShipped("open_room");
  const ComfortCore agent(l.model);
  const auto [s0, s, p] = settledInFront(l);
  const auto out = search(agent, s);
  ASSERT_EQ(out.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  const auto here = agent.rankAt(s, s.x, s.y);
  const auto there = agent.rankAt(s, out.proposals.spot[0], out.proposals.spot[1]);
  EXPECT_TRUE(there.valid);
  EXPECT_TRUE(there.betterThan(here));
  // Before the posture has settled, while walking to a spot, or before the target is seen, it
  // says nothing.
  auto moving = s;
  moving.still_ticks = 2;
  EXPECT_EQ(search(agent, moving).proposals.spot_op, 0u);
  auto walking = s;
  walking.spot_set = 1;
  walking.spot[0] = p.x() + 1.0;
  walking.spot[1] = p.y();
  EXPECT_EQ(search(agent, walking).proposals.spot_op, 0u);
  auto unaimed = s;
  unaimed.alpha = unaimed.theta_b = 0;
  unaimed.theta += 1.0;  // looking away
  EXPECT_EQ(search(agent, unaimed).proposals.spot_op, 0u);
}

// A proposed spot the agent set does not reach is given up: the agent proposes the spot it came
// from again (where the posture held) and never that one again.
TEST(agents_Comfort, GivesUpASpotThatIsNotReachedAndGoesBack) {
  const auto l = loadShipped("open_room");
  const ComfortCore agent(l.model);
  auto [s0, s, p] = settledInFront(l);
  s.tick = 100;
  const auto first = search(agent, s);
  ASSERT_EQ(first.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  const Eigen::Vector2d to(first.proposals.spot[0], first.proposals.spot[1]);
  // On the blackboard now; the manikin stays where it was (held in a balance on the way).
  auto stuck = s;
  stuck.spot_set = 1;
  stuck.spot[0] = to.x();
  stuck.spot[1] = to.y();
  stuck.still_ticks = 0;
  stuck.tick = 150;
  const auto waiting = agent.compute(stuck, first.memory);
  EXPECT_EQ(waiting.proposals.spot_op, 0u) << "gave up at once";
  stuck.tick = 100 + 5000;
  const auto back = agent.compute(stuck, waiting.memory);
  ASSERT_EQ(back.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  EXPECT_NEAR(back.proposals.spot[0], p.x(), 1e-12);
  EXPECT_NEAR(back.proposals.spot[1], p.y(), 1e-12);
  // Back on its first spot and settled: it does not propose the spot it gave up.
  auto home = s;
  home.spot_set = 1;
  home.spot[0] = p.x();
  home.spot[1] = p.y();
  home.tick = 5200;
  const auto again = search(agent, home, back.memory);
  if (again.proposals.spot_op == static_cast<std::uint32_t>(bb::SpotOp::kSet)) {
    EXPECT_GT((Eigen::Vector2d(again.proposals.spot[0], again.proposals.spot[1]) - to).norm(),
              0.04);
  }
  // Reached in time, a spot is not given up.
  auto arrived = task::facingTarget(*l.model, s0, to.x(), to.y());
  arrived.spot_set = 1;
  arrived.spot[0] = to.x();
  arrived.spot[1] = to.y();
  arrived.tick = 100 + 5000;
  const auto there = search(agent, arrived, first.memory);
  EXPECT_FALSE(there.proposals.spot_op == static_cast<std::uint32_t>(bb::SpotOp::kSet) &&
               std::abs(there.proposals.spot[0] - p.x()) < 1e-12 &&
               std::abs(there.proposals.spot[1] - p.y()) < 1e-12);
}

/// With a reach: the manikin settled on a spot posted at `q`, in the reach pose there (the pose
/// the posture and reach agents take), the whole task holding.
bb::DynamicState settledReaching(const task::TaskModel& model, const bb::DynamicState& task,
                                 const Eigen::Vector2d& q) {
  bb::DynamicState posted = task;
  posted.spot_set = 1;
  posted.spot[0] = q.x();
  posted.spot[1] = q.y();
  const auto pose = task::reachPoseAt(model, task::atSpot(posted));
  if (!pose) return {};
  bb::DynamicState s = pose->state;
  s.spot_set = 1;
  s.spot[0] = q.x();
  s.spot[1] = q.y();
  s.still_ticks = 10;
  s.tick = 100;
  return s;
}

TEST(agents_Comfort, WithAReachProposesASpotWhoseWholeBodyScoresLower) {
  const auto l = loadShipped("open_room");
  const ComfortCore agent(l.model);
  // A point at hip height, the trunk posted 0.35 m short of its floor point: standing upright,
  // the arm reaches down and forward (RULA 3, action level 2); a step nearer, in the same body
  // setting, the upper arm hangs lower (RULA 2, level 1).
  const Eigen::Vector3d p(0, 1.0, 0.95);
  const bb::DynamicState task = fixtures::reaching(p, 2);
  std::optional<bb::DynamicState> far = settledReaching(*l.model, task, Eigen::Vector2d(0, 0.65));
  ASSERT_TRUE(far->reach_set && task::evaluate(*l.model, *far, 0, true).solved);
  const auto here = task::bodyComfortOf(l.model->manikin(), *far);
  const auto out = search(agent, *far);
  ASSERT_EQ(out.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet))
      << "RULA " << here.rula.grand << " REBA " << here.reba.final_score << " at y " << far->y;
  const Eigen::Vector2d to(out.proposals.spot[0], out.proposals.spot[1]);
  const auto there = agent.reachRankAt(*far, to.x(), to.y());
  ASSERT_TRUE(there.valid);
  EXPECT_TRUE(comfort::rulaActionLevel(there.rula) < comfort::rulaActionLevel(here.rula.grand) ||
              comfort::rebaRiskLevel(there.reba) < comfort::rebaRiskLevel(here.reba.final_score))
      << "RULA " << here.rula.grand << " -> " << there.rula << ", REBA " << here.reba.final_score
      << " -> " << there.reba;
  EXPECT_TRUE(agent.clearReachWalk(*far, Eigen::Vector2d(far->x, far->y), to,
                                   agent.reachRankAt(*far, far->x, far->y).setting));

  // Not before the whole task holds, nor with an approach (an arm in a hole stays put).
  auto short_of_it = *far;
  short_of_it.reach[2] += 0.1;  // the hand now 10 cm from its point
  EXPECT_EQ(search(agent, short_of_it).proposals.spot_op, 0u);
  auto along = *far;
  along.approach_set = 1;
  along.reach_approach[0] = 0;
  along.reach_approach[1] = 1;
  along.reach_approach[2] = 0;
  EXPECT_EQ(search(agent, along).proposals.spot_op, 0u);
}

// Spot after spot, as the agent set would take them, the proposals end: each is strictly better
// by RULA, REBA or the neck's ISO class, never by the joint-range discomfort alone.
TEST(agents_Comfort, WithAReachTheProposalsClimbToAnEnd) {
  const auto l = loadShipped("open_room");
  const ComfortCore agent(l.model);
  const Eigen::Vector3d p(0, 1.0, 0.95);
  const bb::DynamicState task = fixtures::reaching(p, 2);
  // Climb as the agent set would, then nothing more is proposed from the last spot.
  bb::DynamicState s = settledReaching(*l.model, task, Eigen::Vector2d(0, 0.65));
  ASSERT_TRUE(s.reach_set);
  int moves = 0;
  for (; moves < 10; ++moves) {
    const auto out = search(agent, s);
    if (out.proposals.spot_op == 0) break;
    s = settledReaching(*l.model, task,
                        Eigen::Vector2d(out.proposals.spot[0], out.proposals.spot[1]));
    ASSERT_TRUE(s.reach_set);
  }
  EXPECT_GE(moves, 1);
  EXPECT_LT(moves, 10) << "the ranking climbs to an end";
}

TEST(agents_Comfort, KeepsTheTasksViewingDistance) {
  auto l = loadShipped("open_room");
  l.scene.viewing_min = 0.5;
  l.scene.viewing_max = 0.9;
  const auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(l.scene));
  const ComfortCore agent(model);
  const auto s0 = master::initialState(l.scene);
  const Eigen::Vector2d g(s0.target[0], s0.target[1]);
  auto s = task::facingTarget(*model, s0, g.x(), g.y() - 0.6);
  s.still_ticks = 10;  // settled
  // Climb the ranking spot after spot, as the agent set would.
  for (int k = 0; k < 30; ++k) {
    const auto out = search(agent, s);
    if (out.proposals.spot_op == 0) break;
    s = task::facingTarget(*model, s, out.proposals.spot[0], out.proposals.spot[1]);
  }
  const double d_eye = (task::targetOf(s) - model->eye(s)).norm();
  EXPECT_GE(d_eye, 0.5 - 1e-9);
  EXPECT_LE(d_eye, 0.9 + 1e-9);
}

}  // namespace
}  // namespace mkp::agents
