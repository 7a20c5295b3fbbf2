#pragma once
// Private to the navigator agent (navigator_core.hpp): its floor grid, the envelope's test per
// cell, and the narrow-place search (step 3 of the plan), which has a concern of its own: the body
// walking at its heading of travel where the rotation envelope cannot pass.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "mkp/collision/collision_line.hpp"
#include "mkp/task/task_model.hpp"
#include "navigator_core.hpp"

namespace mkp::agents {
namespace nav {

// Weighted A*: the heuristic counts twice, so the search heads for the spot and checks far fewer
// cells; the route found is at most twice the shortest (the straight cuts then shorten it).
inline constexpr float kHeuristicWeight = 2.0F;
inline constexpr double kTurnCheck = 10.0 * M_PI / 180.0;  // rad, spacing of the checks of the turn
// The narrow-place search's headings of travel: its 16 steps, to the 8 neighbours and the 8
// knight's-move cells (a heading every 22.5 degrees or so; 8 missed passages at 30 degrees).
inline constexpr int kLatticeHeadings = 16;
inline constexpr std::size_t kMaxNarrowGoals =
    400;  // seeing spots the narrow-place search heads for
inline constexpr std::size_t kNarrowChecksPerCall =
    100;  // body checks: 5 ms in Release, 40 under ASan
inline constexpr int kLatticeStep[kLatticeHeadings][2] = {
    {1, 0},  {2, 1},   {1, 1},   {1, 2},   {0, 1},  {-1, 2}, {-1, 1}, {-2, 1},
    {-1, 0}, {-2, -1}, {-1, -1}, {-1, -2}, {0, -1}, {1, -2}, {1, -1}, {2, -1}};

/// The navigator's floor grid: cell (i, j) centred at lo + c (i, j), indexed row by row.
struct FloorGrid {
  Eigen::Vector2d lo;
  double c;
  int nx, ny;
  [[nodiscard]] Eigen::Vector2d centre(int i, int j) const {
    return {lo.x() + i * c, lo.y() + j * c};
  }
  [[nodiscard]] Eigen::Vector2d centre(std::size_t cell) const {
    return centre(static_cast<int>(cell % static_cast<std::size_t>(nx)),
                  static_cast<int>(cell / static_cast<std::size_t>(nx)));
  }
  [[nodiscard]] std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
  }
  [[nodiscard]] std::pair<int, int> cellOf(const Eigen::Vector2d& q) const {
    return {std::clamp(static_cast<int>(std::lround((q.x() - lo.x()) / c)), 0, nx - 1),
            std::clamp(static_cast<int>(std::lround((q.y() - lo.y()) / c)), 0, ny - 1)};
  }
};

/// Is the body's rotation envelope free standing in cell (i, j) at height z? Evaluated once per
/// cell into `known` (-1 unknown, 0 blocked, 1 free); `checks` counts the evaluations.
inline bool envelopeFreeAt(const FloorGrid& grid,
                           const collision::CollisionEnvironment& environment,
                           const collision::PrismStack& envelope, double z,
                           std::vector<std::int8_t>& known, int i, int j, std::size_t& checks) {
  auto& f = known[grid.index(i, j)];
  if (f < 0) {
    const Eigen::Vector2d q = grid.centre(i, j);
    f = collision::collides(environment, envelope, Eigen::Vector3d(q.x(), q.y(), z), true) ? 0 : 1;
    ++checks;
  }
  return f == 1;
}

}  // namespace nav

