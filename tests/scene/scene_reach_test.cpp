// Reach tasks: "reach": {"xyz", "hand", "tolerance", "approach", "part"} beside or instead of
// "target". Defaults, the normalised approach, a reach alone (nothing to see, the target fields
// filled from it), both, a reach on a part, the writer's round trip, and one line naming the file
// and the field for every bad value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "bracket_nut_obstacles.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr const char* kObstacles = test_scenes::kBracketNutObstacles;

class scene_Reach : public ::testing::Test {
 protected:
  /// A scene of kObstacles with `tail` (top-level keys, e.g. `"reach": {...}`) after them.
  fs::path write(const std::string& tail) const {
    const fs::path p = dir_ / "scene.json";
    std::ofstream(p) << R"({"obstacles": [)" << kObstacles << "]" << (tail.empty() ? "" : ", ")
                     << tail << "}";
    return p;
  }
  Scene reach(const std::string& reach) const { return loadScene(write(R"("reach": )" + reach)); }
  /// Expects one line "<file>: <field>: ..." for the scene with `tail`; returns it.
  std::string errorOf(const std::string& tail, const std::string& field) const {
    const fs::path p = write(tail);
    try {
      (void)loadScene(p);
    } catch (const SceneError& e) {
      const std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(p.string() + ": " + field + ": ")) << msg;
      EXPECT_THAT(msg, Not(HasSubstr("\n"))) << msg;
      return msg;
    }
    ADD_FAILURE() << "accepted " << tail;
    return {};
  }
  std::string reachError(const std::string& reach, const std::string& field) const {
    return errorOf(R"("reach": )" + reach, field);
  }
  mkp::testing::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

TEST_F(scene_Reach, ADefaultReachAloneNeedsNothingSeenAndFillsTheTarget) {
  const Scene s = reach(R"({"xyz": [0.2, 0.9, 1.3]})");
  ASSERT_TRUE(s.reach.has_value());
  EXPECT_EQ(s.reach->xyz_W, Eigen::Vector3d(0.2, 0.9, 1.3));
  EXPECT_EQ(s.reach->hand, Hand::kEither);
  EXPECT_EQ(s.reach->tolerance, kDefaultReachTolerance);
  EXPECT_EQ(kDefaultReachTolerance, 0.02);
  EXPECT_FALSE(s.reach->has_approach);
  EXPECT_EQ(s.reach->approach_W, Eigen::Vector3d::Zero());
  EXPECT_TRUE(s.reach->part.empty());
  EXPECT_FALSE(s.see_target);
  // The point of interest of the code that needs one: the reach point, the default radius.
  EXPECT_EQ(s.target_W, Eigen::Vector3d(0.2, 0.9, 1.3));
  EXPECT_EQ(s.target_radius, kDefaultTargetRadius);
  EXPECT_TRUE(s.target_part.empty());
  EXPECT_THAT(s.notes, Contains("reach: either hand to (0.2000, 0.9000, 1.3000) m within 0.0200 m; "
                                "no target: nothing need be seen"));
}

