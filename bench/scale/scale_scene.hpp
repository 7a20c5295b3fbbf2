#pragma once
// The generated scene of bench_scale: a room with one closed tank refined to a wanted number of
// triangles, written as a mesh file (glTF binary, OBJ or binary STL) and two scene files that
// share its geometry (so that they share one collision-model cache entry).
#include <cstddef>
#include <filesystem>
#include <string>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::bench::scale {

enum class MeshFormat { kGlb, kObj, kStl };

/// "glb", "obj", "stl"; the file extension too.
const char* formatName(MeshFormat f);
/// Parses "glb" | "obj" | "stl"; throws std::invalid_argument otherwise.
MeshFormat parseFormat(const std::string& name);

/// The tank's extent (m): a box 1.6 x 1.0 x 1.1 standing on the floor, centred on the origin.
inline constexpr double kTankX = 1.6, kTankY = 1.0, kTankZ = 1.1;

/// A closed, outward-oriented box of the tank's size, each face a regular grid, with about
/// `want_triangles` triangles (at least 12). Shared edges and corners get bit-identical
/// coordinates from both faces (one formula per axis and grid index), so the loader's exact weld
/// closes the surface whatever the file's precision.
mesh::TriMesh makeTank(std::size_t want_triangles);

/// Writes `m` to `file` in `format`. glb and STL store float32 coordinates, OBJ nine significant
/// digits (float32's round-trip). Throws std::runtime_error naming the file when it cannot.
void writeMesh(const std::filesystem::path& file, const mesh::TriMesh& m, MeshFormat format);

/// What the scene files make the manikin do.
enum class SceneUse {
  kSolve,    // start beside the tank, the target behind it: the agents walk around it
  kContact,  // start pressed into the tank's wall, the pose held (tiny deltas): every tick in
             // contact with the big mesh
};

/// Writes a scene file naming `mesh_file` (relative to the scene's directory) as the tank, with
/// four walls (primitives) around it.
void writeScene(const std::filesystem::path& file, const std::string& name,
                const std::string& mesh_file, SceneUse use);

}  // namespace mkp::bench::scale