/// The narrow-place search (step 3 of the plan, see the header), resumable: it runs a budget of
/// body checks per call, so that no activation of the agent outlasts a realtime tick (under ASan
/// a check costs 0.4 ms, and a whole search can take 20,000 of them). Deterministic: the same
/// calls give the same route, whatever the clock.
struct NavigatorCore::Narrow {
  struct Goal {
    Eigen::Vector2d spot;
    double facing;  // trunk heading facing the target there
  };
  Narrow(const task::TaskModel& model, const collision::PrismStack& envelope,
         std::vector<std::int8_t>& envelope_free, const bb::DynamicState& s,
         const nav::FloorGrid& grid, std::vector<std::int32_t> goal_of, std::vector<Goal> goals,
         Plan so_far)
      : model_(model),
        envelope_(envelope),
        envelope_free_(envelope_free),
        probe_(s),
        grid_(grid),
        n_(envelope_free.size()),
        goal_of_(std::move(goal_of)),
        goals_(std::move(goals)),
        out_(std::move(so_far)),
        start_(s.x, s.y),
        start_theta_(s.theta),
        per_rad_(s.delta_or > 0 ? s.delta_pos / s.delta_or : 1.0),
        body_at_(n_ * kBins, -1),
        h_cell_(n_, -1.0F),
        cost_(n_ * nav::kLatticeHeadings, std::numeric_limits<float>::infinity()),
        parent_(n_ * nav::kLatticeHeadings, -1),
        closed_(n_ * nav::kLatticeHeadings, 0) {
    probe_.alpha = probe_.beta = probe_.theta_b = 0;
    for (int h = 0; h < nav::kLatticeHeadings; ++h) {  // travel headings, and half way between them
      const int* a = nav::kLatticeStep[h];
      const int* b = nav::kLatticeStep[(h + 1) % nav::kLatticeHeadings];
      const double la = std::hypot(a[0], a[1]), lb = std::hypot(b[0], b[1]);
      bin_heading_[static_cast<std::size_t>(h) * 2] = task::headingToward(a[0], a[1]);
      bin_heading_[static_cast<std::size_t>(h) * 2 + 1] =
          task::headingToward(a[0] / la + b[0] / lb, a[1] / la + b[1] / lb);
    }
    int start_h = 0;  // the heading of travel nearest the trunk's
    auto off = [&](int h) { return std::abs(std::remainder(travel(h) - start_theta_, 2 * M_PI)); };
    for (int h = 1; h < nav::kLatticeHeadings; ++h) {
      if (off(h) < off(start_h)) start_h = h;
    }
    const auto [si, sj] = grid_.cellOf(start_);
    start_state_ = grid_.index(si, sj) * nav::kLatticeHeadings + static_cast<std::size_t>(start_h);
    cost_[start_state_] = 0;
    open_.emplace(nav::kHeuristicWeight * heuristic(grid_.index(si, sj)),
                  static_cast<std::int32_t>(start_state_));
  }

