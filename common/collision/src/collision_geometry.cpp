#include "mkp/collision/collision_geometry.hpp"

#include <fcl/geometry/bvh/detail/BV_fitter_base.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "collision_impl.hpp"
#include "pair_traversal.hpp"

namespace mkp::collision {
namespace detail {

void validateMesh(const mesh::TriMesh& mesh, const char* what) {
  if (mesh.triangles.empty()) {
    throw std::invalid_argument(std::string(what) + ": empty mesh (no triangles)");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      throw std::invalid_argument(std::string(what) + ": vertex " + std::to_string(i) +
                                  " is not finite");
    }
  }
  const std::size_t nv = mesh.vertices.size();
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (std::uint32_t v : mesh.triangles[i]) {
      if (v >= nv) {
        throw std::invalid_argument(std::string(what) + ": triangle " + std::to_string(i) +
                                    " uses vertex " + std::to_string(v) + " but there are only " +
                                    std::to_string(nv) + " vertices");
      }
    }
  }
}

namespace {

// Cheap OBBRSS fitting (no eigen-decomposition). Inner nodes: the world axes sorted by
// decreasing extent (FCL's splitter cuts along axis 0); leaves: a flat box in the triangle's
// plane. The OBB is the bounding box in those axes, the RSS its mid-plane rectangle swept by the
// smallest half extent, so both contain the primitives.
class AxisAlignedFitter final : public fcl::detail::BVFitterBase<fcl::OBBRSSd> {
 public:
  void set(fcl::Vector3d* vertices, fcl::Triangle* tris, fcl::BVHModelType) override {
    vertices_ = vertices;
    tris_ = tris;
  }
  void set(fcl::Vector3d* vertices, fcl::Vector3d*, fcl::Triangle* tris,
           fcl::BVHModelType type) override {
    set(vertices, tris, type);
  }
  void clear() override {
    vertices_ = nullptr;
    tris_ = nullptr;
  }
  fcl::OBBRSSd fit(unsigned int* primitive_indices, int num_primitives) override {
    if (num_primitives == 1) return fitTriangle(tris_[primitive_indices[0]]);
    return fitBox(primitive_indices, num_primitives);
  }

 private:
  fcl::OBBRSSd fitBox(const unsigned int* primitive_indices, int num_primitives) const {
    Eigen::AlignedBox3d box;
    for (int i = 0; i < num_primitives; ++i) {
      const fcl::Triangle& t = tris_[primitive_indices[i]];
      for (int k = 0; k < 3; ++k) box.extend(vertices_[t[k]]);
    }
    const Eigen::Vector3d half = 0.5 * box.sizes();
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return half[a] > half[b]; });
    Eigen::Matrix3d axis;
    axis.col(0) = Eigen::Vector3d::Unit(order[0]);
    axis.col(1) = Eigen::Vector3d::Unit(order[1]);
    axis.col(2) = axis.col(0).cross(axis.col(1));
    const Eigen::Vector3d c = axis.transpose() * box.center();
    const Eigen::Vector3d e(half[order[0]], half[order[1]], half[order[2]]);
    return fromBox(axis, c - e, c + e);
  }

  // Leaves: a flat box in the triangle's plane, axis 0 along its longest edge.
  fcl::OBBRSSd fitTriangle(const fcl::Triangle& t) const {
    const std::array<Eigen::Vector3d, 3> p{vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]};
    int longest = 0;
    double best = -1.0;
    for (int k = 0; k < 3; ++k) {
      const double len = (p[(k + 1) % 3] - p[k]).squaredNorm();
      if (len > best) {
        best = len;
        longest = k;
      }
    }
    Eigen::Vector3d a0 = p[(longest + 1) % 3] - p[longest];
    Eigen::Vector3d a2 = a0.cross(p[(longest + 2) % 3] - p[longest]);
    if (!(a0.norm() > 0.0) || !(a2.norm() > 0.0)) {  // degenerate: fall back to a box
      unsigned int id = static_cast<unsigned int>(&t - tris_);
      return fitBox(&id, 1);
    }
    a0.normalize();
    a2.normalize();
    Eigen::Matrix3d axis;
    axis << a0, a2.cross(a0), a2;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& q : p) {
      const Eigen::Vector3d c = axis.transpose() * q;
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    return fromBox(axis, lo, hi);
  }

  static fcl::OBBRSSd fromBox(const Eigen::Matrix3d& axis, const Eigen::Vector3d& lo,
                              const Eigen::Vector3d& hi) {
    const Eigen::Vector3d e = 0.5 * (hi - lo);
    const Eigen::Vector3d centre = axis * (0.5 * (hi + lo));
    fcl::OBBRSSd bv;
    bv.obb.axis = axis;
    bv.obb.To = centre;
    bv.obb.extent = e;
    bv.rss.axis = axis;
    bv.rss.To = centre - e[0] * axis.col(0) - e[1] * axis.col(1);
    bv.rss.l[0] = 2.0 * e[0];
    bv.rss.l[1] = 2.0 * e[1];
    bv.rss.r = e[2];
    return bv;
  }

  fcl::Vector3d* vertices_ = nullptr;
  fcl::Triangle* tris_ = nullptr;
};

}  // namespace

