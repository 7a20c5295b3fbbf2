#include "navigator_route.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

#include "mkp/state/state.hpp"
#include "navigator_narrow.hpp"

namespace mkp::agents::nav {

std::optional<std::vector<Eigen::Vector2d>> routeCorners(
    const task::FloorGrid& grid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal_p,
    const std::function<bool(int, int)>& traversable, std::size_t max_expansions,
    std::vector<std::int8_t>& explored) {
  const std::size_t n = grid.size();
  const int nx = grid.nx, ny = grid.ny;
  const double c = grid.c;
  const auto [si, sj] = grid.cellOf(start);
  const auto [ti, tj] = grid.cellOf(goal_p);
  std::vector<float> cost(n, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::int8_t> closed(n, 0);
  using Item = std::pair<float, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const Eigen::Vector2d goal = grid.centre(ti, tj);
  auto heuristic = [&](int i, int j) {
    return static_cast<float>((grid.centre(i, j) - goal).norm());
  };
  cost[grid.index(si, sj)] = 0;
  open.emplace(heuristic(si, sj), static_cast<std::int32_t>(grid.index(si, sj)));
  bool reached = false;
  std::size_t expansions = 0;
  while (!open.empty() && expansions < max_expansions) {
    const auto [f, id] = open.top();
    open.pop();
    const auto u = static_cast<std::size_t>(id);
    if (closed[u]) continue;
    closed[u] = 1;
    explored[u] = 1;
    ++expansions;
    const int ui = static_cast<int>(u % static_cast<std::size_t>(nx));
    const int uj = static_cast<int>(u / static_cast<std::size_t>(nx));
    if (ui == ti && uj == tj) {
      reached = true;
      break;
    }
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (!di && !dj) continue;
        const int vi = ui + di, vj = uj + dj;
        if (vi < 0 || vj < 0 || vi >= nx || vj >= ny) continue;
        const std::size_t v = grid.index(vi, vj);
        if (closed[v] || !traversable(vi, vj)) continue;
        // A diagonal step needs both side cells too (no corner cutting).
        if (di && dj && (!traversable(ui + di, uj) || !traversable(ui, uj + dj))) continue;
        const float step = static_cast<float>(c * ((di && dj) ? M_SQRT2 : 1.0));
        if (cost[u] + step < cost[v]) {
          cost[v] = cost[u] + step;
          parent[v] = static_cast<std::int32_t>(u);
          open.emplace(cost[v] + kHeuristicWeight * heuristic(vi, vj),
                       static_cast<std::int32_t>(v));
        }
      }
    }
  }
  if (!reached) return std::nullopt;
  // The cell path, then straight cuts through traversable cells.
  std::vector<std::pair<int, int>> path;
  for (auto v = static_cast<std::int32_t>(grid.index(ti, tj)); v >= 0;
       v = parent[static_cast<std::size_t>(v)]) {
    path.emplace_back(static_cast<int>(static_cast<std::size_t>(v) % static_cast<std::size_t>(nx)),
                      static_cast<int>(static_cast<std::size_t>(v) / static_cast<std::size_t>(nx)));
  }
  std::reverse(path.begin(), path.end());
  auto clearLine = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int steps = 1 + static_cast<int>((b - a).norm() / (0.5 * c));
    for (int k2 = 1; k2 < steps; ++k2) {
      const auto [i, j] = grid.cellOf(a + (b - a) * (static_cast<double>(k2) / steps));
      if (!traversable(i, j)) return false;
    }
    return true;
  };
  std::vector<Eigen::Vector2d> corners;
  Eigen::Vector2d from = start;
  std::size_t at = 0;
  while (at + 1 < path.size()) {
    std::size_t best = at + 1;
    for (std::size_t j = path.size() - 1; j > at + 1; --j) {
      if (clearLine(from, grid.centre(path[j].first, path[j].second))) {
        best = j;
        break;
      }
    }
    at = best;
    from = grid.centre(path[at].first, path[at].second);
    corners.push_back(from);
  }
  if (!corners.empty()) corners.pop_back();  // the last corner is the goal's cell
  if (corners.size() > bb::kMaxWaypoints) corners.resize(bb::kMaxWaypoints);
  return corners;
}

std::vector<Eigen::Vector2d> slotMouths(
    const task::FloorGrid& grid, const Eigen::Vector2d& spot, double theta,
    const std::function<bool(const Eigen::Vector2d&, double)>& realFree,
    const std::function<bool(int, int)>& envelopeFree, std::size_t& checked) {
  std::vector<Eigen::Vector2d> mouths;
  for (const double side : {M_PI / 2, -M_PI / 2, M_PI}) {
    const Eigen::Vector2d u(-std::sin(theta + side), std::cos(theta + side));
    for (double t = kSlotStep; t <= kSlotLength + 1e-9; t += kSlotStep) {
      const Eigen::Vector2d q = spot + t * u;
      if (q.x() < grid.lo.x() || q.y() < grid.lo.y() || q.x() > grid.hi.x() || q.y() > grid.hi.y())
        break;
      checked += 1;
      if (!realFree(q, theta)) break;
      if (const auto [i, j] = grid.cellOf(q); envelopeFree(i, j)) {
        mouths.push_back(q);
        break;
      }
    }
  }
  return mouths;
}

}  // namespace mkp::agents::nav
