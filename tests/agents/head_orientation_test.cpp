// Head-orientation agent: aims the gaze, spills over at the limits.
#include <gtest/gtest.h>

#include <cmath>

#include "agent_fixtures.hpp"
#include "head_orientation_core.hpp"

namespace mkp::agents {
namespace {

using fixtures::kDeg;

task::TaskParams params() {
  task::TaskParams p;
  p.head_limits = scene::defaultHeadLimits();  // alpha, beta [-45, 45], theta [-60, 60]
  return p;
}

bb::DynamicState state(double tx, double ty, double tz) {
  return fixtures::stateWithTarget(tx, ty, tz);
}

TEST(agents_HeadOrientation, LooksDownAndLeftAtATargetLowOnTheLeft) {
  HeadOrientationCore h(params());
  const auto c = h.contribution(state(-1.0, 2.0, 1.0));
  EXPECT_GT(c.v[bb::kAlpha], 0.0);   // flexion
  EXPECT_GT(c.v[bb::kThetaB], 0.0);  // to the left
  EXPECT_EQ(c.v[bb::kTheta], 0.0);   // within the limits: the trunk stays
  EXPECT_EQ(c.v[bb::kX], 0.0);
}

TEST(agents_HeadOrientation, AReachAloneBringsTheHeadToRest) {
  HeadOrientationCore h(params());
  bb::DynamicState s = fixtures::reaching({0.4, 0.5, 0.2});  // low beside: it would look down
  s.alpha = 0.3;
  s.beta = -0.1;
  s.theta_b = 0.2;
  const auto c = h.contribution(s);
  EXPECT_EQ(c.v[bb::kAlpha], -0.3);
  EXPECT_EQ(c.v[bb::kBeta], 0.1);
  EXPECT_EQ(c.v[bb::kThetaB], -0.2);
  EXPECT_EQ(c.v[bb::kTheta], 0.0);  // no spill
  EXPECT_EQ(c.v[bb::kX], 0.0);
  EXPECT_EQ(c.v[bb::kY], 0.0);
}

TEST(agents_HeadOrientation, ConvergesOntoTheTarget) {
  HeadOrientationCore h(params());
  auto s = state(0.5, 2.0, 2.0);
  manikin::Manikin m(1.75);
  for (int i = 0; i < 20; ++i) {
    const auto c = h.contribution(s);
    s.alpha += c.v[bb::kAlpha];
    s.theta_b += c.v[bb::kThetaB];
  }
  const Eigen::Vector3d u =
      (task::targetOf(s) - m.p_WE(task::trunkPose(s), task::headAngles(s))).normalized();
  const Eigen::Vector3d y_s = manikin::Manikin::gazeDir_W(task::trunkPose(s), task::headAngles(s));
  EXPECT_LT(std::acos(std::min(1.0, u.dot(y_s))), 0.01 * kDeg);
}

TEST(agents_HeadOrientation, YawBeyondTheLimitTurnsTheTrunk) {
  HeadOrientationCore h(params());
  auto s = state(-2.0, -0.5, 1.6);  // ~104 deg to the left
  s.theta_b = 60 * kDeg;            // at the limit
  const auto c = h.contribution(s);
  EXPECT_NEAR(c.v[bb::kThetaB], 0.0, 1e-12);
  EXPECT_GT(c.v[bb::kTheta], 30 * kDeg);  // the rest, to the left
}

// While the trunk walks at a heading given with its intermediate target, or stands on the spot at
// the spot's heading, the head aims within its limits and spills nothing over into the trunk.
TEST(agents_HeadOrientation, NoSpillOverWhileTheTrunkKeepsAGivenHeading) {
  HeadOrientationCore h(params());
  auto s = state(-2.0, -0.5, 1.6);  // beyond the yaw limit
  s.theta_b = 60 * kDeg;
  s.waypoint_count = 1;
  s.waypoints[0][0] = 1.0;
  s.waypoint_heading_mask = 1;  // heading 0
  EXPECT_EQ(h.contribution(s).v[bb::kTheta], 0.0);
  s.waypoint_heading_mask = 0;  // the point alone: the trunk turns, as before
  EXPECT_GT(h.contribution(s).v[bb::kTheta], 30 * kDeg);
  s.waypoint_active = 1;  // passed; on the spot at its heading
  s.spot_set = 1;
  s.spot_heading_set = 1;
  EXPECT_EQ(h.contribution(s).v[bb::kTheta], 0.0);
  auto high = state(0.0, 0.4, 2.6);  // and no step back
  high.alpha = -45 * kDeg;
  high.spot_set = 1;
  high.spot_heading_set = 1;
  const auto c = h.contribution(high);
  EXPECT_EQ(c.v[bb::kX], 0.0);
  EXPECT_EQ(c.v[bb::kY], 0.0);
  EXPECT_NEAR(c.v[bb::kAlpha], 0.0, 1e-12);  // the head still aims, within its limits
}

TEST(agents_HeadOrientation, PitchBeyondTheLimitStepsBackFromAHighTarget) {
  HeadOrientationCore h(params());
  auto s = state(0.0, 0.4, 2.6);  // ~1 m above the eyes, 0.3 m ahead: 73 deg up
  s.alpha = -45 * kDeg;           // at the extension limit
  const auto c = h.contribution(s);
  EXPECT_NEAR(c.v[bb::kAlpha], 0.0, 1e-12);
  EXPECT_LT(c.v[bb::kY], 0.0);  // step back, away from the target
  EXPECT_NEAR(c.v[bb::kX], 0.0, 1e-9);
}

// At the limit, an excess within half the cone's half-angle is no reason to step back: the gaze
// stays well inside the cone, and stepping back for it made the trunk shuttle for ever between
// head_orientation and attraction under an overhead hatch (bench room overhead_hatch 20240508).
TEST(agents_HeadOrientation, PitchJustBeyondTheLimitWithinTheConeDoesNotStepBack) {
  HeadOrientationCore h(params());
  manikin::Manikin m(1.75);
  const auto stateAt = [&](double elevation_deg) {
    auto s = state(0.0, 0.0, 0.0);
    s.alpha = -45 * kDeg;  // at the extension limit
    s.eps = 1 * kDeg;
    const Eigen::Vector3d eye = m.p_WE(task::trunkPose(s), task::headAngles(s));
    const double e = elevation_deg * kDeg;
    const Eigen::Vector3d g = eye + Eigen::Vector3d(0.0, std::cos(e), std::sin(e));  // ahead: +y
    s.target[0] = g.x();
    s.target[1] = g.y();
    s.target[2] = g.z();
    return s;
  };
  const auto within = h.contribution(stateAt(45.3));  // 0.3 deg beyond, half-angle 1 deg
  EXPECT_EQ(within.v[bb::kX], 0.0);
  EXPECT_EQ(within.v[bb::kY], 0.0);
  const auto beyond = h.contribution(stateAt(46.0));  // 1 deg beyond: more than half the cone
  EXPECT_LT(beyond.v[bb::kY], 0.0);
}

}  // namespace
}  // namespace mkp::agents
