#pragma once
// Private: our own descent of two FCL OBBRSS trees, for the collision-line queries.
//
// Why not fcl::collide: at every leaf pair FCL runs its own triangle test and builds a Contact
// (allocation included), and the collision line then intersects the same two triangles again.
// Here leaves go straight to the caller, and the body's boxes are put in world frame once per
// query (a few hundred nodes) instead of rotating one of them at every box test. The descent
// rule is FCL's (split the node with the larger box unless it is a leaf).

#include <fcl/math/bv/OBB.h>

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "collision_impl.hpp"

namespace mkp::collision::detail {

/// Calls leaf(env_triangle, body_triangle) for every pair of leaves whose oriented boxes overlap,
/// the body at pose X_WM, the environment in world frame. leaf returns true to stop the descent.
/// Returns true when a leaf stopped it.
template <class Leaf>
bool forEachOverlappingLeafPair(const Bvh& env, const Bvh& body, const Eigen::Isometry3d& X_WM,
                                Leaf&& leaf) {
  struct WorldBox {
    Eigen::Matrix3d axis;
    Eigen::Vector3d center;
  };
  const int body_nodes = body.getNumBVs();
  if (body_nodes <= 0 || env.getNumBVs() <= 0) return false;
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
  auto disjoint = [&](int ie, int ib) {
    const fcl::OBBd& e = env.getBV(ie).bv.obb;
    const WorldBox& w = worldBox(ib);
    const Eigen::Matrix3d B = e.axis.transpose() * w.axis;
    const Eigen::Vector3d T = e.axis.transpose() * (w.center - e.To);
    return fcl::obbDisjoint(B, T, e.extent, body.getBV(ib).bv.obb.extent);
  };
  // Explicit stack: environment trees can be deep.
  thread_local std::vector<std::pair<int, int>> stack;
  stack.clear();
  stack.emplace_back(0, 0);
  while (!stack.empty()) {
    const auto [ie, ib] = stack.back();
    stack.pop_back();
    if (disjoint(ie, ib)) continue;
    const auto& ne = env.getBV(ie);
    const auto& nb = body.getBV(ib);
    const bool le = ne.isLeaf(), lb = nb.isLeaf();
    if (le && lb) {
      if (leaf(ne.primitiveId(), nb.primitiveId())) return true;
      continue;
    }
    if (lb || (!le && ne.bv.size() > nb.bv.size())) {
      stack.emplace_back(ne.rightChild(), ib);
      stack.emplace_back(ne.leftChild(), ib);
    } else {
      stack.emplace_back(ie, nb.rightChild());
      stack.emplace_back(ie, nb.leftChild());
    }
  }
  return false;
}

/// Calls leaf(env_triangle) for every environment leaf whose oriented box overlaps the box with
/// axes R (columns), centre `centre` and half extents `half`, all in world frame. leaf returns true
/// to stop the descent; returns true when a leaf stopped it.
template <class Leaf>
bool forEachLeafInBox(const Bvh& env, const Eigen::Matrix3d& R, const Eigen::Vector3d& centre,
                      const Eigen::Vector3d& half, Leaf&& leaf) {
  if (env.getNumBVs() <= 0) return false;
  thread_local std::vector<int> stack;
  stack.assign(1, 0);
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    const auto& node = env.getBV(id);
    const fcl::OBBd& e = node.bv.obb;
    const Eigen::Matrix3d B = e.axis.transpose() * R;
    const Eigen::Vector3d T = e.axis.transpose() * (centre - e.To);
    if (fcl::obbDisjoint(B, T, e.extent, half)) continue;
    if (!node.isLeaf()) {
      stack.push_back(node.rightChild());
      stack.push_back(node.leftChild());
      continue;
    }
    if (leaf(node.primitiveId())) return true;
  }
  return false;
}

}  // namespace mkp::collision::detail
