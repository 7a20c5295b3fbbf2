// STEP obstacles in scene files: one obstacle per part, names (with the obstacle's name as a
// prefix), scale and pose on top of the file's placements and unit, deflections, the parts
// filter, and the one-line errors of bad STEP files and bad fields.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "step_fixtures.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

class scene_Step : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("mkp_scene_step_") + info->name() + "_" +
                                        std::to_string(std::random_device{}()));
    fs::create_directories(dir_ / "cad");
    testing::writeBay(dir_ / "cad" / "bay.step");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path scene(const std::string& obstacles) const {
    fs::path p = dir_ / "scene.json";
    std::ofstream(p) << R"({"obstacles": [)" << obstacles
                     << R"(], "target": {"xyz": [1, 0, 1.5]}})";
    return p;
  }
  static std::vector<std::string> names(const Scene& s) {
    std::vector<std::string> out;
    for (const auto& o : s.obstacles) out.push_back(o.name);
    return out;
  }
  /// Expects SceneError "<scene>: <field>: ...<problem>..." on one line.
  std::string errorOf(const std::string& obstacles, const std::string& field,
                      const std::string& problem) const {
    const fs::path p = scene(obstacles);
    try {
      (void)loadScene(p);
    } catch (const SceneError& e) {
      std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(p.string() + ": " + field + ": ")) << msg;
      EXPECT_THAT(msg, HasSubstr(problem)) << msg;
      EXPECT_THAT(msg, Not(HasSubstr("\n"))) << msg;
      return msg;
    }
    ADD_FAILURE() << "no SceneError for " << obstacles;
    return {};
  }
  fs::path dir_;
};

TEST_F(scene_Step, EveryPartIsANamedObstacle) {
  const Scene s = loadScene(scene(R"({"mesh": "cad/bay.step"}, {"box": [1, 1, 1]})"));
  EXPECT_THAT(names(s), ElementsAre("bay/rack_1/panel", "bay/rack_1/pipe", "bay/rack_2/panel",
                                    "bay/rack_2/pipe", "floor_plate", "obstacle_1"));
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(s.obstacles[i].kind, "step");
    EXPECT_TRUE(mesh::isClosedAndOriented(s.obstacles[i].mesh_W)) << s.obstacles[i].name;
  }
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_THAT(s.notes[0], HasSubstr("bay.step: 5 of 5 parts"));
}

TEST_F(scene_Step, NamePrefixScaleAndPoseApplyOnTop) {
  const Scene s = loadScene(scene(
      R"({"name": "hangar", "mesh": "cad/bay.step", "scale": 2, "pose": {"xyz": [10, 0, 0], "rpy_deg": [0, 0, 90]}})"));
  ASSERT_EQ(s.obstacles.size(), 5u);
  EXPECT_EQ(s.obstacles[2].name, "hangar/bay/rack_2/panel");
  // panel of rack_2 in the file: x [-0.05, 0.05], y [1.9, 2.1], z [0, 0.3] m; scaled by 2 then
  // turned 90 deg about z ((x, y) -> (-y, x)) and moved by 10 along x.
  const auto [lo, hi] = mesh::bounds(s.obstacles[2].mesh_W);
  EXPECT_LE((lo - Eigen::Vector3d(10 - 4.2, -0.1, 0.0)).cwiseAbs().maxCoeff(), 1e-9) << lo;
  EXPECT_LE((hi - Eigen::Vector3d(10 - 3.8, 0.1, 0.6)).cwiseAbs().maxCoeff(), 1e-9) << hi;
}

TEST_F(scene_Step, DeflectionsChangeTheTessellation) {
  // A finer angular deflection gives the pipes more sides; the boxes stay at 12 triangles.
  const Scene coarse = loadScene(scene(R"({"mesh": "cad/bay.step"})"));
  const Scene fine = loadScene(scene(
      R"({"mesh": "cad/bay.step", "linear_deflection": 0.0005, "angular_deflection_deg": 5})"));
  EXPECT_EQ(fine.obstacles[0].mesh_W.triangles.size(), 12u);
  EXPECT_GT(fine.obstacles[1].mesh_W.triangles.size(),
            2 * coarse.obstacles[1].mesh_W.triangles.size());
}

TEST_F(scene_Step, PartsFilterKeepsAndDrops) {
  Scene s = loadScene(scene(R"({"mesh": "cad/bay.step", "parts": {"drop": ["floor_plate"]}})"));
  EXPECT_THAT(names(s), ElementsAre("bay/rack_1/panel", "bay/rack_1/pipe", "bay/rack_2/panel",
                                    "bay/rack_2/pipe"));
  // Globs match the name or the full path; '*' crosses '/'.
  s = loadScene(scene(R"({"mesh": "cad/bay.step", "parts": {"keep": ["*pipe"]}})"));
  EXPECT_THAT(names(s), ElementsAre("bay/rack_1/pipe", "bay/rack_2/pipe"));
  s = loadScene(scene(
      R"({"mesh": "cad/bay.step", "parts": {"keep": ["bay/rack_2/*", "bay/floor_plate"], "drop": ["*/pipe"]}})"));
  EXPECT_THAT(names(s), ElementsAre("bay/rack_2/panel", "floor_plate"));
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_THAT(s.notes[0], HasSubstr("2 of 5 parts"));
}

