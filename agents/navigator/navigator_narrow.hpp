#pragma once
// Private to the navigator agent (navigator_core.hpp): its floor grid, the envelope's test per
// cell, and the narrow-place search (step 3 of the plan), which has a concern of its own: the body
// walking at its heading of travel where the rotation envelope cannot pass, then, where that finds
// nothing, also stepping sideways and standing turned from the target.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <queue>
#include <vector>

#include "mkp/collision/collision_line.hpp"
#include "mkp/task/task_model.hpp"
#include "mkp/task/viewing_spots.hpp"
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
// The second round's steps to the side: the lattice turned by a quarter (4 of its 16 headings,
// exactly 90 degrees, the lattice being symmetric), the trunk kept at its heading. A side step is
// slower and less natural than a forward one, so a forward route of the same length wins.
inline constexpr int kSideStep = kLatticeHeadings / 4;
inline constexpr float kSideStepCost = 1.5F;
// The second round's turned viewing spots: the trunk turned from facing the target by multiples of
// this, as far as the head's axial rotation can make up (its joint limits decide).
inline constexpr double kTurnedSpotStep = 20.0 * M_PI / 180.0;
inline constexpr int kLatticeStep[kLatticeHeadings][2] = {
    {1, 0},  {2, 1},   {1, 1},   {1, 2},   {0, 1},  {-1, 2}, {-1, 1}, {-2, 1},
    {-1, 0}, {-2, -1}, {-1, -1}, {-1, -2}, {0, -1}, {1, -2}, {1, -1}, {2, -1}};

// The floor grid and the viewing band are the task library's (mkp/task/viewing_spots.hpp): the
// why-not analysis seeks its viewing spots on the same grid.
using FloorGrid = task::FloorGrid;
using ViewingBand = task::ViewingBand;

