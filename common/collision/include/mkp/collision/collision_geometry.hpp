#pragma once
// Collision geometry built once and queried many times: the fixed environment (all obstacles
// merged into one BVH) and the manikin members (each a mesh in its own frame M). FCL stays
// behind a pimpl; queries live in collision_line.hpp.
//
// Both classes are move-only (they own an FCL BVH) and thread-compatible: const member
// functions and the const queries of collision_line.hpp only read the geometry, so any number
// of threads may query the same objects at once; moving or destroying an object needs
// exclusive access. A moved-from object may only be destroyed or assigned to.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision {

namespace detail {
struct EnvironmentImpl;
struct BodyImpl;
}  // namespace detail

/// The fixed cluttered environment, in world frame W. Every triangle carries the index of the
/// obstacle it belongs to, so results can be reported per obstacle.
///
/// Containment (a body inside an obstacle, found by ray parity) is the one predicate every
/// consumer asks (the collision line, the boolean queries, the prism stack, obstaclesContaining):
/// only the triangles that bound a solid take part in it (mesh::classifyShells: an open skin, a
/// duct or a hollow lining would otherwise contain everything inside it). Every triangle takes
/// part in the crossing tests, so a member crossing a skin still collides, and an obstacle of any
/// kind lying wholly inside a member is still found.
class CollisionEnvironment {
 public:
  /// Builds the BVH (OBBRSS). `obstacle_of_triangle[i]` is the obstacle of triangle i; obstacle
  /// indices are 0..max (gaps allowed: they give obstacles without triangles). `bounds_solid[i]`
  /// (0 or 1) says whether triangle i bounds a solid; empty: every triangle does.
  /// Throws std::invalid_argument for an empty mesh, a size mismatch, a vertex index out of
  /// range or a non-finite vertex. Cost: O(n log n); about 0.3 s per 100k triangles, 4-6 s
  /// per million, and about 600 MB resident per million triangles (FCL's 2n OBBRSS nodes of
  /// 256 bytes dominate).
  CollisionEnvironment(const mesh::TriMesh& mesh_W, std::vector<std::uint32_t> obstacle_of_triangle,
                       std::vector<std::uint8_t> bounds_solid = {});
  /// Convenience: obstacle i is obstacles_W[i], every triangle bounding a solid.
  static CollisionEnvironment fromObstacles(const std::vector<mesh::TriMesh>& obstacles_W);

  CollisionEnvironment(CollisionEnvironment&&) noexcept;
  CollisionEnvironment& operator=(CollisionEnvironment&&) noexcept;
  CollisionEnvironment(const CollisionEnvironment&) = delete;
  CollisionEnvironment& operator=(const CollisionEnvironment&) = delete;
  ~CollisionEnvironment();

  [[nodiscard]] std::size_t triangleCount() const;
  [[nodiscard]] std::size_t obstacleCount() const;
  [[nodiscard]] std::uint32_t obstacleOfTriangle(std::size_t triangle) const;
  /// Whether triangle i bounds a solid (takes part in containment).
  [[nodiscard]] bool boundsSolid(std::size_t triangle) const;
  /// Indices of the obstacles whose solid encloses p_WQ (ray parity over the triangles that bound
  /// a solid, majority of three rays, BVH-accelerated: O(log n + hits)).
  [[nodiscard]] std::vector<std::uint32_t> obstaclesContaining(const Eigen::Vector3d& p_WQ) const;

  /// Implementation access for the queries in this library; not for users.
  [[nodiscard]] const detail::EnvironmentImpl& impl() const { return *impl_; }

 private:
  std::unique_ptr<detail::EnvironmentImpl> impl_;
};

/// A rigid member (or any moving part) as a mesh in its own frame M, with its BVH.
class CollisionBody {
 public:
  /// Throws std::invalid_argument for an empty mesh, a vertex index out of range or a
  /// non-finite vertex. Cost: O(n log n), microseconds for a few hundred triangles.
  explicit CollisionBody(const mesh::TriMesh& mesh_M);

  CollisionBody(CollisionBody&&) noexcept;
  CollisionBody& operator=(CollisionBody&&) noexcept;
  CollisionBody(const CollisionBody&) = delete;
  CollisionBody& operator=(const CollisionBody&) = delete;
  ~CollisionBody();

  [[nodiscard]] std::size_t triangleCount() const;
  [[nodiscard]] const mesh::TriMesh& mesh_M() const;

  [[nodiscard]] const detail::BodyImpl& impl() const { return *impl_; }

 private:
  std::unique_ptr<detail::BodyImpl> impl_;
};

}  // namespace mkp::collision
