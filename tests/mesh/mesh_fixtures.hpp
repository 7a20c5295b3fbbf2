#pragma once
// Mesh files written by the tests at run time (no binary fixtures in the repository): OBJ cubes,
// and glTF 2.0 files of a few nodes with names, transforms and triangle meshes, as a .gltf with its
// buffer embedded (base64 data URI) or as a .glb (binary container).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace mkp::testing {

/// The unit cube at (x, 0, 0) as OBJ statements after `head` ("o a", "g b" ...), outward; `first`
/// is the 1-based index of its first vertex (OBJ indices run through the file). `midway` goes
/// between its third and fourth face ("usemtl blue").
std::string objCube(const std::string& head, double x, int first, const std::string& midway = "");

struct GltfPrimitive {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

struct GltfMesh {
  std::vector<GltfPrimitive> primitives;  // several: as a glTF exporter splits by material
};

struct GltfNode {
  std::string name;  // empty: the node has no "name"
  int mesh = -1;     // index in GltfFile::meshes; -1: none
  std::array<double, 3> translation{0, 0, 0};
  std::array<double, 4> rotation{0, 0, 0, 1};  // unit quaternion x, y, z, w
  std::array<double, 3> scale{1, 1, 1};
  std::vector<int> children;
};

struct GltfFile {
  std::vector<GltfMesh> meshes;
  std::vector<GltfNode> nodes;
  std::vector<int> scene_nodes;  // the scene's top nodes

  /// Appends a node (identity transform); the reference is valid until the next add.
  GltfNode& add(std::string name, int mesh = -1, std::vector<int> children = {}) {
    GltfNode& n = nodes.emplace_back();
    n.name = std::move(name);
    n.mesh = mesh;
    n.children = std::move(children);
    return n;
  }
};

/// The closed, outward box [lo, hi] (8 vertices, 12 triangles).
GltfPrimitive gltfBox(const std::array<float, 3>& lo, const std::array<float, 3>& hi);

/// Writes `f` as a .glb when `file` ends in ".glb", else as a .gltf with an embedded buffer.
void writeGltf(const GltfFile& f, const std::filesystem::path& file);

}  // namespace mkp::testing
