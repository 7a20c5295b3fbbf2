#pragma once
// Private: the state behind CollisionEnvironment (our flat model) and CollisionBody (an FCL
// OBBRSS tree). Not installed, not included by any public header.

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/collision/environment_model.hpp"
#include "mkp/collision/triangle_intersection.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision::detail {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

/// Throws std::invalid_argument naming `what` for an empty mesh, an index out of range or a
/// non-finite vertex.
void validateMesh(const mesh::TriMesh& mesh, const char* what);
/// Builds the OBBRSS BVH of a validated mesh (vertices as given). `fast_fit` skips FCL's
/// eigen-decomposition fitting (inner nodes: boxes in the mesh's axes, leaves: flat boxes in the
/// triangle's plane): ~3x cheaper to build, used for small bodies rebuilt on every call and for
/// bodies modelled about their own axes (CollisionBody).
std::unique_ptr<Bvh> buildBvh(const mesh::TriMesh& mesh, bool fast_fit = false);

/// Whether the half-line o + s d (s > 0) crosses triangle (a, b, c), edges included.
bool rayHitsTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c);
/// Three generic (non axis-aligned) ray directions used for the majority vote.
const std::array<Eigen::Vector3d, 3>& parityDirections();

/// The environment: a view of a flat model (environment_model.hpp), owned or mapped. The per
/// obstacle boxes are unpacked into Eigen types at view time (O(obstacles)); everything per
/// triangle is read in place.
struct EnvironmentImpl {
  std::shared_ptr<const void> owner;  // keeps `bytes` alive: a buffer or a mapping
  std::span<const std::byte> bytes;
  ModelHeader header{};
  std::span<const ModelVertex> vertices;
  std::span<const ModelTriangle> triangles;
  std::span<const std::uint32_t> obstacle_of_triangle;
  std::span<const std::uint8_t> bounds_solid;  // 1 when the triangle bounds a solid
  std::span<const ModelNode> nodes;
  std::span<const std::uint32_t> leaf_triangles;
  std::uint32_t obstacle_count = 0;
  std::vector<Eigen::AlignedBox3d> obstacle_box;  // per obstacle, empty box when no triangle
  std::vector<Eigen::Vector3d> obstacle_probe;    // one vertex of each obstacle
  // Per obstacle, the box of its triangles that bound a solid (empty: it can hold nothing).
  std::vector<Eigen::AlignedBox3d> solid_box;
  // Obstacle k's triangles that bound a solid:
  // obstacle_triangles[obstacle_first[k] .. obstacle_first[k + 1]).
  std::span<const std::uint32_t> obstacle_first;
  std::span<const std::uint32_t> obstacle_triangles;
  // Every triangle of obstacle k: obstacle_all_triangles[obstacle_all_first[k] .. [k + 1]).
  std::span<const std::uint32_t> obstacle_all_first;
  std::span<const std::uint32_t> obstacle_all_triangles;
  // Obstacle k's floor hull: footprint_points[footprint_first[k] .. [k + 1]).
  std::span<const std::uint32_t> footprint_first;
  std::span<const ModelPoint2> footprint_points;

  /// A view of `bytes` (already checked by checkModel).
  EnvironmentImpl(std::span<const std::byte> bytes, std::shared_ptr<const void> owner);

  [[nodiscard]] Eigen::Vector3d vertex(std::uint32_t v) const {
    const double* p = vertices[v].p;
    return {p[0], p[1], p[2]};
  }
  [[nodiscard]] Triangle3 triangle(std::size_t i) const {
    const auto& t = triangles[i].v;
    return {vertex(t[0]), vertex(t[1]), vertex(t[2])};
  }
  /// Obstacles whose solid triangles the ray from o along d crosses an odd number of times,
  /// ascending.
  [[nodiscard]] std::vector<std::uint32_t> oddObstacles(const Eigen::Vector3d& o,
                                                        const Eigen::Vector3d& d) const;
  /// How many of obstacle k's solid triangles the ray from o along d crosses (as oddObstacles
  /// counts).
  [[nodiscard]] std::size_t rayHits(std::uint32_t k, const Eigen::Vector3d& o,
                                    const Eigen::Vector3d& d) const;
  /// The obstacles among `candidates` that hold point o (two of the three parity rays odd), in
  /// the candidates' order.
  [[nodiscard]] std::vector<std::uint32_t> holding(const std::vector<std::uint32_t>& candidates,
                                                   const Eigen::Vector3d& o) const;
};

/// A node's box as centre and half extents in double, padded by a nanometre-scale margin so
/// that the roundings of this conversion never let a box miss a triangle it holds.
inline void nodeBox(const ModelNode& n, Eigen::Vector3d& centre, Eigen::Vector3d& half) {
  for (int k = 0; k < 3; ++k) {
    const double lo = n.lo[k], hi = n.hi[k];
    centre[k] = 0.5 * (lo + hi);
    half[k] = 0.5 * (hi - lo) + 1e-12 * (1.0 + std::abs(centre[k]));
  }
}

struct BodyImpl {
  std::unique_ptr<Bvh> bvh;
  mesh::TriMesh mesh_M;
  Eigen::AlignedBox3d box_M;  // of mesh_M's vertices
};

}  // namespace mkp::collision::detail
