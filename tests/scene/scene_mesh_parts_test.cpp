// Mesh files with several bodies (OBJ objects and groups, glTF nodes) in scene files: one
// obstacle per body, named like STEP parts (with the obstacle's name as a prefix), scale and pose
// on top of the node transforms, the parts filter, and a single-body file giving the obstacle it
// always gave.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include "mesh_fixtures.hpp"
#include "mkp/mesh/mesh_file.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::objCube;

class scene_MeshParts : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("mkp_scene_mesh_parts_") + info->name() + "_" +
                                        std::to_string(std::random_device{}()));
    fs::create_directories(dir_ / "meshes");
    // Three bodies: an object, a group of two materials, an object.
    write("meshes/bay.obj", objCube("o frame", 0, 1) +
                                objCube("g panel\nusemtl red", 2, 9, "usemtl blue") +
                                objCube("o pipe", 4, 17));
    write("meshes/hull.obj", objCube("o hull_body", 0, 1));
    // Top nodes rack (panel, pipe), rack moved by (0, 2, 0) (panel) and floor (moved down).
    testing::GltfFile g;
    g.meshes.push_back({{testing::gltfBox({0, 0, 0}, {1, 1, 1})}});
    g.add("rack", -1, {3, 4});
    g.add("rack", -1, {5}).translation = {0, 2, 0};
    g.add("floor", 0).translation = {0, 0, -1};
    g.add("panel", 0);
    g.add("pipe", 0).translation = {2, 0, 0};
    g.add("panel", 0);
    g.scene_nodes = {0, 1, 2};
    testing::writeGltf(g, dir_ / "meshes" / "racks.gltf");
    testing::writeGltf(g, dir_ / "meshes" / "racks.glb");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void write(const std::string& name, const std::string& content) const {
    std::ofstream(dir_ / name, std::ios::binary) << content;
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

void expectBounds(const Obstacle& ob, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const auto [b_lo, b_hi] = mesh::bounds(ob.mesh_W);
  EXPECT_LE((b_lo - lo).cwiseAbs().maxCoeff(), 1e-6) << ob.name << " min " << b_lo.transpose();
  EXPECT_LE((b_hi - hi).cwiseAbs().maxCoeff(), 1e-6) << ob.name << " max " << b_hi.transpose();
}

TEST_F(scene_MeshParts, EveryBodyIsANamedObstacle) {
  const Scene s = loadScene(scene(R"({"mesh": "meshes/bay.obj"}, {"box": [1, 1, 1]})"));
  EXPECT_THAT(names(s), ElementsAre("frame", "panel", "pipe", "obstacle_1"));
  for (std::size_t i = 0; i < 3; ++i) {
    const Obstacle& ob = s.obstacles[i];
    EXPECT_EQ(ob.kind, "mesh");
    EXPECT_EQ(ob.mesh_W.triangles.size(), 12u) << ob.name;  // panel: both materials
    EXPECT_TRUE(mesh::isClosedAndOriented(ob.mesh_W)) << ob.name;
  }
  expectBounds(s.obstacles[2], {4, 0, 0}, {5, 1, 1});
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_THAT(s.notes[0], HasSubstr("bay.obj: 3 of 3 parts, 36 triangles"));
}

TEST_F(scene_MeshParts, NamePrefixScaleAndPoseApplyOnTop) {
  for (const char* file : {"meshes/racks.gltf", "meshes/racks.glb"}) {
    SCOPED_TRACE(file);
    const Scene s =
        loadScene(scene(R"({"name": "hangar", "mesh": ")" + std::string(file) +
                        R"(", "scale": 2, "pose": {"xyz": [10, 0, 0], "rpy_deg": [0, 0, 90]}})"));
    EXPECT_THAT(names(s), ElementsAre("hangar/rack_1/panel", "hangar/pipe", "hangar/rack_2/panel",
                                      "hangar/floor"));
    // rack_2's panel in the file: [0, 1] x [2, 3] x [0, 1]; scaled by 2, turned 90 degrees about
    // z ((x, y) -> (-y, x)), moved by 10 along x.
    expectBounds(s.obstacles[2], {4, 0, 0}, {6, 2, 2});
    expectBounds(s.obstacles[3], {8, 0, -2}, {10, 2, 0});  // floor: moved down in the file
    ASSERT_EQ(s.notes.size(), 1u);
    EXPECT_THAT(s.notes[0], HasSubstr(": 4 of 4 parts, 48 triangles"));
  }
}

TEST_F(scene_MeshParts, SingleBodyFileKeepsItsObstacle) {
  // The obstacle of a one-body file is what it always was: its name, kind and mesh, no note.
  const Scene s = loadScene(scene(
      R"({"name": "hull", "mesh": "meshes/hull.obj", "scale": 2, "pose": {"xyz": [1, 2, 3]}}, {"mesh": "meshes/hull.obj"})"));
  EXPECT_THAT(names(s), ElementsAre("hull", "obstacle_1"));
  EXPECT_TRUE(s.notes.empty());
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Eigen::Vector3d(1, 2, 3);
  const mesh::TriMesh expected =
      mesh::transformed(mesh::loadMeshFile(dir_ / "meshes" / "hull.obj", 2.0), X_WO);
  EXPECT_EQ(s.obstacles[0].kind, "mesh");
  EXPECT_EQ(s.obstacles[0].mesh_W.vertices, expected.vertices);
  EXPECT_EQ(s.obstacles[0].mesh_W.triangles, expected.triangles);
  // The filter sees the body by its own name; the obstacle keeps the obstacle's.
  const Scene kept = loadScene(
      scene(R"({"name": "hull", "mesh": "meshes/hull.obj", "parts": {"keep": ["hull_*"]}})"));
  EXPECT_THAT(names(kept), ElementsAre("hull"));
  errorOf(R"({"mesh": "meshes/hull.obj", "parts": {"drop": ["hull_body"]}})", "obstacles[0].parts",
          "every part is left out");
}

