// Every scene shipped in scenes/ loads without error and is sane for the agents.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mkp/mesh/mesh_file.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;

fs::path scenesDir() {
  const char* env = std::getenv("MKP_SOURCE_DIR");
  return fs::path(env != nullptr && *env != '\0' ? env : MKP_SOURCE_DIR_FALLBACK) / "scenes";
}

std::vector<fs::path> sceneFiles() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(scenesDir())) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// The open shells of the shipped CAD data: lower_fuselage's skin and floor panels (single faces).
bool openShell(const std::string& scene, const std::string& obstacle) {
  return scene == "lower_fuselage" &&
         (obstacle == "skin" || obstacle.rfind("lower_fuselage/floor/floor_panel_", 0) == 0);
}

TEST(scene_Shipped, EveryOneLoads) {
  const auto files = sceneFiles();
  ASSERT_GE(files.size(), 4u) << scenesDir();
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Scene s;
    ASSERT_NO_THROW(s = loadScene(f));
    EXPECT_FALSE(s.name.empty());
    EXPECT_FALSE(s.obstacles.empty());
    for (const auto& ob : s.obstacles) {
      if (openShell(s.name, ob.name)) {
        EXPECT_FALSE(mesh::isClosedAndOriented(ob.mesh_W)) << ob.name;
        EXPECT_EQ(ob.shell_kind, mesh::ShellKind::kSurface) << ob.name << ": " << ob.shells;
        EXPECT_EQ(std::count(ob.bounds_solid.begin(), ob.bounds_solid.end(), 1), 0) << ob.name;
        continue;
      }
      EXPECT_TRUE(mesh::isClosedAndOriented(ob.mesh_W)) << ob.name;
      EXPECT_GT(mesh::signedVolume(ob.mesh_W), 0.0) << ob.name;
      // So every one is a solid, and the agents see them as before the classification existed.
      EXPECT_EQ(ob.shell_kind, mesh::ShellKind::kSolid) << ob.name << ": " << ob.shells;
      EXPECT_EQ(std::count(ob.bounds_solid.begin(), ob.bounds_solid.end(), 1),
                static_cast<std::ptrdiff_t>(ob.mesh_W.triangles.size()))
          << ob.name;
      const auto [lo, hi] = mesh::bounds(ob.mesh_W);
      EXPECT_GE(lo.z(), -1e-9) << ob.name << " goes below the floor";
    }
    EXPECT_GT(s.target_W.z(), 0.0);
  }
}

TEST(scene_Shipped, TheNamedOnesExist) {
  for (const char* name : {"open_room", "aircraft_trap", "shelf_blocks", "u_trap"}) {
    const fs::path f = scenesDir() / (std::string(name) + ".json");
    ASSERT_TRUE(fs::exists(f)) << f;
    EXPECT_EQ(loadScene(f).name, name);
  }
}

TEST(scene_Shipped, AircraftTrapUsesAMesh) {
  const Scene s = loadScene(scenesDir() / "aircraft_trap.json");
  bool has_mesh = false;
  for (const auto& ob : s.obstacles) has_mesh = has_mesh || ob.kind == "mesh";
  EXPECT_TRUE(has_mesh);
}

TEST(scene_Shipped, TheBellySkinIsItsFilesWholeMesh) {
  // A mesh file of one body gives the one obstacle it gave before files were split into bodies
  // (the benchmarks' scenes must not change): the obstacle's name, the file's mesh as
  // loadMeshFile merges it, vertex for vertex, posed at z = 1.96.
  const Scene s = loadScene(scenesDir() / "aircraft_trap.json");
  std::size_t meshes = 0;
  for (const auto& ob : s.obstacles) meshes += ob.kind == "mesh" ? 1 : 0;
  EXPECT_EQ(meshes, 1u);
  EXPECT_TRUE(s.notes.empty());
  ASSERT_EQ(s.obstacles.at(0).name, "belly_skin");
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Eigen::Vector3d(0.0, 0.0, 1.96);
  const mesh::TriMesh expected =
      mesh::transformed(mesh::loadMeshFile(scenesDir() / "meshes" / "belly_skin.obj"), X_WO);
  EXPECT_EQ(s.obstacles[0].mesh_W.triangles.size(), 32u);
  EXPECT_EQ(s.obstacles[0].mesh_W.vertices, expected.vertices);
  EXPECT_EQ(s.obstacles[0].mesh_W.triangles, expected.triangles);
}