/// The gaze and the cone of `at` (the head aimed) within half-angle `eps`: the solve predicate's
/// view, without the body.
inline bool viewFree(const task::TaskModel& model, const bb::DynamicState& at, double eps) {
  return task::gazeError(model, at) <= eps && model.coneFree(at, eps);
}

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
///
/// Two rounds. The first walks forward only and stands facing the target at spots where the body
/// is free so. Only when it is exhausted does the second run, over the same states: it also steps
/// sideways (the trunk kept at its heading) and may stand turned from the target (the head makes
/// up), at every spot whose view is free facing the target, the turned posture's own view and
/// body checked on arrival. Its route gives the trunk heading of every leg and of the spot, which
/// attraction and the navigator's walk keep; a rotation envelope or a forward walk cannot pass
/// where a body about 50 cm wide and 30 cm deep side-steps.
struct NavigatorCore::Narrow {
  struct Goal {
    Eigen::Vector2d spot;
    double facing;  // trunk heading facing the target there
  };
  /// `goal_of` maps cells to the first round's `goals`; `wider_goals` (one per cell) are the
  /// second round's.
  Narrow(const task::TaskModel& model, const collision::PrismStack& envelope,
         std::vector<std::int8_t>& envelope_free, const bb::DynamicState& s,
         const nav::FloorGrid& grid, const nav::ViewingBand& band,
         std::vector<std::int32_t> goal_of, std::vector<Goal> goals, std::vector<Goal> wider_goals,
         Plan so_far)
      : model_(model),
        envelope_(envelope),
        envelope_free_(envelope_free),
        probe_(s),
        grid_(grid),
        band_(band),
        n_(envelope_free.size()),
        goal_of_(std::move(goal_of)),
        goals_(std::move(goals)),
        wider_goals_(std::move(wider_goals)),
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
    const auto& l = model_.params().head_limits;
    const double axial = std::max(std::abs(l.theta_min), std::abs(l.theta_max));
    turn_offsets_.push_back(0.0);
    for (int k = 1; k * nav::kTurnedSpotStep <= axial + 1e-9; ++k) {
      turn_offsets_.push_back(k * nav::kTurnedSpotStep);
      turn_offsets_.push_back(-k * nav::kTurnedSpotStep);
    }
    if (goals_.empty()) {
      beginWiderRound();
    } else {
      beginSearch();
    }
  }

  /// Runs until the route is found, the search is exhausted or `budget` body checks are spent;
  /// false while it must go on.
  bool run(std::size_t budget, std::size_t max_expansions) {
    const std::size_t stop = checks_ + budget;
    for (;;) {
      if (search(stop, max_expansions)) return true;
      if (checks_ >= stop && !open_.empty() && expansions_ < max_expansions) return false;
      if (!wider_ && !wider_goals_.empty()) {
        beginWiderRound();
        continue;
      }
      out_.cells_checked += checks_;
      return true;  // exhausted: not found
    }
  }
  [[nodiscard]] const Plan& plan() const { return out_; }

 private:
  static constexpr int kBins = 2 * nav::kLatticeHeadings;  // body checks at and between headings

  /// The search's own loop: true when a route is found, false when the budget, the expansions or
  /// the states run out.
  bool search(std::size_t stop, std::size_t max_expansions) {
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
        if (wider_) {
          // A state reached by turning in place here was tested before its turn, at the heading
          // the last step arrived at: the route does not keep the turns in place, so the agents
          // turn from that heading (arriveTurned tested this posture from there already).
          const std::int32_t before = parent_[u];
          const bool turned_here =
              before >= 0 && static_cast<std::size_t>(before) / nav::kLatticeHeadings == cell;
          if (!turned_here && arriveTurned(u, static_cast<std::size_t>(gi), arrive)) return true;
        } else {
          const Goal& goal = goals_[static_cast<std::size_t>(gi)];
          if (turnFree(goal.spot, arrive, goal.facing)) {
            finish(u, goal);
            return true;
          }
          goal_of_[cell] = -1;  // cannot turn to face the target there
        }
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
      // A step forward, and in the second round to either side, the trunk kept at heading h.
      const int ui = static_cast<int>(cell % static_cast<std::size_t>(grid_.nx));
      const int uj = static_cast<int>(cell / static_cast<std::size_t>(grid_.nx));
      for (const int side : {0, nav::kSideStep, -nav::kSideStep}) {
        if (side != 0 && !wider_) break;
        const int* step =
            nav::kLatticeStep[(h + side + nav::kLatticeHeadings) % nav::kLatticeHeadings];
        const int di = step[0], dj = step[1];
        const int vi = ui + di, vj = uj + dj;
        if (vi < 0 || vj < 0 || vi >= grid_.nx || vj >= grid_.ny) continue;
        const std::size_t v = grid_.index(vi, vj);
        if (!freeAt(v, 2 * h)) continue;
        if (std::abs(di) + std::abs(dj) == 3) {  // a knight's move: half way too
          const Eigen::Vector2d half = 0.5 * (grid_.centre(ui, uj) + grid_.centre(vi, vj));
          if (!pointFree(half, travel(h))) continue;
        }
        const float length = static_cast<float>(grid_.c * std::hypot(di, dj));
        relax(u, v * nav::kLatticeHeadings + static_cast<std::size_t>(h),
              side == 0 ? length : nav::kSideStepCost * length);
      }
    }
    return false;
  }

  void beginSearch() {
    std::fill(cost_.begin(), cost_.end(), std::numeric_limits<float>::infinity());
    std::fill(parent_.begin(), parent_.end(), -1);
    std::fill(closed_.begin(), closed_.end(), 0);
    std::fill(h_cell_.begin(), h_cell_.end(), -1.0F);
    open_ = {};
    expansions_ = 0;
    cost_[start_state_] = 0;
    open_.emplace(nav::kHeuristicWeight * heuristic(start_state_ / nav::kLatticeHeadings),
                  static_cast<std::int32_t>(start_state_));
  }
  /// The second round: its goals, then the same search with side steps and turned spots.
  void beginWiderRound() {
    wider_ = true;
    goals_ = std::move(wider_goals_);
    wider_goals_.clear();
    std::fill(goal_of_.begin(), goal_of_.end(), -1);
    for (std::size_t gi = 0; gi < goals_.size(); ++gi) {
      const auto [i, j] = grid_.cellOf(goals_[gi].spot);
      goal_of_[grid_.index(i, j)] = static_cast<std::int32_t>(gi);
    }
    turned_free_.assign(goals_.size() * turn_offsets_.size(), -1);
    beginSearch();
  }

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

  /// The second round at a goal's cell, arriving at trunk heading `arrive`: the first of its
  /// postures (facing the target, then turned from it, the least turn first) whose view and body
  /// are free, that the body can turn to where it stands, and whose route the agents can walk as
  /// they walk it (walkable) ends the search.
  bool arriveTurned(std::size_t reached, std::size_t gi, double arrive) {
    const Goal goal = goals_[gi];
    std::optional<Route> route;  // the same for every posture: built once, when one needs it
    bool any = false;
    for (std::size_t k = 0; k < turn_offsets_.size(); ++k) {
      auto& known = turned_free_[gi * turn_offsets_.size() + k];
      const double heading = goal.facing + turn_offsets_[k];
      if (known < 0) known = seesTurned(goal.spot, heading) ? 1 : 0;
      if (known == 0) continue;
      any = true;
      if (!turnFree(goal.spot, arrive, heading)) continue;
      if (!route) {
        route = routeTo(reached);
        // Refused rather than cut short, which would strand the manikin; the search goes on.
        if (route->corners.size() > bb::kMaxWaypoints) return false;
      }
      if (!walkable(*route, goal.spot, heading)) continue;
      out_.found = true;
      out_.spot = goal.spot;
      out_.route = std::move(route->corners);
      out_.route_headings = std::move(route->headings);
      out_.spot_heading = heading;
      out_.why.clear();
      out_.cells_checked += checks_;
      return true;
    }
    if (!any) goal_of_[reached / nav::kLatticeHeadings] = -1;  // no posture there sees it
    return false;
  }
  /// The solve predicate apart from stillness standing at `q`, trunk heading `theta`, the head
  /// aimed at the target: joint limits, the viewing band the candidates were sought in, gaze and
  /// cone at the cone's narrowest, and the body.
  bool seesTurned(const Eigen::Vector2d& q, double theta) {
    const bb::DynamicState at = task::aimedFrom(model_, probe_, q.x(), q.y(), theta);
    if (!task::headWithinLimits(model_, at)) return false;
    if (!band_.holds((task::targetOf(at) - model_.eye(at)).norm())) return false;
    ++checks_;
    if (!nav::viewFree(model_, at, model_.params().cone_min)) return false;
    ++checks_;
    return model_.collisionFree(at);
  }
  /// The second round's route to state `reached`: a corner where the step's direction or the
  /// trunk's heading changes, each with the heading of the leg that ends there, no straight cuts
  /// (a side step cannot be cut across). A turn in place of more than a quarter turn also leaves
  /// corners where it stands, a quarter turn apart, so that the agents, who turn the shorter way
  /// to each given heading, turn the way the search did (the master passes each one only once the
  /// trunk is at its heading). The spot's cell stays the last corner.
  struct Route {
    std::vector<Eigen::Vector2d> corners;
    std::vector<double> headings;
  };
  [[nodiscard]] Route routeTo(std::size_t reached) const {
    std::vector<std::size_t> states;
    for (auto v = static_cast<std::int32_t>(reached); v >= 0;
         v = parent_[static_cast<std::size_t>(v)])
      states.push_back(static_cast<std::size_t>(v));
    std::reverse(states.begin(), states.end());
    Route route;
    auto headingOf = [&](std::size_t state) {
      return static_cast<int>(state % nav::kLatticeHeadings);
    };
    std::size_t last_step = 0;  // the previous step's index in `states`, 0 before the first
    int chain = 0;              // lattice headings turned in place since the last step, signed
    for (std::size_t k = 1; k < states.size(); ++k) {
      const std::size_t from = states[k - 1] / nav::kLatticeHeadings;
      const std::size_t to = states[k] / nav::kLatticeHeadings;
      if (from == to) {  // a turn in place, by one lattice heading
        const int dh = (headingOf(states[k]) - headingOf(states[k - 1]) + nav::kLatticeHeadings) %
                       nav::kLatticeHeadings;
        chain += dh == 1 ? 1 : -1;
        if (std::abs(chain) > nav::kSideStep) {  // a quarter turn done: stand here at it
          const int h = (headingOf(states[k]) - (chain > 0 ? 1 : -1) + nav::kLatticeHeadings) %
                        nav::kLatticeHeadings;
          route.corners.push_back(last_step == 0 ? start_ : grid_.centre(from));
          route.headings.push_back(travel(h));
          chain = chain > 0 ? 1 : -1;
        }
        continue;
      }
      // The same leg: the previous move was a step (no turn since) by the same cell offset.
      const bool same_leg =
          k >= 2 && last_step == k - 1 && to - from == from - states[k - 2] / nav::kLatticeHeadings;
      if (same_leg) {
        route.corners.back() = grid_.centre(to);
      } else {
        route.corners.push_back(grid_.centre(to));
        route.headings.push_back(travel(headingOf(states[k])));
      }
      last_step = k;
      chain = 0;
    }
    return route;
  }
  /// The route as attraction and the navigator's walk take it, where that leaves the lattice's
  /// own checks: the trunk turns to each leg's heading by the shorter way where it stands (at the
  /// start, and both at a corner and where the master passes it: bb::waypointPassRadius before
  /// it); the walk from there back onto the lattice's line (the first lattice step of the leg,
  /// checked every half cell at the leg's heading: the start and the pass points are off the
  /// lattice); the whole last leg, onto the spot at its heading (an off-grid spot is off it too).
  bool walkable(const Route& route, const Eigen::Vector2d& spot, double spot_heading) {
    const double pass = bb::waypointPassRadius(probe_.delta_pos, 1.0);
    const double lattice_step = std::sqrt(5.0) * grid_.c;  // the longest, a knight's move
    Eigen::Vector2d at = start_;
    double heading = start_theta_;
    for (std::size_t i = 0; i <= route.corners.size(); ++i) {
      const bool last = i == route.corners.size();
      const Eigen::Vector2d to = last ? spot : route.corners[i];
      const double leg_heading = last ? spot_heading : route.headings[i];
      if (i > 0 && !turnFree(route.corners[i - 1], heading, leg_heading)) return false;
      if (!turnFree(at, heading, leg_heading)) return false;
      const Eigen::Vector2d leg = to - at;
      const double checked = last ? leg.norm() : std::min(leg.norm(), lattice_step);
      const int steps = 1 + static_cast<int>(checked / (0.5 * grid_.c));
      for (int k = 1; k <= steps && leg.norm() > 1e-9; ++k) {
        const double along = checked * k / steps;
        if (!pointFree(at + leg * (along / leg.norm()), leg_heading)) return false;
      }
      heading = leg_heading;
      if (!last && leg.norm() > pass) at = to - pass * leg.normalized();
    }
    return true;
  }

  const task::TaskModel& model_;
  const collision::PrismStack& envelope_;
  std::vector<std::int8_t>& envelope_free_;  // the memo's, shared with the envelope's grid
  bb::DynamicState probe_;
  nav::FloorGrid grid_;
  nav::ViewingBand band_;
  std::size_t n_;
  std::vector<std::int32_t> goal_of_;  // cell -> goal standing there
  std::vector<Goal> goals_;
  std::vector<Goal> wider_goals_;         // the second round's, until it begins
  bool wider_ = false;                    // the second round is under way
  std::vector<double> turn_offsets_;      // rad, the turned spots' headings from facing
  std::vector<std::int8_t> turned_free_;  // (goal, offset) -> -1 unknown, 0 no, 1 yes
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