TEST_F(scene_Reach, EveryFieldIsReadAndTheApproachNormalised) {
  const Scene s = reach(
      R"({"xyz": [0, 0.98, 1.25], "hand": "left", "tolerance": 0.05, "approach": [0, 3, 4]})");
  ASSERT_TRUE(s.reach.has_value());
  EXPECT_EQ(s.reach->hand, Hand::kLeft);
  EXPECT_DOUBLE_EQ(s.reach->tolerance, 0.05);
  EXPECT_TRUE(s.reach->has_approach);
  EXPECT_NEAR((s.reach->approach_W - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
  EXPECT_THAT(s.notes,
              Contains(HasSubstr("left hand to (0.0000, 0.9800, 1.2500) m within 0.0500 m, "
                                 "approach (0.0000, 0.6000, 0.8000)")));
  EXPECT_EQ(reach(R"({"xyz": [0, 0.98, 1.25], "hand": "right"})").reach->hand, Hand::kRight);
  EXPECT_EQ(reach(R"({"xyz": [0, 0.98, 1.25], "hand": "either"})").reach->hand, Hand::kEither);
  // The range's upper end is allowed.
  EXPECT_EQ(reach(R"({"xyz": [0, 0.98, 1.25], "tolerance": 0.5})").reach->tolerance, 0.5);
}

TEST_F(scene_Reach, TinyAndHugeApproachesNormaliseToUnitVectors) {
  // A plain norm would give 0 (squares underflow) and inf (squares overflow) here.
  for (const char* a : {"[1e-200, 1e-200, 0]", "[1e308, 1e308, 0]", "[5e-324, 0, 0]"}) {
    SCOPED_TRACE(a);
    const Scene s = reach(std::string(R"({"xyz": [0, 0.9, 1], "approach": )") + a + "}");
    ASSERT_TRUE(s.reach->has_approach);
    EXPECT_NEAR(s.reach->approach_W.norm(), 1.0, 1e-12);
    EXPECT_GT(s.reach->approach_W.x(), 0.0);
  }
}

TEST_F(scene_Reach, ATargetAloneIsTodaysTask) {
  const Scene s = loadScene(write(R"("target": {"xyz": [0, 0.5, 1]})"));
  EXPECT_FALSE(s.reach.has_value());
  EXPECT_TRUE(s.see_target);
  EXPECT_EQ(s.target_W, Eigen::Vector3d(0, 0.5, 1));
  EXPECT_THAT(s.notes, Not(Contains(HasSubstr("reach"))));
}

TEST_F(scene_Reach, BothKeepTheirOwnPoints) {
  const Scene s = loadScene(write(
      R"("target": {"xyz": [0, 0.5, 1.6], "radius": 0.04}, "reach": {"xyz": [0.05, 0.98, 1.25]})"));
  EXPECT_TRUE(s.see_target);
  ASSERT_TRUE(s.reach.has_value());
  EXPECT_EQ(s.target_W, Eigen::Vector3d(0, 0.5, 1.6));
  EXPECT_EQ(s.target_radius, 0.04);
  EXPECT_EQ(s.reach->xyz_W, Eigen::Vector3d(0.05, 0.98, 1.25));
  EXPECT_THAT(s.notes,
              Contains("reach: either hand to (0.0500, 0.9800, 1.2500) m within 0.0200 m"));
}

TEST_F(scene_Reach, OnAPartWithoutAPointTheTargetsRuleChoosesIt) {
  const Scene s = reach(R"({"part": "*nut", "hand": "right"})");
  ASSERT_TRUE(s.reach.has_value());
  EXPECT_EQ(s.reach->part, "bay/nut");
  // The nut's open face (y = 0.987), not the one on the bracket: as target.part chooses.
  EXPECT_NEAR((s.reach->xyz_W - Eigen::Vector3d(0.05, 0.987, 1.25)).norm(), 0.0, 1e-9);
  EXPECT_EQ(s.target_W, s.reach->xyz_W);
  EXPECT_EQ(s.target_radius, kDefaultTargetRadius);  // nothing is seen: no radius from the part
  EXPECT_THAT(s.notes, Contains(HasSubstr("on part 'bay/nut' (the centre of its largest face seen "
                                          "from open space); no target")));
  const Scene given = reach(R"({"part": "bay/nut", "xyz": [0.05, 0.986, 1.255]})");
  EXPECT_EQ(given.reach->xyz_W, Eigen::Vector3d(0.05, 0.986, 1.255));
  EXPECT_EQ(given.reach->part, "bay/nut");
}

TEST_F(scene_Reach, TheWriterGivesWhatTheReaderReadsBack) {
  for (const char* r : {R"({"xyz": [0.2, 0.9, 1.3]})",
                        R"({"part": "bay/nut", "hand": "left", "tolerance": 0.01,
                            "approach": [0, 2, 0]})"}) {
    SCOPED_TRACE(r);
    const ReachTask a = *reach(r).reach;
    const ReachTask b = *reach(reachJson(a).dump()).reach;
    EXPECT_EQ(b.xyz_W, a.xyz_W);
    EXPECT_EQ(b.hand, a.hand);
    EXPECT_EQ(b.tolerance, a.tolerance);
    EXPECT_EQ(b.has_approach, a.has_approach);
    EXPECT_EQ(b.approach_W, a.approach_W);
    EXPECT_EQ(b.part, a.part);
  }
  const auto j = reachJson(*reach(R"({"xyz": [0.2, 0.9, 1.3]})").reach);
  EXPECT_FALSE(j.contains("approach"));
  EXPECT_FALSE(j.contains("part"));
  EXPECT_EQ(j["hand"], "either");
}

TEST_F(scene_Reach, HandNamesRoundTrip) {
  for (Hand h : {Hand::kEither, Hand::kLeft, Hand::kRight}) {
    EXPECT_EQ(handFromString(toString(h)), h);
  }
  EXPECT_EQ(toString(Hand::kLeft), "left");
  EXPECT_EQ(static_cast<std::uint32_t>(Hand::kEither), 0u);
  EXPECT_FALSE(handFromString("Left").has_value());
  EXPECT_FALSE(handFromString("").has_value());
}

TEST_F(scene_Reach, NeitherTargetNorReachIsTheMissingTargetError) {
  const std::string msg = errorOf("", "target");
  EXPECT_THAT(msg, HasSubstr("missing required field"));
  EXPECT_THAT(msg, HasSubstr("needs a target or a reach"));
}

TEST_F(scene_Reach, BadReachesAreOneLineNamingTheField) {
  EXPECT_THAT(reachError("[0, 0.9, 1]", "reach"), HasSubstr("expected an object, got array"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "size": 1})", "reach.size"),
              HasSubstr("unknown key (allowed here: xyz, hand, tolerance, approach, part)"));
  EXPECT_THAT(reachError(R"({"hand": "left"})", "reach.xyz"), HasSubstr("missing required field"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9]})", "reach.xyz"),
              HasSubstr("expected an array of 3 numbers, got 2 elements"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 1e400, 1]})", "reach.xyz[1]"), HasSubstr("not finite"));
  EXPECT_THAT(reachError(R"({"xyz": ["0", 0.9, 1]})", "reach.xyz[0]"),
              HasSubstr("expected a number, got string"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "hand": "both"})", "reach.hand"),
              HasSubstr(R"(expected "left", "right" or "either", got 'both')"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "hand": 1})", "reach.hand"),
              HasSubstr("expected a string, got number"));
  for (const char* t : {"0", "-0.01", "0.5000001", "3"}) {
    EXPECT_THAT(reachError(std::string(R"({"xyz": [0, 0.9, 1], "tolerance": )") + t + "}",
                           "reach.tolerance"),
                HasSubstr("must be in (0, 0.5] m, got"))
        << t;
  }
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "tolerance": 1e999})", "reach.tolerance"),
              HasSubstr("not finite"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "tolerance": "2cm"})", "reach.tolerance"),
              HasSubstr("expected a number"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "approach": [0, 0, 0]})", "reach.approach"),
              HasSubstr("must be a non-zero direction"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "approach": [0, -0.0, 0]})", "reach.approach"),
              HasSubstr("must be a non-zero direction"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "approach": [0, 1]})", "reach.approach"),
              HasSubstr("expected an array of 3 numbers"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "approach": [1e999, 0, 0]})", "reach.approach[0]"),
              HasSubstr("not finite"));
  EXPECT_THAT(reachError(R"({"xyz": [0, 0.9, 1], "approach": "up"})", "reach.approach"),
              HasSubstr("expected an array"));
}