std::unique_ptr<Bvh> buildBvh(const mesh::TriMesh& mesh, bool fast_fit) {
  auto bvh = std::make_unique<Bvh>();
  if (fast_fit) bvh->bv_fitter = std::make_shared<AxisAlignedFitter>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  const int n_tris = static_cast<int>(mesh.triangles.size());
  const int n_verts = static_cast<int>(mesh.vertices.size());
  if (bvh->beginModel(n_tris, n_verts) != fcl::BVH_OK ||
      bvh->addSubModel(mesh.vertices, tris) != fcl::BVH_OK || bvh->endModel() != fcl::BVH_OK) {
    throw std::runtime_error("mkp::collision: FCL failed to build the BVH");
  }
  return bvh;
}

bool rayHitsTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Moller-Trumbore.
  const Eigen::Vector3d e1 = b - a;
  const Eigen::Vector3d e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (det == 0.0) return false;  // ray parallel to the triangle
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - a;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = inv * d.dot(q);
  if (v < 0.0 || u + v > 1.0) return false;
  return inv * e2.dot(q) > 0.0;
}

const std::array<Eigen::Vector3d, 3>& parityDirections() {
  static const std::array<Eigen::Vector3d, 3> dirs{
      Eigen::Vector3d(1.0, 0.3157, 0.2213).normalized(),
      Eigen::Vector3d(-0.2718, 1.0, 0.1414).normalized(),
      Eigen::Vector3d(0.1732, -0.2236, 1.0).normalized()};
  return dirs;
}

namespace {

// Ray against a node's box (slab test), slightly inflated so flat boxes around coplanar
// triangles still hit.
bool rayHitsNode(const ModelNode& n, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t_min = 0.0;
  double t_max = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double pad =
        1e-9 * (std::abs(static_cast<double>(n.hi[i])) + std::abs(static_cast<double>(n.lo[i]))) +
        1e-12;
    const double lo = n.lo[i] - pad, hi = n.hi[i] + pad;
    if (std::abs(d[i]) < 1e-300) {
      if (o[i] < lo || o[i] > hi) return false;
      continue;
    }
    double t1 = (lo - o[i]) / d[i];
    double t2 = (hi - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_min = std::max(t_min, t1);
    t_max = std::min(t_max, t2);
    if (t_max < t_min) return false;
  }
  return true;
}

}  // namespace

std::vector<std::uint32_t> EnvironmentImpl::oddObstacles(const Eigen::Vector3d& o,
                                                         const Eigen::Vector3d& d) const {
  std::vector<std::uint32_t> hits;
  std::vector<std::uint32_t> stack{0};
  while (!stack.empty()) {
    const std::uint32_t id = stack.back();
    stack.pop_back();
    const ModelNode& node = nodes[id];
    if (!rayHitsNode(node, o, d)) continue;
    if (node.count == 0) {
      stack.push_back(node.first);
      stack.push_back(node.first + 1);
      continue;
    }
    for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
      const std::uint32_t tri = leaf_triangles[k];
      if (!bounds_solid[tri]) continue;
      const Triangle3 T = triangle(tri);
      if (rayHitsTriangle(o, d, T[0], T[1], T[2])) hits.push_back(obstacle_of_triangle[tri]);
    }
  }
  std::sort(hits.begin(), hits.end());
  std::vector<std::uint32_t> odd;
  for (std::size_t i = 0; i < hits.size();) {
    std::size_t j = i;
    while (j < hits.size() && hits[j] == hits[i]) ++j;
    if ((j - i) % 2 == 1) odd.push_back(hits[i]);
    i = j;
  }
  return odd;
}