TEST_F(scene_Step, PartsFilterErrors) {
  const std::string m = errorOf(R"({"mesh": "cad/bay.step", "parts": {"keep": ["pannel"]}})",
                                "obstacles[0].parts.keep[0]", "pattern 'pannel' matches no part");
  EXPECT_THAT(m, HasSubstr("bay/rack_1/panel"));  // the parts are listed
  errorOf(R"({"mesh": "cad/bay.step", "parts": {"drop": ["*"]}})", "obstacles[0].parts",
          "every part is left out");
  errorOf(R"({"mesh": "cad/bay.step", "parts": {"keep": []}})", "obstacles[0].parts.keep",
          "empty list");
  errorOf(R"({"mesh": "cad/bay.step", "parts": {"only": ["x"]}})", "obstacles[0].parts.only",
          "unknown key");
  errorOf(R"({"mesh": "cad/bay.step", "parts": ["panel"]})", "obstacles[0].parts",
          "expected an object");
  errorOf(R"({"mesh": "cad/bay.step", "parts": {"keep": [3]}})", "obstacles[0].parts.keep[0]",
          "expected a string");
}

TEST_F(scene_Step, FieldErrors) {
  errorOf(R"({"mesh": "cad/bay.step", "linear_deflection": 0})", "obstacles[0].linear_deflection",
          "must be in [1e-05, 0.5] m");
  errorOf(R"({"mesh": "cad/bay.step", "angular_deflection_deg": 120})",
          "obstacles[0].angular_deflection_deg", "must be in [0.5, 90] deg");
  errorOf(R"({"box": [1, 1, 1], "parts": {"keep": ["a"]}})", "obstacles[0].parts",
          "'parts' applies to mesh obstacles only");
  errorOf(R"({"mesh": "cad/bay.step", "reader_time_limit_s": -1})",
          "obstacles[0].reader_time_limit_s", "must be in [0, 1000000] s");
  errorOf(R"({"box": [1, 1, 1], "reader_time_limit_s": 5})", "obstacles[0].reader_time_limit_s",
          "applies to STEP meshes");
  // A limit the reader keeps loads; one it cannot keep (1 ms for parsing and meshing the file at
  // the finest deflection allowed) is an error naming the obstacle and the file.
  EXPECT_EQ(
      loadScene(scene(R"({"mesh": "cad/bay.step", "reader_time_limit_s": 60})")).obstacles.size(),
      5u);
  errorOf(R"({"mesh": "cad/bay.step", "linear_deflection": 1e-5, "reader_time_limit_s": 0.001})",
          "obstacles[0].mesh", "the STEP reader did not finish within the time limit of 0.001 s");
  std::ofstream(dir_ / "cube.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  errorOf(R"({"mesh": "cube.obj", "linear_deflection": 0.001})", "obstacles[0].linear_deflection",
          "applies to STEP meshes");
  // Two copies of the same file clash unless named.
  errorOf(R"({"mesh": "cad/bay.step"}, {"mesh": "cad/bay.step"})", "obstacles[1].name",
          "duplicate obstacle name 'bay/rack_1/panel'");
  const Scene s = loadScene(scene(
      R"({"mesh": "cad/bay.step"}, {"name": "second", "mesh": "cad/bay.step", "pose": {"xyz": [5, 0, 0]}})"));
  EXPECT_EQ(s.obstacles.size(), 10u);
  EXPECT_EQ(s.obstacles[5].name, "second/bay/rack_1/panel");
  errorOf(R"({"name": ")" + std::string(200, 'n') + R"(", "box": [1, 1, 1]})", "obstacles[0].name",
          "longer than 127 bytes");
}

TEST_F(scene_Step, BadStepFilesNameTheFieldTheFileAndTheProblem) {
  errorOf(R"({"mesh": "cad/missing.step"})", "obstacles[0].mesh",
          (dir_ / "cad" / "missing.step").string() + ": STEP file not found");
  for (const auto kind : testing::kAllBadSteps) {
    const fs::path f = dir_ / "cad" / "bad.stp";
    testing::writeBadStep(kind, f);
    errorOf(R"({"mesh": "cad/bad.stp"})", "obstacles[0].mesh",
            f.string() + ": " + testing::expectedProblem(kind));
  }
}

TEST_F(scene_Step, LongPartPathsAreShortenedAndStayUnique) {
  testing::StepBuilder b;
  const std::string long_name(90, 'a');
  const auto top = b.assembly("top_" + long_name);
  const auto mid = b.assembly("mid_" + long_name);
  const auto leaf = b.box("leaf", 100, 100, 100);
  b.place(mid, leaf, {0, 0, 0});
  b.place(mid, leaf, {200, 0, 0});
  b.place(top, mid, {0, 0, 0});
  b.write(dir_ / "cad" / "long.step");
  const Scene s = loadScene(scene(R"({"mesh": "cad/long.step"})"));
  ASSERT_EQ(s.obstacles.size(), 2u);
  std::set<std::string> unique;
  for (const auto& o : s.obstacles) {
    EXPECT_LE(o.name.size(), kMaxObstacleNameBytes) << o.name;
    EXPECT_THAT(o.name, HasSubstr("/leaf"));  // the end of the path stays readable
    EXPECT_THAT(o.name, ::testing::StartsWith("top_aaaa"));
    unique.insert(o.name);
  }
  EXPECT_EQ(unique.size(), 2u);
  EXPECT_THAT(s.obstacles[0].name, ::testing::EndsWith("/leaf_1"));
  EXPECT_THAT(s.obstacles[1].name, ::testing::EndsWith("/leaf_2"));
}

}  // namespace
}  // namespace mkp::scene
