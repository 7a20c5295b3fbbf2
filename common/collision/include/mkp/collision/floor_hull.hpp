#pragma once
// An obstacle's footprint on the floor: the convex hull of its vertices' (x, y). The collision
// model stores one per obstacle, computed once at build time, so that no agent reads a part of
// millions of triangles to find it.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace mkp::collision {

/// Andrew's monotone chain: the hull of `points`, counter-clockwise from the lowest x, without
/// duplicates or collinear points. Fewer than three distinct points come back sorted.
[[nodiscard]] std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> points);

/// The hull of the floor projections of the corners of `which` triangles (indices into
/// `triangles`, whose entries index `vertices`); empty when `which` is. O(n) before the sort of
/// the few points outside the octagon of extreme points (Akl and Toussaint's heuristic).
[[nodiscard]] std::vector<Eigen::Vector2d> floorHull(
    std::span<const Eigen::Vector3d> vertices,
    std::span<const std::array<std::uint32_t, 3>> triangles, std::span<const std::uint32_t> which);

}  // namespace mkp::collision