std::size_t EnvironmentImpl::rayHits(std::uint32_t k, const Eigen::Vector3d& o,
                                     const Eigen::Vector3d& d) const {
  std::size_t hits = 0;
  for (std::uint32_t i = obstacle_first[k]; i < obstacle_first[k + 1]; ++i) {
    const Triangle3 T = triangle(obstacle_triangles[i]);
    if (rayHitsTriangle(o, d, T[0], T[1], T[2])) ++hits;
  }
  return hits;
}

// Up to this many triangles in the candidate obstacles, the parity rays are cast against their
// own triangles one by one rather than down the environment's tree (the same counts, without
// walking the tree across the whole scene).
constexpr std::size_t kRayTrianglesByHand = 256;

std::vector<std::uint32_t> EnvironmentImpl::holding(const std::vector<std::uint32_t>& candidates,
                                                    const Eigen::Vector3d& o) const {
  std::vector<std::uint32_t> out;
  std::size_t candidate_triangles = 0;
  for (const std::uint32_t k : candidates)
    candidate_triangles += obstacle_first[k + 1] - obstacle_first[k];
  if (candidate_triangles <= kRayTrianglesByHand) {
    for (const std::uint32_t k : candidates) {
      int votes = 0;
      for (const Eigen::Vector3d& d : parityDirections())
        votes += static_cast<int>(rayHits(k, o, d) % 2);
      if (votes >= 2) out.push_back(k);
    }
    return out;
  }
  std::vector<std::uint32_t> votes;
  for (const Eigen::Vector3d& d : parityDirections()) {
    const auto odd = oddObstacles(o, d);
    votes.insert(votes.end(), odd.begin(), odd.end());
  }
  std::sort(votes.begin(), votes.end());
  for (const std::uint32_t k : candidates) {
    const auto [lo, hi] = std::equal_range(votes.begin(), votes.end(), k);
    if (hi - lo >= 2) out.push_back(k);
  }
  return out;
}

}  // namespace detail

namespace detail {

namespace {
template <class T>
std::span<const T> sectionOf(std::span<const std::byte> bytes, const ModelSection& s) {
  return {reinterpret_cast<const T*>(bytes.data() + s.offset), s.bytes / sizeof(T)};
}
Eigen::AlignedBox3d boxOf(const double* lo, const double* hi) {
  Eigen::AlignedBox3d b;
  b.min() = Eigen::Vector3d(lo[0], lo[1], lo[2]);
  b.max() = Eigen::Vector3d(hi[0], hi[1], hi[2]);
  return b;
}
}  // namespace

EnvironmentImpl::EnvironmentImpl(std::span<const std::byte> b, std::shared_ptr<const void> o)
    : owner(std::move(o)), bytes(b) {
  std::memcpy(&header, bytes.data(), sizeof(header));
  vertices = sectionOf<ModelVertex>(bytes, header.vertices);
  triangles = sectionOf<ModelTriangle>(bytes, header.triangles);
  obstacle_of_triangle = sectionOf<std::uint32_t>(bytes, header.obstacle_of_triangle);
  bounds_solid = sectionOf<std::uint8_t>(bytes, header.bounds_solid);
  nodes = sectionOf<ModelNode>(bytes, header.nodes);
  leaf_triangles = sectionOf<std::uint32_t>(bytes, header.leaf_triangles);
  obstacle_first = sectionOf<std::uint32_t>(bytes, header.obstacle_first);
  obstacle_triangles = sectionOf<std::uint32_t>(bytes, header.obstacle_triangles);
  obstacle_all_first = sectionOf<std::uint32_t>(bytes, header.obstacle_all_first);
  obstacle_all_triangles = sectionOf<std::uint32_t>(bytes, header.obstacle_all_triangles);
  footprint_first = sectionOf<std::uint32_t>(bytes, header.footprint_first);
  footprint_points = sectionOf<ModelPoint2>(bytes, header.footprint_points);
  obstacle_count = static_cast<std::uint32_t>(header.obstacle_count);
  const auto obstacles = sectionOf<ModelObstacle>(bytes, header.obstacles);
  obstacle_box.reserve(obstacle_count);
  solid_box.reserve(obstacle_count);
  obstacle_probe.reserve(obstacle_count);
  for (const ModelObstacle& k : obstacles) {
    obstacle_box.push_back(boxOf(k.box_lo, k.box_hi));
    solid_box.push_back(boxOf(k.solid_lo, k.solid_hi));
    obstacle_probe.emplace_back(k.probe[0], k.probe[1], k.probe[2]);
  }
}

}  // namespace detail

