#pragma once
// Private: the descent of the environment's tree (our flat model, axis-aligned boxes) against a
// body's FCL OBBRSS tree or one oriented box, for every query of this library.
//
// Leaves go straight to the caller (no Contact per pair as fcl::collide builds), and the body's
// boxes are put in world frame once per query (a few hundred nodes). The descent rule is FCL's
// (split the node with the larger box unless it is a leaf).

#include <fcl/math/bv/OBB.h>

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "collision_impl.hpp"

namespace mkp::collision::detail {

/// The triangles of an environment leaf whose plane an oriented box (axes `axis` as columns,
/// centre, half extents) reaches, as a bit mask over the leaf's triangles. An axis-aligned leaf
/// box round a large slanted triangle holds much space the triangle does not: a member box
/// beside a rotated wall overlaps the leaf's box but lies wholly on one side of the wall's plane,
/// and this test prunes it where FCL's flat per-triangle boxes did.
inline unsigned leafPlanesReached(const EnvironmentImpl& env, const ModelNode& leaf,
                                  unsigned candidates, const Eigen::Matrix3d& axis,
                                  const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  unsigned reached = 0;
  for (std::uint32_t k = 0; k < leaf.count; ++k) {
    if (!(candidates & (1u << k))) continue;
    const auto& t = env.triangles[env.leaf_triangles[leaf.first + k]].v;
    const Eigen::Vector3d a = env.vertex(t[0]);
    const Eigen::Vector3d n = (env.vertex(t[1]) - a).cross(env.vertex(t[2]) - a);
    const double radius = (axis.transpose() * n).cwiseAbs().dot(half);
    const double offset = n.dot(centre - a);
    // A margin for roundings (and degenerate triangles, n = 0, are always kept).
    if (std::abs(offset) <= radius * (1.0 + 1e-9) + 1e-12 * n.norm() * (1.0 + centre.norm()))
      reached |= 1u << k;
  }
  return reached;
}

/// Calls leaf(env_triangle, body_triangle) for every pair of an environment leaf's triangle and a
/// body leaf whose boxes overlap, the body at pose X_WM, the environment in world frame. leaf
/// returns true to stop the descent. Returns true when a leaf stopped it.
template <class Leaf>
bool forEachOverlappingLeafPair(const EnvironmentImpl& env, const Bvh& body,
                                const Eigen::Isometry3d& X_WM, Leaf&& leaf) {
  struct WorldBox {
    Eigen::Matrix3d axis;
    Eigen::Vector3d center;
  };
  const int body_nodes = body.getNumBVs();
  if (body_nodes <= 0 || env.nodes.empty()) return false;
  // Body boxes in world frame, made when first needed (a clear query touches a handful). Scratch
  // per thread: no allocation per query, and queries stay thread-compatible.
  thread_local std::vector<WorldBox> body_W;
  thread_local std::vector<unsigned char> made;
  body_W.resize(static_cast<std::size_t>(body_nodes));
  made.assign(static_cast<std::size_t>(body_nodes), 0);
  const Eigen::Matrix3d R = X_WM.linear();
  auto worldBox = [&](int ib) -> const WorldBox& {
    const auto i = static_cast<std::size_t>(ib);
    if (!made[i]) {
      const fcl::OBBd& b = body.getBV(ib).bv.obb;
      body_W[i] = {R * b.axis, X_WM * b.To};
      made[i] = 1;
    }
    return body_W[i];
  };
  // An environment box is axis-aligned: the body box's axes are already in its frame.
  auto disjoint = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& half, int ib) {
    const WorldBox& w = worldBox(ib);
    return fcl::obbDisjoint(w.axis, Eigen::Vector3d(w.center - centre), half,
                            body.getBV(ib).bv.obb.extent);
  };
  // Explicit stack: environment trees can be deep. Each entry carries, for an environment
  // leaf, the mask of its triangles whose planes the body's boxes above still reached.
  struct Pair {
    std::uint32_t ie;
    int ib;
    unsigned planes;
  };
  constexpr unsigned kAll = (1u << kLeafTriangles) - 1;
  thread_local std::vector<Pair> stack;
  stack.clear();
  stack.push_back({0, 0, kAll});
  Eigen::Vector3d centre, half;
  while (!stack.empty()) {
    const Pair p = stack.back();
    stack.pop_back();
    const ModelNode& ne = env.nodes[p.ie];
    nodeBox(ne, centre, half);
    if (disjoint(centre, half, p.ib)) continue;
    const auto& nb = body.getBV(p.ib);
    const bool le = ne.count > 0, lb = nb.isLeaf();
    unsigned planes = p.planes;
    if (le) {
      const WorldBox& w = worldBox(p.ib);
      planes = leafPlanesReached(env, ne, planes, w.axis, w.center, nb.bv.obb.extent);
      if (planes == 0) continue;
    }
    if (le && lb) {
      for (std::uint32_t k = 0; k < ne.count; ++k) {
        if (!(planes & (1u << k))) continue;
        if (leaf(static_cast<int>(env.leaf_triangles[ne.first + k]), nb.primitiveId())) return true;
      }
      continue;
    }
    if (lb || (!le && half.squaredNorm() > nb.bv.size())) {
      stack.push_back({ne.first + 1, p.ib, kAll});
      stack.push_back({ne.first, p.ib, kAll});
    } else {
      stack.push_back({p.ie, nb.rightChild(), planes});
      stack.push_back({p.ie, nb.leftChild(), planes});
    }
  }
  return false;
}

