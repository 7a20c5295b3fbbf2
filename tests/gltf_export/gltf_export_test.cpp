// The glTF export of a known scene and pose, read back with assimp as a DMU tool would: one node
// per obstacle and per member with their names, the triangle counts, and every member's vertices
// where mkp::manikin puts them once the root's y-up rotation is undone. Bad paths: one line.
#include "mkp/gltf_export/gltf_export.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gltf_reader.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/task/task_model.hpp"
#include "process.hpp"

namespace mkp::gltf_export {
namespace {

namespace fs = std::filesystem;
using testing::findGltfNode;
using testing::GltfNode;
using ::testing::HasSubstr;

/// A pose off every axis (turned trunk, raised floor, the three head angles), so that a wrong
/// order of the transforms or a transposed matrix shows.
Posture knownPosture() {
  Posture p;
  p.pose = {0.31, -0.42, 0.7, 0.05};
  p.head = {-0.4, 0.12, 0.25};
  p.cone_half_angle = 5.0 * scene::kDegToRad;
  p.target_W = Eigen::Vector3d(0.1, 0.2, 2.3);
  p.target_radius = 0.03;
  // A stooping body with the right arm raised and bent: members drawn at the resting body would
  // be centimetres to decimetres off.
  p.body.posture = manikin::Posture::kStoop;
  p.body.trunk_flexion = 0.5;
  p.body.armOf(manikin::Side::kRight).shoulder_flexion = 1.0;
  p.body.armOf(manikin::Side::kRight).elbow_flexion = 1.2;
  p.reach_W = Eigen::Vector3d(0.6, -0.1, 1.2);
  p.reach_tolerance = 0.025;
  return p;
}

/// Our world (z up) coordinates of a point read back in glTF's (y up).
Eigen::Vector3d zUp(const Eigen::Vector3d& p_gltf) { return yUpFromZUp().transpose() * p_gltf; }

/// Each triangle's corners of `expected_W` against those read back (float precision).
void expectCorners(const GltfNode& n, const mesh::TriMesh& expected_W) {
  ASSERT_EQ(n.triangles, expected_W.triangles.size()) << n.name;
  double worst = 0;
  for (std::size_t t = 0; t < expected_W.triangles.size(); ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d want = expected_W.vertices[expected_W.triangles[t][k]];
      worst = std::max(worst, (zUp(n.corners[3 * t + k]) - want).norm());
    }
  }
  EXPECT_LT(worst, 2e-6) << n.name;
}

class GltfExport : public ::testing::TestWithParam<const char*> {
 protected:
  testing::TempDir dir;
};

TEST_P(GltfExport, ReadsBackWithEveryPartAndMemberWhereTheLibrariesPutThem) {
  const auto sc = scene::loadScene(testing::sourceDir() / "scenes" / "aircraft_trap.json");
  const Posture p = knownPosture();
  const fs::path file = dir.path() / (std::string("run") + GetParam());
  const Written w = writeGltf(file, sc, p);
  ASSERT_TRUE(fs::exists(file));
  if (std::string(GetParam()) == ".gltf") {
    EXPECT_TRUE(fs::exists(dir.path() / "run.bin"));
  }
  const auto nodes = testing::readGltf(file);

  // The root turns z up into y up, and carries the scene's name.
  const GltfNode* root = findGltfNode(nodes, sc.name);
  ASSERT_NE(root, nullptr);
  const Eigen::Matrix3d R = root->global.topLeftCorner(3, 3);
  EXPECT_TRUE(R.isApprox(yUpFromZUp(), 1e-12)) << R;
  EXPECT_TRUE(root->global.col(3).head(3).isZero());

  // Parts: every obstacle, in scene order, by its exact name, its triangles where they are.
  const GltfNode* parts = findGltfNode(nodes, kPartsNode);
  ASSERT_NE(parts, nullptr);
  std::vector<std::string> names;
  for (const auto& o : sc.obstacles) names.push_back(o.name);
  EXPECT_EQ(parts->children, names);
  std::size_t triangles = 0;
  for (const auto& o : sc.obstacles) {
    const GltfNode* n = findGltfNode(nodes, o.name, kPartsNode);
    ASSERT_NE(n, nullptr) << o.name;
    expectCorners(*n, o.mesh_W);
    EXPECT_EQ(n->material, "part");
    triangles += o.mesh_W.triangles.size();
  }

  // Members: the manikin library's names, frames and meshes.
  const manikin::Manikin man(sc.manikin.stature);
  const GltfNode* body = findGltfNode(nodes, kManikinNode);
  ASSERT_NE(body, nullptr);
  ASSERT_EQ(body->children.size(), man.members().size());
  EXPECT_TRUE(zUp(body->global.col(3).head(3))
                  .isApprox(Eigen::Vector3d(p.pose.x, p.pose.y, p.pose.z), 1e-6));
  for (std::size_t i = 0; i < man.members().size(); ++i) {
    const auto& m = man.members()[i];
    EXPECT_EQ(body->children[i], m.name);
    const GltfNode* n = findGltfNode(nodes, m.name, kManikinNode);
    ASSERT_NE(n, nullptr) << m.name;
    expectCorners(*n, mesh::transformed(m.mesh_M, man.X_WM(i, p.pose, p.head, p.body)));
    EXPECT_EQ(n->material, "manikin");
    triangles += m.mesh_M.triangles.size();
  }

  // The target and the cone the solve predicate tests.
  const GltfNode* target = findGltfNode(nodes, kTargetNode);
  ASSERT_NE(target, nullptr);
  EXPECT_TRUE(zUp(target->global.col(3).head(3)).isApprox(p.target_W, 1e-6));
  EXPECT_EQ(target->material, "target");
  const auto cone = task::makeVisionCone(man.p_WE(p.pose, p.head, p.body), p.target_W,
                                         p.target_radius, p.cone_half_angle, sc.cone.facets);
  const GltfNode* c = findGltfNode(nodes, kConeNode);
  ASSERT_NE(c, nullptr);
  expectCorners(*c, cone.mesh_W);
  EXPECT_EQ(c->material, "vision_cone");
  EXPECT_NEAR(c->color[3], 0.25F, 1e-6);  // translucent: the target shows through it
  triangles += target->triangles + c->triangles;

  // The reach marker: a sphere of the tolerance at the reach point.
  const GltfNode* r = findGltfNode(nodes, kReachNode);
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(zUp(r->global.col(3).head(3)).isApprox(*p.reach_W, 1e-6));
  EXPECT_EQ(r->material, "reach");
  const auto dot = mesh::makeSphere(p.reach_tolerance, 2);
  expectCorners(*r, mesh::transformed(dot, Eigen::Isometry3d(Eigen::Translation3d(*p.reach_W))));
  triangles += r->triangles;

  EXPECT_EQ(w.triangles, triangles);
  EXPECT_EQ(w.nodes, nodes.size());
  EXPECT_EQ(w.nodes, 1 + 1 + sc.obstacles.size() + 1 + man.members().size() + 3);
}

INSTANTIATE_TEST_SUITE_P(gltf, GltfExport, ::testing::Values(".glb", ".gltf", ".GLB"));

TEST(gltf_Export, NoConeWhenTheEyeIsAtTheTarget) {
  testing::TempDir dir;
  scene::Scene sc;
  sc.name = "empty";
  Posture p;
  const manikin::Manikin man(sc.manikin.stature);
  p.target_W = man.p_WE(p.pose, p.head);
  writeGltf(dir.path() / "x.glb", sc, p);
  const auto nodes = testing::readGltf(dir.path() / "x.glb");
  EXPECT_EQ(findGltfNode(nodes, kConeNode), nullptr);
  EXPECT_EQ(findGltfNode(nodes, kReachNode), nullptr);  // no reach in the task: no marker
  ASSERT_NE(findGltfNode(nodes, kTargetNode), nullptr);
  ASSERT_NE(findGltfNode(nodes, kPartsNode), nullptr);
  EXPECT_TRUE(findGltfNode(nodes, kPartsNode)->children.empty());
}

// A reach alone (DynamicState::reach_only) asks no view: no gaze target and no vision cone,
// the reach marker kept.
TEST(gltf_Export, AReachAloneHasNoTargetAndNoCone) {
  testing::TempDir dir;
  const auto sc = scene::loadScene(testing::sourceDir() / "scenes" / "reach_panel.json");
  Posture p = knownPosture();
  p.see_target = false;
  const Written w = writeGltf(dir.path() / "reach.glb", sc, p);
  const auto nodes = testing::readGltf(dir.path() / "reach.glb");
  EXPECT_EQ(findGltfNode(nodes, kTargetNode), nullptr);
  EXPECT_EQ(findGltfNode(nodes, kConeNode), nullptr);
  const GltfNode* r = findGltfNode(nodes, kReachNode);
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(zUp(r->global.col(3).head(3)).isApprox(*p.reach_W, 1e-6));
  ASSERT_NE(findGltfNode(nodes, kPartsNode), nullptr);
  ASSERT_NE(findGltfNode(nodes, kManikinNode), nullptr);
  const manikin::Manikin man(sc.manikin.stature);
  EXPECT_EQ(w.nodes, nodes.size());
  EXPECT_EQ(w.nodes, 1 + 1 + sc.obstacles.size() + 1 + man.members().size() + 1);
  // The same posture asking the view has both.
  p.see_target = true;
  writeGltf(dir.path() / "see.glb", sc, p);
  const auto seen = testing::readGltf(dir.path() / "see.glb");
  EXPECT_NE(findGltfNode(seen, kTargetNode), nullptr);
  EXPECT_NE(findGltfNode(seen, kConeNode), nullptr);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ExportError& e) {
    return e.what();
  }
  return "";
}

