// loadMeshFile: OBJ/STL/Collada through assimp, and every error case with its message.
// loadMeshParts: one part per body of OBJ, glTF 2.0 (.gltf, .glb) and FBX files, their names,
// transforms and welding, and single-body files giving loadMeshFile's mesh.

#include "mkp/mesh/mesh_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "mesh_fixtures.hpp"
#include "mkp/mesh/one_line.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::mesh {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

// A unit cube [0,1]^3 as OBJ, outward faces (1-based indices).
constexpr const char* kCubeObj = R"(# unit cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 3 4 8 7
f 1 5 8 4
f 2 3 7 6
)";

class mesh_LoadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("mkp_mesh_") + info->name() + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& content) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  /// Runs loadMeshFile and loadMeshParts expecting MeshError, the same from both; returns what().
  static std::string errorOf(const fs::path& p, double scale = 1.0) {
    std::string file_error, parts_error;
    try {
      loadMeshFile(p, scale);
    } catch (const MeshError& e) {
      file_error = e.what();
    }
    try {
      loadMeshParts(p, scale);
    } catch (const MeshError& e) {
      parts_error = e.what();
    }
    if (file_error.empty()) ADD_FAILURE() << "no MeshError for " << p;
    EXPECT_EQ(parts_error, file_error);
    return file_error;
  }
  static void expectOneLineNaming(const std::string& msg, const fs::path& p) {
    EXPECT_THAT(msg, HasSubstr(p.string()));
    EXPECT_THAT(msg, Not(HasSubstr("\n")));
  }
  fs::path dir_;
};

TEST_F(mesh_LoadFile, LoadsObjCubeClosedWithScale) {
  const fs::path p = write("cube.obj", kCubeObj);
  const TriMesh m = loadMeshFile(p);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_TRUE(isClosedAndOriented(m));
  EXPECT_NEAR(signedVolume(m), 1.0, 1e-12);

  const TriMesh m2 = loadMeshFile(p, 2.5);
  EXPECT_NEAR(signedVolume(m2), 2.5 * 2.5 * 2.5, 1e-9);
  const auto [lo, hi] = bounds(m2);
  EXPECT_TRUE(lo.isZero(1e-12));
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3d::Constant(2.5)));
}

TEST_F(mesh_LoadFile, ObjWithTwoObjectsIsMerged) {
  std::string two = kCubeObj;
  two +=
      "o second\nv 3 0 0\nv 4 0 0\nv 3 1 0\nv 3 0 1\nf 9 11 10\nf 9 10 12\nf 9 12 11\nf 10 11 12\n";
  const TriMesh m = loadMeshFile(write("two.obj", two));
  EXPECT_EQ(m.triangles.size(), 12u + 4u);
  EXPECT_TRUE(isClosedAndOriented(m));
  EXPECT_NEAR(signedVolume(m), 1.0 + 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(bounds(m).second.x(), 4.0, 1e-12);
}

// Tetrahedron (0,0,0) (1,0,0) (0,1,0) (0,0,1), outward.
constexpr const char* kTetraStl = R"(solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
endsolid tetra
)";

TEST_F(mesh_LoadFile, LoadsAsciiStlWelded) {
  const TriMesh m = loadMeshFile(write("tetra.stl", kTetraStl));
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_EQ(m.vertices.size(), 4u);  // facets' vertices welded despite differing normals
  EXPECT_TRUE(isClosedAndOriented(m));
  EXPECT_NEAR(signedVolume(m), 1.0 / 6.0, 1e-7);  // STL stores floats
}

TEST_F(mesh_LoadFile, LoadsBinaryStl) {
  const float tris[4][3][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},
                               {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},
                               {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                               {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  std::string bin(80, ' ');
  const std::uint32_t n = 4;
  bin.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 0};
    bin.append(reinterpret_cast<const char*>(normal), sizeof normal);
    bin.append(reinterpret_cast<const char*>(t), sizeof t);
    bin.append(2, '\0');
  }
  ASSERT_EQ(bin.size(), 84u + 50u * 4u);
  const TriMesh m = loadMeshFile(write("tetra_bin.stl", bin));
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_TRUE(isClosedAndOriented(m));
  EXPECT_NEAR(signedVolume(m), 1.0 / 6.0, 1e-7);
}