TEST(scene_Shipped, ShelfBlocksStepHasTheBoxesOfShelfBlocks) {
  const Scene cad = loadScene(scenesDir() / "shelf_blocks_step.json");
  const Scene prim = loadScene(scenesDir() / "shelf_blocks.json");
  const std::vector<std::pair<std::string, std::string>> same = {
      {"shelf_unit", "shelf_unit"},
      {"gauge_panel", "gauge_panel"},
      {"back_wall", "back_wall"},
      {"shelf_room/walls/side_wall_1", "side_wall_west"},
      {"shelf_room/walls/side_wall_2", "side_wall_east"}};
  ASSERT_EQ(cad.obstacles.size(), same.size());
  auto find = [](const Scene& s, const std::string& name) -> const Obstacle& {
    for (const auto& o : s.obstacles) {
      if (o.name == name) return o;
    }
    throw std::runtime_error("no obstacle " + name);
  };
  for (const auto& [c, p] : same) {
    const Obstacle& a = find(cad, c);
    const Obstacle& b = find(prim, p);
    EXPECT_EQ(a.kind, "step");
    EXPECT_EQ(a.mesh_W.triangles.size(), 12u) << c;
    const auto [alo, ahi] = mesh::bounds(a.mesh_W);
    const auto [blo, bhi] = mesh::bounds(b.mesh_W);
    EXPECT_LE((alo - blo).cwiseAbs().maxCoeff(), 1e-9) << c;
    EXPECT_LE((ahi - bhi).cwiseAbs().maxCoeff(), 1e-9) << c;
  }
  EXPECT_EQ(cad.target_W, prim.target_W);
}

// The paper's reference case as DMU data (cad/lower_fuselage.step, tests/cad/step_fixtures.cpp):
// over a million triangles at the scene's deflection, the parts named from the assembly tree,
// the skin and floor panels surfaces, the target on connector J12 of rack 1.
TEST(scene_Shipped, LowerFuselageIsAMillionTrianglesOfNamedParts) {
  const Scene s = loadScene(scenesDir() / "lower_fuselage.json");
  std::size_t triangles = 0, step_parts = 0, surfaces = 0;
  for (const auto& ob : s.obstacles) {
    triangles += ob.mesh_W.triangles.size();
    step_parts += ob.kind == "step" ? 1 : 0;
    surfaces += ob.shell_kind == mesh::ShellKind::kSurface ? 1 : 0;
  }
  EXPECT_GE(triangles, 1000000u);
  EXPECT_EQ(step_parts, 317u);
  EXPECT_EQ(surfaces, 1u + 18u);  // the skin, the floor panels
  EXPECT_EQ(s.target_part, "lower_fuselage/bay/rack_1/connector_J12");
  EXPECT_LE((s.target_W - Eigen::Vector3d(-0.145, 0.285, 2.374)).norm(), 1e-3)
      << s.target_W.transpose();
  EXPECT_TRUE(std::any_of(s.notes.begin(), s.notes.end(), [](const std::string& n) {
    return n.find("lower_fuselage.step: 317 of 317 parts") != std::string::npos;
  }));
}

TEST(scene_Shipped, UTrapHasNoWaypoints) {
  EXPECT_TRUE(loadScene(scenesDir() / "u_trap.json").waypoints.empty());
}

}  // namespace
}  // namespace mkp::scene