TEST(gltf_Export, BadPathsAreOneLineNamingTheFile) {
  testing::TempDir dir;
  scene::Scene sc;
  const Posture p;
  const fs::path obj = dir.path() / "x.obj";
  for (const auto& msg :
       {errorOf([&] { checkWritable(obj); }), errorOf([&] { writeGltf(obj, sc, p); })}) {
    EXPECT_THAT(msg, HasSubstr("cannot write the glTF file " + obj.string()));
    EXPECT_THAT(msg, HasSubstr(".glb (binary) or .gltf"));
  }
  const fs::path missing = dir.path() / "no" / "such" / "x.glb";
  EXPECT_THAT(errorOf([&] { checkWritable(missing); }), HasSubstr("no directory"));
  const std::string late = errorOf([&] { writeGltf(missing, sc, p); });
  EXPECT_THAT(late, HasSubstr("cannot write the glTF file " + missing.string()));
  EXPECT_EQ(late.find('\n'), std::string::npos) << late;
  // A parent that is a file, and a path that is a directory.
  std::ofstream(dir.path() / "file") << "x";
  EXPECT_THAT(errorOf([&] { checkWritable(dir.path() / "file" / "x.glb"); }),
              HasSubstr("no directory"));
  fs::create_directory(dir.path() / "d.glb");
  EXPECT_THAT(errorOf([&] { checkWritable(dir.path() / "d.glb"); }), HasSubstr("a directory"));
  EXPECT_NE(errorOf([&] { writeGltf(dir.path() / "d.glb", sc, p); }), "");
  EXPECT_TRUE(fs::is_directory(dir.path() / "d.glb"));
  // Permissions (root may write anywhere, so only as a user).
  if (geteuid() != 0) {
    fs::create_directory(dir.path() / "ro");
    fs::permissions(dir.path() / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THAT(errorOf([&] { checkWritable(dir.path() / "ro" / "x.glb"); }),
                HasSubstr("ermission denied"));
    fs::permissions(dir.path() / "ro", fs::perms::owner_all);
  }
  EXPECT_EQ(errorOf([&] { checkWritable(dir.path() / "ok.gltf"); }), "");
  EXPECT_FALSE(fs::exists(dir.path() / "ok.gltf"));  // the check creates nothing
}

std::string findOnPath(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t a = 0, b; a <= dirs.size(); a = b + 1) {
    b = dirs.find(':', a);
    if (b == std::string::npos) b = dirs.size();
    const fs::path p = fs::path(dirs.substr(a, b - a)) / exe;
    if (!dirs.substr(a, b - a).empty() && ::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

// A web viewer's loader: three.js's GLTFLoader (the version the viewer ships) reads the file
// with every name and triangle, the manikin's head at eye height in its y-up world.
TEST(gltf_Export, LoadsInThreeJs) {
  const std::string node = findOnPath("node");
  const fs::path modules = testing::sourceDir() / "viewer/node_modules";
  if (node.empty()) GTEST_SKIP() << "node is not installed (apt-get install nodejs)";
  if (!fs::exists(modules / "three/examples/jsm/loaders/GLTFLoader.js")) {
    GTEST_SKIP() << "three is missing: run npm ci in viewer";
  }
  testing::TempDir dir;
  const auto sc = scene::loadScene(testing::sourceDir() / "scenes" / "aircraft_trap.json");
  const Posture p = knownPosture();
  const Written w = writeGltf(dir.path() / "trap.glb", sc, p);
  const auto r =
      testing::run({node, (testing::sourceDir() / "tests/gltf_export/three_load.mjs").string(),
                    "--modules", modules.string(), "--file", (dir.path() / "trap.glb").string(),
                    "--at", "head,target,hand_r,reach"},
                   std::chrono::seconds(60));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto names = j.at("names").get<std::vector<std::string>>();
  EXPECT_EQ(names.size(), w.nodes);
  for (const auto& o : sc.obstacles) EXPECT_THAT(names, ::testing::Contains(o.name));
  EXPECT_THAT(names, ::testing::Contains("head"));
  EXPECT_EQ(j.at("triangles").get<std::size_t>(), w.triangles);
  EXPECT_THAT(names, ::testing::Contains(kReachNode));
  const manikin::Manikin man(sc.manikin.stature);
  // The stooping head, the raised right hand and the reach point where a page shows them.
  const auto expectAt = [&](const std::string& name, const Eigen::Vector3d& p_W) {
    const auto at = j.at("at").at(name);
    EXPECT_NEAR(at[0].get<double>(), p_W.x(), 1e-5) << name;
    EXPECT_NEAR(at[1].get<double>(), p_W.z(), 1e-5) << name;  // y up
    EXPECT_NEAR(at[2].get<double>(), -p_W.y(), 1e-5) << name;
  };
  for (const char* m : {"head", "hand_r"})
    expectAt(m, man.X_WM(man.memberIndex(m), p.pose, p.head, p.body).translation());
  expectAt(kReachNode, *p.reach_W);
}

}  // namespace
}  // namespace mkp::gltf_export
