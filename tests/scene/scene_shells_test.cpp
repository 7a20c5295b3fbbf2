// Solids, surfaces and hollows at scene load: each obstacle is classified (mesh/shells.hpp), the
// scene's "solid" overrides it, the notes name what is not a solid, and a bad "solid" is one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"
#include "shell_meshes.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

class scene_Shells : public ::testing::Test {
 protected:
  void SetUp() override {
    test::writeObj(dir_ / "tube.obj", test::openTube(2.0, 6.0, 32, 4));
    test::writeObj(dir_ / "lining.obj", test::flipped(mesh::makeBox(Eigen::Vector3d(6, 4, 3))));
    test::writeObj(dir_ / "tank.obj", mesh::makeBox(Eigen::Vector3d(1, 1, 1)));
  }
  Scene load(const std::string& obstacles) const {
    const fs::path p = dir_ / "scene.json";
    std::ofstream(p) << R"({"obstacles": [)" + obstacles + R"(], "target": {"xyz": [1, 0, 1]}})";
    return loadScene(p);
  }
  static std::size_t solidTriangles(const Obstacle& o) {
    return std::accumulate(o.bounds_solid.begin(), o.bounds_solid.end(), std::size_t{0});
  }
  mkp::testing::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

TEST_F(scene_Shells, EachObstacleIsClassifiedAndTheNotesNameTheNonSolids) {
  const Scene s = load(R"({"name": "skin", "mesh": "tube.obj"},
                          {"name": "lining", "mesh": "lining.obj"},
                          {"name": "tank", "mesh": "tank.obj"},
                          {"name": "rack", "box": [1, 1, 1]})");
  ASSERT_EQ(s.obstacles.size(), 4u);
  EXPECT_EQ(s.obstacles[0].shell_kind, mesh::ShellKind::kSurface);
  EXPECT_EQ(s.obstacles[1].shell_kind, mesh::ShellKind::kHollow);
  EXPECT_EQ(s.obstacles[2].shell_kind, mesh::ShellKind::kSolid);
  EXPECT_EQ(s.obstacles[3].shell_kind, mesh::ShellKind::kSolid);
  for (const auto& o : s.obstacles) EXPECT_EQ(o.bounds_solid.size(), o.mesh_W.triangles.size());
  EXPECT_EQ(solidTriangles(s.obstacles[0]), 0u);
  EXPECT_EQ(solidTriangles(s.obstacles[1]), 0u);
  EXPECT_EQ(solidTriangles(s.obstacles[3]), 12u);
  EXPECT_THAT(s.notes, Contains(HasSubstr("obstacle 'skin': surface (only a crossing collides")));
  EXPECT_THAT(s.notes, Contains(HasSubstr("obstacle 'lining': hollow")));
  EXPECT_THAT(s.notes, Not(Contains(HasSubstr("'tank'"))));
}

TEST_F(scene_Shells, TheSceneOverridesTheClassification) {
  const Scene s = load(R"({"name": "skin", "mesh": "tube.obj", "solid": true},
                          {"name": "rack", "box": [1, 1, 1], "solid": false})");
  EXPECT_EQ(s.obstacles[0].shell_kind, mesh::ShellKind::kSolid);
  EXPECT_EQ(s.obstacles[0].solid, true);
  EXPECT_EQ(solidTriangles(s.obstacles[0]), s.obstacles[0].mesh_W.triangles.size());
  EXPECT_EQ(s.obstacles[1].shell_kind, mesh::ShellKind::kSurface);
  EXPECT_EQ(solidTriangles(s.obstacles[1]), 0u);
  EXPECT_THAT(s.notes, Contains(HasSubstr("obstacle 'skin': solid, as the scene says")));
  EXPECT_THAT(s.notes, Contains(HasSubstr("obstacle 'rack': surface, as the scene says")));
}

TEST_F(scene_Shells, AClassifiedObstacleMatchesTheOneClassifiedInCode) {
  const Scene s = load(R"({"name": "skin", "mesh": "tube.obj"})");
  Obstacle in_code = s.obstacles[0];
  in_code.bounds_solid.clear();
  EXPECT_EQ(shellsOf(in_code).bounds_solid, s.obstacles[0].bounds_solid);
  classify(in_code);
  EXPECT_EQ(in_code.shells, s.obstacles[0].shells);
}

TEST_F(scene_Shells, ABadSolidIsOneLineNamingTheField) {
  for (const char* bad : {R"("yes")", "1", "null"}) {
    const fs::path p = dir_ / "bad.json";
    std::ofstream(p) << R"({"obstacles": [{"box": [1, 1, 1], "solid": )" << bad
                     << R"(}], "target": {"xyz": [1, 0, 1]}})";
    try {
      (void)loadScene(p);
      ADD_FAILURE() << "accepted solid: " << bad;
    } catch (const SceneError& e) {
      const std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(p.string() + ": obstacles[0].solid: ")) << msg;
      EXPECT_THAT(msg, Not(HasSubstr("\n")));
    }
  }
}

}  // namespace
}  // namespace mkp::scene