TEST_F(scene_MeshParts, PartsFilterKeepsAndDrops) {
  Scene s = loadScene(scene(R"({"mesh": "meshes/racks.gltf", "parts": {"drop": ["floor"]}})"));
  EXPECT_THAT(names(s), ElementsAre("rack_1/panel", "pipe", "rack_2/panel"));
  // Globs match the name or the full path; '*' crosses '/'.
  s = loadScene(scene(R"({"mesh": "meshes/racks.gltf", "parts": {"keep": ["*pipe"]}})"));
  EXPECT_THAT(names(s), ElementsAre("pipe"));
  s = loadScene(scene(
      R"({"mesh": "meshes/racks.glb", "parts": {"keep": ["rack_1/*", "floor"], "drop": ["*/pipe"]}})"));
  EXPECT_THAT(names(s), ElementsAre("rack_1/panel", "floor"));
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_THAT(s.notes[0], HasSubstr("racks.glb: 2 of 4 parts, 24 triangles"));
  // A filter that keeps one body of several still names it as a part.
  s = loadScene(
      scene(R"({"name": "bay", "mesh": "meshes/bay.obj", "parts": {"keep": ["panel"]}})"));
  EXPECT_THAT(names(s), ElementsAre("bay/panel"));
  EXPECT_EQ(s.obstacles[0].mesh_W.triangles.size(), 12u);
}

TEST_F(scene_MeshParts, PartsFilterErrors) {
  const std::string m = errorOf(R"({"mesh": "meshes/racks.gltf", "parts": {"keep": ["pannel"]}})",
                                "obstacles[0].parts.keep[0]", "pattern 'pannel' matches no part");
  EXPECT_THAT(m, HasSubstr("(parts: rack_1/panel, pipe, rack_2/panel, floor)"));
  errorOf(R"({"mesh": "meshes/bay.obj", "parts": {"drop": ["*"]}})", "obstacles[0].parts",
          "every part is left out");
  errorOf(R"({"mesh": "meshes/bay.obj", "parts": {"keep": ["frame"], "drop": ["frame"]}})",
          "obstacles[0].parts", "every part is left out");
  errorOf(R"({"mesh": "meshes/bay.obj", "parts": {"drop": []}})", "obstacles[0].parts.drop",
          "empty list");
  errorOf(R"({"mesh": "meshes/bay.obj", "parts": {"only": ["x"]}})", "obstacles[0].parts.only",
          "unknown key");
  errorOf(R"({"sphere": {"radius": 1}, "parts": {"keep": ["a"]}})", "obstacles[0].parts",
          "'parts' applies to mesh obstacles only");
  // The tessellation keys stay STEP's.
  errorOf(R"({"mesh": "meshes/racks.gltf", "angular_deflection_deg": 10})",
          "obstacles[0].angular_deflection_deg", "applies to STEP meshes (.step, .stp) only");
}

TEST_F(scene_MeshParts, TwoCopiesOfAFileClashUnlessNamed) {
  errorOf(R"({"mesh": "meshes/bay.obj"}, {"mesh": "meshes/bay.obj"})", "obstacles[1].name",
          "duplicate obstacle name 'frame'");
  const Scene s = loadScene(scene(
      R"({"mesh": "meshes/bay.obj"}, {"name": "second", "mesh": "meshes/bay.obj", "pose": {"xyz": [0, 5, 0]}})"));
  EXPECT_THAT(names(s),
              ElementsAre("frame", "panel", "pipe", "second/frame", "second/panel", "second/pipe"));
  EXPECT_EQ(s.notes.size(), 2u);
}

TEST_F(scene_MeshParts, LongNodeNamesAreShortenedAndStayUnique) {
  const std::string long_name(200, 'a');
  write("meshes/long.obj",
        objCube("o " + long_name + "_x", 0, 1) + objCube("o " + long_name + "_y", 2, 9));
  const Scene s = loadScene(scene(R"({"name": "cell", "mesh": "meshes/long.obj"})"));
  ASSERT_EQ(s.obstacles.size(), 2u);
  std::set<std::string> unique;
  for (const auto& o : s.obstacles) {
    EXPECT_LE(o.name.size(), kMaxObstacleNameBytes) << o.name;
    EXPECT_THAT(o.name, ::testing::StartsWith("cell/aaaa"));
    unique.insert(o.name);
  }
  EXPECT_EQ(unique.size(), 2u);
  EXPECT_THAT(s.obstacles[0].name, ::testing::EndsWith("a_x"));  // the end stays readable
  EXPECT_THAT(s.obstacles[1].name, ::testing::EndsWith("a_y"));
}

TEST_F(scene_MeshParts, BadFilesNameTheFieldAndTheFile) {
  errorOf(R"({"mesh": "meshes/missing.glb"})", "obstacles[0].mesh",
          (dir_ / "meshes" / "missing.glb").string() + ": mesh file not found");
  std::string glb;
  {
    std::ifstream in(dir_ / "meshes" / "racks.glb", std::ios::binary);
    glb.assign(std::istreambuf_iterator<char>(in), {});
  }
  write("meshes/cut.glb", glb.substr(0, glb.size() / 2));
  errorOf(R"({"mesh": "meshes/cut.glb"})", "obstacles[0].mesh",
          (dir_ / "meshes" / "cut.glb").string() + ": cannot read mesh");
}

}  // namespace
}  // namespace mkp::scene
