// NavigatorCore::plan: the candidate spots, the route to the first that holds, the narrow-place
// search where no direct route reaches one (navigator_core.hpp, steps 1-3).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>

#include "mkp/task/body_comfort.hpp"
#include "mkp/task/reach_spots.hpp"
#include "navigator_core.hpp"
#include "navigator_memo.hpp"
#include "navigator_narrow.hpp"
#include "navigator_route.hpp"

namespace mkp::agents {

namespace {

using nav::envelopeFreeAt;
using nav::FloorGrid;
using nav::kMaxNarrowGoals;
using nav::kNarrowChecksPerCall;
using nav::kPostureClasses;
using nav::kTurnCheck;

constexpr double kNearRadius = 0.5;  // m, real-body checks round the start and the spot
constexpr double kBanRadius = 0.3;   // m, candidates this close to a banned spot are skipped
constexpr std::size_t kMaxRouteSearches = 40;  // A* runs (and turn checks) per plan
constexpr std::size_t kMemoPlans = 4;
constexpr double kReachTurn = 25.0 * M_PI / 180.0;  // rad, reach spots turned from the point
constexpr std::size_t kComfortChoices = 16;         // reach spots ranked by comfort together

/// A candidate viewing spot (mkp/task/viewing_spots.hpp: the why-not analysis takes the same).
using Cand = task::ViewingSpot;

/// Reach spots appended to `cands` as candidates (their place, heading and distance).
void appendReachSpots(std::vector<Cand>& cands, const std::vector<task::ReachSpot>& spots) {
  for (const task::ReachSpot& r : spots) {
    Cand k;
    k.p = r.p;
    k.theta = r.theta;
    k.dist = r.dist;
    cands.push_back(k);
  }
}

}  // namespace

NavigatorCore::Plan NavigatorCore::plan(const bb::DynamicState& s,
                                        const std::vector<Eigen::Vector2d>& banned) const {
  std::lock_guard lock(memo_mutex_);
  std::vector<double> key = {s.x,         s.y,         s.theta,     s.z,
                             s.target[0], s.target[1], s.target[2], s.target_radius};
  for (const auto& b : banned) key.insert(key.end(), {b.x(), b.y()});
  const bool reach = s.reach_set != 0;
  const std::vector<double> reach_fields = task::reachFields(s);
  key.insert(key.end(), reach_fields.begin(), reach_fields.end());
  for (const auto& e : memo_->plans) {
    if (e.key == key) return e.plan;
  }
  if (memo_->narrow) {
    if (memo_->narrow_key == key) return resumeNarrow();
    memo_->narrow.reset();  // asked for another plan: that search is moot
  }

  Plan out;
  const auto& model = *model_;
  const auto& p = model.params();
  const double cell = options_.cell;
  const Eigen::Vector2d start(s.x, s.y);
  const Eigen::Vector3d G = task::targetOf(s);
  // The point the spots face: the target, or with a reach the reach point (the view, when also
  // asked, is part of a reach spot's test).
  const Eigen::Vector2d g = reach ? Eigen::Vector2d(s.reach[0], s.reach[1]) : G.head<2>();

  // The grid: the environment's floor box with the start and the target, plus a margin.
  const task::FloorGrid grid = task::floorGridFor(model, start, g, cell);
  const Eigen::Vector2d lo = grid.lo;
  const double c = grid.c;
  const int nx = grid.nx, ny = grid.ny;
  const std::size_t n = grid.size();
  if (memo_->grid_z != s.z || memo_->envelope_free.size() != n) {
    memo_->grid_z = s.z;
    memo_->envelope_free.assign(n, -1);
  }
  auto envelopeFree = [&](int i, int j) {
    return envelopeFreeAt(grid, model.environment(), *envelope_, s.z, memo_->envelope_free, i, j,
                          out.cells_checked);
  };
  bb::DynamicState probe = s;
  auto realFree = [&](const Eigen::Vector2d& q, double theta) {
    probe.x = q.x();
    probe.y = q.y();
    probe.theta = theta;
    probe.alpha = probe.beta = probe.theta_b = 0;
    return model.collisionFree(probe);
  };

  // 1. Viewing spots (mkp/task/viewing_spots.hpp): grid cells within reach of the viewing
  // distance and the spots just past the head's pitch limit, best ISO class first, then nearest
  // to the manikin. The neck's pitch limit can keep every aim farther than the task's viewing
  // distance (a target high above the eyes): then the band is moved out to begin there, its
  // width kept, rather than no spot at all: the comfort agent ranks a smaller excess first too,
  // and the run report says that the distance was not met.
  task::ViewingSpotQuery query;
  query.start = start;
  query.banned = banned;
  query.ban_radius = kBanRadius;
  nav::ViewingBand band;
  std::vector<Cand> cands;
  if (reach) {
    // Reach spots (mkp/task/reach_spots.hpp): trunk places round the reach point, nearest first;
    // which of them hold is asked class by class below.
    appendReachSpots(cands, task::reachSpotCandidates(model, s, grid, start, banned, kBanRadius));
  } else {
    cands = task::viewingSpotsForTask(model, s, grid, query, &band, &out.beyond_viewing_distance);
  }

  // 2. Route to the first valid, reachable candidate.
  // Plain ints, not a structured binding: the A* lambda below captures them (clang 14, which
  // clang-tidy uses, cannot capture bindings yet).
  const std::pair<int, int> start_cell = grid.cellOf(start);
  const int si = start_cell.first, sj = start_cell.second;
  std::vector<std::int8_t> closed_any(n, 0);  // cells reached by some failed search
  // The real body near the start (at the start's heading) and near a spot (facing the target),
  // per cell: the same for every search, so evaluated once per plan.
  std::vector<std::int8_t> real_free_as_start(n, -1), real_free_facing(n, -1);
  bool any_failed = false;
  std::size_t searches = 0;
  // Two passes: first the spots seen through the widest cone (cone_max), where the visibility
  // agent, which widens ε wherever the cone is free, has nothing to push against; then those seen
  // only through a narrower one.
  std::vector<std::int8_t> wide_ok(cands.size(), 0);
  // The solve predicate apart from stillness at a candidate, for cone half-angle `eps`: the
  // conditions of task::evaluate (the head limits held when the candidate was made), cheapest
  // and most often failing first (the cone, one query, before the body, sixteen), and the body's
  // verdict kept for the second pass (it does not depend on the cone).
  std::vector<std::int8_t> body_free(cands.size(), -1);
  if (std::vector<double> seen_key = {s.z, s.target[0], s.target[1], s.target[2], s.target_radius,
                                      lo.x(), lo.y(), c, static_cast<double>(nx),
                                      static_cast<double>(ny)};
      seen_key.insert(seen_key.end(), reach_fields.begin(), reach_fields.end()),
      memo_->seen_key != seen_key) {
    memo_->seen_key = seen_key;
    memo_->seen_at_cell.assign(n, {});
    memo_->seen_off_grid.clear();
    memo_->reach_at.clear();
    memo_->agents_class.clear();
  }
  auto seenAt = [&](std::size_t ci) -> Memo::Seen& {
    const Cand& k = cands[ci];
    return k.cell >= 0 ? memo_->seen_at_cell[static_cast<std::size_t>(k.cell)]
                       : memo_->seen_off_grid[{k.p.x(), k.p.y()}];
  };
  bool any_view = false;  // some candidate's gaze and cone are free (one cone or the other)
  auto viewFrom = [&](std::size_t ci, bool widest) {  // gaze and cone, facing the target
    std::int8_t& view = widest ? seenAt(ci).wide : seenAt(ci).narrow;
    if (view < 0) {
      const double eps = widest ? p.cone_max : p.cone_min;
      const bb::DynamicState at = cands[ci].aimed(s, eps);
      const double tested = std::max(eps, p.cone_min);
      view = nav::viewFree(model, at, tested) ? 1 : 0;
      out.views_queried += 1;
    }
    any_view = any_view || view == 1;
    return view == 1;
  };
  auto seesFrom = [&](std::size_t ci, bool widest) {
    if (!viewFrom(ci, widest)) return false;
    Memo::Seen& known = seenAt(ci);
    if (known.body < 0) {
      const bb::DynamicState at = cands[ci].aimed(s, widest ? p.cone_max : p.cone_min);
      known.body = model.collisionFree(at) ? 1 : 0;
      out.views_queried += 1;
    }
    body_free[ci] = known.body;
    return body_free[ci] == 1;
  };
  // With a reach, a pass per posture class, the most comfortable first: a spot holds in a pass
  // when a reach pose of that class does there (task::reachPoseAt, memoised per candidate).
  // With a view asked too, twice over: first the spots seen through the widest cone (as for the
  // viewing spots: there the visibility agent, which widens the cone wherever it is free, has
  // nothing to push the trunk against), then those seen only through a narrower one.
  // The navigator screens its candidates without the arm's slide (task::ArmSlide), which costs
  // a few arm-contact gradients at every place whose solved arm meets something; only the last
  // resort (2d) asks with it.
  task::ArmSlide slide = task::ArmSlide::kNo;
  auto reachAt = [&](std::size_t ci, int cls) -> const Memo::ReachAt& {
    const Cand& k = cands[ci];
    Memo::ReachAt& known =
        memo_->reach_at.try_emplace({k.p.x(), k.p.y(), k.theta, static_cast<double>(slide)})
            .first->second[static_cast<std::size_t>(cls)];
    if (known.holds < 0) {
      bb::DynamicState at = s;
      at.x = k.p.x();
      at.y = k.p.y();
      at.theta = k.theta;
      auto pose = task::reachPoseAt(model, at, static_cast<manikin::Posture>(cls), slide);
      // With the slide, a class's slid pose comes before a higher class's solved one here, but
      // not for the posture agent, which asks every class without the slide first: the place
      // holds in this class only if the class it takes there is this one.
      if (pose && slide == task::ArmSlide::kWhenNoneHolds) {
        const auto [first, unknown] =
            memo_->agents_class.try_emplace({k.p.x(), k.p.y(), k.theta}, std::int8_t{-1});
        if (unknown) {
          if (const auto taken = task::reachPoseAt(model, at, std::nullopt, slide))
            first->second = static_cast<std::int8_t>(taken->posture());
        }
        if (first->second != static_cast<std::int8_t>(pose->posture())) pose.reset();
      }
      known.holds = pose ? 1 : 0;
      if (pose) {
        const task::BodyComfort comfort = task::bodyComfortOf(model.manikin(), pose->state);
        known.rula = static_cast<std::int8_t>(comfort.rula.grand);
        known.reba = static_cast<std::int8_t>(comfort.reba.final_score);
        known.narrow_view =
            !s.reach_only && !model.coneFree(pose->state, p.cone_max) ? std::int8_t{1} : 0;
        known.pose = std::make_unique<const task::ReachPose>(std::move(*pose));
      }
      out.views_queried += 1;
    }
    any_view = any_view || known.holds == 1;
    return known;
  };
  // Whether the arm has a direct way to the reach pose of class `cls` at candidate ci
  // (task::directWay: straight from rest, or raised first), memoised: the agents' arm follows it
  // clear; without one it goes straight and may end against a rail or an edge. From the pose
  // reachAt solved (kept only until this asks).
  auto wayAt = [&](std::size_t ci, int cls) {
    const Cand& k = cands[ci];
    Memo::ReachAt& known =
        memo_->reach_at.try_emplace({k.p.x(), k.p.y(), k.theta, static_cast<double>(slide)})
            .first->second[static_cast<std::size_t>(cls)];
    if (known.way < 0 && known.pose) {
      const std::optional<double> way = task::directWay(model, *known.pose);
      known.way = way ? 1 : 0;
      known.walk_in = way.value_or(0.0);
      known.pose.reset();
    }
  };
  const int classes = static_cast<int>(kPostureClasses);
  const int passes = reach ? (s.reach_only ? classes : 2 * classes) : 2;
  // Whether candidate ci is one of reach pass `pass`'s.
  auto inPass = [&](std::size_t ci, int pass) {
    const Memo::ReachAt& r = reachAt(ci, pass % classes);
    return r.holds == 1 && (r.narrow_view == 1) == (pass >= classes);
  };
  // The order a pass tries the candidates in, one at a time (next(ci) false at the end): as
  // sorted; with a reach, those whose pose holds in the pass's class and whose arm has a way to
  // it (`with_way`) or has none, nearest the manikin first, by groups of kComfortChoices; with a
  // way, the most comfortable of a group first (RULA grand score, then REBA: the nearest place is
  // often the one at arm's length); without, nearest first (without a checked way, comfort would
  // pick the place tightest against what the arm must pass). A group bounds the poses solved
  // before the first route is tried.
  auto passOrder = [&](int pass, bool with_way) {
    return [&, pass, with_way, scan = std::size_t{0}, group = std::vector<std::size_t>{},
            at = std::size_t{0}](std::size_t& ci) mutable {
      if (at == group.size()) {
        group.clear();
        at = 0;
        while (scan < cands.size() && group.size() < (reach ? kComfortChoices : 1)) {
          const std::size_t c = scan++;
          if (!reach) {
            group.push_back(c);
          } else if (inPass(c, pass)) {
            wayAt(c, pass % classes);
            if ((reachAt(c, pass % classes).way == 1) == with_way) group.push_back(c);
          }
        }
        if (reach && with_way) {
          std::stable_sort(group.begin(), group.end(), [&](std::size_t x, std::size_t y) {
            const Memo::ReachAt &rx = reachAt(x, pass % classes), &ry = reachAt(y, pass % classes);
            return rx.rula != ry.rula ? rx.rula < ry.rula : rx.reba < ry.reba;
          });
        }
        if (group.empty()) return false;
      }
      ci = group[at++];
      return true;
    };
  };
  auto slotMouths = [&](const Eigen::Vector2d& spot, double theta) {
    return nav::slotMouths(grid, spot, theta, realFree, envelopeFree, out.cells_checked);
  };
  // With a reach, every pass's spots whose arm has a way to the pose before any without one: a
  // pose the arm has no checked way to is often never taken (the arm ends against the edge of
  // the hole or the rail it must pass), so a lower class with a way comes first.
  const int rounds = reach ? 2 : 1;
  auto routeToCandidates = [&]() {
    for (int turn = 0; turn < rounds * passes && !out.found; ++turn) {
      const int round = turn / passes, pass = turn % passes;
      searches = 0;
      auto order = passOrder(pass, !reach || round == 0);
      for (std::size_t ci = 0; order(ci);) {
        const Cand& k = cands[ci];
        if (searches >= kMaxRouteSearches) {
          out.why = reach ? "no route to the first reach spots found"
                          : "no route to the first viewing spots found";
          break;
        }
        if (!reach && pass == 1 && (wide_ok[ci] || body_free[ci] == 0)) continue;  // tried already
        out.spots_tested += 1;
        if (!reach && !seesFrom(ci, pass == 0)) continue;
        if (pass == 0) wide_ok[ci] = 1;
        // Whether a failed search has explored round cell (ti, tj): it has explored the whole
        // start component, so a goal away from it is not searched again.
        auto nearExplored = [&](int ti, int tj) {
          if (!any_failed) return true;
          const int r = static_cast<int>(std::ceil(kNearRadius / c));
          for (int dj = -r; dj <= r; ++dj)
            for (int di = -r; di <= r; ++di) {
              const int i = ti + di, j = tj + dj;
              if (i >= 0 && j >= 0 && i < nx && j < ny && closed_any[grid.index(i, j)]) return true;
            }
          return false;
        };
        // The route's corners from the start to goal_p (the goal's cell left out), by A* over the
        // envelope's grid and the real body's cells near the start and the goal; none when no
        // path is found.
        auto searchTo =
            [&](const Eigen::Vector2d& goal_p) -> std::optional<std::vector<Eigen::Vector2d>> {
          const std::pair<int, int> goal_cell = grid.cellOf(goal_p);
          const int ti = goal_cell.first, tj = goal_cell.second;
          searches += 1;
          // A* with lazily evaluated cells.
          auto traversable = [&](int i, int j) {
            if ((i == si && j == sj) || (i == ti && j == tj)) return true;
            if (envelopeFree(i, j)) return true;
            const Eigen::Vector2d q = grid.centre(i, j);
            const bool by_start = (q - start).norm() <= kNearRadius;
            const bool by_spot = (q - goal_p).norm() <= kNearRadius;
            if (!by_start && !by_spot) return false;
            const Eigen::Vector2d to = g - q;
            const bool facing = by_spot && to.norm() > 1e-9;
            auto& f = (facing ? real_free_facing : real_free_as_start)[grid.index(i, j)];
            if (f < 0) {
              f = realFree(q, facing ? task::headingToward(to.x(), to.y()) : s.theta) ? 1 : 0;
              out.cells_checked += 1;
            }
            return f == 1;
          };
          auto corners = nav::routeCorners(grid, start, goal_p, traversable,
                                           options_.max_expansions, closed_any);
          if (!corners) any_failed = true;
          return corners;
        };
        std::optional<std::vector<Eigen::Vector2d>> found_corners;
        std::optional<Eigen::Vector2d> via;  // a slot's mouth, walked to before the side step
        // A route to `point` that leaves a waypoint for it (the walk's start, a slot's mouth):
        // taken as the route's last leg, `via`.
        auto routeVia = [&](const Eigen::Vector2d& point) {
          found_corners = searchTo(point);
          if (found_corners && found_corners->size() < bb::kMaxWaypoints) {
            via = point;
            return true;
          }
          found_corners.reset();
          return false;
        };
        // A reach spot whose arm's way walks the trunk in: the route goes to the walk's start,
        // the trunk turns there, and the walk on (checked by task::directWay) is straight.
        double walk_in = 0.0;
        if (reach) {
          wayAt(ci, pass % classes);
          walk_in = reachAt(ci, pass % classes).walk_in;
        }
        if (walk_in > 0) {
          bb::DynamicState at = s;
          at.x = k.p.x();
          at.y = k.p.y();
          const Eigen::Vector2d walk_start = task::walkInStart(at, walk_in);
          if (const auto [ti, tj] = grid.cellOf(walk_start); nearExplored(ti, tj))
            routeVia(walk_start);
        } else if (const auto [ti, tj] = grid.cellOf(k.p); nearExplored(ti, tj)) {
          found_corners = searchTo(k.p);
        }
        // A reach spot in a slot (between a rail and a machine, say) that no route enters facing
        // along it: a straight step out of it at the spot's heading, sideways or back, to where
        // the body can turn round, and a route to there.
        if (!found_corners && reach && walk_in == 0) {
          for (const Eigen::Vector2d& mouth : slotMouths(k.p, k.theta)) {
            if (searches >= kMaxRouteSearches) break;
            if (const auto [mi, mj] = grid.cellOf(mouth); !nearExplored(mi, mj)) continue;
            if (routeVia(mouth)) break;
          }
        }
        if (!found_corners) continue;
        std::vector<Eigen::Vector2d> corners = std::move(*found_corners);
        // The manikin arrives heading along the last leg and must then turn to face the target:
        // the real body must be free all along that turn (else repulsion undoes the turn in
        // contact, every tick, and the posture is never reached). Into a slot, the turn is at its
        // mouth, and the side step from there keeps the spot's heading (checked by slotMouths).
        {
          const Eigen::Vector2d turn_at = via ? *via : k.p;
          const Eigen::Vector2d last = corners.empty() ? start : corners.back();
          const Eigen::Vector2d leg = turn_at - last;
          const double arrive = leg.norm() > 1e-6 ? task::headingToward(leg.x(), leg.y()) : s.theta;
          const double turn = std::remainder(k.theta - arrive, 2 * M_PI);
          const int steps = 1 + static_cast<int>(std::abs(turn) / kTurnCheck);
          bool free_turn = true;
          for (int q = 0; q < steps && free_turn; ++q) {
            free_turn = realFree(turn_at, arrive + turn * q / steps);
            out.cells_checked += 1;
          }
          if (!free_turn) continue;
        }
        if (via) corners.push_back(*via);
        out.found = true;
        out.spot = k.p;
        out.route = std::move(corners);
        if (reach) out.spot_heading = k.theta;  // the heading the reach pose was found at
        out.walk_in = walk_in;
        out.why.clear();
        break;
      }
    }
  };
  routeToCandidates();
  // 2b. The last resort where no candidate sees the target: the view may exist only past a head
  // limit by less than the cone (a target high above an overhead opening, visible only from
  // nearer than the pitch limit allows: the head held at its limit, the gaze a fraction of a
  // degree off the target, which the solve predicate accepts within ε). Only then, so that every
  // room a candidate aimed within the limits solves is planned as before.
  if (!reach && !out.found && !any_view && out.why.empty()) {
    query.aim = task::HeadAim::kHeldAtLimits;
    cands = task::viewingSpots(model, s, grid, band, query);
    wide_ok.assign(cands.size(), 0);
    body_free.assign(cands.size(), -1);
    any_failed = false;
    std::fill(closed_any.begin(), closed_any.end(), std::int8_t{0});
    out.at_limit = !cands.empty();
    routeToCandidates();
  }
  // 2c. With a reach and no spot facing the point: the same places turned from it both ways too
  // (the shoulder, not the trunk's axis, must face a point beside a post or over a rail's end).
  // The searches that failed have explored the start's component: only candidates next to it
  // are searched again.
  if (reach && !out.found && out.why.empty()) {
    appendReachSpots(cands, task::reachSpotCandidates(model, s, grid, start, banned, kBanRadius,
                                                      {-kReachTurn, kReachTurn}));
    wide_ok.resize(cands.size(), 0);
    body_free.resize(cands.size(), -1);
    routeToCandidates();
  }
  // 2d. With a reach through an opening and still no spot: the places that put the forearm
  // along the approach line, an arm whose solve meets the edge of a tight hole slid clear of it
  // (the arm beside it passes), as the other agents take the pose at a posted spot. Those places
  // only: the slide costs a few arm-contact gradients at each failed setting, and the grid's
  // places stand off the line. The searches that failed have explored the start's component.
  // Without a spot there, the narrow-place search (3.) goes on as before, over the places and
  // verdicts of the passes above.
  if (reach && !out.found && out.why.empty()) {
    std::vector<Cand> on_line;
    appendReachSpots(on_line, task::approachLineSpots(model, s, grid, start, banned, kBanRadius));
    if (!on_line.empty()) {
      const bool any_view_screened = any_view;
      std::swap(cands, on_line);
      std::vector<std::int8_t> wide_screened(cands.size(), 0), body_screened(cands.size(), -1);
      std::swap(wide_ok, wide_screened);
      std::swap(body_free, body_screened);
      slide = task::ArmSlide::kWhenNoneHolds;
      routeToCandidates();
      if (!out.found) {
        std::swap(cands, on_line);
        std::swap(wide_ok, wide_screened);
        std::swap(body_free, body_screened);
        slide = task::ArmSlide::kNo;
        out.why.clear();
        any_view = any_view_screened;
      }
    }
  }
  // 3. Where no route exists for the rotation envelope: the narrow-place search, toward every
  // seeing spot at once (the nearest by the walk is taken), resumed call after call. Its second
  // round's spots are those whose view is free facing the target, whatever the body meets there
  // so (it may stand turned). With a reach: toward the reach spots that hold, in the order the
  // passes take them, the first round only (a reach spot keeps the heading it was found at).
  memo_->narrow_reach_goals.clear();
  if (reach && !out.found) {
    std::vector<std::int32_t> goal_of(n, -1);  // cell -> the first reach spot standing there
    std::vector<Narrow::Goal> goals;
    for (int turn = 0; turn < rounds * passes && goals.size() < kMaxNarrowGoals; ++turn) {
      auto order = passOrder(turn % passes, turn < passes);
      for (std::size_t ci = 0; order(ci);) {
        if (goals.size() >= kMaxNarrowGoals) break;
        // The narrow-place route ends on the spot itself: not one whose way walks the trunk in.
        if (reachAt(ci, turn % passes % classes).walk_in > 0) continue;
        const auto [gi, gj] = grid.cellOf(cands[ci].p);
        const std::size_t gc = grid.index(gi, gj);
        if (goal_of[gc] >= 0) continue;
        goal_of[gc] = static_cast<std::int32_t>(goals.size());
        goals.push_back({cands[ci].p, cands[ci].theta});
      }
    }
    if (!goals.empty()) {
      memo_->narrow_reach_goals = goals;
      memo_->narrow = std::make_unique<Narrow>(model, *envelope_, memo_->envelope_free, s, grid,
                                               band, std::move(goal_of), std::move(goals),
                                               std::vector<Narrow::Goal>{}, out);
      memo_->narrow_key = std::move(key);
      return resumeNarrow();
    }
  }
  if (!reach && !out.found) {
    std::vector<std::int32_t> goal_of(n, -1);  // cell -> the best seeing candidate standing there
    std::vector<Narrow::Goal> goals;
    for (std::size_t ci = 0; ci < cands.size() && goals.size() < kMaxNarrowGoals; ++ci) {
      const auto [gi, gj] = grid.cellOf(cands[ci].p);
      const std::size_t gc = grid.index(gi, gj);
      if (goal_of[gc] >= 0 || body_free[ci] == 0) continue;
      if (!seesFrom(ci, false)) continue;
      goal_of[gc] = static_cast<std::int32_t>(goals.size());
      goals.push_back({cands[ci].p, cands[ci].theta});
    }
    std::vector<Narrow::Goal> wider_goals;
    std::vector<std::int8_t> wider_at(n, 0);
    for (std::size_t ci = 0; ci < cands.size() && wider_goals.size() < kMaxNarrowGoals; ++ci) {
      const auto [gi, gj] = grid.cellOf(cands[ci].p);
      const std::size_t gc = grid.index(gi, gj);
      if (wider_at[gc] || !viewFrom(ci, false)) continue;
      wider_at[gc] = 1;
      wider_goals.push_back({cands[ci].p, cands[ci].theta});
    }
    if (!goals.empty() || !wider_goals.empty()) {
      memo_->narrow = std::make_unique<Narrow>(model, *envelope_, memo_->envelope_free, s, grid,
                                               band, std::move(goal_of), std::move(goals),
                                               std::move(wider_goals), out);
      memo_->narrow_key = std::move(key);
      return resumeNarrow();
    }
  }
  if (!out.found && out.why.empty()) {
    if (reach) {
      out.why = !any_view ? "no place round the reach point where the hand reaches it"
                          : "no reach spot reachable";
    } else {
      out.why = cands.empty() ? "no candidate viewing spot within the task's viewing distance"
                              : "no viewing spot reachable";
    }
  }
  memo_->plans.push_back({std::move(key), out});
  if (memo_->plans.size() > kMemoPlans) memo_->plans.erase(memo_->plans.begin());
  return out;
}

NavigatorCore::Plan NavigatorCore::resumeNarrow() const {
  Narrow& search = *memo_->narrow;
  if (!search.run(kNarrowChecksPerCall, options_.max_expansions)) {
    Plan pending = search.plan();
    pending.pending = true;
    pending.why = "searching for a route through narrow places";
    return pending;
  }
  Plan out = search.plan();
  const bool reach = !memo_->narrow_reach_goals.empty();
  if (out.found && reach && !out.spot_heading) {  // the heading the reach spot was found at
    for (const Narrow::Goal& g : memo_->narrow_reach_goals) {
      if (g.spot == out.spot) {
        out.spot_heading = g.facing;
        break;
      }
    }
  }
  if (!out.found && out.why.empty())
    out.why = reach ? "no reach spot reachable" : "no viewing spot reachable";
  memo_->plans.push_back({std::move(memo_->narrow_key), out});
  if (memo_->plans.size() > kMemoPlans) memo_->plans.erase(memo_->plans.begin());
  memo_->narrow.reset();
  return out;
}

}  // namespace mkp::agents
