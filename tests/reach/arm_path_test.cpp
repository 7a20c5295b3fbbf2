// arm_path::plan: a clear way in joint space, found the same every time.
#include "mkp/arm_path/arm_path.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mkp {
namespace {

using manikin::ArmAngles;

double distance(const ArmAngles& a, const ArmAngles& b) {
  double d2 = 0;
  for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
    d2 += (a.value(j) - b.value(j)) * (a.value(j) - b.value(j));
  return std::sqrt(d2);
}

/// A wall in joint space across shoulder flexion 0.6-0.9 rad, with a gap only where the abduction
/// is above 1.2 rad: the straight motion from low to high flexion at low abduction crosses it.
bool clearOfWall(const ArmAngles& q) {
  const bool in_wall = q.value(0) > 0.6 && q.value(0) < 0.9;
  return !in_wall || q.value(1) > 1.2;
}

const ArmAngles kFrom{0.2, 0.3, 0, 0.5, 0, 0, 0};
const ArmAngles kTo{1.4, 0.3, 0, 0.5, 0, 0, 0};

TEST(arm_path_Plan, StraightWhenTheMotionIsClear) {
  const auto path = arm_path::plan(kFrom, kTo, [](const ArmAngles&) { return true; });
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), kFrom);
  EXPECT_EQ(path.back(), kTo);
  EXPECT_EQ(path.size(), 1 + static_cast<std::size_t>(std::ceil(1.2 / 0.05)));
}

TEST(arm_path_Plan, GoesRoundWhatBlocksTheStraightMotion) {
  arm_path::Options options;
  const auto path = arm_path::plan(kFrom, kTo, clearOfWall, options);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), kFrom);
  EXPECT_EQ(path.back(), kTo);
  bool went_round = false;
  for (std::size_t i = 0; i < path.size(); ++i) {
    EXPECT_TRUE(clearOfWall(path[i])) << "arm " << i;
    went_round = went_round || path[i].value(1) > 1.2;
    if (i == 0) continue;
    EXPECT_LE(distance(path[i - 1], path[i]), options.spacing + 1e-9) << "leg " << i;
    // The motion between neighbours is clear too, finer than the planner checked it.
    for (int k = 1; k < 10; ++k) {
      ArmAngles q = path[i - 1];
      for (std::size_t j = 0; j < manikin::kArmJoints; ++j)
        q.setValue(j, path[i - 1].value(j) + (path[i].value(j) - path[i - 1].value(j)) * k / 10);
      EXPECT_TRUE(clearOfWall(q)) << "between " << i - 1 << " and " << i;
    }
  }
  EXPECT_TRUE(went_round);
  // Shortcut, not RRT-Connect's zigzag: within half again the shortest way round (up to the gap,
  // across, down again: about 2.3 rad).
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += distance(path[i - 1], path[i]);
  EXPECT_LT(length, 1.5 * 2.3) << length;
}

// Where only whether a way exists matters (the navigator's check of a candidate spot), the
// search's own path is returned unshortened: the same verdict for far fewer checks.
TEST(arm_path_Plan, AnExistenceCheckFindsAWayWithoutTheShortcutsChecks) {
  std::size_t checks = 0;
  const auto counted = [&](const ArmAngles& q) {
    ++checks;
    return clearOfWall(q);
  };
  const auto shortened = arm_path::plan(kFrom, kTo, counted);
  const std::size_t shortened_checks = checks;
  checks = 0;
  arm_path::Options options;
  options.shorten = false;
  const auto found = arm_path::plan(kFrom, kTo, counted, options);
  ASSERT_FALSE(shortened.empty());
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(found.front(), kFrom);
  EXPECT_EQ(found.back(), kTo);
  for (std::size_t i = 0; i < found.size(); ++i) {
    EXPECT_TRUE(clearOfWall(found[i])) << "arm " << i;
    if (i > 0) {
      EXPECT_LE(distance(found[i - 1], found[i]), options.spacing + 1e-9) << "leg " << i;
    }
  }
  EXPECT_LT(2 * checks, shortened_checks) << checks << " against " << shortened_checks;
}

TEST(arm_path_Plan, TheSameQueryFindsTheSamePath) {
  const auto a = arm_path::plan(kFrom, kTo, clearOfWall);
  const auto b = arm_path::plan(kFrom, kTo, clearOfWall);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST(arm_path_Plan, GivesUpWithinItsBudgetWhenNothingGetsThrough) {
  std::size_t checks = 0;
  const auto closed = [&](const ArmAngles& q) {
    ++checks;
    return !(q.value(0) > 0.6 && q.value(0) < 0.9);  // a wall with no gap
  };
  arm_path::Options options;
  options.max_checks = 500;
  EXPECT_TRUE(arm_path::plan(kFrom, kTo, closed, options).empty());
  // The budget, the two ends and the straight motion's checks, and what one last RRT-Connect
  // iteration adds after the budget is spent (a motion check at resolution over its range).
  EXPECT_LE(checks, options.max_checks + 200) << checks;
  EXPECT_GE(checks, options.max_checks) << "it searched";
}

TEST(arm_path_Plan, NothingFromOrToABlockedArm) {
  const ArmAngles inside{0.7, 0.3, 0, 0.5, 0, 0, 0};
  EXPECT_TRUE(arm_path::plan(inside, kTo, clearOfWall).empty());
  EXPECT_TRUE(arm_path::plan(kFrom, inside, clearOfWall).empty());
}

}  // namespace
}  // namespace mkp
