#pragma once
// Private to the navigator agent (navigator_core.hpp): the route over its floor grid to one goal,
// weighted A* on the cells a caller's test lets through, then straight cuts. The plan decides
// which cells are traversable (the rotation envelope's grid, the real body near the start and
// the spot) and which goals to try; this file only searches.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "mkp/task/viewing_spots.hpp"

namespace mkp::agents::nav {

/// The route's corners from `start` to `goal_p`, the goal's cell left out: A* over `grid`'s
/// cells, 8-connected without cutting corners (a diagonal step needs both side cells), each
/// cell let through by `traversable(i, j)`, at most `max_expansions` cells expanded; then the
/// path cut straight wherever the cells between stay traversable; at most bb::kMaxWaypoints
/// corners. Every expanded cell is marked in `explored` (grid.size() long). nullopt when the
/// goal is not reached.
[[nodiscard]] std::optional<std::vector<Eigen::Vector2d>> routeCorners(
    const task::FloorGrid& grid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal_p,
    const std::function<bool(int, int)>& traversable, std::size_t max_expansions,
    std::vector<std::int8_t>& explored);

inline constexpr double kSlotStep = 0.05;   // m, the checks of a side step out of a slot
inline constexpr double kSlotLength = 1.5;  // m, the longest side step out of a slot

/// Where the body standing at `spot` at heading `theta` steps straight out of the slot it may
/// stand in: sideways either way, then backwards, every kSlotStep up to kSlotLength, the real
/// body free at that heading all along (`realFree(q, theta)`), to the first point whose cell the
/// rotation envelope clears (`envelopeFree(i, j)`: there the body can turn onto the step).
/// Nearest direction first; none when every step meets something first. Adds each point tried
/// to `checked`.
[[nodiscard]] std::vector<Eigen::Vector2d> slotMouths(
    const task::FloorGrid& grid, const Eigen::Vector2d& spot, double theta,
    const std::function<bool(const Eigen::Vector2d&, double)>& realFree,
    const std::function<bool(int, int)>& envelopeFree, std::size_t& checked);

}  // namespace mkp::agents::nav
