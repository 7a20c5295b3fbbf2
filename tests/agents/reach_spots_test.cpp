// Reach spots (mkp/task/reach_spots.hpp) and the three agents that take them: the navigator's
// plan to a reach spot, the posture agent's class and the reach agent's body and arm near one.
#include "mkp/task/reach_spots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>

#include "agent_fixtures.hpp"
#include "mkp/master/master.hpp"
#include "mkp/reach/reach.hpp"
#include "mkp/task/reach_task.hpp"
#include "navigator_core.hpp"
#include "posture_core.hpp"
#include "reach_core.hpp"

namespace mkp::agents {
namespace {

bb::DynamicState reachingFrom(const Eigen::Vector3d& p, double x = 0, double y = 0) {
  return fixtures::reaching(p, 0, x, y);
}

std::shared_ptr<const task::TaskModel> openRoom() {
  return fixtures::loadShipped("open_room").model;
}

TEST(task_ReachPose, APointInFrontAtChestHeightIsReachedStanding) {
  const auto model = openRoom();
  const bb::DynamicState s = reachingFrom({0.1, 0.45, 1.2});
  const auto pose = task::reachPoseAt(*model, s);
  ASSERT_TRUE(pose.has_value());
  EXPECT_EQ(pose->posture(), manikin::Posture::kStand);
  EXPECT_EQ(pose->setting, 0U) << "upright first";
  // The pose is the solve predicate apart from stillness, the hand well within the tolerance.
  EXPECT_TRUE(task::evaluate(*model, pose->state, 0, true).solved);
  const task::HandReach hand = task::handReach(model->manikin(), pose->state);
  EXPECT_LE(hand.distance, 0.25 * s.reach_tolerance);
  EXPECT_EQ(hand.side, pose->side);
  // The trunk stays where it was asked about.
  EXPECT_EQ(pose->state.x, s.x);
  EXPECT_EQ(pose->state.y, s.y);
  EXPECT_EQ(pose->state.theta, s.theta);
}

TEST(task_ReachPose, ALowPointNeedsALowerClassAndAFarOneNone) {
  const auto model = openRoom();
  // A hand's breadth above the floor, a step ahead: no standing or stooping setting reaches it
  // without a member in the floor, or at all.
  const auto low = task::reachPoseAt(*model, reachingFrom({0.1, 0.5, 0.05}));
  ASSERT_TRUE(low.has_value());
  EXPECT_NE(low->posture(), manikin::Posture::kStand);
  EXPECT_TRUE(task::evaluate(*model, low->state, 0, true).solved);
  // Asked for the standing class only: none.
  EXPECT_FALSE(task::reachPoseAt(*model, reachingFrom({0.1, 0.5, 0.05}), manikin::Posture::kStand));
  // Three metres up, or two metres ahead: nothing from here.
  EXPECT_FALSE(task::reachPoseAt(*model, reachingFrom({0.0, 0.4, 3.0})));
  EXPECT_FALSE(task::reachPoseAt(*model, reachingFrom({0.0, 2.0, 1.2})));
  // No reach asked: no pose.
  EXPECT_FALSE(task::reachPoseAt(*model, fixtures::stateWithTarget(0, 0.5, 1.2)));
}

TEST(task_ReachPose, TheNamedHandIsTheOneSolvedAndTheMemoAgrees) {
  const auto model = openRoom();
  bb::DynamicState s = reachingFrom({0.15, 0.45, 1.3});
  s.reach_hand = 1;  // left, on the right of the body
  const auto pose = task::reachPoseAt(*model, s);
  ASSERT_TRUE(pose.has_value());
  EXPECT_EQ(pose->side, manikin::Side::kLeft);
  task::ReachPoseMemo memo;
  const auto again = memo.at(*model, s, std::nullopt);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(std::memcmp(&again->state, &pose->state, sizeof pose->state), 0);
  // The memo answers for other inputs too (its key is every input).
  s.reach[2] = 3.0;
  EXPECT_FALSE(memo.at(*model, s, std::nullopt).has_value());
}

TEST(task_ReachSpots, CandidatesRoundThePointNearestFirstBannedLeftOut) {
  const auto model = openRoom();
  const bb::DynamicState s = reachingFrom({1.0, 1.0, 1.0}, -1.0, -1.0);
  const task::FloorGrid grid = task::floorGridFor(*model, {s.x, s.y}, {1.0, 1.0}, 0.1);
  const Eigen::Vector2d banned(0.5, 0.5);
  const auto spots = task::reachSpotCandidates(*model, s, grid, {s.x, s.y}, {banned}, 0.3);
  ASSERT_FALSE(spots.empty());
  const double radius = task::reachSpotRadius(model->manikin());
  for (std::size_t i = 0; i < spots.size(); ++i) {
    EXPECT_LE((spots[i].p - Eigen::Vector2d(1.0, 1.0)).norm(), radius);
    EXPECT_GT((spots[i].p - banned).norm(), 0.3);
    if (i > 0) {
      EXPECT_GE(spots[i].dist, spots[i - 1].dist);
    }
    // Facing the point.
    const Eigen::Vector2d to = Eigen::Vector2d(1.0, 1.0) - spots[i].p;
    if (to.norm() > 1e-9) {
      EXPECT_NEAR(spots[i].theta, task::headingToward(to.x(), to.y()), 1e-12);
    }
  }
}

/// The reach pose at the navigator's first reach spot in a shipped scene (nullopt when it plans
/// none or no pose holds there).
std::optional<task::ReachPose> poseAtPlannedSpot(const fixtures::ShippedScene& f) {
  NavigatorCore nav(f.model);
  const bb::DynamicState s = master::initialState(f.scene);
  const NavigatorCore::Plan plan = nav.plan(s);
  if (!plan.found || !plan.spot_heading) return std::nullopt;
  bb::DynamicState at = s;
  at.x = plan.spot.x();
  at.y = plan.spot.y();
  at.theta = *plan.spot_heading;
  return task::reachPoseAt(*f.model, at);
}

TEST(agents_NavigatorReach, PlansAReachSpotWhereTheReachPoseHolds) {
  const auto f = fixtures::loadShipped("reach_bolt");
  const auto pose = poseAtPlannedSpot(f);
  ASSERT_TRUE(pose.has_value());
  // The bolt is under a beam, a centimetre off the floor: not standing.
  EXPECT_NE(pose->posture(), manikin::Posture::kStand);
}

TEST(agents_NavigatorReach, SaysWhenNoPlaceReachesThePoint) {
  const auto model = openRoom();
  NavigatorCore nav(model);
  const NavigatorCore::Plan plan = nav.plan(reachingFrom({0.0, 1.0, 3.2}));
  EXPECT_FALSE(plan.found);
  EXPECT_NE(plan.why.find("no place round the reach point"), std::string::npos) << plan.why;
}

/// `s` with the reach spot of its trunk place posted (as the navigator posts it).
bb::DynamicState withSpotHere(bb::DynamicState s) {
  s.spot_set = 1;
  s.spot[0] = s.x;
  s.spot[1] = s.y;
  s.spot_heading_set = 1;
  s.spot_heading = s.theta;
  return s;
}

/// A manikin standing at its posted spot before a point 0.6 m up (a stooped reach in the open
/// room), already in the class of the reach pose found there; and that pose (none: no pose).
struct AtSpot {
  bb::DynamicState s;
  std::optional<task::ReachPose> pose;
};
AtSpot stoopingAtSpot(const task::TaskModel& model) {
  AtSpot at{withSpotHere(reachingFrom({0.1, 0.55, 0.6})), std::nullopt};
  at.pose = task::reachPoseAt(model, task::atSpot(at.s));
  if (at.pose) at.s.posture = static_cast<std::uint32_t>(at.pose->posture());
  return at;
}

TEST(agents_PostureNearASpot, ProposesTheClassOfTheReachPoseThere) {
  const auto model = openRoom();
  PostureCore posture(model);
  const bb::DynamicState s = withSpotHere(reachingFrom({0.1, 0.5, 0.05}));
  const auto pose = task::reachPoseAt(*model, task::atSpot(s));
  ASSERT_TRUE(pose.has_value());
  const agent::Output out = posture.compute(s, agent::Memory{});
  EXPECT_EQ(out.proposals.posture_op, static_cast<std::uint32_t>(bb::PostureOp::kSet));
  EXPECT_EQ(out.proposals.posture, static_cast<std::uint32_t>(pose->posture()));
}

TEST(agents_ReachNearASpot, BendsTowardThePoseAndDoesNotWalk) {
  const auto model = openRoom();
  ReachCore reach(model);
  auto [s, pose] = stoopingAtSpot(*model);
  ASSERT_TRUE(pose.has_value());
  ASSERT_GT(pose->state.trunk_flexion, 0.0) << "a bent body";
  const bb::Contribution c = reach.contribution(s);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  EXPECT_EQ(c.v[bb::kY], 0.0);
  // Toward the pose's flexion and pelvis drop (at most a tenth of a radian and 5 cm a step).
  EXPECT_NEAR(c.v[bb::kTrunkFlexion], std::min(0.1, pose->state.trunk_flexion - s.trunk_flexion),
              1e-12);
  EXPECT_NEAR(c.v[bb::kPelvisDrop], std::min(0.05, pose->state.pelvis_drop - s.pelvis_drop), 1e-12);
  // The arm in joint space to an arm of the pose's way (the hand is far from the point), the
  // way ending at the pose's arm.
  const std::uint32_t k = static_cast<std::uint32_t>(pose->side);
  const auto way = task::wayIn(*model, *pose).arms;
  ASSERT_FALSE(way.empty());
  EXPECT_EQ(way.back(), task::bodyPose(pose->state).armOf(pose->side));
  bool on_way = false;
  for (const manikin::ArmAngles& q : way) {
    bool same = true;
    for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
      same = same && std::abs(s.arm[k][j] + c.v[bb::armDof(k, j)] - q.value(j)) < 1e-12;
    on_way = on_way || same;
  }
  EXPECT_TRUE(on_way);
  // The spot posted but the trunk far from it: no walk either, and no pose taken.
  s.x = -1.0;
  const bb::Contribution far = reach.contribution(s);
  EXPECT_EQ(far.v[bb::kX], 0.0);
  EXPECT_EQ(far.v[bb::kY], 0.0);
}

// Before the spot was posted the nearer hand may have started toward the point; near the spot the
// other arm goes back to the pose's (at rest), which the pose was checked clear with: a hand left
// half raised met the rail of a bench room (reach_rail 20240551) and the run never settled.
TEST(agents_ReachNearASpot, TheOtherArmGoesBackToThePoses) {
  const auto model = openRoom();
  ReachCore reach(model);
  auto [s, pose] = stoopingAtSpot(*model);
  ASSERT_TRUE(pose.has_value());
  const std::uint32_t other = 1 - static_cast<std::uint32_t>(pose->side);
  s.arm[other][0] = 0.8;  // half raised
  s.arm[other][3] = 1.0;
  const bb::Contribution c = reach.contribution(s);
  const manikin::ArmAngles want =
      task::bodyPose(pose->state).armOf(static_cast<manikin::Side>(other));
  EXPECT_EQ(want, manikin::BodyPose{}.armOf(static_cast<manikin::Side>(other)));
  for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
    EXPECT_NEAR(c.v[bb::armDof(other, j)], want.value(j) - s.arm[other][j], 1e-12) << j;
}

TEST(agents_ReachNearASpot, AWayThatStallsGivesWayToStepsOnTheHand) {
  const auto model = openRoom();
  ReachCore reach(model);
  auto [s, pose] = stoopingAtSpot(*model);
  ASSERT_TRUE(pose.has_value());
  agent::Memory memory{};
  // The hand held where it is (the state does not move): no progress for kArmStallTicks.
  for (std::uint64_t t = 0; t <= ReachCore::kArmStallTicks + 1; ++t) {
    s.tick = t;
    memory = reach.compute(s, memory).memory;
  }
  EXPECT_EQ(memory.as<ReachCore::Memory>().by_steps, 1U);
  EXPECT_NE(std::memcmp(reach.compute(s, memory).delta.v, reach.contribution(s).v,
                        sizeof(bb::Contribution::v)),
            0)
      << "steps on the hand, not the way";
  // Another spot: the way again.
  s.spot[0] += 0.1;
  s.x += 0.1;
  memory = reach.compute(s, memory).memory;
  EXPECT_EQ(memory.as<ReachCore::Memory>().by_steps, 0U);
}

TEST(task_WayIn, ArmsClearFromOutsideToThePose) {
  const auto f = fixtures::loadShipped("reach_panel");
  const auto pose = poseAtPlannedSpot(f);
  ASSERT_TRUE(pose.has_value());
  const task::WayIn way_in = task::wayIn(*f.model, *pose);
  const auto& way = way_in.arms;
  ASSERT_FALSE(way.empty());
  EXPECT_EQ(way.back(), task::bodyPose(pose->state).armOf(pose->side));
  ASSERT_TRUE(way_in.from_rest);
  EXPECT_EQ(way.front(), manikin::BodyPose{}.armOf(pose->side));
  const Eigen::Vector3d point = task::reachPointOf(pose->state);
  const Eigen::Vector3d a = *task::approachOf(pose->state);
  double most_out = 0;
  for (std::size_t i = 0; i < way.size(); ++i) {
    // Straight legs between the arms, no longer than the way's node spacing with a margin: an
    // agent moving straight from arm to arm does not cut through what the search slid past.
    if (i > 0) {
      double d2 = 0;
      for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
        d2 += (way[i].value(j) - way[i - 1].value(j)) * (way[i].value(j) - way[i - 1].value(j));
      EXPECT_LE(std::sqrt(d2), 0.12) << "leg " << i;
    }
    manikin::BodyPose b = task::bodyPose(pose->state);
    b.armOf(pose->side) = way[i];
    bb::DynamicState probe = pose->state;
    task::setBodyPose(probe, b);
    EXPECT_FALSE(f.model->armContact(probe, pose->side).collides()) << "arm " << i;
    const double out =
        (point - f.model->manikin().armPoints_W(pose->side, task::trunkPose(probe), b).grasp)
            .dot(a);
    most_out = std::max(most_out, out);
  }
  EXPECT_GT(most_out, 0.1) << "the way passes with the hand out along the approach";
}

/// The navigator's plan in scenes/reach_deep_hole.json (a connector 0.30 m behind a 150 mm access
/// hole, a 1.63 m manikin: reach_hole seed 20240519, which the agents failed before ways walked
/// the trunk in), the reach pose at its spot and that pose's way.
struct DeepHole {
  fixtures::ShippedScene f = fixtures::loadShipped("reach_deep_hole");
  bb::DynamicState start = master::initialState(f.scene);
  NavigatorCore nav{f.model};  // its plan memoised: compute() from `start` posts the same
  NavigatorCore::Plan plan;
  std::optional<task::ReachPose> pose;
  task::WayIn way;
  Eigen::Vector2d u = Eigen::Vector2d::Zero();  // the approach's floor direction
  DeepHole() {
    plan = nav.plan(start);
    if (!plan.found || !plan.spot_heading) return;
    bb::DynamicState at = start;
    at.x = plan.spot.x();
    at.y = plan.spot.y();
    at.theta = *plan.spot_heading;
    pose = task::reachPoseAt(*f.model, at);
    if (pose) way = task::wayIn(*f.model, *pose);
    const Eigen::Vector3d a = task::approachOf(start)->normalized();
    u = Eigen::Vector2d(a.x(), a.y()).normalized();
  }
  /// The pose's state with the trunk `behind` back from the spot along u and the reaching arm
  /// `arm`.
  [[nodiscard]] bb::DynamicState poseWith(double behind, const manikin::ArmAngles& arm) const {
    bb::DynamicState probe = pose->state;
    probe.x -= behind * u.x();
    probe.y -= behind * u.y();
    manikin::BodyPose b = task::bodyPose(probe);
    b.armOf(pose->side) = arm;
    task::setBodyPose(probe, b);
    return probe;
  }
};

// The forearm and hand are about as long as the point is deep: the poses that hold put the arm
// straight along the hole's axis, which no arm motion withdraws with the trunk on the spot. The
// way walks the trunk in: the arm rises to the pose's arm with the trunk back along the axis and
// the hand out of the hole, then the trunk walks straight in.
TEST(task_WayIn, ADeepPointIsReachedByWalkingTheTrunkIn) {
  const DeepHole h;
  ASSERT_TRUE(h.plan.found) << h.plan.why;
  ASSERT_TRUE(h.pose.has_value());
  ASSERT_TRUE(h.way.from_rest);
  ASSERT_GT(h.way.walk_in, 0.0);
  EXPECT_LE(h.way.walk_in, task::kWalkInMax);
  EXPECT_EQ(h.plan.walk_in, h.way.walk_in) << "the navigator's check finds the same walk";
  const Eigen::Vector2d walk_start = task::walkInStart(h.pose->state, h.way.walk_in);
  EXPECT_NEAR((h.plan.spot - walk_start).dot(h.u), h.way.walk_in, 1e-12);
  ASSERT_FALSE(h.plan.route.empty());
  EXPECT_LE((h.plan.route.back() - walk_start).norm(), 1e-12) << "the route ends at its start";
  const manikin::ArmAngles held = task::bodyPose(h.pose->state).armOf(h.pose->side);
  EXPECT_EQ(h.way.arms.front(), manikin::BodyPose{}.armOf(h.pose->side));
  EXPECT_EQ(h.way.arms.back(), held);
  // From rest to the pose's arm at the walk's start, every arm clear, the hand out of the hole
  // at the end (in front of the point by more than the hole is deep).
  for (std::size_t i = 0; i < h.way.arms.size(); ++i)
    EXPECT_TRUE(h.f.model->collisionFree(h.poseWith(h.way.walk_in, h.way.arms[i]))) << "arm " << i;
  const bb::DynamicState risen = h.poseWith(h.way.walk_in, held);
  const Eigen::Vector3d a = task::approachOf(risen)->normalized();
  const Eigen::Vector3d grasp =
      h.f.model->manikin()
          .armPoints_W(h.pose->side, task::trunkPose(risen), task::bodyPose(risen))
          .grasp;
  EXPECT_GT((task::reachPointOf(risen) - grasp).dot(a), 0.30);
  // The walk in with the arm held: clear every centimetre, onto the pose.
  for (double t = h.way.walk_in; t >= 0; t -= 0.01)
    EXPECT_TRUE(h.f.model->collisionFree(h.poseWith(t, held))) << t << " m back";
  EXPECT_TRUE(task::evaluate(*h.f.model, h.poseWith(0, held), 0, true).solved);
}

TEST(task_BehindSpotOnApproach, OnTheLineBehindTheSpotOnly) {
  bb::DynamicState s =
      fixtures::withApproachAndSpot(fixtures::reaching({0.0, 2.0, 1.2}), {0, 1, 0}, 0.0, 1.5);
  s.x = 0.1;
  s.y = 1.0;
  ASSERT_TRUE(task::behindSpotOnApproach(s).has_value());
  EXPECT_NEAR(*task::behindSpotOnApproach(s), 0.5, 1e-12);
  s.x = 0.5;  // aside by more than kNearSpot
  EXPECT_FALSE(task::behindSpotOnApproach(s).has_value());
  s.x = 0.0;
  s.y = 1.5 - task::kWalkInMax - task::kNearSpot - 0.01;  // too far back
  EXPECT_FALSE(task::behindSpotOnApproach(s).has_value());
  s.y = 1.7;  // just past the spot
  EXPECT_NEAR(*task::behindSpotOnApproach(s), -0.2, 1e-12);
  s.reach_approach[0] = 0.0;  // a vertical approach has no floor direction to walk along
  s.reach_approach[1] = 0.2;
  s.reach_approach[2] = 1.0;
  EXPECT_FALSE(task::behindSpotOnApproach(s).has_value());
  s.approach_set = 0;
  EXPECT_FALSE(task::behindSpotOnApproach(s).has_value());
}

// The agents on a way that walks the trunk in: the reach agent raises the arm only with the trunk
// at the walk's start, and the navigator holds the trunk there until the arm holds the pose's.
TEST(agents_WalkIn, TheArmRisesAtTheStartAndTheTrunkWalksInOnceItHolds) {
  const DeepHole h;
  ASSERT_TRUE(h.pose.has_value());
  ASSERT_GT(h.way.walk_in, 0.0);
  const Eigen::Vector2d walk_start = task::walkInStart(h.pose->state, h.way.walk_in);
  const std::uint32_t k = static_cast<std::uint32_t>(h.pose->side);

  // The navigator's proposal, then the blackboard as the master makes it when the trunk has
  // walked its route to the walk's start and turned there.
  const agent::Output posted = h.nav.compute(h.start, agent::Memory{});
  ASSERT_EQ(posted.proposals.spot_op, static_cast<std::uint32_t>(bb::SpotOp::kSet));
  bb::DynamicState s = h.start;
  s.tick = 1;
  const std::uint32_t count = posted.proposals.waypoint_count;
  ASSERT_EQ(count, h.plan.route.size());
  for (std::uint32_t i = 0; i < count; ++i) {
    s.waypoints[i][0] = posted.proposals.waypoints[i][0];
    s.waypoints[i][1] = posted.proposals.waypoints[i][1];
    s.waypoint_headings[i] = posted.proposals.waypoint_headings[i];
  }
  s.waypoint_heading_mask = posted.proposals.waypoint_heading_mask;
  // The route ends at the walk's start, walked facing along its legs: the trunk turns to the
  // spot's heading there, where the plan checked the turn.
  EXPECT_NEAR(
      (Eigen::Vector2d(s.waypoints[count - 1][0], s.waypoints[count - 1][1]) - walk_start).norm(),
      0.0, 1e-9);
  EXPECT_FALSE(bb::headingBit(s.waypoint_heading_mask, count - 1));
  s.waypoint_count = count;
  s.waypoint_active = count;
  s.spot_set = 1;
  s.spot[0] = posted.proposals.spot[0];
  s.spot[1] = posted.proposals.spot[1];
  s.spot_heading_set = 1;
  s.spot_heading = posted.proposals.spot_heading;
  s.x = walk_start.x();
  s.y = walk_start.y();
  s.theta = s.spot_heading;
  s.posture = static_cast<std::uint32_t>(h.pose->posture());
  s.trunk_flexion = h.pose->state.trunk_flexion;
  s.pelvis_drop = h.pose->state.pelvis_drop;

  // Arm at rest at the start: the trunk holds; the reach agent raises the arm along the way.
  const agent::Output waiting = h.nav.compute(s, posted.memory);
  EXPECT_NEAR(waiting.delta.v[bb::kX], 0.0, 1e-9);
  EXPECT_NEAR(waiting.delta.v[bb::kY], 0.0, 1e-9);
  ReachCore reach(h.f.model);
  const bb::Contribution rising = reach.contribution(s);
  double arm_step = 0;
  for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
    arm_step += std::abs(rising.v[bb::armDof(k, j)]);
  EXPECT_GT(arm_step, 0.0);
  EXPECT_EQ(rising.v[bb::kX], 0.0);
  EXPECT_EQ(rising.v[bb::kY], 0.0);

  // Anywhere but the start, the arm at rest waits there: nearer the spot, farther back, aside
  // of the line, not yet turned to the spot's heading, or still on the route.
  const Eigen::Vector2d across(-h.u.y(), h.u.x());
  std::vector<std::pair<const char*, bb::DynamicState>> elsewhere;
  for (const auto& [what, shift] : {std::pair{"ahead", 0.1 * h.u}, std::pair{"back", -0.1 * h.u},
                                    std::pair{"aside", 0.1 * across}}) {
    bb::DynamicState at = s;
    at.x += shift.x();
    at.y += shift.y();
    elsewhere.emplace_back(what, at);
  }
  elsewhere.emplace_back("unturned", s);
  elsewhere.back().second.theta += 0.5;
  elsewhere.emplace_back("on the route", s);
  elsewhere.back().second.waypoint_active = count - 1;
  for (const auto& [what, at] : elsewhere) {
    const bb::Contribution waits = reach.contribution(at);
    for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j)
      EXPECT_NEAR(waits.v[bb::armDof(k, j)], 0.0, 1e-12) << what << ", joint " << j;
  }

