#pragma once
// Collision geometry built once and queried many times: the fixed environment (all obstacles
// merged into one tree: our flat model of environment_model.hpp, which can be mapped from shared
// memory or a file) and the manikin members (each a mesh in its own frame M, with an FCL OBBRSS
// tree behind a pimpl, its boxes fitted in M's axes). Queries live in collision_line.hpp.
//
// What is ours and why: FCL's BVHModel holds pointers and std::vectors, so it cannot live in
// shared memory, and its OBBRSS nodes cost ~600 bytes a triangle; the environment's tree is ours
// (32-byte boxes, ~50-90 bytes a triangle with the mesh). FCL stays for the members, the cone's
// small tree, and the triangle-level tests (intersection, distance).
//
// Both classes are move-only and thread-compatible: const member
// functions and the const queries of collision_line.hpp only read the geometry, so any number
// of threads may query the same objects at once; moving or destroying an object needs
// exclusive access. A moved-from object may only be destroyed or assigned to.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "mkp/collision/environment_model.hpp"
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
/// The points x with lo <= axis . x <= hi (a plane when lo == hi): a region a query can
/// descend the environment's tree with (CollisionEnvironment::forEachTriangleInSlabs).
struct Slab {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lo = 0.0, hi = 0.0;
};

class CollisionEnvironment {
 public:
  /// Builds the model in memory of its own (ModelBuild). `obstacle_of_triangle[i]` is the
  /// obstacle of triangle i; obstacle indices are 0..max (gaps allowed: they give obstacles
  /// without triangles). `bounds_solid[i]` (0 or 1) says whether triangle i bounds a solid;
  /// empty: every triangle does. Throws std::invalid_argument for an empty mesh, a size
  /// mismatch, a vertex index out of range or a non-finite vertex. Cost: O(n log n); see
  /// docs/benchmarks.md (bench_geometry) for the time and bytes per triangle.
  CollisionEnvironment(const mesh::TriMesh& mesh_W, std::vector<std::uint32_t> obstacle_of_triangle,
                       std::vector<std::uint8_t> bounds_solid = {});
  /// A view of a model built elsewhere (a shared-memory segment, a mapped cache file): nothing
  /// is copied but the per-obstacle boxes. `owner` keeps the bytes alive (it may be null when
  /// the caller does). Throws std::invalid_argument with checkModel's line when the bytes do not
  /// hold a model (kDeep also checks every index and the payload hash).
  static CollisionEnvironment view(std::span<const std::byte> model,
                                   std::shared_ptr<const void> owner,
                                   ModelCheck check = ModelCheck::kHeader);
  /// Convenience: obstacle i is obstacles_W[i], every triangle bounding a solid.
  static CollisionEnvironment fromObstacles(const std::vector<mesh::TriMesh>& obstacles_W);

  CollisionEnvironment(CollisionEnvironment&&) noexcept;
  CollisionEnvironment& operator=(CollisionEnvironment&&) noexcept;
  CollisionEnvironment(const CollisionEnvironment&) = delete;
  CollisionEnvironment& operator=(const CollisionEnvironment&) = delete;
  ~CollisionEnvironment();

  [[nodiscard]] std::size_t triangleCount() const;
  [[nodiscard]] std::size_t obstacleCount() const;
  /// The mesh as the model holds it (for consumers that need triangles: no copy of the mesh is
  /// needed beside the model). Throw std::out_of_range for an index out of range.
  [[nodiscard]] std::size_t vertexCount() const;
  [[nodiscard]] Eigen::Vector3d vertex(std::size_t v) const;
  [[nodiscard]] std::array<std::uint32_t, 3> triangle(std::size_t t) const;
  /// Every triangle of obstacle k, ascending; its box (empty when it has none); the box of all.
  [[nodiscard]] std::span<const std::uint32_t> obstacleTriangles(std::size_t k) const;
  [[nodiscard]] Eigen::AlignedBox3d obstacleBox(std::size_t k) const;
  /// Obstacle k's floor hull (floorHull of its triangles, stored in the model): counter-clockwise,
  /// empty when it has no triangles.
  [[nodiscard]] std::vector<Eigen::Vector2d> obstacleFootprint(std::size_t k) const;
  [[nodiscard]] Eigen::AlignedBox3d box() const;
  /// The model's bytes (to write it to a segment or a file) and the hash of its inputs.
  [[nodiscard]] std::span<const std::byte> model() const;
  [[nodiscard]] std::uint64_t geometryHash() const;
  [[nodiscard]] std::uint32_t obstacleOfTriangle(std::size_t triangle) const;
  /// Whether triangle i bounds a solid (takes part in containment).
  [[nodiscard]] bool boundsSolid(std::size_t triangle) const;
  /// Indices of the obstacles whose solid encloses p_WQ (ray parity over the triangles that bound
  /// a solid, majority of three rays, BVH-accelerated: O(log n + hits)).
  [[nodiscard]] std::vector<std::uint32_t> obstaclesContaining(const Eigen::Vector3d& p_WQ) const;
  /// Calls `f(triangle)` for the triangles of every leaf of the tree whose box meets all
  /// `slabs` (a superset of the triangles that do: the caller tests each), in no set order,
  /// until `f` returns true; returns whether it did. A thin slab meets the surfaces along a
  /// curve: O(log n + k) where a scan of an obstacle's triangles is O(n).
  bool forEachTriangleInSlabs(std::span<const Slab> slabs,
                              const std::function<bool(std::uint32_t)>& f) const;

  /// Implementation access for the queries in this library; not for users.
  [[nodiscard]] const detail::EnvironmentImpl& impl() const { return *impl_; }

 private:
  explicit CollisionEnvironment(std::unique_ptr<detail::EnvironmentImpl> impl);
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
