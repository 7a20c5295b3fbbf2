#include "mkp/collision/environment_model.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <stdexcept>
#include <thread>

#include "collision_impl.hpp"
#include "mkp/collision/floor_hull.hpp"

namespace mkp::collision {

static_assert(std::is_trivially_copyable_v<ModelObstacle> &&
              std::is_trivially_copyable_v<ModelVertex>);

namespace {

constexpr std::size_t kAlign = 8;
std::size_t aligned(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

std::uint64_t hashInputs(const mesh::TriMesh& m, std::span<const std::uint32_t> obstacle,
                         std::span<const std::uint8_t> bounds_solid) {
  GeometryHasher h;
  h.vertices(m.vertices);
  h.triangles(m.triangles, 0);
  h.obstacles(obstacle);
  h.boundsSolid(bounds_solid);
  return h.finish();
}

// Float bounds that hold the double ones: every box of the tree holds its triangles exactly.
float down(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

struct Box {
  std::array<float, 3> lo{std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::infinity()};
  std::array<float, 3> hi{-std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
  void extend(const Box& b) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], b.lo[k]);
      hi[k] = std::max(hi[k], b.hi[k]);
    }
  }
  void extend(const std::array<float, 3>& p) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  [[nodiscard]] double area() const {
    const double x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    return x < 0 ? 0.0 : x * y + y * z + z * x;
  }
};

// The tree over triangle boxes, built top-down with a binned surface-area heuristic on the
// triangles' centres. `order` is shared between threads; each builds a disjoint range of it.
class TreeBuilder {
 public:
  TreeBuilder(const std::vector<Box>& box, std::vector<std::uint32_t>& order,
              std::atomic<std::size_t>& placed)
      : box_(box), order_(order), placed_(placed) {}