TEST_F(mesh_LoadFile, NodeTransformsAreApplied) {
  // Collada: the same triangle instanced by two nodes, one translated by (10, 0, 0).
  const std::string dae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri"><mesh>
      <source id="tri-pos">
        <float_array id="tri-pos-array" count="9">0 0 0 1 0 0 0 1 0</float_array>
        <technique_common><accessor source="#tri-pos-array" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common>
      </source>
      <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="a" name="a"><instance_geometry url="#tri"/></node>
      <node id="b" name="b"><matrix>1 0 0 10 0 1 0 0 0 0 1 0 0 0 0 1</matrix><instance_geometry url="#tri"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
  const TriMesh m = loadMeshFile(write("two_nodes.dae", dae));
  EXPECT_EQ(m.triangles.size(), 2u);
  const auto [lo, hi] = bounds(m);
  EXPECT_NEAR(lo.x(), 0.0, 1e-9);
  EXPECT_NEAR(hi.x(), 11.0, 1e-9);
  EXPECT_NEAR(hi.y(), 1.0, 1e-9);
}

TEST_F(mesh_LoadFile, DegenerateTrianglesAmongGoodOnesAreDropped) {
  std::string obj = kCubeObj;
  obj += "v 5 5 5\nv 6 6 6\nv 7 7 7\nf 9 10 11\n";  // collinear
  const TriMesh m = loadMeshFile(write("cube_plus_sliver.obj", obj));
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_TRUE(isClosedAndOriented(m));
}

TEST_F(mesh_LoadFile, MissingFile) {
  const fs::path p = dir_ / "nope.obj";
  const std::string msg = errorOf(p);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("not found"));
}

TEST_F(mesh_LoadFile, Directory) {
  const std::string msg = errorOf(dir_);
  expectOneLineNaming(msg, dir_);
  EXPECT_THAT(msg, HasSubstr("not a regular file"));
}

TEST_F(mesh_LoadFile, EmptyFile) {
  const fs::path p = write("empty.stl", "");
  const std::string msg = errorOf(p);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("empty"));
}

// The one helper the reader and the glTF export word assimp's messages with: its line breaks
// become spaces, its trailing newline goes.
TEST(mesh_OneLine, AssimpMessagesBecomeOneLine) {
  EXPECT_EQ(oneLine("OBJ: bad face\nat line 3\r\n"), "OBJ: bad face at line 3");
  EXPECT_EQ(oneLine("  leading kept\r"), "  leading kept");
  EXPECT_EQ(oneLine("\n\n"), "");
  EXPECT_EQ(oneLine(""), "");
}

TEST_F(mesh_LoadFile, GarbledBinaryStl) {
  std::string junk(777, '\0');
  std::mt19937 rng(42);
  for (char& c : junk) c = static_cast<char>(rng() & 0xff);
  junk[0] = 'x';  // not "solid"
  const fs::path p = write("junk.stl", junk);
  expectOneLineNaming(errorOf(p), p);
}

TEST_F(mesh_LoadFile, GarbledText) {
  const fs::path p = write("garbled.obj", "this is { not ] a mesh\nf f f\nv x y\n");
  expectOneLineNaming(errorOf(p), p);
}

TEST_F(mesh_LoadFile, UnknownFormat) {
  const fs::path p = write("mesh.unknownext", "hello\n");
  const std::string msg = errorOf(p);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("cannot read"));
}

TEST_F(mesh_LoadFile, NoTriangles) {
  const fs::path p = write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  const std::string msg = errorOf(p);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("no triangles"));
}

TEST_F(mesh_LoadFile, OnlyDegenerateTriangles) {
  const fs::path p = write("sliver.obj", "v 0 0 0\nv 1 1 1\nv 2 2 2\nv 0 0 0\nf 1 2 3\nf 1 4 2\n");
  const std::string msg = errorOf(p);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("degenerate"));
}

