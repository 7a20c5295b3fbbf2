#pragma once
// Triangle meshes: the one geometry currency of the project (obstacles, manikin members, the
// vision cone). Closed surfaces are expected for everything that takes part in collisions.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mkp::mesh {

/// Value type; copyable and movable. Triangles index into vertices, counter-clockwise seen from
/// outside (outward normals).
struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  [[nodiscard]] bool empty() const { return triangles.empty(); }
};

/// Thrown for a mesh that cannot be read or used; what() names the file and the problem.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Axis-aligned box centred at the origin; size = full edge lengths (m).
TriMesh makeBox(const Eigen::Vector3d& size);
/// Cylinder along z, centred at the origin, closed by two caps.
TriMesh makeCylinder(double radius, double length, int segments = 24);
/// Icosphere centred at the origin.
TriMesh makeSphere(double radius, int subdivisions = 2);
/// Capsule along z, centred at the origin; `length` is the distance between the two hemisphere
/// centres (total extent = length + 2 radius).
TriMesh makeCapsule(double radius, double length, int segments = 12, int rings = 3);
/// Closed faceted cone (a pyramid with `facets` sides): apex at p_apex, base polygon in the plane
/// orthogonal to the axis through p_base_centre, circumscribed by the circle of half-angle
/// `half_angle_rad` seen from the apex.
TriMesh makeFacetedCone(const Eigen::Vector3d& p_apex, const Eigen::Vector3d& p_base_centre,
                        double half_angle_rad, int facets);

/// Copy of `mesh` with every vertex mapped by X (X_WM maps mesh frame M to world W).
TriMesh transformed(const TriMesh& mesh_M, const Eigen::Isometry3d& X_WM);
/// Appends `from` to `into`, re-indexing its triangles.
void append(TriMesh& into, const TriMesh& from);
/// Axis-aligned bounds; returns {min, max}. Empty mesh gives {+inf, -inf}.
std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds(const TriMesh& mesh);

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

/// Subdivides every triangle 4-to-1 `levels` times (used to build large benchmark scenes).
TriMesh refined(const TriMesh& mesh, int levels);

// ---- Added helpers (not part of the original contract; safe to ignore). ----

/// Signed volume enclosed by the surface (divergence theorem, m^3): positive for a closed mesh
/// with outward normals, negative when inside-out, meaningless for an open mesh.
double signedVolume(const TriMesh& mesh);
/// Total surface area (m^2).
double surfaceArea(const TriMesh& mesh);
/// True when every edge is shared by exactly two triangles that traverse it in opposite
/// directions (a closed, consistently oriented 2-manifold-with-respect-to-edges surface).
bool isClosedAndOriented(const TriMesh& mesh);

}  // namespace mkp::mesh