  // Splits [b, e) in two and returns the middle; b + (e - b) / 2 when the centres coincide.
  std::size_t split(std::size_t b, std::size_t e) const {
    Box centres;
    for (std::size_t i = b; i < e; ++i) centres.extend(centre(order_[i]));
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (centres.hi[k] - centres.lo[k] > centres.hi[axis] - centres.lo[axis]) axis = k;
    const double lo = centres.lo[axis], extent = centres.hi[axis] - lo;
    const std::size_t middle = b + (e - b) / 2;
    auto byCentre = [&](std::uint32_t t) { return centre(t)[axis]; };
    if (!(extent > 0.0)) return middle;
    constexpr int kBins = 16;
    auto binOf = [&](std::uint32_t t) {
      return std::clamp(static_cast<int>(kBins * ((byCentre(t) - lo) / extent)), 0, kBins - 1);
    };
    std::array<Box, kBins> bins;
    std::array<std::size_t, kBins> count{};
    for (std::size_t i = b; i < e; ++i) {
      const int k = binOf(order_[i]);
      bins[k].extend(box_[order_[i]]);
      ++count[k];
    }
    std::array<double, kBins> right_cost{};
    Box acc;
    std::size_t n = 0;
    for (int k = kBins - 1; k > 0; --k) {
      acc.extend(bins[k]);
      n += count[k];
      right_cost[k] = acc.area() * static_cast<double>(n);
    }
    acc = Box{};
    n = 0;
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k + 1 < kBins; ++k) {
      acc.extend(bins[k]);
      n += count[k];
      if (n == 0 || n == e - b) continue;
      const double cost = acc.area() * static_cast<double>(n) + right_cost[k + 1];
      if (cost < best_cost) {
        best_cost = cost;
        best = k;
      }
    }
    if (best < 0) {
      std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(b),
                       order_.begin() + static_cast<std::ptrdiff_t>(middle),
                       order_.begin() + static_cast<std::ptrdiff_t>(e),
                       [&](std::uint32_t x, std::uint32_t y) { return byCentre(x) < byCentre(y); });
      return middle;
    }
    const auto mid = std::partition(order_.begin() + static_cast<std::ptrdiff_t>(b),
                                    order_.begin() + static_cast<std::ptrdiff_t>(e),
                                    [&](std::uint32_t t) { return binOf(t) <= best; });
    return static_cast<std::size_t>(mid - order_.begin());
  }

  // The subtree over [b, e), its root at index 0; leaves index `order` globally.
  std::vector<ModelNode> build(std::size_t b, std::size_t e,
                               const std::function<void()>& report) const {
    std::vector<ModelNode> nodes(1);
    struct Job {
      std::uint32_t node;
      std::size_t b, e;
    };
    std::vector<Job> stack{{0, b, e}};
    std::size_t since_report = 0;
    while (!stack.empty()) {
      const Job j = stack.back();
      stack.pop_back();
      Box bounds;
      for (std::size_t i = j.b; i < j.e; ++i) bounds.extend(box_[order_[i]]);
      ModelNode& n = nodes[j.node];
      std::copy(bounds.lo.begin(), bounds.lo.end(), n.lo);
      std::copy(bounds.hi.begin(), bounds.hi.end(), n.hi);
      if (j.e - j.b <= kLeafTriangles) {
        n.first = static_cast<std::uint32_t>(j.b);
        n.count = static_cast<std::uint32_t>(j.e - j.b);
        placed_ += j.e - j.b;
        since_report += j.e - j.b;
        if (report && since_report > (1u << 16)) {
          report();
          since_report = 0;
        }
        continue;
      }
      const std::size_t m = split(j.b, j.e);
      const auto c = static_cast<std::uint32_t>(nodes.size());
      nodes[j.node].first = c;
      nodes[j.node].count = 0;
      nodes.resize(nodes.size() + 2);
      stack.push_back({c + 1, m, j.e});
      stack.push_back({c, j.b, m});
    }
    return nodes;
  }

  // As build(), the top `depth` levels split between threads: each thread builds one part
  // (its own array), and the parts are stitched where the model is written. Merging them into
  // one array doubled the nodes' memory at the end of the build.
  detail::TreeParts buildParallel(std::size_t b, std::size_t e, int depth,
                                  const std::function<void()>& report) const {
    detail::TreeParts tree;
    tree.top.resize(1);
    std::vector<std::pair<std::size_t, std::size_t>> ranges;  // of each part
    splitTop(b, e, depth, 0, tree, ranges);
    // Every part but the first on a thread of its own; the first here, with the progress.
    std::vector<std::future<std::vector<ModelNode>>> jobs;
    for (std::size_t k = 1; k < ranges.size(); ++k) {
      jobs.push_back(std::async(std::launch::async,
                                [this, r = ranges[k]] { return build(r.first, r.second, {}); }));
    }
    tree.parts[0].nodes = build(ranges[0].first, ranges[0].second, report);
    for (std::size_t k = 1; k < ranges.size(); ++k) tree.parts[k].nodes = jobs[k - 1].get();
    // Final places: each part's other nodes after the top, in part order.
    auto at = static_cast<std::uint32_t>(tree.top.size());
    for (auto& part : tree.parts) {
      part.offset = at;
      at += static_cast<std::uint32_t>(part.nodes.size() - 1);
      ModelNode root = part.nodes[0];
      if (root.count == 0) root.first = part.offset + root.first - 1;
      tree.top[part.slot] = root;
    }
    // The top's own boxes, children before parents (a child's slot is above its parent's).
    for (std::size_t i = tree.top.size(); i-- > 0;) {
      ModelNode& n = tree.top[i];
      if (n.count != 0 || n.first >= tree.top.size()) continue;  // a leaf, or a part's root
      const ModelNode &l = tree.top[n.first], &r = tree.top[n.first + 1];
      for (int k = 0; k < 3; ++k) {
        n.lo[k] = std::min(l.lo[k], r.lo[k]);
        n.hi[k] = std::max(l.hi[k], r.hi[k]);
      }
    }
    return tree;
  }

 private:
  // The top levels over [b, e), their root at top[slot]: split while `depth` lasts, then a part.
  void splitTop(std::size_t b, std::size_t e, int depth, std::uint32_t slot,
                detail::TreeParts& tree,
                std::vector<std::pair<std::size_t, std::size_t>>& ranges) const {
    constexpr std::size_t kWorthAThread = 1u << 15;
    if (depth <= 0 || e - b < kWorthAThread) {
      tree.parts.push_back({slot, 0, {}});
      ranges.emplace_back(b, e);
      return;
    }
    const std::size_t m = split(b, e);
    const auto c = static_cast<std::uint32_t>(tree.top.size());
    tree.top[slot].first = c;
    tree.top[slot].count = 0;
    tree.top.resize(tree.top.size() + 2);
    splitTop(b, m, depth - 1, c, tree, ranges);
    splitTop(m, e, depth - 1, c + 1, tree, ranges);
  }
  [[nodiscard]] std::array<float, 3> centre(std::uint32_t t) const {
    const Box& b = box_[t];
    return {0.5f * (b.lo[0] + b.hi[0]), 0.5f * (b.lo[1] + b.hi[1]), 0.5f * (b.lo[2] + b.hi[2])};
  }
  const std::vector<Box>& box_;
  std::vector<std::uint32_t>& order_;
  std::atomic<std::size_t>& placed_;
};