TEST_F(mesh_LoadFile, DegenerateAfterScaling) {
  // Area 5e-7 m^2 in the file, 5e-15 m^2 at scale 1e-4.
  const fs::path p = write("tiny.obj", "v 0 0 0\nv 0.001 0 0\nv 0 0.001 0\nf 1 2 3\n");
  EXPECT_EQ(loadMeshFile(p).triangles.size(), 1u);
  const std::string msg = errorOf(p, 1e-4);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("degenerate"));
}

TEST_F(mesh_LoadFile, BadScale) {
  const fs::path p = write("cube.obj", kCubeObj);
  const std::string msg = errorOf(p, -1.0);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("scale"));
}

// ---- loadMeshParts ----

using testing::objCube;

std::vector<std::string> namesOf(const std::vector<MeshPart>& parts) {
  std::vector<std::string> out;
  for (const auto& p : parts) out.push_back(p.name);
  return out;
}

std::vector<std::string> pathsOf(const std::vector<MeshPart>& parts) {
  std::vector<std::string> out;
  for (const auto& p : parts) out.push_back(p.path);
  return out;
}

void expectBounds(const TriMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  double tol) {
  const auto [b_lo, b_hi] = bounds(m);
  EXPECT_LE((b_lo - lo).cwiseAbs().maxCoeff(), tol) << b_lo.transpose();
  EXPECT_LE((b_hi - hi).cwiseAbs().maxCoeff(), tol) << b_hi.transpose();
}

TEST_F(mesh_LoadFile, ObjObjectsAndGroupsArePartsInFileOrder) {
  const fs::path p =
      write("three.obj", objCube("o a", 0, 1) + objCube("o b", 2, 9) + objCube("g c", 4, 17));
  const auto parts = loadMeshParts(p, 2.0);
  EXPECT_THAT(namesOf(parts), ElementsAre("a", "b", "c"));
  EXPECT_THAT(pathsOf(parts), ElementsAre("a", "b", "c"));
  for (const auto& part : parts) {
    EXPECT_EQ(part.mesh.vertices.size(), 8u) << part.name;  // welded within the part
    EXPECT_EQ(part.mesh.triangles.size(), 12u) << part.name;
    EXPECT_TRUE(isClosedAndOriented(part.mesh)) << part.name;
    EXPECT_NEAR(signedVolume(part.mesh), 8.0, 1e-12) << part.name;  // scale 2
  }
  expectBounds(parts[2].mesh, {8, 0, 0}, {10, 2, 2}, 1e-12);
  // loadMeshFile still merges them.
  EXPECT_EQ(loadMeshFile(p).triangles.size(), 36u);
}

TEST_F(mesh_LoadFile, ObjObjectWithTwoMaterialsIsOnePart) {
  // assimp splits the object into one mesh per material; the body is the object.
  const std::string thing = objCube("o thing\nusemtl red", 0, 1, "usemtl blue");
  const fs::path one = write("two_materials.obj", thing);
  const auto parts = loadMeshParts(one);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].name, "thing");
  EXPECT_EQ(parts[0].mesh.triangles.size(), 12u);
  EXPECT_EQ(parts[0].mesh.vertices.size(), 8u);
  EXPECT_TRUE(isClosedAndOriented(parts[0].mesh));

  const auto two = loadMeshParts(write("two_bodies.obj", thing + objCube("o other", 3, 9)));
  EXPECT_THAT(namesOf(two), ElementsAre("thing", "other"));
  EXPECT_EQ(two[0].mesh.triangles.size(), 12u);
  EXPECT_TRUE(isClosedAndOriented(two[0].mesh));
}

TEST_F(mesh_LoadFile, ObjObjectFollowedByItsGroupIsOneBody) {
  // "o a" then "g a": assimp makes two nodes "a", the first without faces; it is no body and
  // does not number its sibling.
  const auto parts =
      loadMeshParts(write("o_and_g.obj", objCube("o a\ng a", 0, 1) + objCube("o b\ng b", 2, 9)));
  EXPECT_THAT(namesOf(parts), ElementsAre("a", "b"));
  EXPECT_THAT(pathsOf(parts), ElementsAre("a", "b"));
}