  /// Runs until the route is found, the search is exhausted or `budget` body checks are spent;
  /// false while it must go on.
  bool run(std::size_t budget, std::size_t max_expansions) {
    const std::size_t stop = checks_ + budget;
    while (!open_.empty() && expansions_ < max_expansions && checks_ < stop) {
      const auto u = static_cast<std::size_t>(open_.top().second);
      open_.pop();
      if (closed_[u]) continue;
      closed_[u] = 1;
      ++expansions_;
      const std::size_t cell = u / nav::kLatticeHeadings;
      const int h = static_cast<int>(u % nav::kLatticeHeadings);
      if (const std::int32_t gi = goal_of_[cell]; gi >= 0) {
        const double arrive = u == start_state_ ? start_theta_ : travel(h);
        const Goal& goal = goals_[static_cast<std::size_t>(gi)];
        if (turnFree(goal.spot, arrive, goal.facing)) {
          finish(u, goal);
          return true;
        }
        goal_of_[cell] = -1;  // cannot turn to face the target there
      }
      for (const int dh : {-1, 1}) {  // turn in place to the next heading
        const int h2 = (h + dh + nav::kLatticeHeadings) % nav::kLatticeHeadings;
        if (freeAt(cell, 2 * h + dh) && freeAt(cell, 2 * h2)) {
          const double turn = std::remainder(travel(h2) - travel(h), 2 * M_PI);
          // A turn costs the walk it would buy at Δ_pos per Δ_or.
          relax(u, cell * nav::kLatticeHeadings + static_cast<std::size_t>(h2),
                static_cast<float>(per_rad_ * std::abs(turn)));
        }
      }
      const int di = nav::kLatticeStep[h][0], dj = nav::kLatticeStep[h][1];  // a step forward
      const int ui = static_cast<int>(cell % static_cast<std::size_t>(grid_.nx));
      const int uj = static_cast<int>(cell / static_cast<std::size_t>(grid_.nx));
      const int vi = ui + di, vj = uj + dj;
      if (vi < 0 || vj < 0 || vi >= grid_.nx || vj >= grid_.ny) continue;
      const std::size_t v = grid_.index(vi, vj);
      if (!freeAt(v, 2 * h)) continue;
      if (std::abs(di) + std::abs(dj) == 3) {  // a knight's move: half way too
        const Eigen::Vector2d half = 0.5 * (grid_.centre(ui, uj) + grid_.centre(vi, vj));
        if (!pointFree(half, travel(h))) continue;
      }
      relax(u, v * nav::kLatticeHeadings + static_cast<std::size_t>(h),
            static_cast<float>(grid_.c * std::hypot(di, dj)));
    }
    if (checks_ >= stop && !open_.empty() && expansions_ < max_expansions) return false;
    out_.cells_checked += checks_;
    return true;  // exhausted: not found
  }
  [[nodiscard]] const Plan& plan() const { return out_; }

 private:
  static constexpr int kBins = 2 * nav::kLatticeHeadings;  // body checks at and between headings

  /// The trunk's heading walking at heading of travel h.
  [[nodiscard]] double travel(int h) const { return bin_heading_[static_cast<std::size_t>(h) * 2]; }

