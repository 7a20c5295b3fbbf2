// Mesh operations: transform, merge, bounds, refinement and surface measures.

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::mesh {
namespace {

using Index = std::uint32_t;

std::uint64_t edgeKey(Index a, Index b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}

}  // namespace

TriMesh transformed(const TriMesh& mesh_M, const Eigen::Isometry3d& X_WM) {
  TriMesh mesh_W;
  mesh_W.vertices.reserve(mesh_M.vertices.size());
  for (const auto& p_MV : mesh_M.vertices) mesh_W.vertices.push_back(X_WM * p_MV);
  mesh_W.triangles = mesh_M.triangles;
  // An Isometry3d may still carry a reflection; keep the normals outward if it does.
  if (X_WM.linear().determinant() < 0.0) {
    for (auto& t : mesh_W.triangles) std::swap(t[1], t[2]);
  }
  return mesh_W;
}

void append(TriMesh& into, const TriMesh& from) {
  if (into.vertices.size() + from.vertices.size() > std::numeric_limits<Index>::max()) {
    throw std::length_error("mkp::mesh::append: more than 2^32-1 vertices");
  }
  const auto offset = static_cast<Index>(into.vertices.size());
  into.vertices.insert(into.vertices.end(), from.vertices.begin(), from.vertices.end());
  into.triangles.reserve(into.triangles.size() + from.triangles.size());
  for (const auto& t : from.triangles) {
    into.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds(const TriMesh& mesh) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-kInf);
  // Only vertices used by a triangle count: an empty mesh stays {+inf, -inf}.
  for (const auto& t : mesh.triangles) {
    for (const Index i : t) {
      lo = lo.cwiseMin(mesh.vertices[i]);
      hi = hi.cwiseMax(mesh.vertices[i]);
    }
  }
  return {lo, hi};
}

TriMesh refined(const TriMesh& mesh, int levels) {
  if (levels < 0) {
    throw std::invalid_argument(fmt::format("refined: levels must be >= 0, got {}", levels));
  }
  TriMesh current = mesh;
  for (int level = 0; level < levels; ++level) {
    TriMesh next;
    next.vertices = current.vertices;
    next.triangles.reserve(current.triangles.size() * 4);
    // One midpoint per undirected edge, so neighbouring triangles share it (stays closed).
    std::map<std::uint64_t, Index> midpoints;
    auto midpoint = [&](Index a, Index b) {
      const std::uint64_t key = edgeKey(std::min(a, b), std::max(a, b));
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      next.vertices.push_back(0.5 * (current.vertices[a] + current.vertices[b]));
      const auto index = static_cast<Index>(next.vertices.size() - 1);
      midpoints.emplace(key, index);
      return index;
    };
    for (const auto& t : current.triangles) {
      const Index ab = midpoint(t[0], t[1]);
      const Index bc = midpoint(t[1], t[2]);
      const Index ca = midpoint(t[2], t[0]);
      next.triangles.push_back({t[0], ab, ca});
      next.triangles.push_back({t[1], bc, ab});
      next.triangles.push_back({t[2], ca, bc});
      next.triangles.push_back({ab, bc, ca});
    }
    current = std::move(next);
  }
  return current;
}

double signedVolume(const TriMesh& mesh) {
  double six_v = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

double surfaceArea(const TriMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    area += 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  return area;
}

bool isClosedAndOriented(const TriMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  // Each directed edge must occur exactly once and its reverse exactly once.
  std::map<std::uint64_t, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Index a = t[k], b = t[(k + 1) % 3];
      if (a == b) return false;
      if (++directed[edgeKey(a, b)] > 1) return false;
    }
  }
  return std::all_of(directed.begin(), directed.end(), [&](const auto& entry) {
    const std::uint64_t key = entry.first;
    const auto a = static_cast<Index>(key >> 32);
    const auto b = static_cast<Index>(key & 0xffffffffu);
    return directed.contains(edgeKey(b, a));
  });
}

}  // namespace mkp::mesh