TEST_F(mesh_LoadFile, SingleBodyFilesGiveTheMergedMesh) {
  // What the scene's obstacles were before files were split into bodies: the same vertices and
  // triangles, in the same order.
  std::vector<fs::path> files = {
      write("cube.obj", kCubeObj), write("named.obj", objCube("o belly", 0, 1)),
      write("two_materials.obj", objCube("o thing\nusemtl red", 0, 1, "usemtl blue")),
      write("tetra.stl", kTetraStl),
      write("cube_plus_sliver.obj",
            std::string(kCubeObj) + "v 5 5 5\nv 6 6 6\nv 7 7 7\nf 9 10 11\n")};
  testing::GltfFile g;
  g.meshes.push_back({{testing::gltfBox({0, 0, 0}, {1, 2, 3})}});
  g.add("top", -1, {1}).translation = {1, 0, 0};
  g.add("leaf", 0).rotation = {0, 0, 0.70710678, 0.70710678};
  g.scene_nodes = {0};
  testing::writeGltf(g, dir_ / "nested.gltf");
  files.push_back(dir_ / "nested.gltf");
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    for (const double scale : {1.0, 0.001}) {
      const TriMesh merged = loadMeshFile(f, scale);
      const auto parts = loadMeshParts(f, scale);
      ASSERT_EQ(parts.size(), 1u);
      EXPECT_EQ(parts[0].mesh.vertices, merged.vertices);
      EXPECT_EQ(parts[0].mesh.triangles, merged.triangles);
    }
  }
}

TEST_F(mesh_LoadFile, DuplicateNamesGetTheirPaths) {
  // Siblings of one name are numbered; a name that occurs more than once is replaced by the path.
  testing::GltfFile g;
  g.meshes.push_back({{testing::gltfBox({0, 0, 0}, {1, 1, 1})}});
  g.add("rack", -1, {3, 4});
  g.add("rack", -1, {5}).translation = {0, 2, 0};
  g.add("floor", 0).translation = {0, 0, -1};
  g.add("panel", 0);
  g.add("pipe", 0).translation = {2, 0, 0};
  g.add("panel", 0);
  g.scene_nodes = {0, 1, 2};
  testing::writeGltf(g, dir_ / "racks.gltf");
  const auto parts = loadMeshParts(dir_ / "racks.gltf");
  EXPECT_THAT(namesOf(parts), ElementsAre("rack_1/panel", "pipe", "rack_2/panel", "floor"));
  EXPECT_THAT(pathsOf(parts), ElementsAre("rack_1/panel", "rack_1/pipe", "rack_2/panel", "floor"));
  expectBounds(parts[2].mesh, {0, 2, 0}, {1, 3, 1}, 1e-12);

  // An OBJ group that comes back is another body (assimp makes a node per "g"); a path that
  // equals another name still gives unique names.
  const auto obj =
      loadMeshParts(write("groups.obj", objCube("g a", 0, 1) + objCube("g b", 2, 9) +
                                            objCube("g a", 4, 17) + objCube("g a_1", 6, 25)));
  EXPECT_THAT(namesOf(obj), ElementsAre("a_1", "b", "a_2", "a_1#2"));
  EXPECT_THAT(pathsOf(obj), ElementsAre("a_1", "b", "a_2", "a_1"));
}

/// A glTF scene: "base" (one mesh of two primitives: two boxes), "arm" turned 90 degrees about z
/// and moved by (10, 0, 0) with the child "hand" (a unit box scaled by 2, moved by (0, 2, 0)),
/// and "mirror" (a unit box mirrored in x).
testing::GltfFile armScene() {
  testing::GltfFile g;
  g.meshes.push_back({{testing::gltfBox({0, 0, 0}, {1, 1, 1})}});
  g.meshes.push_back(
      {{testing::gltfBox({0, 0, 0}, {1, 1, 1}), testing::gltfBox({0, 0, 2}, {1, 1, 3})}});
  g.add("base", 1);
  testing::GltfNode& arm = g.add("arm", -1, {2});
  arm.translation = {10, 0, 0};
  arm.rotation = {0, 0, 0.70710678118654752, 0.70710678118654752};
  testing::GltfNode& hand = g.add("hand", 0);
  hand.translation = {0, 2, 0};
  hand.scale = {2, 2, 2};
  testing::GltfNode& mirror = g.add("mirror", 0);
  mirror.translation = {-5, 0, 0};
  mirror.scale = {-1, 1, 1};
  g.scene_nodes = {0, 1, 3};
  return g;
}