  bool envelopeFree(int i, int j) {
    return nav::envelopeFreeAt(grid_, model_.environment(), envelope_, probe_.z, envelope_free_, i,
                               j, checks_);
  }
  bool realFree(const Eigen::Vector2d& q, double theta) {
    probe_.x = q.x();
    probe_.y = q.y();
    probe_.theta = theta;
    ++checks_;
    return model_.collisionFree(probe_);
  }
  /// The body at `q`, heading `theta`: free for the envelope, or for the real body.
  bool pointFree(const Eigen::Vector2d& q, double theta) {
    const auto [i, j] = grid_.cellOf(q);
    return envelopeFree(i, j) || realFree(q, theta);
  }
  bool freeAt(std::size_t cell, int bin) {
    bin = ((bin % kBins) + kBins) % kBins;
    const int i = static_cast<int>(cell % static_cast<std::size_t>(grid_.nx));
    const int j = static_cast<int>(cell / static_cast<std::size_t>(grid_.nx));
    if (envelopeFree(i, j)) return true;
    auto& f = body_at_[cell * kBins + static_cast<std::size_t>(bin)];
    if (f < 0) f = realFree(grid_.centre(i, j), bin_heading_[bin]) ? 1 : 0;
    return f == 1;
  }
  bool turnFree(const Eigen::Vector2d& q, double from, double to) {
    const double turn = std::remainder(to - from, 2 * M_PI);
    const int steps = 1 + static_cast<int>(std::abs(turn) / nav::kTurnCheck);
    for (int k = 1; k <= steps; ++k) {
      if (!realFree(q, from + turn * k / steps)) return false;
    }
    return true;
  }
  float heuristic(std::size_t cell) {
    float& h = h_cell_[cell];
    if (h < 0) {
      const Eigen::Vector2d q = grid_.centre(cell);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& goal : goals_) best = std::min(best, (goal.spot - q).norm());
      h = static_cast<float>(best);
    }
    return h;
  }
  void relax(std::size_t u, std::size_t v, float step) {
    if (closed_[v] || cost_[u] + step >= cost_[v]) return;
    cost_[v] = cost_[u] + step;
    parent_[v] = static_cast<std::int32_t>(u);
    open_.emplace(cost_[v] + nav::kHeuristicWeight * heuristic(v / nav::kLatticeHeadings),
                  static_cast<std::int32_t>(v));
  }
  /// The cells where the walk changes direction, then straight cuts: a leg from a corner is kept
  /// while the body is free at the leg's heading along it (every half cell), through the turn
  /// onto it at the corner and, on the last leg, through the turn to face the target at the spot.
  void finish(std::size_t reached, const Goal& goal) {
    std::vector<Eigen::Vector2d> cells;
    for (auto v = static_cast<std::int32_t>(reached); v >= 0;
         v = parent_[static_cast<std::size_t>(v)]) {
      const std::size_t cell = static_cast<std::size_t>(v) / nav::kLatticeHeadings;
      const Eigen::Vector2d q = grid_.centre(cell);
      if (cells.empty() || (cells.back() - q).norm() > 1e-9) cells.push_back(q);
    }
    std::reverse(cells.begin(), cells.end());
    cells.front() = start_;
    auto headingOf = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return task::headingToward(b.x() - a.x(), b.y() - a.y());
    };
    auto legFree = [&](const Eigen::Vector2d& a, double heading_at_a, const Eigen::Vector2d& b) {
      const double heading = headingOf(a, b);
      const auto [ai, aj] = grid_.cellOf(a);
      if (!envelopeFree(ai, aj) && !turnFree(a, heading_at_a, heading)) return false;
      const int steps = 1 + static_cast<int>((b - a).norm() / (0.5 * grid_.c));
      for (int k = 1; k <= steps; ++k) {
        if (!pointFree(a + (b - a) * (static_cast<double>(k) / steps), heading)) return false;
      }
      return true;
    };
    std::vector<Eigen::Vector2d> corners;
    std::size_t at = 0;
    double heading_at = start_theta_;
    while (at + 1 < cells.size()) {
      std::size_t next = at + 1;  // the lattice's own step, checked at its cells
      while (next + 1 < cells.size() && legFree(cells[at], heading_at, cells[next + 1]) &&
             (next + 2 < cells.size() ||
              turnFree(goal.spot, headingOf(cells[at], cells[next + 1]), goal.facing)))
        ++next;
      heading_at = headingOf(cells[at], cells[next]);
      at = next;
      corners.push_back(cells[at]);
    }
    // The last corner is the spot's cell: kept as an intermediate target, so that the turn to
    // face the target is made there, in place, as checked.
    if (corners.size() > bb::kMaxWaypoints) corners.resize(bb::kMaxWaypoints);
    out_.found = true;
    out_.spot = goal.spot;
    out_.route = std::move(corners);
    out_.why.clear();
    out_.cells_checked += checks_;
  }

  const task::TaskModel& model_;
  const collision::PrismStack& envelope_;
  std::vector<std::int8_t>& envelope_free_;  // the memo's, shared with the envelope's grid
  bb::DynamicState probe_;
  nav::FloorGrid grid_;
  std::size_t n_;
  std::vector<std::int32_t> goal_of_;  // cell -> goal standing there
  std::vector<Goal> goals_;
  Plan out_;
  Eigen::Vector2d start_;
  double start_theta_;
  double per_rad_;
  std::array<double, kBins> bin_heading_{};
  std::size_t start_state_ = 0;
  std::size_t checks_ = 0, expansions_ = 0;
  std::vector<std::int8_t> body_at_;  // (cell, bin) -> -1 unknown, 0 blocked, 1 free
  std::vector<float> h_cell_;
  std::vector<float> cost_;
  std::vector<std::int32_t> parent_;
  std::vector<std::int8_t> closed_;
  using Item = std::pair<float, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open_;
};

}  // namespace mkp::agents
