#include "mkp/mesh/shells.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace mkp::mesh {
namespace {

using Index = std::uint32_t;

constexpr Index kNone = std::numeric_limits<Index>::max();

/// The welding grid's cells that hold a representative, each with its representatives in the
/// order they came: open addressing over a flat array and one link per vertex, where a node-based
/// map with a vector per cell spent most of a large mesh's classification in the allocator.
class CellLists {
 public:
  using Cell = std::array<std::int64_t, 3>;
  explicit CellLists(std::size_t vertices) : next_(vertices, kNone) {
    std::size_t capacity = 16;
    while (capacity < vertices + vertices / 2) capacity *= 2;
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
  }
  /// The first representative of `cell`, kNone when it has none; next(r) walks the rest.
  [[nodiscard]] Index first(const Cell& cell) const {
    for (std::size_t i = hash(cell) & mask_;; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (s.head == kNone) return kNone;
      if (s.cell[0] == cell[0] && s.cell[1] == cell[1] && s.cell[2] == cell[2]) return s.head;
    }
  }
  [[nodiscard]] Index next(Index r) const { return next_[r]; }
  void add(const Cell& cell, Index v) {
    for (std::size_t i = hash(cell) & mask_;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.head == kNone) {
        s = Slot{cell, v, v};
        return;
      }
      if (s.cell[0] == cell[0] && s.cell[1] == cell[1] && s.cell[2] == cell[2]) {
        next_[s.tail] = v;
        s.tail = v;
        return;
      }
    }
  }

 private:
  struct Slot {
    Cell cell{};
    Index head = kNone, tail = kNone;
  };
  static std::size_t hash(const Cell& c) {
    std::uint64_t h = 1469598103934665603ull;
    for (const std::int64_t v : c) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
  std::vector<Slot> slots_;
  std::vector<Index> next_;
  std::size_t mask_ = 0;
};

/// Welds vertices closer than `tol`: a vertex joins the first earlier representative within
/// `tol` found in the cells around it (a hash grid). Returns the representative of every vertex.
std::vector<Index> weldVertices(const std::vector<Eigen::Vector3d>& vertices, double tol) {
  // Cells twice `tol` wide: a point within `tol` of p lies, on each axis, in p's cell or in the
  // neighbour on the side of p's nearer face, so 8 cells are read where cells `tol` wide need 27
  // (each a cache miss on a large mesh).
  CellLists grid(vertices.size());
  std::vector<Index> rep(vertices.size());
  const double inv = 0.5 / tol;
  const double tol2 = tol * tol;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d& p = vertices[i];
    CellLists::Cell cell{}, side{};
    for (int k = 0; k < 3; ++k) {
      // Clamped before the cast: a coordinate far beyond the grid's range (1e300 m in a fuzzed
      // file) must not overflow it; such vertices share the outermost cells, compared exactly.
      const double scaled = p[k] * inv;
      const double c = std::clamp(std::floor(scaled), -4e18, 4e18);
      cell[static_cast<std::size_t>(k)] = static_cast<std::int64_t>(c);
      side[static_cast<std::size_t>(k)] = scaled - c < 0.5 ? -1 : 1;
    }
    bool found = false;
    for (int corner = 0; corner < 8 && !found; ++corner) {
      const CellLists::Cell at{cell[0] + ((corner & 1) ? side[0] : 0),
                               cell[1] + ((corner & 2) ? side[1] : 0),
                               cell[2] + ((corner & 4) ? side[2] : 0)};
      for (Index r = grid.first(at); r != kNone; r = grid.next(r)) {
        if ((vertices[r] - p).squaredNorm() <= tol2) {
          rep[i] = r;
          found = true;
          break;
        }
      }
    }
    if (!found) {
      rep[i] = static_cast<Index>(i);
      grid.add(cell, static_cast<Index>(i));
    }
  }
  return rep;
}

/// The items `emit(visit)` gives (it calls visit(bucket, item) for each, and is called twice: a
/// count, then a fill), grouped by bucket (below `buckets`) in bucket order, then sorted within
/// each bucket by operator<: the order of one std::sort when the bucket is the leading part of
/// the order. The counting passes are O(n) where a comparison sort of millions of edges was a
/// quarter of a large mesh's classification, and the items are written once, in place: no copy
/// of them stands beside them (30 M edges at 10 M triangles).
template <class T, class Emit>
std::vector<T> groupedAndSorted(std::size_t buckets, Emit emit) {
  std::vector<std::size_t> next(buckets + 1, 0);
  emit([&](std::size_t bucket, const T&) { ++next[bucket + 1]; });
  for (std::size_t k = 0; k < buckets; ++k) next[k + 1] += next[k];
  std::vector<T> items(next[buckets]);
  const std::vector<std::size_t> start(next.begin(), next.end());
  emit([&](std::size_t bucket, const T& x) { items[next[bucket]++] = x; });
  for (std::size_t k = 0; k < buckets; ++k) {
    if (start[k + 1] - start[k] > 1)
      std::sort(items.begin() + static_cast<std::ptrdiff_t>(start[k]),
                items.begin() + static_cast<std::ptrdiff_t>(start[k + 1]));
  }
  return items;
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
    using Keyed = std::pair<std::array<Index, 3>, Index>;  // sorted welded vertices, triangle
    const std::vector<Keyed> sorted =
        groupedAndSorted<Keyed>(mesh.vertices.size(), [&](auto&& visit) {
          for (std::size_t t = 0; t < n; ++t) {
            if (!topo.counts[t]) continue;
            auto key = welded[t];
            std::sort(key.begin(), key.end());
            visit(key[0], Keyed{key, static_cast<Index>(t)});
          }
        });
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
  // 12 bytes an edge use: its welded ends, smaller first, and its triangle with, in the low bit,
  // whether the triangle runs it from the smaller end to the larger.
  struct Edge {
    Index lo, hi, triangle_dir;
    [[nodiscard]] Index triangle() const { return triangle_dir >> 1; }
    [[nodiscard]] bool forward() const { return (triangle_dir & 1u) != 0; }
    [[nodiscard]] bool sameAs(const Edge& o) const { return lo == o.lo && hi == o.hi; }
    bool operator<(const Edge& o) const { return lo != o.lo ? lo < o.lo : hi < o.hi; }
  };
  if (n > (std::numeric_limits<Index>::max() >> 1)) {
    throw MeshError(fmt::format("a mesh of {} triangles is beyond the classification's {}", n,
                                std::numeric_limits<Index>::max() >> 1));
  }
  const std::vector<Edge> edges = groupedAndSorted<Edge>(mesh.vertices.size(), [&](auto&& visit) {
    for (std::size_t t = 0; t < n; ++t) {
      if (!topo.counts[t]) continue;
      for (int k = 0; k < 3; ++k) {
        const Index a = welded[t][k], b = welded[t][(k + 1) % 3];
        const Index lo = std::min(a, b), hi = std::max(a, b);
        visit(lo, Edge{lo, hi, static_cast<Index>(2 * t + (a == lo ? 1 : 0))});
      }
    }
  });
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    for (; j < edges.size() && edges[j].sameAs(edges[i]); ++j)
      uf.unite(edges[i].triangle(), edges[j].triangle());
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
    for (; j < edges.size() && edges[j].sameAs(edges[i]); ++j) forward += edges[j].forward();
    const std::size_t uses = j - i;
    const Index c = topo.component_of_triangle[edges[i].triangle()];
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