CollisionEnvironment::CollisionEnvironment(std::unique_ptr<detail::EnvironmentImpl> impl)
    : impl_(std::move(impl)) {}

CollisionEnvironment::CollisionEnvironment(const mesh::TriMesh& mesh_W,
                                           std::vector<std::uint32_t> obstacle_of_triangle,
                                           std::vector<std::uint8_t> bounds_solid) {
  ModelBuild build(mesh_W, std::move(obstacle_of_triangle), bounds_solid);
  // Owned storage of 8-byte words: the model's sections are 8-byte aligned.
  auto words = std::shared_ptr<std::uint64_t[]>(new std::uint64_t[(build.bytes() + 7) / 8]);
  const std::span<std::byte> bytes(reinterpret_cast<std::byte*>(words.get()), build.bytes());
  std::move(build).moveInto(bytes);
  impl_ = std::make_unique<detail::EnvironmentImpl>(bytes, std::move(words));
}

CollisionEnvironment CollisionEnvironment::view(std::span<const std::byte> model,
                                                std::shared_ptr<const void> owner,
                                                ModelCheck check) {
  if (const std::string bad = checkModel(model, check); !bad.empty()) {
    throw std::invalid_argument("CollisionEnvironment: " + bad);
  }
  return CollisionEnvironment(std::make_unique<detail::EnvironmentImpl>(model, std::move(owner)));
}

std::span<const std::byte> CollisionEnvironment::model() const { return impl_->bytes; }
std::uint64_t CollisionEnvironment::geometryHash() const { return impl_->header.geometry_hash; }

CollisionEnvironment CollisionEnvironment::fromObstacles(
    const std::vector<mesh::TriMesh>& obstacles_W) {
  mesh::TriMesh merged;
  std::vector<std::uint32_t> obstacle;
  for (std::size_t k = 0; k < obstacles_W.size(); ++k) {
    const auto offset = static_cast<std::uint32_t>(merged.vertices.size());
    const mesh::TriMesh& m = obstacles_W[k];
    merged.vertices.insert(merged.vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const auto& t : m.triangles) {
      merged.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
      obstacle.push_back(static_cast<std::uint32_t>(k));
    }
  }
  return CollisionEnvironment(merged, std::move(obstacle));
}

CollisionEnvironment::CollisionEnvironment(CollisionEnvironment&&) noexcept = default;
CollisionEnvironment& CollisionEnvironment::operator=(CollisionEnvironment&&) noexcept = default;
CollisionEnvironment::~CollisionEnvironment() = default;

std::size_t CollisionEnvironment::triangleCount() const { return impl_->triangles.size(); }
std::size_t CollisionEnvironment::obstacleCount() const { return impl_->obstacle_count; }
std::size_t CollisionEnvironment::vertexCount() const { return impl_->vertices.size(); }

Eigen::Vector3d CollisionEnvironment::vertex(std::size_t v) const {
  if (v >= impl_->vertices.size()) {
    throw std::out_of_range("CollisionEnvironment::vertex: vertex " + std::to_string(v) +
                            " out of range (" + std::to_string(impl_->vertices.size()) +
                            " vertices)");
  }
  return impl_->vertex(static_cast<std::uint32_t>(v));
}

std::array<std::uint32_t, 3> CollisionEnvironment::triangle(std::size_t t) const {
  if (t >= impl_->triangles.size()) {
    throw std::out_of_range("CollisionEnvironment::triangle: triangle " + std::to_string(t) +
                            " out of range (" + std::to_string(impl_->triangles.size()) +
                            " triangles)");
  }
  const auto& v = impl_->triangles[t].v;
  return {v[0], v[1], v[2]};
}

std::span<const std::uint32_t> CollisionEnvironment::obstacleTriangles(std::size_t k) const {
  if (k >= impl_->obstacle_count) {
    throw std::out_of_range("CollisionEnvironment::obstacleTriangles: obstacle " +
                            std::to_string(k) + " out of range");
  }
  const std::uint32_t first = impl_->obstacle_all_first[k];
  return impl_->obstacle_all_triangles.subspan(first, impl_->obstacle_all_first[k + 1] - first);
}

Eigen::AlignedBox3d CollisionEnvironment::obstacleBox(std::size_t k) const {
  if (k >= impl_->obstacle_count) {
    throw std::out_of_range("CollisionEnvironment::obstacleBox: obstacle " + std::to_string(k) +
                            " out of range");
  }
  return impl_->obstacle_box[k];
}

