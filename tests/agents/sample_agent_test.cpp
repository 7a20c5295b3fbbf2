// The sample agent in-process: its options, its proposal, its memory.
#include <gtest/gtest.h>

#include "route_scout_core.hpp"

namespace mkp::sample {
namespace {

TEST(agents_RouteScout, ProposesTheRouteOnceAndRemembersIt) {
  const RouteScout scout(RouteScout::parse({"--", "--route", "1,2;-0.5,3", "--cone", "4"}));
  bb::DynamicState s{};
  s.tick = 12;
  const agent::Output first = scout.compute(s, agent::Memory{});
  EXPECT_EQ(first.proposals.waypoint_op, static_cast<std::uint32_t>(bb::WaypointOp::kReplace));
  ASSERT_EQ(first.proposals.waypoint_count, 2u);
  EXPECT_EQ(first.proposals.waypoints[1][0], -0.5);
  EXPECT_EQ(first.proposals.waypoints[1][1], 3.0);
  EXPECT_EQ(first.proposals.cone_request, 1u);
  EXPECT_NEAR(first.proposals.cone_eps, 4 * M_PI / 180, 1e-15);
  const auto remembered = first.memory.as<RouteScout::Remembered>();
  EXPECT_EQ(remembered.proposed, 1u);
  EXPECT_EQ(remembered.at_tick, 12u);
  s.tick = 13;
  const agent::Output second = scout.compute(s, first.memory);
  EXPECT_EQ(second.proposals.waypoint_op, 0u);
  EXPECT_EQ(second.proposals.cone_request, 0u);
  for (double v : second.delta.v) EXPECT_EQ(v, 0.0);
}

TEST(agents_RouteScout, BadOptionsAreNamed) {
  EXPECT_THROW((void)RouteScout::parse({"--route", "1;2"}), std::invalid_argument);
  EXPECT_THROW((void)RouteScout::parse({"--route", "1,x"}), std::invalid_argument);
  EXPECT_THROW((void)RouteScout::parse({"--speed", "3"}), std::invalid_argument);
  try {
    (void)RouteScout::parse({"--cone"});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--cone needs a value");
  }
}

}  // namespace
}  // namespace mkp::sample
