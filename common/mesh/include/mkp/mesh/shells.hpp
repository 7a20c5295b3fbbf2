#pragma once
// Solids, surfaces and hollows: what a mesh from CAD or a scanner encloses.
//
// The containment test (a point is inside an obstacle when rays from it cross the obstacle's
// triangles an odd number of times) is only meaningful for a closed surface around material. CAD
// exports a fuselage skin as an open surface, a duct as an open tube, a cabin lining as a closed
// mesh whose normals face the cabin: inside any of them every ray crosses once and the manikin
// would be "contained" everywhere. So each connected component of a mesh is classified:
//
//   solid    closed (every edge is used an even number of times) and either consistently
//            oriented with a positive enclosed volume, or inconsistently oriented (mixed STL
//            normals: the normals cannot say which side is material, and most closed parts are
//            solids). Containment counts.
//   surface  open: some edge is used by one triangle only (or an odd number of times). Only a
//            crossing counts.
//   hollow   closed, consistently oriented, negative volume: the normals face the enclosed space
//            (a lining exported inward, or a solid exported inside out). Free inside; only a
//            crossing counts.
//
// Components are the triangles joined through shared edges, after welding vertices closer than
// the weld tolerance (CAD faces are tessellated apart and their shared edges' nodes coincide only
// to rounding). A triangle repeated with the same three welded vertices (coincident duplicated
// faces, either orientation: STL double-sided faces, CAD exports of touching parts) is counted
// once: a duplicate would cross every ray twice and hide a solid from the parity test. A triangle
// whose welded vertices repeat (degenerate) joins nothing and bounds nothing.
//
// Cost: O(n log n) for n triangles (one sort of the 3n edges), about 0.4 s per million triangles.
// Pure function, thread-safe.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::mesh {

enum class ShellKind : std::uint8_t { kSolid = 0, kSurface = 1, kHollow = 2 };

/// "solid", "surface", "hollow".
[[nodiscard]] const char* shellKindName(ShellKind kind);

inline constexpr std::uint32_t kNoComponent = 0xffffffffu;

struct ShellClassification {
  /// Per triangle: 1 when it counts for containment (it lies on a solid component and is not a
  /// duplicate nor degenerate), else 0.
  std::vector<std::uint8_t> bounds_solid;
  /// Per triangle, its component (dense, 0-based, in order of first triangle; kNoComponent for
  /// a degenerate triangle).
  std::vector<std::uint32_t> component_of_triangle;
  std::vector<ShellKind> component_kind;
  std::size_t duplicate_triangles = 0;
  std::size_t degenerate_triangles = 0;
  /// Closed components whose orientation is inconsistent (taken as solid).
  std::size_t inconsistent_components = 0;
  /// Whether the classification was given (the scene's "solid": true | false) rather than found.
  bool overridden = false;

  [[nodiscard]] std::size_t count(ShellKind kind) const;
  /// What containment sees of the whole mesh: kSolid when every component is solid, kSurface or
  /// kHollow when none is (the more frequent of the two), std::nullopt when mixed.
  [[nodiscard]] std::optional<ShellKind> overall() const;
  /// One phrase for logs: "solid", "surface (2 open components)", "3 solid, 1 surface
  /// component(s)", with the duplicates and inconsistent orientations found.
  [[nodiscard]] std::string summary() const;
};

/// Default weld tolerance: this fraction of the mesh's bounding-box diagonal (at least 1e-9 m).
inline constexpr double kRelativeWeldTolerance = 1e-7;

/// Classifies every connected component of `mesh` (see the file comment). `weld_tolerance` in the
/// mesh's units; <= 0 takes kRelativeWeldTolerance of the bounding-box diagonal.
[[nodiscard]] ShellClassification classifyShells(const TriMesh& mesh, double weld_tolerance = 0.0);

/// The classification forced by a scene's override: every component solid (`solid` true) or none
/// (false); duplicates and degenerate triangles still bound nothing.
[[nodiscard]] ShellClassification classifyShellsAs(const TriMesh& mesh, bool solid);

}  // namespace mkp::mesh
