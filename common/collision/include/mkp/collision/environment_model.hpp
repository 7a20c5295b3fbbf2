#pragma once
// The environment's collision model as one flat, position-independent block of bytes: built once
// (by the server, or by CollisionEnvironment's own constructor), then mapped read-only by every
// agent process from shared memory or from a cache file, and queried in place.
//
// Why our own tree and not FCL's: fcl::BVHModel owns its nodes and vertices through pointers
// and std::vectors, so it cannot live in shared memory, and its OBBRSS nodes cost ~600 bytes per
// triangle. Here the nodes are 32-byte axis-aligned boxes with float bounds rounded outward (so
// every box holds its triangles exactly), up to kLeafTriangles triangles a leaf; the vertices
// stay doubles, so every leaf test sees the same numbers as before. FCL and libccd stay for the
// manikin's members (small trees rebuilt rarely), the cone, and the triangle-level tests.
//
// Layout: ModelHeader, then sections at 8-byte aligned offsets from the header, each named by a
// ModelSection. Every type is trivially copyable with a pinned size; kModelVersion changes with
// any of them. A block from outside the process (a cache file) is checked with checkModel(...,
// kDeep) before use: every offset, index and the payload hash.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision {

inline constexpr std::uint64_t kModelMagic = 0x444d564e45504b4dULL;  // "MKPENVMD"
// 1: AABB tree (float bounds rounded outward), leaves of up to 4 triangles, double vertices.
// 2: every obstacle's triangles (not only those bounding a solid), so that no process needs a
//    mesh of its own beside the model.
// 3: every obstacle's floor hull (mkp/collision/floor_hull.hpp), so that no process reads a
//    whole mesh to find it when it starts.
inline constexpr std::uint32_t kModelVersion = 3;
inline constexpr std::uint32_t kLeafTriangles = 4;

struct ModelSection {
  std::uint64_t offset;  // from the start of the header
  std::uint64_t bytes;
};

struct ModelHeader {
  std::uint64_t magic;
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint64_t total_bytes;
  std::uint64_t geometry_hash;  // of the inputs: vertices, triangles, obstacles, solid flags
  std::uint64_t payload_hash;   // of every byte after the header
  std::uint64_t vertex_count, triangle_count, node_count, obstacle_count, solid_triangle_count;
  ModelSection vertices, triangles, obstacle_of_triangle, bounds_solid, nodes, leaf_triangles,
      obstacles, obstacle_first, obstacle_triangles, obstacle_all_first, obstacle_all_triangles;
  // Obstacle k's floor hull: footprint_points[footprint_first[k] .. footprint_first[k + 1]).
  std::uint64_t footprint_point_count;
  ModelSection footprint_first, footprint_points;
  std::uint64_t reserved[3];  // zero
};

struct ModelVertex {
  double p[3];
};
struct ModelTriangle {
  std::uint32_t v[3];
};
struct ModelPoint2 {
  double p[2];
};
/// A box of the tree. Inner node (count == 0): children at `first` and `first + 1`. Leaf:
/// leaf_triangles[first .. first + count) are its triangles.
struct ModelNode {
  float lo[3];
  float hi[3];
  std::uint32_t first;
  std::uint32_t count;
};
/// Per obstacle: its box, the box of its triangles that bound a solid (min > max: empty) and one
/// of its vertices (probe) for the "obstacle inside the body" test.
struct ModelObstacle {
  double box_lo[3], box_hi[3];
  double solid_lo[3], solid_hi[3];
  double probe[3];
};

static_assert(std::is_trivially_copyable_v<ModelHeader> && sizeof(ModelHeader) == 320);
static_assert(std::is_trivially_copyable_v<ModelNode> && sizeof(ModelNode) == 32);
static_assert(sizeof(ModelVertex) == 24 && sizeof(ModelTriangle) == 12 &&
              sizeof(ModelPoint2) == 16);
static_assert(sizeof(ModelObstacle) == 120);

struct ModelBuildOptions {
  /// Threads for the tree build (0: the machine's cores).
  unsigned threads = 0;
  /// Called now and then with the fraction done, in [0, 1], from the building thread.
  std::function<void(double)> progress;
  /// geometryHash() of these inputs when the caller has it already (a cache lookup needs it
  /// before the build): the build does not hash the whole mesh a second time.
  std::optional<std::uint64_t> geometry_hash;
};

namespace detail {
/// The tree as the building threads left it, stitched where it is written (no merged copy): the
/// top levels, where each part's root has its slot, then each part's other nodes in turn.
struct TreeParts {
  std::vector<ModelNode> top;
  struct Part {
    std::uint32_t slot = 0;        // the part's root is top[slot]
    std::uint32_t offset = 0;      // where its node 1 lands in the written array
    std::vector<ModelNode> nodes;  // its root at 0, child indices its own
  };
  std::vector<Part> parts;
  [[nodiscard]] std::size_t size() const;
};
}  // namespace detail