TEST_F(scene_Reach, BadPartsAreOneLineAsTheTargetsAre) {
  EXPECT_THAT(reachError(R"({"part": "washer"})", "reach.part"),
              HasSubstr("'washer' names no obstacle (obstacles: bracket, bay/nut, bay/bolt, pin)"));
  EXPECT_THAT(reachError(R"({"part": "bay/*"})", "reach.part"),
              HasSubstr("'bay/*' matches 2 obstacles (bay/nut, bay/bolt): name one"));
  EXPECT_THAT(reachError(R"({"part": ""})", "reach.part"), HasSubstr("part name is empty"));
  EXPECT_THAT(reachError(R"({"part": 3})", "reach.part"), HasSubstr("expected a string"));
  EXPECT_THAT(reachError(R"({"part": "pin"})", "reach.part"),
              HasSubstr("no face of part 'pin' is seen from open space: give reach.xyz"));
}

TEST_F(scene_Reach, WithBothABadReachIsStillRefused) {
  errorOf(R"("target": {"xyz": [0, 0.5, 1]}, "reach": {"xyz": [0, 0.9, 1], "tolerance": 0})",
          "reach.tolerance");
  errorOf(R"("target": {"radius": 0.1}, "reach": {"xyz": [0, 0.9, 1]})", "target.xyz");
}

}  // namespace
}  // namespace mkp::scene
