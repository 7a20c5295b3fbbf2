// Attraction agent: turns toward the target, approaches, stops at the standing distance.
#include <gtest/gtest.h>

#include <cmath>

#include "agent_fixtures.hpp"
#include "attraction_core.hpp"

namespace mkp::agents {
namespace {

using fixtures::kDeg;

task::TaskParams params() {
  task::TaskParams p;
  p.head_limits = scene::defaultHeadLimits();
  p.standing_distance = 0.5;
  p.cone_min = kDeg;
  p.cone_max = 8 * kDeg;
  return p;
}

bb::DynamicState state(double tx, double ty, double tz) {
  return fixtures::stateWithTarget(tx, ty, tz);
}

TEST(agents_Attraction, TurnsTowardATargetOnTheRightAndApproaches) {
  AttractionCore a(params());
  const auto s = state(3.0, 0.0, 1.5);  // facing +y, target along +x: turn clockwise (theta < 0)
  const auto c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kTheta], -90 * kDeg, 2 * kDeg);
  EXPECT_NEAR(c.v[bb::kX], 3.0 - 0.5, 1e-9);  // raw: the remaining distance
  EXPECT_NEAR(c.v[bb::kY], 0.0, 1e-12);
  EXPECT_EQ(c.v[bb::kAlpha], 0.0);
  EXPECT_EQ(c.v[bb::kEps], 0.0);
}

TEST(agents_Attraction, StopsAtTheStandingDistance) {
  AttractionCore a(params());
  auto s = state(0.0, 0.5, 1.5);
  auto c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kX], 0.0, 1e-12);
  EXPECT_NEAR(c.v[bb::kY], 0.0, 1e-12);
  EXPECT_NEAR(c.v[bb::kTheta], 0.0, 1e-9);
  s.y = 0.3;  // closer than the standing distance: no push back
  c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kY], 0.0, 1e-12);
}

TEST(agents_Attraction, StopsFartherWhenTheTargetIsTooHighForTheNeck) {
  auto p = params();
  p.head_limits.alpha_min = -30 * kDeg;  // can look up 30 deg only
  AttractionCore a(p);
  const auto s = state(0.0, 3.0, 2.6);  // ~1 m above the eyes
  const double d = a.stopDistance(s);
  EXPECT_GT(d, 1.0 / std::tan(29 * kDeg));
  const auto c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kY], 3.0 - d, 1e-9);
}

/// Target at (0, 5, 1.5), one intermediate target at (-2, 0) to the manikin's left.
bb::DynamicState walkingToAWaypoint() {
  auto s = state(0.0, 5.0, 1.5);
  s.waypoints[0][0] = -2.0;
  s.waypoints[0][1] = 0.0;
  s.waypoint_count = 1;
  return s;
}

TEST(agents_Attraction, HeadsForTheActiveWaypoint) {
  AttractionCore a(params());
  auto s = walkingToAWaypoint();
  auto c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kTheta], 90 * kDeg, 1e-9);  // -x is to the left
  EXPECT_NEAR(c.v[bb::kX], -2.0, 1e-12);          // all the way onto it
  s.waypoint_active = 1;                          // passed: back to the target
  c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kY], 4.5, 1e-9);
}

// A heading given with the intermediate target (a sideways step through a gap) or with the
// standing spot is kept while walking there, instead of facing the point or the target; the trunk
// reaches it where it stands before it walks (bb::kAlignedTurn).
TEST(agents_Attraction, KeepsTheTrunkHeadingGivenForTheWaypointOrTheSpot) {
  AttractionCore a(params());
  auto s = walkingToAWaypoint();
  s.waypoint_headings[0] = 0.0;  // facing +y while stepping toward -x
  s.waypoint_heading_mask = 1;
  s.theta = 0.1;
  auto c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kTheta], -0.1, 1e-12);
  EXPECT_NEAR(c.v[bb::kX], -2.0, 1e-12);  // the walk itself is unchanged
  s.theta = 0.5;                          // far from the heading: it turns where it stands first
  c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kTheta], -0.5, 1e-12);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  EXPECT_EQ(c.v[bb::kY], 0.0);
  s.theta = 0.2;
  s.waypoint_active = 1;
  s.spot_set = 1;
  s.spot[0] = 1.0;
  s.spot[1] = 4.0;
  s.spot_heading_set = 1;
  s.spot_heading = 0.25;  // turned from the target; the head makes up
  c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kTheta], 0.25 - 0.2, 1e-12);
  EXPECT_NEAR(c.v[bb::kX], 1.0, 1e-12);
  EXPECT_NEAR(c.v[bb::kY], 4.0, 1e-12);
  s.spot_heading = 0.6;  // turned first there too
  c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kTheta], 0.6 - 0.2, 1e-12);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  s.spot_heading_set = 0;  // no heading: it faces the target from the spot, as before
  c = a.contribution(s);
  EXPECT_GT(std::abs(c.v[bb::kTheta] - 0.4), 0.1);
}

// With a view and a reach along an approach, on the approach's line at or behind the posted spot
// the navigator walks the trunk in (a way that walks it in waits there for the arm): attraction
// turns but does not walk; off that line it walks onto the spot as before.
TEST(agents_Attraction, LeavesTheWalkOnAnApproachsLineToTheNavigator) {
  AttractionCore a(params());
  bb::DynamicState s =
      fixtures::withApproachAndSpot(fixtures::reaching({0.0, 2.0, 1.2}), {0, 1, 0}, 0.0, 1.5);
  s.reach_only = 0;  // the target (the reach point) is to be seen too
  s.spot_heading_set = 1;
  s.spot_heading = 0.0;
  s.y = 1.0;  // 0.5 m behind the spot on the line
  bb::Contribution c = a.contribution(s);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  EXPECT_EQ(c.v[bb::kY], 0.0);
  s.x = 1.0;  // off the line
  c = a.contribution(s);
  EXPECT_NEAR(c.v[bb::kX], -1.0, 1e-12);
  EXPECT_NEAR(c.v[bb::kY], 0.5, 1e-12);
}

}  // namespace
}  // namespace mkp::agents