/// A model built in memory, ready to be written where it will live (a shared-memory segment, a
/// file, a buffer). It owns the mesh and obstacle indices it was given: a caller that moves them
/// in, and writes with moveInto(), never holds the inputs, the build and the model at once.
class ModelBuild {
 public:
  /// `obstacle_of_triangle[i]` is triangle i's obstacle (indices 0..max, gaps allowed);
  /// `bounds_solid[i]` whether it bounds a solid (empty: every triangle does). Throws
  /// std::invalid_argument as CollisionEnvironment's constructor documents.
  ModelBuild(mesh::TriMesh mesh_W, std::vector<std::uint32_t> obstacle_of_triangle,
             std::span<const std::uint8_t> bounds_solid = {},
             const ModelBuildOptions& options = {});

  /// Bytes write() fills.
  [[nodiscard]] std::size_t bytes() const { return header_.total_bytes; }
  [[nodiscard]] std::uint64_t geometryHash() const { return header_.geometry_hash; }
  /// Writes the model into `out` (bytes() long, 8-byte aligned).
  void write(std::span<std::byte> out) const;
  /// As write(), freeing each of the build's arrays once copied, so that the build and the
  /// written model are never both resident; the build is empty afterwards.
  void moveInto(std::span<std::byte> out) &&;

 private:
  template <class Self>
  static void writeSections(Self& self, std::span<std::byte> out);

  ModelHeader header_{};
  mesh::TriMesh mesh_;
  std::vector<std::uint32_t> obstacle_of_triangle_;
  std::vector<std::uint8_t> bounds_solid_;
  detail::TreeParts nodes_;
  std::vector<std::uint32_t> leaf_triangles_;
  std::vector<ModelObstacle> obstacles_;
  std::vector<std::uint32_t> obstacle_first_, obstacle_triangles_;
  std::vector<std::uint32_t> obstacle_all_first_, obstacle_all_triangles_;
  std::vector<std::uint32_t> footprint_first_;
  std::vector<ModelPoint2> footprint_points_;
};

/// The content hash of a model's inputs, as ModelBuild stores it (a cache key).
[[nodiscard]] std::uint64_t geometryHash(const mesh::TriMesh& mesh_W,
                                         std::span<const std::uint32_t> obstacle_of_triangle,
                                         std::span<const std::uint8_t> bounds_solid);

/// A 64-bit hash of bytes (8 at a time; not cryptographic): cache keys and payload checks.
[[nodiscard]] std::uint64_t hashBytes(const void* data, std::size_t size,
                                      std::uint64_t seed = 0x9e3779b97f4a7c15ULL);

/// hashBytes fed in pieces: the same value as one call over the pieces put end to end.
class StreamHash {
 public:
  explicit StreamHash(std::uint64_t seed = 0x9e3779b97f4a7c15ULL);
  void update(const void* data, std::size_t size);
  [[nodiscard]] std::uint64_t finish() const;

 private:
  std::uint64_t a_, b_;
  std::uint64_t total_ = 0;
  unsigned char carry_[16] = {};
  std::size_t held_ = 0;
};

/// geometryHash() of inputs given an obstacle at a time, without the merged copy of the meshes
/// (a cache lookup of a mock-up of millions of triangles). Each phase over every obstacle in
/// turn, in this order: vertices, then triangles (`first_vertex`: the obstacle's first vertex in
/// the merged array), then each triangle's obstacle, then the solid flags; then finish().
class GeometryHasher {
 public:
  void vertices(std::span<const Eigen::Vector3d> vertices);
  void triangles(std::span<const std::array<std::uint32_t, 3>> triangles,
                 std::uint32_t first_vertex);
  void obstacles(std::span<const std::uint32_t> obstacle_of_triangle);
  /// As obstacles() for `triangle_count` triangles all of `obstacle`.
  void obstacle(std::uint32_t obstacle, std::size_t triangle_count);
  void boundsSolid(std::span<const std::uint8_t> bounds_solid);
  [[nodiscard]] std::uint64_t finish();

 private:
  enum class Phase { kVertices, kTriangles, kObstacles, kBoundsSolid };
  void enter(Phase phase);
  Phase phase_ = Phase::kVertices;
  StreamHash hash_;
  std::uint64_t triangles_ = 0;
  std::uint64_t bounds_fed_ = 0;
};

enum class ModelCheck {
  kHeader,  ///< magic, version, sizes and sections: O(1), for a block our own server wrote
  kDeep,    ///< also every index and the payload hash: O(n), for a block read from disk
};

/// Empty when `bytes` holds a usable model; else one line saying what is wrong.
[[nodiscard]] std::string checkModel(std::span<const std::byte> bytes, ModelCheck depth);

}  // namespace mkp::collision
