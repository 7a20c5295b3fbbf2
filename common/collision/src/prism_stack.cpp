#include "mkp/collision/prism_stack.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "collision_impl.hpp"
#include "pair_traversal.hpp"

namespace mkp::collision {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

void checkLayer(const PrismStack::Layer& l, std::size_t i) {
  const std::string where = "PrismStack: layer " + std::to_string(i);
  if (!std::isfinite(l.z_bottom) || !std::isfinite(l.z_top) || l.z_top < l.z_bottom)
    throw std::invalid_argument(where + ": needs finite z_bottom <= z_top");
  const std::size_t n = l.section.size();
  if (n < 3) throw std::invalid_argument(where + ": its section needs at least 3 vertices");
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = l.section[k];
    const Eigen::Vector2d& b = l.section[(k + 1) % n];
    const Eigen::Vector2d& c = l.section[(k + 2) % n];
    if (!a.allFinite()) throw std::invalid_argument(where + ": a section vertex is not finite");
    if (!(cross2(b - a, c - b) > 0.0))
      throw std::invalid_argument(where + ": its section is not convex and counter-clockwise");
  }
}

// The part of triangle T (stack frame) with z in [z0, z1], projected on the floor: a convex
// polygon of at most 5 vertices (clipped against the two planes in turn); empty when none.
int clipToSlab(const std::array<Eigen::Vector3d, 3>& T, double z0, double z1,
               std::array<Eigen::Vector2d, 5>& out) {
  std::array<Eigen::Vector3d, 5> a{T[0], T[1], T[2]}, b;
  int na = 3;
  auto clip = [](const std::array<Eigen::Vector3d, 5>& in, int n, double z, double side,
                 std::array<Eigen::Vector3d, 5>& to) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = in[static_cast<std::size_t>(i)];
      const Eigen::Vector3d& q = in[static_cast<std::size_t>((i + 1) % n)];
      const double dp = side * (p.z() - z), dq = side * (q.z() - z);
      if (dp >= 0) to[static_cast<std::size_t>(m++)] = p;
      if ((dp >= 0) != (dq >= 0) && m < 5)  // the edge crosses the plane
        to[static_cast<std::size_t>(m++)] = p + (q - p) * (dp / (dp - dq));
    }
    return m;
  };
  na = clip(a, na, z0, 1.0, b);   // z >= z0
  na = clip(b, na, z1, -1.0, a);  // z <= z1
  for (int i = 0; i < na; ++i)
    out[static_cast<std::size_t>(i)] = a[static_cast<std::size_t>(i)].head<2>();
  return na;
}

// Whether floor polygon Q (convex, either orientation, possibly a segment or a point) meets the
// layer's section: no separating axis among the section's edge normals and Q's.
bool meets(const PrismStack::Layer& layer, const PrismStack::Axes& axes,
           const std::array<Eigen::Vector2d, 5>& Q, int nq) {
  for (std::size_t k = 0; k < axes.normal.size(); ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i = 0; i < nq; ++i) {
      const double t = axes.normal[k].dot(Q[static_cast<std::size_t>(i)]);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (lo > axes.hi[k] || hi < axes.lo[k]) return false;
  }
  for (int i = 0; i < nq; ++i) {
    const Eigen::Vector2d e =
        Q[static_cast<std::size_t>((i + 1) % nq)] - Q[static_cast<std::size_t>(i)];
    if (e.squaredNorm() == 0.0) continue;
    const Eigen::Vector2d m(-e.y(), e.x());
    double qlo = std::numeric_limits<double>::infinity(), qhi = -qlo;
    for (int j = 0; j < nq; ++j) {
      const double t = m.dot(Q[static_cast<std::size_t>(j)]);
      qlo = std::min(qlo, t);
      qhi = std::max(qhi, t);
    }
    double plo = std::numeric_limits<double>::infinity(), phi = -plo;
    for (const Eigen::Vector2d& v : layer.section) {
      const double t = m.dot(v);
      plo = std::min(plo, t);
      phi = std::max(phi, t);
    }
    if (qlo > phi || qhi < plo) return false;
  }
  return true;
}

}  // namespace

