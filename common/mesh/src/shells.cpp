#include "mkp/mesh/shells.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace mkp::mesh {
namespace {

using Index = std::uint32_t;

/// Welds vertices closer than `tol` (a hash grid of cells `tol` wide; a vertex joins the first
/// earlier representative within `tol` in the 27 cells around it). Returns the representative
/// of every vertex.
std::vector<Index> weldVertices(const std::vector<Eigen::Vector3d>& vertices, double tol) {
  struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
      std::uint64_t h = 1469598103934665603ull;
      for (const std::int64_t v : c) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<Index>, CellHash> grid;
  grid.reserve(vertices.size());
  std::vector<Index> rep(vertices.size());
  const double inv = 1.0 / tol;
  const double tol2 = tol * tol;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d& p = vertices[i];
    // Clamped before the cast: a coordinate far beyond the grid's range (1e300 m in a fuzzed
    // file) must not overflow it; such vertices share the outermost cells, still compared exactly.
    auto at = [inv](double v) {
      return static_cast<std::int64_t>(std::clamp(std::floor(v * inv), -4e18, 4e18));
    };
    const std::array<std::int64_t, 3> cell{at(p.x()), at(p.y()), at(p.z())};
    bool found = false;
    for (std::int64_t dx = -1; dx <= 1 && !found; ++dx) {
      for (std::int64_t dy = -1; dy <= 1 && !found; ++dy) {
        for (std::int64_t dz = -1; dz <= 1 && !found; ++dz) {
          const auto it = grid.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
          if (it == grid.end()) continue;
          for (const Index r : it->second) {
            if ((vertices[r] - p).squaredNorm() <= tol2) {
              rep[i] = r;
              found = true;
              break;
            }
          }
        }
      }
    }
    if (!found) {
      rep[i] = static_cast<Index>(i);
      grid[cell].push_back(static_cast<Index>(i));
    }
  }
  return rep;
}

struct UnionFind {
  std::vector<Index> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  Index find(Index x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// The topology shared by both entry points: welded triangles, duplicates and degenerates marked,
/// components, and per component whether it is closed, consistently oriented and its volume.
struct Topology {
  std::vector<std::uint8_t> counts;  // per triangle: not a duplicate, not degenerate
  std::vector<std::uint8_t> degenerate_at;
  std::vector<std::uint32_t> component_of_triangle;
  std::vector<bool> closed, oriented;
  std::vector<double> volume;
  std::size_t duplicates = 0, degenerate = 0;
};

Topology topologyOf(const TriMesh& mesh, double tol) {
  const std::size_t n = mesh.triangles.size();
  Topology topo;
  topo.counts.assign(n, 1);
  topo.degenerate_at.assign(n, 0);
  if (tol <= 0.0) {
    const auto [lo, hi] = bounds(mesh);
    const double diagonal = n == 0 ? 0.0 : (hi - lo).norm();
    tol = std::max(1e-9, kRelativeWeldTolerance * diagonal);
  }
  const std::vector<Index> rep = weldVertices(mesh.vertices, tol);

  std::vector<std::array<Index, 3>> welded(n);
  for (std::size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) welded[t][k] = rep[mesh.triangles[t][k]];
    const auto& w = welded[t];
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) {
      topo.counts[t] = 0;
      topo.degenerate_at[t] = 1;
      ++topo.degenerate;
    }
  }
  UnionFind uf(n);
  {  // Duplicates: the same welded vertex set. The first keeps counting; the others join it.
    std::vector<std::pair<std::array<Index, 3>, Index>> sorted;
    sorted.reserve(n);
    for (std::size_t t = 0; t < n; ++t) {
      if (!topo.counts[t]) continue;
      auto key = welded[t];
      std::sort(key.begin(), key.end());
      sorted.emplace_back(key, static_cast<Index>(t));
    }
    std::sort(sorted.begin(), sorted.end());
    // Equal keys sort by triangle index: the earliest of a run keeps counting.
    std::size_t run = 0;
    for (std::size_t i = 1; i < sorted.size(); ++i) {
      if (sorted[i].first != sorted[run].first) {
        run = i;
        continue;
      }
      topo.counts[sorted[i].second] = 0;
      uf.unite(sorted[i].second, sorted[run].second);
      ++topo.duplicates;
    }
  }
  struct Edge {
    std::uint64_t key;
    Index triangle;
    bool forward;  // traversed from the smaller vertex index to the larger
    bool operator<(const Edge& o) const { return key < o.key; }
  };
  std::vector<Edge> edges;
  edges.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    if (!topo.counts[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const Index a = welded[t][k], b = welded[t][(k + 1) % 3];
      const Index lo = std::min(a, b), hi = std::max(a, b);
      edges.push_back({(std::uint64_t{lo} << 32) | hi, static_cast<Index>(t), a == lo});
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    for (; j < edges.size() && edges[j].key == edges[i].key; ++j)
      uf.unite(edges[i].triangle, edges[j].triangle);
    i = j;
  }
  // Dense component ids in order of first triangle.
  topo.component_of_triangle.assign(n, 0);
  std::vector<Index> id_of_root(n, std::numeric_limits<Index>::max());
  Index next = 0;
  for (std::size_t t = 0; t < n; ++t) {
    if (topo.degenerate_at[t]) {
      topo.component_of_triangle[t] = kNoComponent;
      continue;
    }
    const Index root = uf.find(static_cast<Index>(t));
    if (id_of_root[root] == std::numeric_limits<Index>::max()) id_of_root[root] = next++;
    topo.component_of_triangle[t] = id_of_root[root];
  }
  topo.closed.assign(next, true);
  topo.oriented.assign(next, true);
  topo.volume.assign(next, 0.0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    std::size_t forward = 0;
    for (; j < edges.size() && edges[j].key == edges[i].key; ++j) forward += edges[j].forward;
    const std::size_t uses = j - i;
    const Index c = topo.component_of_triangle[edges[i].triangle];
    if (uses % 2 == 1) topo.closed[c] = false;
    if (2 * forward != uses) topo.oriented[c] = false;
    i = j;
  }
  for (std::size_t t = 0; t < n; ++t) {
    if (!topo.counts[t]) continue;
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d& a = mesh.vertices[tri[0]];
    topo.volume[topo.component_of_triangle[t]] +=
        a.dot(mesh.vertices[tri[1]].cross(mesh.vertices[tri[2]])) / 6.0;
  }
  return topo;
}

ShellClassification fromTopology(Topology topo, const std::vector<ShellKind>& kinds) {
  ShellClassification out;
  out.component_kind = kinds;
  out.duplicate_triangles = topo.duplicates;
  out.degenerate_triangles = topo.degenerate;
  out.bounds_solid.assign(topo.counts.size(), 0);
  for (std::size_t t = 0; t < topo.counts.size(); ++t) {
    out.bounds_solid[t] = static_cast<std::uint8_t>(
        topo.counts[t] != 0 && kinds[topo.component_of_triangle[t]] == ShellKind::kSolid);
  }
  out.component_of_triangle = std::move(topo.component_of_triangle);
  return out;
}

}  // namespace