void expectArmScene(const std::vector<MeshPart>& parts, double tol) {
  ASSERT_THAT(namesOf(parts), ElementsAre("base", "hand", "mirror"));
  EXPECT_THAT(pathsOf(parts), ElementsAre("base", "arm/hand", "mirror"));
  EXPECT_EQ(parts[0].mesh.triangles.size(), 24u);  // both primitives: one body
  EXPECT_EQ(parts[1].mesh.triangles.size(), 12u);
  EXPECT_EQ(parts[2].mesh.triangles.size(), 12u);
  for (const auto& part : parts) {
    EXPECT_TRUE(isClosedAndOriented(part.mesh)) << part.name;
    EXPECT_GT(signedVolume(part.mesh), 0.0) << part.name;  // outward, mirrored one included
  }
  expectBounds(parts[0].mesh, {0, 0, 0}, {1, 1, 3}, tol);
  // hand: [0, 2]^3 moved to y in [2, 4], turned ((x, y) -> (-y, x)), moved by 10 along x.
  expectBounds(parts[1].mesh, {6, 0, 0}, {8, 2, 2}, tol);
  expectBounds(parts[2].mesh, {-6, 0, 0}, {-5, 1, 1}, tol);
}

TEST_F(mesh_LoadFile, GltfNodesArePartsWithTheirTransforms) {
  testing::writeGltf(armScene(), dir_ / "arm.gltf");
  testing::writeGltf(armScene(), dir_ / "arm.glb");
  const auto gltf = loadMeshParts(dir_ / "arm.gltf");
  expectArmScene(gltf, 1e-6);  // the file holds float coordinates
  const auto glb = loadMeshParts(dir_ / "arm.glb");
  expectArmScene(glb, 1e-6);
  for (std::size_t i = 0; i < gltf.size() && i < glb.size(); ++i) {
    EXPECT_EQ(glb[i].mesh.vertices, gltf[i].mesh.vertices);
    EXPECT_EQ(glb[i].mesh.triangles, gltf[i].mesh.triangles);
  }
  // The merged mesh holds them all.
  EXPECT_EQ(loadMeshFile(dir_ / "arm.glb").triangles.size(), 48u);
}