PrismStack::PrismStack(std::vector<Layer> layers) : layers_(std::move(layers)) {
  if (layers_.empty()) throw std::invalid_argument("PrismStack: needs at least one layer");
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const Layer& l = layers_[i];
    checkLayer(l, i);
    Axes a;
    const std::size_t n = l.section.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d e = l.section[(k + 1) % n] - l.section[k];
      const Eigen::Vector2d normal = Eigen::Vector2d(e.y(), -e.x()).normalized();
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Eigen::Vector2d& v : l.section) {
        lo = std::min(lo, normal.dot(v));
        hi = std::max(hi, normal.dot(v));
      }
      a.normal.push_back(normal);
      a.lo.push_back(lo);
      a.hi.push_back(hi);
      box_.extend(Eigen::Vector3d(l.section[k].x(), l.section[k].y(), l.z_bottom));
      box_.extend(Eigen::Vector3d(l.section[k].x(), l.section[k].y(), l.z_top));
    }
    axes_.push_back(std::move(a));
  }
}

bool collides(const CollisionEnvironment& env, const PrismStack& stack, const Eigen::Vector3d& at,
              bool detect_containment) {
  return collides(env, stack, at, detect_containment, {});
}

bool collides(const CollisionEnvironment& env, const PrismStack& stack, const Eigen::Vector3d& at,
              bool detect_containment, const std::vector<std::uint8_t>& ignored) {
  if (!at.allFinite()) throw std::invalid_argument("collides: the stack's position is not finite");
  const detail::EnvironmentImpl& e = env.impl();
  if (!ignored.empty() && ignored.size() != e.obstacle_count) {
    throw std::invalid_argument("collides: " + std::to_string(ignored.size()) +
                                " ignored flags for " + std::to_string(e.obstacle_count) +
                                " obstacles");
  }
  auto kept = [&](std::uint32_t k) { return ignored.empty() || ignored[k] == 0; };
  const Eigen::AlignedBox3d box(stack.box().min() + at, stack.box().max() + at);
  // A margin for the roundings of the box test: it must hold every point the exact test accepts.
  const double pad =
      1e-9 * (1.0 + box.max().cwiseAbs().maxCoeff() + box.min().cwiseAbs().maxCoeff());
  const Eigen::Vector3d half = 0.5 * box.sizes() + Eigen::Vector3d::Constant(pad);
  const auto& layers = stack.layers();
  const bool met = detail::forEachLeafInBox(
      e, Eigen::Matrix3d::Identity(), box.center(), half, [&](int leaf) {
        if (!kept(e.obstacle_of_triangle[static_cast<std::size_t>(leaf)])) return false;
        const Triangle3 W = e.triangle(static_cast<std::size_t>(leaf));
        const std::array<Eigen::Vector3d, 3> T{W[0] - at, W[1] - at, W[2] - at};
        const double z_lo = std::min({T[0].z(), T[1].z(), T[2].z()});
        const double z_hi = std::max({T[0].z(), T[1].z(), T[2].z()});
        std::array<Eigen::Vector2d, 5> Q;
        for (std::size_t i = 0; i < layers.size(); ++i) {
          const auto& l = layers[i];
          if (z_hi < l.z_bottom || z_lo > l.z_top) continue;
          const int nq = clipToSlab(T, l.z_bottom, l.z_top, Q);
          if (nq > 0 && meets(l, stack.axes()[i], Q, nq)) return true;
        }
        return false;
      });
  if (met) return true;
  if (!detect_containment) return false;
  // Met by no triangle: the stack is wholly inside or wholly outside every solid, so any of its
  // points tells. The parity rays start from its first section vertex at the bottom, where
  // collides() on its boundary mesh starts them (that mesh's first vertex), and count the same
  // triangles (those bounding a solid), so the two answers agree.
  std::vector<std::uint32_t> candidates;
  for (std::uint32_t k = 0; k < e.obstacle_count; ++k) {
    if (kept(k) && !e.solid_box[k].isEmpty() && e.solid_box[k].contains(box))
      candidates.push_back(k);
  }
  if (candidates.empty()) return false;
  const auto& first = layers.front();
  const Eigen::Vector3d inside =
      at + Eigen::Vector3d(first.section[0].x(), first.section[0].y(), first.z_bottom);
  return !e.holding(candidates, inside).empty();
}

}  // namespace mkp::collision
