#pragma once
// Reading mesh files with assimp: a library of its own, so that what only handles meshes in
// memory (the agents) does not load assimp at every start.

#include <filesystem>
#include <string>
#include <vector>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::mesh {

/// Loads an OBJ, STL, glTF 2.0, FBX (anything assimp reads) as one mesh, every body merged, and
/// multiplies it by `scale`. Throws MeshError naming the file when it is missing, unreadable,
/// empty, or made of degenerate triangles only; degenerate triangles among good ones are dropped.
TriMesh loadMeshFile(const std::filesystem::path& path, double scale = 1.0);

/// One body of a mesh file (see loadMeshParts).
struct MeshPart {
  std::string name;  // unique in the file
  std::string path;  // node names from below the file's root, e.g. "rack_2/panel"
  TriMesh mesh;      // scaled, node transforms applied, welded within the part
};

/// The bodies of a mesh file, in file order (a node before its children), with the errors of
/// loadMeshFile. A body is a node of the file's node tree (as assimp builds it) that holds at
/// least one triangle, with all its meshes: an OBJ `o` or `g` (an object that `usemtl` splits into
/// several meshes by material stays one body; faces before the first `o`/`g` are assimp's
/// "defaultobject"), a glTF node with a mesh (all its primitives), an FBX model (the helper nodes
/// assimp adds for pivots, "<name>_$AssimpFbx$_<step>", are folded into it). A file of one mesh
/// (STL, PLY) is one body. A body whose triangles are all degenerate is left out.
///
/// Names, as STEP parts (mkp/cad/step_file.hpp): a part is named after its node ("panel"); when
/// that name occurs more than once among the parts, every such part gets its path instead, node
/// names from below the root joined by '/', siblings of one name numbered _1, _2 ... in file
/// order ("rack_2/panel"); "#2", "#3" ... keep a name that still clashes unique. The root node
/// stands for the file (assimp names it after the file, "ROOT", "RootNode", or it is a glTF
/// scene's only node) and is no segment of the paths; its own triangles, if any, are a body named
/// after it. In a name, '/', control characters and invalid UTF-8 become '_'; an empty name is
/// "unnamed".
std::vector<MeshPart> loadMeshParts(const std::filesystem::path& path, double scale = 1.0);

}  // namespace mkp::mesh