// ASCII FBX 7.4: "panel", a unit box of two materials, with a rotation pivot (0.5, 0.5, 0), a
// turn of 90 degrees about z, a move by (10, 0, 0) and a geometric translation (0, 0, 1); its child
// "bolt", a unit box moved by (0, 3, 0). assimp adds helper nodes for the pivot and the geometric
// transform ("panel_$AssimpFbx$_RotationPivot" ...), above panel and between panel and bolt.
constexpr const char* kPanelFbx = R"(; FBX 7.4.0 project file
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
Objects:  {
	Geometry: 1, "Geometry::box", "Mesh" {
		Vertices: *24 {
			a: 0,0,0,1,0,0,0,1,0,1,1,0,0,0,1,1,0,1,0,1,1,1,1,1
		}
		PolygonVertexIndex: *36 {
			a: 0,2,-4,0,3,-2,4,5,-8,4,7,-7,0,1,-6,0,5,-5,2,6,-8,2,7,-4,0,4,-7,0,6,-3,1,3,-8,1,7,-6
		}
		GeometryVersion: 124
		LayerElementMaterial: 0 {
			Version: 101
			MappingInformationType: "ByPolygon"
			ReferenceInformationType: "IndexToDirect"
			Materials: *12 {
				a: 0,0,0,0,0,0,1,1,1,1,1,1
			}
		}
		Layer: 0 {
			Version: 100
			LayerElement:  {
				Type: "LayerElementMaterial"
				TypedIndex: 0
			}
		}
	}
	Geometry: 2, "Geometry::small", "Mesh" {
		Vertices: *24 {
			a: 0,0,0,1,0,0,0,1,0,1,1,0,0,0,1,1,0,1,0,1,1,1,1,1
		}
		PolygonVertexIndex: *36 {
			a: 0,2,-4,0,3,-2,4,5,-8,4,7,-7,0,1,-6,0,5,-5,2,6,-8,2,7,-4,0,4,-7,0,6,-3,1,3,-8,1,7,-6
		}
		GeometryVersion: 124
	}
	Material: 10, "Material::red", "" {
		Version: 102
		ShadingModel: "lambert"
	}
	Material: 11, "Material::blue", "" {
		Version: 102
		ShadingModel: "lambert"
	}
	Model: 20, "Model::panel", "Mesh" {
		Version: 232
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",10,0,0
			P: "Lcl Rotation", "Lcl Rotation", "", "A",0,0,90
			P: "RotationPivot", "Vector3D", "Vector", "",0.5,0.5,0
			P: "GeometricTranslation", "Vector3D", "Vector", "",0,0,1
		}
	}
	Model: 21, "Model::bolt", "Mesh" {
		Version: 232
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",0,3,0
		}
	}
}
Connections:  {
	C: "OO", 20, 0
	C: "OO", 1, 20
	C: "OO", 10, 20
	C: "OO", 11, 20
	C: "OO", 21, 20
	C: "OO", 2, 21
}
)";

TEST_F(mesh_LoadFile, FbxModelsAreParts) {
  const auto parts = loadMeshParts(write("panel.fbx", kPanelFbx));
  ASSERT_THAT(namesOf(parts), ElementsAre("panel", "bolt"));  // the helpers are folded in
  EXPECT_THAT(pathsOf(parts), ElementsAre("panel", "panel/bolt"));
  for (const auto& part : parts) {
    EXPECT_EQ(part.mesh.triangles.size(), 12u) << part.name;  // panel: both materials
    EXPECT_TRUE(isClosedAndOriented(part.mesh)) << part.name;
    EXPECT_NEAR(signedVolume(part.mesh), 1.0, 1e-5) << part.name;
  }
  // panel: lifted by 1, turned about the pivot (it stays on [0, 1]^2), moved by 10 along x.
  expectBounds(parts[0].mesh, {10, 0, 1}, {11, 1, 2}, 1e-5);
  // bolt: at y in [3, 4] under panel (the geometric translation is not inherited), turned about
  // the pivot ((x, y) -> (1 - y, x)), moved by 10.
  expectBounds(parts[1].mesh, {7, 0, 0}, {8, 1, 1}, 1e-5);
}

TEST_F(mesh_LoadFile, PartNamesAreCleaned) {
  // '/' is the path separator; names go to JSON (valid UTF-8) and logs (no control characters).
  const auto parts = loadMeshParts(write("names.obj", objCube("o bay/rack", 0, 1) +
                                                          objCube("o caf\xc3\xa9\xff", 2, 9) +
                                                          objCube("o tab\x01z", 4, 17)));
  EXPECT_THAT(namesOf(parts), ElementsAre("bay_rack", "caf\xc3\xa9_", "tab_z"));
}

TEST_F(mesh_LoadFile, BodyOfDegenerateTrianglesOnlyIsLeftOut) {
  const std::string flat = "o flat\nv 5 5 5\nv 6 6 6\nv 7 7 7\nf 1 2 3\n";
  const auto parts = loadMeshParts(write("flat_and_cube.obj", flat + objCube("o cube", 0, 4)));
  EXPECT_THAT(namesOf(parts), ElementsAre("cube"));
  EXPECT_EQ(parts[0].mesh.triangles.size(), 12u);
  const fs::path p = write("flat_only.obj", flat + "o flat2\nf 1 2 3\n");
  const std::string msg = errorOf(p);
  expectOneLineNaming(msg, p);
  EXPECT_THAT(msg, HasSubstr("all 2 triangles are degenerate"));
}

}  // namespace
}  // namespace mkp::mesh