/// Descends the environment's tree into every node whose box `meets(centre, half)` and calls
/// leaf(node) for each such leaf node; leaf returns true to stop the descent. Returns true when
/// a leaf stopped it.
template <class Meets, class Leaf>
bool forEachLeafNodeWhere(const EnvironmentImpl& env, Meets&& meets, Leaf&& leaf) {
  if (env.nodes.empty()) return false;
  thread_local std::vector<std::uint32_t> stack;
  stack.assign(1, 0);
  Eigen::Vector3d c, h;
  while (!stack.empty()) {
    const std::uint32_t id = stack.back();
    stack.pop_back();
    const ModelNode& node = env.nodes[id];
    nodeBox(node, c, h);
    if (!meets(c, h)) continue;
    if (node.count == 0) {
      stack.push_back(node.first + 1);
      stack.push_back(node.first);
      continue;
    }
    if (leaf(node)) return true;
  }
  return false;
}

/// Calls leaf(env_triangle) for every triangle of an environment leaf whose box overlaps the box
/// with axes R (columns), centre `centre` and half extents `half`, all in world frame. leaf
/// returns true to stop the descent; returns true when a leaf stopped it.
/// `also_meets(centre, half)` may prune the descent further (a convex body's face planes).
template <class Leaf, class AlsoMeets>
bool forEachLeafInBox(const EnvironmentImpl& env, const Eigen::Matrix3d& R,
                      const Eigen::Vector3d& centre, const Eigen::Vector3d& half, Leaf&& leaf,
                      AlsoMeets&& also_meets) {
  return forEachLeafNodeWhere(
      env,
      [&](const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
        return also_meets(c, h) && !fcl::obbDisjoint(R, Eigen::Vector3d(centre - c), h, half);
      },
      [&](const ModelNode& node) {
        const unsigned planes =
            leafPlanesReached(env, node, (1u << kLeafTriangles) - 1, R, centre, half);
        for (std::uint32_t k = 0; k < node.count; ++k) {
          if (!(planes & (1u << k))) continue;
          if (leaf(static_cast<int>(env.leaf_triangles[node.first + k]))) return true;
        }
        return false;
      });
}

template <class Leaf>
bool forEachLeafInBox(const EnvironmentImpl& env, const Eigen::Matrix3d& R,
                      const Eigen::Vector3d& centre, const Eigen::Vector3d& half, Leaf&& leaf) {
  return forEachLeafInBox(env, R, centre, half, std::forward<Leaf>(leaf),
                          [](const Eigen::Vector3d&, const Eigen::Vector3d&) { return true; });
}

}  // namespace mkp::collision::detail