const char* shellKindName(ShellKind kind) {
  switch (kind) {
    case ShellKind::kSolid:
      return "solid";
    case ShellKind::kSurface:
      return "surface";
    case ShellKind::kHollow:
      return "hollow";
  }
  return "?";
}

std::size_t ShellClassification::count(ShellKind kind) const {
  return static_cast<std::size_t>(std::count(component_kind.begin(), component_kind.end(), kind));
}

std::optional<ShellKind> ShellClassification::overall() const {
  const std::size_t solid = count(ShellKind::kSolid);
  if (solid == component_kind.size()) return ShellKind::kSolid;
  if (solid > 0) return std::nullopt;
  return count(ShellKind::kHollow) > count(ShellKind::kSurface) ? ShellKind::kHollow
                                                                : ShellKind::kSurface;
}

std::string ShellClassification::summary() const {
  std::string s;
  const std::size_t solid = count(ShellKind::kSolid), surface = count(ShellKind::kSurface),
                    hollow = count(ShellKind::kHollow);
  const std::size_t kinds = (solid > 0) + (surface > 0) + (hollow > 0);
  if (kinds <= 1) {
    const auto k = overall().value_or(ShellKind::kSolid);
    s = shellKindName(k);
    if (component_kind.size() > 1) s += fmt::format(" ({} components)", component_kind.size());
  } else {
    std::vector<std::string> parts;
    if (solid) parts.push_back(fmt::format("{} solid", solid));
    if (surface) parts.push_back(fmt::format("{} surface", surface));
    if (hollow) parts.push_back(fmt::format("{} hollow", hollow));
    s = fmt::format("{} components", fmt::join(parts, ", "));
  }
  if (overridden) s += ", as the scene says";
  if (duplicate_triangles)
    s += fmt::format(", {} duplicated triangles counted once", duplicate_triangles);
  if (inconsistent_components)
    s += fmt::format(", {} closed with mixed normals taken as solid", inconsistent_components);
  return s;
}

ShellClassification classifyShells(const TriMesh& mesh, double weld_tolerance) {
  Topology topo = topologyOf(mesh, weld_tolerance);
  std::vector<ShellKind> kinds(topo.closed.size(), ShellKind::kSurface);
  std::size_t inconsistent = 0;
  for (std::size_t c = 0; c < kinds.size(); ++c) {
    if (!topo.closed[c]) continue;
    if (!topo.oriented[c]) {
      kinds[c] = ShellKind::kSolid;
      ++inconsistent;
    } else {
      kinds[c] = topo.volume[c] < 0.0 ? ShellKind::kHollow : ShellKind::kSolid;
    }
  }
  ShellClassification out = fromTopology(std::move(topo), kinds);
  out.inconsistent_components = inconsistent;
  return out;
}

ShellClassification classifyShellsAs(const TriMesh& mesh, bool solid) {
  Topology topo = topologyOf(mesh, 0.0);
  const std::vector<ShellKind> kinds(topo.closed.size(),
                                     solid ? ShellKind::kSolid : ShellKind::kSurface);
  ShellClassification out = fromTopology(std::move(topo), kinds);
  out.overridden = true;
  return out;
}

}  // namespace mkp::mesh
