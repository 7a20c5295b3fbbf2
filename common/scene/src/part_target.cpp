// A target on a part: where on the part a target goes when the scene names the part and no point,
// and the radius its size gives.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "mkp/scene/scene.hpp"

namespace mkp::scene {
namespace {

using Eigen::Vector3d;

// How far in front of a face open space must reach for the face to count as seen.
constexpr double kOpenDepth = 0.05;    // m
constexpr double kProbeOffset = 1e-3;  // m, off the face, so the face itself is not met
constexpr std::size_t kFacesTried = 16;

struct Face {
  double area = 0.0;
  Vector3d normal = Vector3d::UnitZ();
  Vector3d weighted = Vector3d::Zero();  // sum of area x centroid
  std::vector<std::uint32_t> triangles;
};

// Whether the segment a-b crosses triangle (p, q, r) (Moller-Trumbore, t in [0, 1]).
bool segmentHits(const Vector3d& a, const Vector3d& b, const Vector3d& p, const Vector3d& q,
                 const Vector3d& r) {
  const Vector3d d = b - a, e1 = q - p, e2 = r - p;
  const Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const Vector3d s = a - p;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Vector3d k = s.cross(e1);
  const double v = inv * d.dot(k);
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = inv * e2.dot(k);
  return t >= 0.0 && t <= 1.0;
}

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vector3d closestOnTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                           const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

std::array<Vector3d, 3> corners(const mesh::TriMesh& m, std::size_t t) {
  const auto& i = m.triangles[t];
  return {m.vertices[i[0]], m.vertices[i[1]], m.vertices[i[2]]};
}

// Open space in front of a face point: the segment from just off it to kOpenDepth out meets no
// obstacle, and its start lies in no solid (parity over the triangles that bound one).
bool openInFront(const std::vector<Obstacle>& obstacles,
                 const std::vector<Eigen::AlignedBox3d>& boxes, const Vector3d& p,
                 const Vector3d& n) {
  const Vector3d a = p + kProbeOffset * n, b = p + kOpenDepth * n;
  Eigen::AlignedBox3d seg(a.cwiseMin(b), a.cwiseMax(b));
  static const std::array<Vector3d, 3> rays{Vector3d(1.0, 0.3157, 0.2213).normalized(),
                                            Vector3d(-0.2718, 1.0, 0.1414).normalized(),
                                            Vector3d(0.1732, -0.2236, 1.0).normalized()};
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const mesh::TriMesh& m = obstacles[o].mesh_W;
    if (boxes[o].intersects(seg)) {
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const auto c = corners(m, t);
        if (segmentHits(a, b, c[0], c[1], c[2])) return false;
      }
    }
    if (!boxes[o].contains(a)) continue;
    int votes = 0;
    for (const Vector3d& d : rays) {
      // A ray as a long segment: beyond the obstacle's box nothing can be met.
      const Vector3d far = a + (boxes[o].diagonal().norm() + 1.0) * d;
      int hits = 0;
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        if (t < obstacles[o].bounds_solid.size() && !obstacles[o].bounds_solid[t]) continue;
        const auto c = corners(m, t);
        hits += segmentHits(a, far, c[0], c[1], c[2]) ? 1 : 0;
      }
      votes += hits % 2;
    }
    if (votes >= 2) return false;
  }
  return true;
}

}  // namespace

double partTargetRadius(const Obstacle& part) {
  const auto [lo, hi] = mesh::bounds(part.mesh_W);
  std::array<double, 3> e{hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z()};
  std::sort(e.begin(), e.end());
  if (!std::isfinite(e[1])) return kDefaultTargetRadius;
  return std::clamp(0.25 * e[1], kMinPartTargetRadius, kDefaultTargetRadius);
}

PartTarget targetOnPart(const std::vector<Obstacle>& obstacles, std::size_t part) {
  const mesh::TriMesh& m = obstacles.at(part).mesh_W;
  const auto [lo, hi] = mesh::bounds(m);
  const double tol = std::max(1e-6, 1e-4 * (hi - lo).norm());
  // Planar faces: triangles of one plane (normal to 0.3 degrees, offset to 1e-4 of the part's
  // size), as a CAD face is tessellated.
  std::map<std::tuple<long, long, long, long>, Face> by_plane;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto c = corners(m, t);
    const Vector3d cross = (c[1] - c[0]).cross(c[2] - c[0]);
    const double area = 0.5 * cross.norm();
    if (!(area > 0.0)) continue;
    const Vector3d n = cross.normalized();
    const auto key = std::make_tuple(std::lround(n.x() * 200), std::lround(n.y() * 200),
                                     std::lround(n.z() * 200), std::lround(n.dot(c[0]) / tol));
    Face& f = by_plane[key];
    f.area += area;
    f.normal = n;
    f.weighted += area * (c[0] + c[1] + c[2]) / 3.0;
    f.triangles.push_back(static_cast<std::uint32_t>(t));
  }
  std::vector<const Face*> faces;
  for (const auto& [key, f] : by_plane) faces.push_back(&f);
  std::stable_sort(faces.begin(), faces.end(),
                   [](const Face* a, const Face* b) { return a->area > b->area; });
  std::vector<Eigen::AlignedBox3d> boxes;
  boxes.reserve(obstacles.size());
  for (const auto& o : obstacles) {
    const auto [olo, ohi] = mesh::bounds(o.mesh_W);
    boxes.emplace_back(olo, ohi);
  }
  // A solid's normals face out; a surface's or a hollow's may face either way.
  const bool outward_known = obstacles[part].shell_kind == mesh::ShellKind::kSolid;
  for (std::size_t k = 0; k < faces.size() && k < kFacesTried; ++k) {
    const Face& f = *faces[k];
    const Vector3d centre = f.weighted / f.area;
    Vector3d best = centre;
    double best_d = std::numeric_limits<double>::infinity();
    for (const std::uint32_t t : f.triangles) {
      const auto c = corners(m, t);
      const Vector3d q = closestOnTriangle(centre, c[0], c[1], c[2]);
      if ((q - centre).squaredNorm() < best_d) {
        best_d = (q - centre).squaredNorm();
        best = q;
      }
    }
    for (const double side : {1.0, -1.0}) {
      if (side < 0 && outward_known) break;
      if (openInFront(obstacles, boxes, best, side * f.normal)) {
        return PartTarget{best, side * f.normal, f.area, true};
      }
    }
  }
  return {};
}

}  // namespace mkp::scene
