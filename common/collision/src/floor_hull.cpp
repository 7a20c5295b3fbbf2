#include "mkp/collision/floor_hull.hpp"

#include <algorithm>
#include <limits>

namespace mkp::collision {

std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> pts) {
  auto less = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  std::sort(pts.begin(), pts.end(), less);
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

std::vector<Eigen::Vector2d> floorHull(std::span<const Eigen::Vector3d> vertices,
                                       std::span<const std::array<std::uint32_t, 3>> triangles,
                                       std::span<const std::uint32_t> which) {
  if (which.empty()) return {};
  auto corners = [&](auto&& visit) {
    for (const std::uint32_t t : which) {
      for (const std::uint32_t v : triangles[t]) {
        const Eigen::Vector3d& p = vertices[v];
        visit(Eigen::Vector2d(p.x(), p.y()));
      }
    }
  };
  // A part of millions of triangles would cost a sort of all its corners: the eight extreme
  // points (along the axes and diagonals) span an octagon of points of the set, and a point
  // inside it cannot be a hull vertex, so only the points outside it are kept and sorted.
  const std::array<Eigen::Vector2d, 8> dirs{Eigen::Vector2d(1, 0),  Eigen::Vector2d(1, 1),
                                            Eigen::Vector2d(0, 1),  Eigen::Vector2d(-1, 1),
                                            Eigen::Vector2d(-1, 0), Eigen::Vector2d(-1, -1),
                                            Eigen::Vector2d(0, -1), Eigen::Vector2d(1, -1)};
  std::array<Eigen::Vector2d, 8> extreme;
  extreme.fill(Eigen::Vector2d::Zero());
  std::array<double, 8> best;
  best.fill(-std::numeric_limits<double>::infinity());
  corners([&](const Eigen::Vector2d& p) {
    for (std::size_t k = 0; k < 8; ++k) {
      const double d = dirs[k].dot(p);
      if (d > best[k]) {
        best[k] = d;
        extreme[k] = p;
      }
    }
  });
  const std::vector<Eigen::Vector2d> octagon =
      convexHull(std::vector<Eigen::Vector2d>(extreme.begin(), extreme.end()));
  // A point inside the octagon or on one of its edges is no hull vertex (convexHull drops
  // collinear points too): the sides of a box-shaped part all project onto its footprint's edges.
  auto withinOctagon = [&](const Eigen::Vector2d& p) {
    if (octagon.size() < 3) return false;
    for (std::size_t i = 0; i < octagon.size(); ++i) {
      const Eigen::Vector2d& a = octagon[i];
      const Eigen::Vector2d& b = octagon[(i + 1) % octagon.size()];
      if ((b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()) < 0) return false;
    }
    return true;
  };
  std::vector<Eigen::Vector2d> kept(octagon.begin(), octagon.end());
  corners([&](const Eigen::Vector2d& p) {
    if (!withinOctagon(p)) kept.push_back(p);
  });
  return convexHull(std::move(kept));
}

}  // namespace mkp::collision
