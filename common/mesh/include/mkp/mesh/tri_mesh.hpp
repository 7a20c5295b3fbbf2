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
