// A target on a part: "target": {"part": ...} names an obstacle (exactly, or by one glob match);
// without xyz the target is the centre of the part's largest face that open space sees, without
// radius the part's size gives it; the notes say which; bad parts are one line naming the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

class scene_TargetPart : public ::testing::Test {
 protected:
  fs::path write(const std::string& target) const {
    const fs::path p = dir_ / "scene.json";
    std::ofstream(p) << R"({"obstacles": [)" << kObstacles << R"(], "target": )" << target << "}";
    return p;
  }
  std::string errorOf(const std::string& target) const {
    const fs::path p = write(target);
    try {
      (void)loadScene(p);
    } catch (const SceneError& e) {
      const std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(p.string() + ": target.part: ")) << msg;
      EXPECT_THAT(msg, Not(HasSubstr("\n")));
      return msg;
    }
    ADD_FAILURE() << "accepted " << target;
    return {};
  }
  mkp::testing::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

TEST_F(scene_TargetPart, WithoutAPointTheTargetIsTheCentreOfTheFaceOpenSpaceSees) {
  const Scene s = loadScene(write(R"({"part": "bay/nut"})"));
  EXPECT_EQ(s.target_part, "bay/nut");
  // The nut's two large faces are at y = 0.987 (open) and y = 0.995 (on the bracket).
  EXPECT_NEAR(s.target_W.x(), 0.05, 1e-9);
  EXPECT_NEAR(s.target_W.y(), 0.987, 1e-9);
  EXPECT_NEAR(s.target_W.z(), 1.25, 1e-9);
  EXPECT_NEAR(s.target_radius, 0.005, 1e-12);  // a quarter of the nut's 20 mm
  EXPECT_THAT(s.notes, Contains(HasSubstr("target on part 'bay/nut' at (0.0500, 0.9870, 1.2500) m "
                                          "(the centre of its largest face seen from open space), "
                                          "radius 0.0050 m (from the part's size)")));
}

TEST_F(scene_TargetPart, AGivenPointAndRadiusAreKept) {
  const Scene s = loadScene(write(R"({"part": "bay/nut", "xyz": [0.05, 0.987, 1.255]})"));
  EXPECT_EQ(s.target_W, Eigen::Vector3d(0.05, 0.987, 1.255));
  EXPECT_NEAR(s.target_radius, 0.005, 1e-12);
  const Scene r = loadScene(write(R"({"part": "bay/nut", "radius": 0.008})"));
  EXPECT_NEAR(r.target_radius, 0.008, 1e-12);
  EXPECT_NEAR(r.target_W.y(), 0.987, 1e-9);
  const Scene none = loadScene(write(R"({"xyz": [0, 0.5, 1]})"));
  EXPECT_TRUE(none.target_part.empty());
  EXPECT_EQ(none.target_radius, kDefaultTargetRadius);
}

TEST_F(scene_TargetPart, AGlobNamesThePartWhenItMatchesOne) {
  EXPECT_EQ(loadScene(write(R"({"part": "*nut"})")).target_part, "bay/nut");
  // A small round part: its radius floor, and a point on its open end.
  const Scene bolt = loadScene(write(R"({"part": "*/bolt"})"));
  EXPECT_EQ(bolt.target_part, "bay/bolt");
  EXPECT_NEAR(bolt.target_radius, 0.002, 1e-12);
}

TEST_F(scene_TargetPart, BadPartsAreOneLine) {
  EXPECT_THAT(errorOf(R"({"part": "washer"})"),
              HasSubstr("'washer' names no obstacle (obstacles: bracket, bay/nut, bay/bolt, pin)"));
  EXPECT_THAT(errorOf(R"({"part": "bay/*"})"),
              HasSubstr("'bay/*' matches 2 obstacles (bay/nut, bay/bolt): name one"));
  EXPECT_THAT(errorOf(R"({"part": ""})"), HasSubstr("part name is empty"));
  EXPECT_THAT(errorOf(R"({"part": "pin"})"),
              HasSubstr("no face of part 'pin' is seen from open space: give target.xyz"));
  const fs::path p = write(R"({"part": 3})");
  EXPECT_THROW((void)loadScene(p), SceneError);
}

}  // namespace
}  // namespace mkp::scene