void setBox(double* lo, double* hi, const Eigen::AlignedBox3d& box) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = box.min()[k];
    hi[k] = box.max()[k];
  }
}

}  // namespace

std::uint64_t geometryHash(const mesh::TriMesh& mesh_W,
                           std::span<const std::uint32_t> obstacle_of_triangle,
                           std::span<const std::uint8_t> bounds_solid) {
  return hashInputs(mesh_W, obstacle_of_triangle, bounds_solid);
}

ModelBuild::ModelBuild(mesh::TriMesh mesh_in, std::vector<std::uint32_t> obstacle_in,
                       std::span<const std::uint8_t> bounds_solid, const ModelBuildOptions& options)
    : mesh_(std::move(mesh_in)), obstacle_of_triangle_(std::move(obstacle_in)) {
  const mesh::TriMesh& mesh_W = mesh_;
  const std::span<const std::uint32_t> obstacle_of_triangle = obstacle_of_triangle_;
  detail::validateMesh(mesh_W, "CollisionEnvironment");
  const std::size_t nt = mesh_W.triangles.size();
  if (obstacle_of_triangle.size() != nt) {
    throw std::invalid_argument("CollisionEnvironment: obstacle_of_triangle has " +
                                std::to_string(obstacle_of_triangle.size()) + " entries for " +
                                std::to_string(nt) + " triangles");
  }
  if (!bounds_solid.empty() && bounds_solid.size() != nt) {
    throw std::invalid_argument("CollisionEnvironment: bounds_solid has " +
                                std::to_string(bounds_solid.size()) + " entries for " +
                                std::to_string(nt) + " triangles");
  }
  if (nt >= std::numeric_limits<std::uint32_t>::max() / 2) {
    throw std::invalid_argument("CollisionEnvironment: " + std::to_string(nt) +
                                " triangles: at most 2^31 are supported");
  }
  const std::uint32_t max_obstacle =
      *std::max_element(obstacle_of_triangle.begin(), obstacle_of_triangle.end());
  if (max_obstacle == std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("CollisionEnvironment: obstacle index 4294967295 is reserved");
  }
  const std::uint64_t geometry_hash = options.geometry_hash
                                          ? *options.geometry_hash
                                          : hashInputs(mesh_W, obstacle_of_triangle, bounds_solid);
  bounds_solid_.resize(nt);
  for (std::size_t i = 0; i < nt; ++i)
    bounds_solid_[i] = bounds_solid.empty() || bounds_solid[i] != 0 ? 1 : 0;

  // Obstacles: boxes, probes, and their triangles that bound a solid (contiguous per obstacle).
  const std::uint32_t obstacle_count = max_obstacle + 1;
  std::vector<Eigen::AlignedBox3d> box(obstacle_count), solid(obstacle_count);
  std::vector<Eigen::Vector3d> probe(obstacle_count, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < nt; ++i) {
    const std::uint32_t k = obstacle_of_triangle[i];
    if (box[k].isEmpty()) probe[k] = mesh_W.vertices[mesh_W.triangles[i][0]];
    for (std::uint32_t v : mesh_W.triangles[i]) {
      box[k].extend(mesh_W.vertices[v]);
      if (bounds_solid_[i]) solid[k].extend(mesh_W.vertices[v]);
    }
  }
  obstacles_.resize(obstacle_count);
  for (std::uint32_t k = 0; k < obstacle_count; ++k) {
    setBox(obstacles_[k].box_lo, obstacles_[k].box_hi, box[k]);
    setBox(obstacles_[k].solid_lo, obstacles_[k].solid_hi, solid[k]);
    for (int c = 0; c < 3; ++c) obstacles_[k].probe[c] = probe[k][c];
  }
  obstacle_first_.assign(obstacle_count + 1, 0);
  for (std::size_t i = 0; i < nt; ++i)
    if (bounds_solid_[i]) ++obstacle_first_[obstacle_of_triangle[i] + 1];
  for (std::uint32_t k = 0; k < obstacle_count; ++k) obstacle_first_[k + 1] += obstacle_first_[k];
  obstacle_triangles_.resize(obstacle_first_.back());
  {
    std::vector<std::uint32_t> next(obstacle_first_.begin(), obstacle_first_.end() - 1);
    for (std::size_t i = 0; i < nt; ++i)
      if (bounds_solid_[i])
        obstacle_triangles_[next[obstacle_of_triangle[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Every obstacle's triangles, in triangle order.
  obstacle_all_first_.assign(obstacle_count + 1, 0);
  for (std::size_t i = 0; i < nt; ++i) ++obstacle_all_first_[obstacle_of_triangle[i] + 1];
  for (std::uint32_t k = 0; k < obstacle_count; ++k)
    obstacle_all_first_[k + 1] += obstacle_all_first_[k];
  obstacle_all_triangles_.resize(nt);
  {
    std::vector<std::uint32_t> next(obstacle_all_first_.begin(), obstacle_all_first_.end() - 1);
    for (std::size_t i = 0; i < nt; ++i)
      obstacle_all_triangles_[next[obstacle_of_triangle[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Every obstacle's floor hull.
  footprint_first_.assign(1, 0);
  for (std::uint32_t k = 0; k < obstacle_count; ++k) {
    const std::span<const std::uint32_t> own(
        obstacle_all_triangles_.data() + obstacle_all_first_[k],
        obstacle_all_first_[k + 1] - obstacle_all_first_[k]);
    for (const Eigen::Vector2d& p : floorHull(mesh_W.vertices, mesh_W.triangles, own))
      footprint_points_.push_back(ModelPoint2{{p.x(), p.y()}});
    footprint_first_.push_back(static_cast<std::uint32_t>(footprint_points_.size()));
  }

  // The tree: triangle boxes (float, outward), then the top-down build.
  std::vector<Box> tri_box(nt);
  for (std::size_t i = 0; i < nt; ++i) {
    Eigen::AlignedBox3d b;
    for (std::uint32_t v : mesh_W.triangles[i]) b.extend(mesh_W.vertices[v]);
    for (int k = 0; k < 3; ++k) {
      tri_box[i].lo[k] = down(b.min()[k]);
      tri_box[i].hi[k] = up(b.max()[k]);
    }
  }
  leaf_triangles_.resize(nt);
  for (std::size_t i = 0; i < nt; ++i) leaf_triangles_[i] = static_cast<std::uint32_t>(i);
  std::atomic<std::size_t> placed{0};
  const TreeBuilder builder(tri_box, leaf_triangles_, placed);
  const unsigned threads =
      options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  int depth = 0;
  while ((1u << depth) < threads && depth < 6) ++depth;
  std::function<void()> report;
  if (options.progress) {
    report = [&] {
      options.progress(static_cast<double>(placed.load()) / static_cast<double>(nt));
    };
  }
  nodes_ = builder.buildParallel(0, nt, depth, report);
  if (options.progress) options.progress(1.0);

  // The header: sections in a fixed order, each 8-byte aligned.
  ModelHeader& h = header_;
  h.magic = kModelMagic;
  h.version = kModelVersion;
  h.header_bytes = sizeof(ModelHeader);
  h.geometry_hash = geometry_hash;
  h.vertex_count = mesh_W.vertices.size();
  h.triangle_count = nt;
  h.node_count = nodes_.size();
  h.obstacle_count = obstacle_count;
  h.solid_triangle_count = obstacle_triangles_.size();
  h.footprint_point_count = footprint_points_.size();
  std::size_t at = aligned(sizeof(ModelHeader));
  auto section = [&](ModelSection& s, std::size_t bytes) {
    s.offset = at;
    s.bytes = bytes;
    at = aligned(at + bytes);
  };
  section(h.vertices, h.vertex_count * sizeof(ModelVertex));
  section(h.triangles, nt * sizeof(ModelTriangle));
  section(h.obstacle_of_triangle, nt * sizeof(std::uint32_t));
  section(h.bounds_solid, nt);
  section(h.nodes, h.node_count * sizeof(ModelNode));
  section(h.leaf_triangles, nt * sizeof(std::uint32_t));
  section(h.obstacles, obstacle_count * sizeof(ModelObstacle));
  section(h.obstacle_first, (obstacle_count + 1) * sizeof(std::uint32_t));
  section(h.obstacle_triangles, obstacle_triangles_.size() * sizeof(std::uint32_t));
  section(h.obstacle_all_first, (obstacle_count + 1) * sizeof(std::uint32_t));
  section(h.obstacle_all_triangles, nt * sizeof(std::uint32_t));
  section(h.footprint_first, (obstacle_count + 1) * sizeof(std::uint32_t));
  section(h.footprint_points, footprint_points_.size() * sizeof(ModelPoint2));
  h.total_bytes = at;
}

std::size_t detail::TreeParts::size() const {
  std::size_t n = top.size();
  for (const auto& p : parts) n += p.nodes.size() - 1;
  return n;
}

void ModelBuild::write(std::span<std::byte> out) const { writeSections(*this, out); }

void ModelBuild::moveInto(std::span<std::byte> out) && { writeSections(*this, out); }

namespace {

/// Takes the pages of [p, p + bytes) in one call before they are written (MADV_POPULATE_WRITE,
/// Linux 5.14): a page fault per 4 kB page cost 40 % of writing a model into a new segment on
/// this VM (576 MB: 1.85 s with the faults, 1.08 s populated first). Section by section, so the
/// segment grows as the build's arrays are freed. An older kernel refuses it and the pages are
/// taken as written, as before.
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux's value, for C library headers older than the kernel
#endif
void populate(std::byte* p, std::size_t bytes) {
  if (bytes == 0) return;
  static const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t lo = reinterpret_cast<std::uintptr_t>(p) & ~(page - 1);
  const std::uintptr_t hi = reinterpret_cast<std::uintptr_t>(p) + bytes;
  (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_POPULATE_WRITE);
}

}  // namespace

template <class Self>
void ModelBuild::writeSections(Self& self, std::span<std::byte> out) {
  const ModelHeader& header = self.header_;
  if (out.size() != header.total_bytes) {
    throw std::invalid_argument("ModelBuild::write: buffer of " + std::to_string(out.size()) +
                                " bytes for a model of " + std::to_string(header.total_bytes));
  }
  if (reinterpret_cast<std::uintptr_t>(out.data()) % kAlign != 0) {
    throw std::invalid_argument("ModelBuild::write: buffer not 8-byte aligned");
  }
  std::byte* base = out.data();
  // Only the gaps are zeroed: zeroing the whole buffer first would make all of it resident
  // while the build still is.
  std::size_t end = 0;
  auto put = [&](const ModelSection& s, auto& array) {
    populate(base + end, s.offset + s.bytes - end);
    std::memset(base + end, 0, s.offset - end);
    if (s.bytes > 0) std::memcpy(base + s.offset, array.data(), s.bytes);
    end = s.offset + s.bytes;
    if constexpr (!std::is_const_v<Self>) {
      array.clear();
      array.shrink_to_fit();
    }
  };
  // Eigen::Vector3d and std::array<uint32_t, 3> are laid out as ModelVertex and ModelTriangle.
  put(header.vertices, self.mesh_.vertices);
  put(header.triangles, self.mesh_.triangles);
  put(header.obstacle_of_triangle, self.obstacle_of_triangle_);
  put(header.bounds_solid, self.bounds_solid_);
  {
    // The tree's parts, stitched: the top, then each part's nodes after its root, their
    // children's indices moved to where the part lands.
    const ModelSection& s = header.nodes;
    populate(base + end, s.offset + s.bytes - end);
    std::memset(base + end, 0, s.offset - end);
    auto* out_nodes = reinterpret_cast<ModelNode*>(base + s.offset);
    auto& tree = self.nodes_;
    std::copy(tree.top.begin(), tree.top.end(), out_nodes);
    for (auto& part : tree.parts) {
      for (std::size_t i = 1; i < part.nodes.size(); ++i) {
        ModelNode n = part.nodes[i];
        if (n.count == 0) n.first = part.offset + n.first - 1;
        out_nodes[part.offset + i - 1] = n;
      }
      if constexpr (!std::is_const_v<Self>) {
        part.nodes.clear();
        part.nodes.shrink_to_fit();
      }
    }
    end = s.offset + s.bytes;
  }
  put(header.leaf_triangles, self.leaf_triangles_);
  put(header.obstacles, self.obstacles_);
  put(header.obstacle_first, self.obstacle_first_);
  put(header.obstacle_triangles, self.obstacle_triangles_);
  put(header.obstacle_all_first, self.obstacle_all_first_);
  put(header.obstacle_all_triangles, self.obstacle_all_triangles_);
  put(header.footprint_first, self.footprint_first_);
  put(header.footprint_points, self.footprint_points_);
  std::memset(base + end, 0, out.size() - end);
  ModelHeader h = header;
  h.payload_hash = hashBytes(base + sizeof(ModelHeader), out.size() - sizeof(ModelHeader));
  std::memcpy(base, &h, sizeof(h));
}

namespace {

std::string checkSections(const ModelHeader& h, std::size_t size) {
  struct Expect {
    const char* name;
    const ModelSection& s;
    std::uint64_t count, element;
  };
  const Expect expected[] = {
      {"vertices", h.vertices, h.vertex_count, sizeof(ModelVertex)},
      {"triangles", h.triangles, h.triangle_count, sizeof(ModelTriangle)},
      {"obstacle_of_triangle", h.obstacle_of_triangle, h.triangle_count, 4},
      {"bounds_solid", h.bounds_solid, h.triangle_count, 1},
      {"nodes", h.nodes, h.node_count, sizeof(ModelNode)},
      {"leaf_triangles", h.leaf_triangles, h.triangle_count, 4},
      {"obstacles", h.obstacles, h.obstacle_count, sizeof(ModelObstacle)},
      {"obstacle_first", h.obstacle_first, h.obstacle_count + 1, 4},
      {"obstacle_triangles", h.obstacle_triangles, h.solid_triangle_count, 4},
      {"obstacle_all_first", h.obstacle_all_first, h.obstacle_count + 1, 4},
      {"obstacle_all_triangles", h.obstacle_all_triangles, h.triangle_count, 4},
      {"footprint_first", h.footprint_first, h.obstacle_count + 1, 4},
      {"footprint_points", h.footprint_points, h.footprint_point_count, sizeof(ModelPoint2)},
  };
  for (const auto& e : expected) {
    if (e.count > (1ULL << 40) || e.s.bytes != e.count * e.element) {
      return std::string("section ") + e.name + " has " + std::to_string(e.s.bytes) +
             " bytes for " + std::to_string(e.count) + " entries";
    }
    if (e.s.offset % kAlign != 0 || e.s.offset < sizeof(ModelHeader) || e.s.offset > size ||
        e.s.bytes > size - e.s.offset) {
      return std::string("section ") + e.name + " lies outside the model's " +
             std::to_string(size) + " bytes";
    }
  }
  return {};
}

template <class T>
const T* at(std::span<const std::byte> bytes, const ModelSection& s) {
  return reinterpret_cast<const T*>(bytes.data() + s.offset);
}

}  // namespace

std::string checkModel(std::span<const std::byte> bytes, ModelCheck depth) {
  if (bytes.size() < sizeof(ModelHeader)) {
    return "model of " + std::to_string(bytes.size()) + " bytes is shorter than its header";
  }
  if (reinterpret_cast<std::uintptr_t>(bytes.data()) % kAlign != 0)
    return "model not 8-byte aligned";
  ModelHeader h;
  std::memcpy(&h, bytes.data(), sizeof(h));
  if (h.magic != kModelMagic) return "not a collision model (bad magic)";
  if (h.version != kModelVersion) {
    return "collision model version " + std::to_string(h.version) + ", this build reads " +
           std::to_string(kModelVersion);
  }
  if (h.header_bytes != sizeof(ModelHeader)) return "collision model header of another size";
  if (h.total_bytes != bytes.size()) {
    return "collision model says " + std::to_string(h.total_bytes) + " bytes, " +
           std::to_string(bytes.size()) + " are there (truncated?)";
  }
  if (h.triangle_count == 0 || h.node_count == 0 || h.obstacle_count == 0) {
    return "collision model is empty";
  }
  if (h.triangle_count >= (1ULL << 31) || h.vertex_count >= (1ULL << 32) ||
      h.node_count >= (1ULL << 32) || h.obstacle_count >= (1ULL << 32) - 1 ||
      h.solid_triangle_count > h.triangle_count || h.footprint_point_count >= (1ULL << 32)) {
    return "collision model counts out of range";
  }
  if (auto bad = checkSections(h, bytes.size()); !bad.empty()) return bad;
  if (depth == ModelCheck::kHeader) return {};

  if (hashBytes(bytes.data() + sizeof(ModelHeader), bytes.size() - sizeof(ModelHeader)) !=
      h.payload_hash) {
    return "collision model payload hash does not match (damaged file)";
  }
  const auto* vertices = at<ModelVertex>(bytes, h.vertices);
  for (std::uint64_t i = 0; i < h.vertex_count; ++i)
    for (double c : vertices[i].p)
      if (!std::isfinite(c))
        return "collision model vertex " + std::to_string(i) + " is not finite";
  const auto* triangles = at<ModelTriangle>(bytes, h.triangles);
  const auto* obstacle = at<std::uint32_t>(bytes, h.obstacle_of_triangle);
  const auto* solid = at<std::uint8_t>(bytes, h.bounds_solid);
  for (std::uint64_t i = 0; i < h.triangle_count; ++i) {
    for (std::uint32_t v : triangles[i].v)
      if (v >= h.vertex_count)
        return "collision model triangle " + std::to_string(i) + " out of range";
    if (obstacle[i] >= h.obstacle_count || solid[i] > 1)
      return "collision model triangle " + std::to_string(i) + " has a bad obstacle or flag";
  }
  // Children always come after their parent, so the descent cannot loop; every triangle sits in
  // exactly one leaf.
  const auto* nodes = at<ModelNode>(bytes, h.nodes);
  const auto* leaf = at<std::uint32_t>(bytes, h.leaf_triangles);
  std::vector<std::uint8_t> seen(h.triangle_count, 0);
  for (std::uint64_t i = 0; i < h.node_count; ++i) {
    const ModelNode& n = nodes[i];
    if (n.count == 0) {
      if (n.first <= i || n.first + 1ULL >= h.node_count)
        return "collision model node " + std::to_string(i) + " has children out of order";
    } else if (n.count > kLeafTriangles ||
               n.first + static_cast<std::uint64_t>(n.count) > h.triangle_count) {
      return "collision model leaf " + std::to_string(i) + " out of range";
    } else {
      for (std::uint32_t k = n.first; k < n.first + n.count; ++k) {
        if (leaf[k] >= h.triangle_count || seen[leaf[k]]++)
          return "collision model leaf " + std::to_string(i) + " repeats or loses a triangle";
      }
    }
  }
  if (std::find(seen.begin(), seen.end(), 0) != seen.end()) {
    return "collision model leaves miss a triangle";
  }
  const auto* first = at<std::uint32_t>(bytes, h.obstacle_first);
  const auto* solid_list = at<std::uint32_t>(bytes, h.obstacle_triangles);
  if (first[0] != 0 || first[h.obstacle_count] != h.solid_triangle_count) {
    return "collision model obstacle ranges do not add up";
  }
  for (std::uint64_t k = 0; k < h.obstacle_count; ++k)
    if (first[k + 1] < first[k]) return "collision model obstacle ranges out of order";
  for (std::uint64_t i = 0; i < h.solid_triangle_count; ++i)
    if (solid_list[i] >= h.triangle_count) return "collision model solid triangle out of range";
  const auto* all_first = at<std::uint32_t>(bytes, h.obstacle_all_first);
  const auto* all = at<std::uint32_t>(bytes, h.obstacle_all_triangles);
  if (all_first[0] != 0 || all_first[h.obstacle_count] != h.triangle_count) {
    return "collision model obstacle triangle lists do not add up";
  }
  for (std::uint64_t k = 0; k < h.obstacle_count; ++k) {
    if (all_first[k + 1] < all_first[k]) return "collision model obstacle lists out of order";
    for (std::uint32_t i = all_first[k]; i < all_first[k + 1]; ++i)
      if (all[i] >= h.triangle_count || obstacle[all[i]] != k)
        return "collision model obstacle " + std::to_string(k) + " lists a triangle not its own";
  }
  const auto* hull_first = at<std::uint32_t>(bytes, h.footprint_first);
  const auto* hull = at<ModelPoint2>(bytes, h.footprint_points);
  if (hull_first[0] != 0 || hull_first[h.obstacle_count] != h.footprint_point_count) {
    return "collision model floor hulls do not add up";
  }
  for (std::uint64_t k = 0; k < h.obstacle_count; ++k)
    if (hull_first[k + 1] < hull_first[k]) return "collision model floor hulls out of order";
  for (std::uint64_t i = 0; i < h.footprint_point_count; ++i)
    for (double c : hull[i].p)
      if (!std::isfinite(c)) return "collision model floor hull point is not finite";
  return {};
}

}  // namespace mkp::collision