  // The arm holds the pose's: the trunk walks in along the approach.
  const manikin::ArmAngles held = task::bodyPose(h.pose->state).armOf(h.pose->side);
  for (std::uint32_t j = 0; j < bb::kArmJointCount; ++j) s.arm[k][j] = held.value(j);
  const agent::Output walking = h.nav.compute(s, posted.memory);
  const Eigen::Vector2d step(walking.delta.v[bb::kX], walking.delta.v[bb::kY]);
  EXPECT_GT(step.dot(h.u), 0.1) << "toward the spot";
  EXPECT_NEAR((step - step.dot(h.u) * h.u).norm(), 0.0, 1e-6) << "straight along the approach";

  // On the way in, the arm nudged off the held one (repulsion at the hole's edge): the walk goes
  // on; without the walk's memory the trunk would go back to the start.
  bb::DynamicState in = s;
  in.tick = 2;
  in.x += 0.1 * h.u.x();
  in.y += 0.1 * h.u.y();
  in.arm[k][0] = held.value(0) + 0.1;
  const agent::Output on = h.nav.compute(in, walking.memory);
  EXPECT_GT(Eigen::Vector2d(on.delta.v[bb::kX], on.delta.v[bb::kY]).dot(h.u), 0.0);
  const agent::Output back = h.nav.compute(in, posted.memory);
  EXPECT_LT(Eigen::Vector2d(back.delta.v[bb::kX], back.delta.v[bb::kY]).dot(h.u), 0.0);
}

// scenes/reach_tight_hole.json: a connector 0.34 m behind a 103 x 105 mm hole. At this trunk place
// (one the navigator's approach-line spots give), every arm the solve puts on the point grazes the
// hole's edge, and the arm beside it passes: reachPoseAt finds it by the slide, and only with it.
TEST(task_ArmSlide, AnArmThatGrazesATightHolesEdgeIsSlidClear) {
  const auto f = fixtures::loadShipped("reach_tight_hole");
  bb::DynamicState at = master::initialState(f.scene);
  at.x = 1.2554133562358227;
  at.y = -4.864242607273761;
  at.theta = -2.0637681735546805;
  ASSERT_FALSE(task::reachPoseAt(*f.model, at, std::nullopt, task::ArmSlide::kNo).has_value())
      << "a solved arm holds here already";
  const auto pose = task::reachPoseAt(*f.model, at);
  ASSERT_TRUE(pose.has_value());
  EXPECT_TRUE(task::evaluate(*f.model, pose->state, 0, true).solved);
  EXPECT_FALSE(f.model->armContact(pose->state, pose->side).collides());
  EXPECT_LE(task::handReach(f.model->manikin(), pose->state).distance, 0.25 * at.reach_tolerance);

  // The same body with the arm as the solve puts it: it meets the edge, by a graze; slid, clear.
  manikin::BodyPose body = task::bodyPose(pose->state);
  body.armOf(pose->side) = manikin::BodyPose{}.armOf(pose->side);
  reach::ReachOptions as_poses;  // the pose search's solve (reach_spots.cpp)
  as_poses.tolerance = 0.004;
  as_poses.angle_tolerance = 0.03;
  as_poses.max_iterations = 150;
  const reach::ArmSolution solved =
      reach::solveArm(f.model->manikin(), pose->side, task::trunkPose(pose->state), body,
                      task::reachPointOf(at), task::approachOf(at), as_poses);
  body.armOf(pose->side) = solved.arm;
  bb::DynamicState grazing = pose->state;
  task::setBodyPose(grazing, body);
  const task::ArmContact graze = f.model->armContact(grazing, pose->side);
  ASSERT_TRUE(graze.collides());
  EXPECT_FALSE(graze.inside);
  const auto slid = task::slideArmClear(*f.model, grazing, pose->side);
  ASSERT_TRUE(slid.has_value());
  EXPECT_EQ(*slid, task::bodyPose(pose->state).armOf(pose->side))
      << "the pose's arm is the slid one";
  const manikin::ArmLimits& lim = manikin::armLimits();
  for (std::size_t j = 0; j < manikin::kArmJoints; ++j) {
    EXPECT_GE(slid->value(j), lim.lo[j]) << j;
    EXPECT_LE(slid->value(j), lim.hi[j]) << j;
  }
  body.armOf(pose->side) = *slid;
  task::setBodyPose(grazing, body);
  EXPECT_FALSE(f.model->armContact(grazing, pose->side).collides());
  // A clear arm is not slid.
  EXPECT_FALSE(task::slideArmClear(*f.model, pose->state, pose->side).has_value());
}

// `at` with `side`'s arm at q, swung sideways by `swing` rad of abduction within its limits: the
// arms through reach_panel's panel that the arm tests probe.
bb::DynamicState withArmSwung(const bb::DynamicState& at, manikin::Side side,
                              const manikin::ArmAngles& q, double swing) {
  manikin::BodyPose b = task::bodyPose(at);
  b.armOf(side) = q;
  b.armOf(side).setValue(
      1, std::clamp(q.value(1) + swing, manikin::armLimits().lo[1], manikin::armLimits().hi[1]));
  bb::DynamicState probe = at;
  task::setBodyPose(probe, b);
  return probe;
}

// armClear is armContact's verdict by early-exit tests: the same on every arm of a way into a
// hole and on arms swung through the panel round it, for both sides (the reaching hand's touch of
// what its point lies on allowed on the reaching side only).
TEST(task_ArmClear, AgreesWithArmContact) {
  const auto f = fixtures::loadShipped("reach_panel");
  const auto pose = poseAtPlannedSpot(f);
  ASSERT_TRUE(pose.has_value());
  const auto way = task::wayIn(*f.model, *pose).arms;
  ASSERT_FALSE(way.empty());
  int clear = 0, blocked = 0;
  for (const manikin::Side side : {manikin::Side::kLeft, manikin::Side::kRight}) {
    for (const manikin::ArmAngles& q : way) {
      for (const double swing : {0.0, 0.6, -0.6}) {
        const bb::DynamicState probe = withArmSwung(pose->state, side, q, swing);
        const bool c = f.model->armClear(probe, side);
        EXPECT_EQ(c, !f.model->armContact(probe, side).collides());
        (c ? clear : blocked) += 1;
      }
    }
  }
  EXPECT_GT(clear, 0);
  EXPECT_GT(blocked, 0) << "some arms meet the panel";
}

// The arm's contact gradient is analytic (each member's twist gradient along the joints it is
// distal to): it agrees with central differences of the length itself wherever the length is
// smooth, for both sides, the reaching hand's touch of its part left out of both.
TEST(task_ArmContact, TheGradientIsTheLengthsDerivativeInTheJoints) {
  const auto f = fixtures::loadShipped("reach_panel");
  const auto pose = poseAtPlannedSpot(f);
  ASSERT_TRUE(pose.has_value());
  const auto way = task::wayIn(*f.model, *pose).arms;
  ASSERT_FALSE(way.empty());
  int samples = 0, agreeing = 0;
  for (const manikin::Side side : {manikin::Side::kLeft, manikin::Side::kRight}) {
    for (const manikin::ArmAngles& q : way) {
      for (const double swing : {0.3, 0.6, -0.3, -0.6}) {
        const bb::DynamicState probe = withArmSwung(pose->state, side, q, swing);
        const manikin::BodyPose b = task::bodyPose(probe);
        const task::ArmContact c = f.model->armContact(probe, side);
        if (!(c.length > 0) || c.inside) continue;
        auto lengthAt = [&](std::size_t j, double dq) {
          manikin::BodyPose moved = b;
          moved.armOf(side).setValue(j, b.armOf(side).value(j) + dq);
          bb::DynamicState s = probe;
          task::setBodyPose(s, moved);
          return f.model->armContact(s, side, /*gradient=*/false).length;
        };
        constexpr double kStep = 1e-6;
        bool all = true;
        for (std::size_t j = 0; j < manikin::kArmJoints; ++j) {
          const double numeric = (lengthAt(j, kStep) - lengthAt(j, -kStep)) / (2 * kStep);
          all = all && std::abs(c.gradient[j] - numeric) <= 1e-3 + 1e-2 * std::abs(numeric);
        }
        samples += 1;
        agreeing += all ? 1 : 0;
      }
    }
  }
  ASSERT_GE(samples, 20) << "arms swung through the panel";
  // A length of a few hundred triangle pairs has kinks (a capsule vertex passing an edge) that a
  // difference step can straddle: nearly all, not all.
  EXPECT_GE(agreeing, samples * 9 / 10) << agreeing << " of " << samples;
}

}  // namespace
}  // namespace mkp::agents