std::vector<Eigen::Vector2d> CollisionEnvironment::obstacleFootprint(std::size_t k) const {
  if (k >= impl_->obstacle_count) {
    throw std::out_of_range("CollisionEnvironment::obstacleFootprint: obstacle " +
                            std::to_string(k) + " out of range");
  }
  std::vector<Eigen::Vector2d> hull;
  for (std::uint32_t i = impl_->footprint_first[k]; i < impl_->footprint_first[k + 1]; ++i)
    hull.emplace_back(impl_->footprint_points[i].p[0], impl_->footprint_points[i].p[1]);
  return hull;
}

Eigen::AlignedBox3d CollisionEnvironment::box() const {
  Eigen::AlignedBox3d all;
  for (const auto& b : impl_->obstacle_box)
    if (!b.isEmpty()) all.extend(b);
  return all;
}

bool CollisionEnvironment::forEachTriangleInSlabs(
    std::span<const Slab> slabs, const std::function<bool(std::uint32_t)>& f) const {
  const auto& env = *impl_;
  return detail::forEachLeafNodeWhere(
      env,
      [&](const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
        for (const Slab& s : slabs) {
          const double mid = s.axis.dot(c), reach = s.axis.cwiseAbs().dot(h);
          if (mid + reach < s.lo || mid - reach > s.hi) return false;
        }
        return true;
      },
      [&](const ModelNode& node) {
        for (std::uint32_t k = 0; k < node.count; ++k)
          if (f(env.leaf_triangles[node.first + k])) return true;
        return false;
      });
}

std::uint32_t CollisionEnvironment::obstacleOfTriangle(std::size_t triangle) const {
  if (triangle >= impl_->obstacle_of_triangle.size()) {
    throw std::out_of_range("CollisionEnvironment::obstacleOfTriangle: triangle " +
                            std::to_string(triangle) + " out of range (" +
                            std::to_string(impl_->obstacle_of_triangle.size()) + " triangles)");
  }
  return impl_->obstacle_of_triangle[triangle];
}

bool CollisionEnvironment::boundsSolid(std::size_t triangle) const {
  if (triangle >= impl_->bounds_solid.size()) {
    throw std::out_of_range("CollisionEnvironment::boundsSolid: triangle " +
                            std::to_string(triangle) + " out of range (" +
                            std::to_string(impl_->bounds_solid.size()) + " triangles)");
  }
  return impl_->bounds_solid[triangle] != 0;
}

std::vector<std::uint32_t> CollisionEnvironment::obstaclesContaining(
    const Eigen::Vector3d& p_WQ) const {
  std::vector<std::uint32_t> votes;
  for (const Eigen::Vector3d& d : detail::parityDirections()) {
    const auto odd = impl_->oddObstacles(p_WQ, d);
    votes.insert(votes.end(), odd.begin(), odd.end());
  }
  std::sort(votes.begin(), votes.end());
  std::vector<std::uint32_t> inside;
  for (std::size_t i = 0; i < votes.size();) {
    std::size_t j = i;
    while (j < votes.size() && votes[j] == votes[i]) ++j;
    if (j - i >= 2) inside.push_back(votes[i]);
    i = j;
  }
  return inside;
}

CollisionBody::CollisionBody(const mesh::TriMesh& mesh_M)
    : impl_(std::make_unique<detail::BodyImpl>()) {
  detail::validateMesh(mesh_M, "CollisionBody");
  impl_->mesh_M = mesh_M;
  for (const auto& p_M : mesh_M.vertices) impl_->box_M.extend(p_M);
  // The axis-aligned fit: a body is modelled in its own frame, about its own axes (the manikin's
  // capsules along z), where the boxes in those axes are as tight as FCL's principal axes. FCL's
  // fit takes an eigen-decomposition per node: a third of each geometric agent's start.
  impl_->bvh = detail::buildBvh(mesh_M, /*fast_fit=*/true);
}

CollisionBody::CollisionBody(CollisionBody&&) noexcept = default;
CollisionBody& CollisionBody::operator=(CollisionBody&&) noexcept = default;
CollisionBody::~CollisionBody() = default;

std::size_t CollisionBody::triangleCount() const { return impl_->mesh_M.triangles.size(); }
const mesh::TriMesh& CollisionBody::mesh_M() const { return impl_->mesh_M; }

}  // namespace mkp::collision
