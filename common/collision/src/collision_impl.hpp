#pragma once
// Private: the FCL-backed state behind CollisionEnvironment and CollisionBody. Not installed,
// not included by any public header.

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/collision/triangle_intersection.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision::detail {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

/// Throws std::invalid_argument naming `what` for an empty mesh, an index out of range or a
/// non-finite vertex.
void validateMesh(const mesh::TriMesh& mesh, const char* what);
/// Builds the OBBRSS BVH of a validated mesh (vertices as given). `fast_fit` skips FCL's
/// eigen-decomposition fitting (inner nodes: world-axis boxes, leaves: flat boxes in the
/// triangle's plane): ~3x cheaper to build, used for small bodies rebuilt on every call.
std::unique_ptr<Bvh> buildBvh(const mesh::TriMesh& mesh, bool fast_fit = false);

/// Whether the half-line o + s d (s > 0) crosses triangle (a, b, c), edges included.
bool rayHitsTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c);
/// Three generic (non axis-aligned) ray directions used for the majority vote.
const std::array<Eigen::Vector3d, 3>& parityDirections();

struct EnvironmentImpl {
  std::unique_ptr<Bvh> bvh;  // holds the vertices and triangles (FCL keeps the input order)
  std::vector<std::uint32_t> obstacle_of_triangle;
  std::uint32_t obstacle_count = 0;
  std::vector<Eigen::AlignedBox3d> obstacle_box;  // per obstacle, empty box when no triangle
  std::vector<Eigen::Vector3d> obstacle_probe;    // one vertex of each obstacle
  // Per triangle, 1 when it bounds a solid (see CollisionEnvironment); per obstacle, the box of
  // those triangles (empty: the obstacle can hold nothing).
  std::vector<std::uint8_t> bounds_solid;
  std::vector<Eigen::AlignedBox3d> solid_box;
  // Obstacle k's triangles that bound a solid:
  // obstacle_triangles[obstacle_first[k] .. obstacle_first[k + 1]).
  std::vector<std::uint32_t> obstacle_first;
  std::vector<std::uint32_t> obstacle_triangles;

  [[nodiscard]] Triangle3 triangle(std::size_t i) const {
    const fcl::Triangle& t = bvh->tri_indices[i];
    return {bvh->vertices[t[0]], bvh->vertices[t[1]], bvh->vertices[t[2]]};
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

struct BodyImpl {
  std::unique_ptr<Bvh> bvh;
  mesh::TriMesh mesh_M;
  Eigen::AlignedBox3d box_M;  // of mesh_M's vertices
};

}  // namespace mkp::collision::detail
