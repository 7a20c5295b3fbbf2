#include "navigator_core.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <queue>
#include <stdexcept>

#include "mkp/collision/collision_line.hpp"
#include "mkp/comfort/comfort.hpp"
#include "mkp/task/body_comfort.hpp"
#include "mkp/task/envelope.hpp"
#include "mkp/task/reach_spots.hpp"
#include "navigator_narrow.hpp"
#include "navigator_route.hpp"

namespace mkp::agents {

namespace {

using nav::envelopeFreeAt;
using nav::FloorGrid;
using nav::kHeuristicWeight;
using nav::kMaxNarrowGoals;
using nav::kNarrowChecksPerCall;
using nav::kTurnCheck;

constexpr double kNearRadius = 0.5;        // m, real-body checks round the start and the spot
constexpr double kProgress = 0.10;         // m, less than this over stall_ticks is no progress
constexpr double kTurnProgress = 0.2;      // rad, ... unless the trunk turned by more than this
constexpr double kHandProgress = 0.02;     // m, ... or the hand came this much nearer its point
constexpr double kHandAngleWeight = 0.25;  // m per rad of the hand's angle to the approach

/// Ticks without progress before a replan: `stall_ticks`, and at a reach spot at least the time
/// the arm needs to swing through half a turn at Δ_or (the arm's joints move at Δ_or a tick,
/// all together, while the trunk stands: 360 ticks at 0.5°).
std::uint64_t stallWindow(const bb::DynamicState& s, std::uint64_t stall_ticks) {
  if (!task::nearPostedSpot(s) || !(s.delta_or > 0)) return stall_ticks;
  return std::max<std::uint64_t>(stall_ticks,
                                 static_cast<std::uint64_t>(std::ceil(M_PI / s.delta_or)));
}
constexpr std::uint64_t kRepostTicks = 20;
// A stall is counted this many times later while someone else's spot replaces ours (a reach):
// the comfort agent gives its spot up after 300 ticks or more, and a paused one must not hold
// the navigator for ever.
constexpr std::uint64_t kForeignSpotStall = 4;
constexpr std::uint64_t kRetryTicks = 1000;  // after "no spot": try again this much later
constexpr std::size_t kMaxBanned = 5;
constexpr double kBanRadius = 0.3;  // m, candidates this close to a banned spot are skipped
constexpr std::size_t kMaxRouteSearches = 40;  // A* runs (and turn checks) per plan
constexpr std::size_t kMemoPlans = 4;
constexpr double kReachTurn = 25.0 * M_PI / 180.0;  // rad, reach spots turned from the point
constexpr std::size_t kPostureClasses = 4;          // stand, stoop, squat, kneel (manikin::Posture)
constexpr std::size_t kComfortChoices = 16;         // reach spots ranked by comfort together
constexpr double kMinFacingDistance = 0.10;  // m, as attraction: nearer, u's floor part is noise
/// What the navigator keeps between its ticks (agent::Memory, 256 bytes).
struct NavMemory {
  std::uint32_t started;  // 0 before the first tick
  std::uint32_t plans;
  std::uint64_t plan_tick, post_tick, anchor_tick;
  double origin[2];  // trunk position the current plan starts from
  double anchor[2];  // progress watchdog
  double target[3];
  double delta_pos, delta_or;
  double spot[2];
  std::uint8_t have_plan;     // 1: our route and spot are (meant to be) on the blackboard
  std::uint8_t seen;          // 1: our proposal showed on the blackboard
  std::uint8_t no_spot;       // 1: the last plan found no reachable viewing spot
  std::uint8_t planning;      // 1: a plan from `origin` is under way (Plan::pending); go on with it
  std::uint32_t route_count;  // intermediate targets we posted
  double route_last[2];       // the last of them (our signature on the list)
  std::uint32_t banned_count;
  double banned[kMaxBanned][2];
  float anchor_theta;       // heading at the anchor (turning in place is progress too)
  float anchor_hand;        // with a reach: the hand's distance to its point at the anchor (m)
  double origin_theta;      // heading the current plan started from (with `origin`: its memo key)
  std::uint32_t reach_key;  // reachKey of the task planned for (a new reach point: a new plan)
};
static_assert(sizeof(NavMemory) <= agent::Memory::kBytes);

double parseNumber(const std::string& flag, const std::string& v) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || !std::isfinite(x)) {
    throw std::invalid_argument("navigator: " + flag + " needs a number, got '" + v + "'");
  }
  return x;
}

NavigatorCore::Options parseOptions(const std::vector<std::string>& args) {
  NavigatorCore::Options o;
  for (std::size_t i = 0; i < args.size(); i += 2) {  // every option takes a value
    const std::string& a = args[i];
    if (i + 1 >= args.size()) throw std::invalid_argument("navigator: " + a + " needs a value");
    const double v = parseNumber(a, args[i + 1]);
    if (a == "--cell") {
      if (!(v >= 0.02 && v <= 1.0))
        throw std::invalid_argument("navigator: --cell must be in [0.02, 1] m, got " + args[i + 1]);
      o.cell = v;
    } else if (a == "--stall-ticks") {
      if (!(v >= 10 && v <= 1e7 && v == std::floor(v)))
        throw std::invalid_argument(
            "navigator: --stall-ticks must be an integer in [10, 1e7], got " + args[i + 1]);
      o.stall_ticks = static_cast<std::uint64_t>(v);
    } else if (a == "--off-route") {
      if (!(v >= 0.1 && v <= 100))
        throw std::invalid_argument("navigator: --off-route must be in [0.1, 100] m, got " +
                                    args[i + 1]);
      o.off_route = v;
    } else {
      throw std::invalid_argument("navigator: unknown option " + a +
                                  " (known: --cell M, --stall-ticks N, --off-route M)");
    }
  }
  return o;
}

/// A candidate viewing spot (mkp/task/viewing_spots.hpp: the why-not analysis takes the same).
using Cand = task::ViewingSpot;

/// The reach part of the task as one number (FNV-1a over its fields): a changed reach point,
/// hand, tolerance or approach is a new task to plan for.
std::uint32_t reachKey(const bb::DynamicState& s) {
  std::uint32_t h = 2166136261U;
  for (const double v : task::reachFields(s)) {
    const auto* b = reinterpret_cast<const unsigned char*>(&v);
    for (std::size_t i = 0; i < sizeof v; ++i) h = (h ^ b[i]) * 16777619U;
  }
  return h;
}

}  // namespace

struct NavigatorCore::Memo {
  double grid_z = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::int8_t> envelope_free;  // -1 unknown, 0 blocked, 1 free
  struct Entry {
    std::vector<double> key;
    Plan plan;
  };
  std::vector<Entry> plans;  // newest last
  // The solve predicate (apart from stillness) at viewing-spot candidates, per candidate point:
  // it depends on the point, the target and the trunk's z, not on where the manikin stands or
  // which spots are banned, so a replan (after a stall, or the operator's move) reuses it instead
  // of a cone and a body query per candidate. -1 unknown, 0 no, 1 yes.
  std::vector<double> seen_key;  // z, target, target radius, and the grid (origin, cell, size)
  struct Seen {
    std::int8_t wide = -1;    // gaze and cone free at the cone's widest
    std::int8_t narrow = -1;  // the same at its narrowest
    std::int8_t body = -1;    // the body collision-free there
  };
  std::vector<Seen> seen_at_cell;                           // candidates at grid cell centres
  std::map<std::pair<double, double>, Seen> seen_off_grid;  // the pitch-limit ring's points
  // With a reach: whether a reach pose of each posture class holds at a candidate (x, y, θ),
  // -1 unknown, 0 no, 1 yes, and its RULA grand and REBA scores (the same key: it adds the
  // reach's fields).
  struct ReachAt {
    std::int8_t holds = -1;
    std::int8_t rula = 0, reba = 0;
    std::int8_t narrow_view = 0;  // a view is asked and seen only through a cone below its widest
    std::int8_t way = -1;         // the arm has a direct way to the pose (task::directWay)
    std::optional<task::ReachPose> pose;  // the pose, until `way` is known
  };
  std::map<std::array<double, 3>, std::array<ReachAt, kPostureClasses>> reach_at;
  std::unique_ptr<Narrow> narrow;  // a narrow-place search under way, for the inputs below
  std::vector<Narrow::Goal> narrow_reach_goals;  // its goals when they are reach spots
  std::vector<double> narrow_key;
};

NavigatorCore::NavigatorCore(std::shared_ptr<const task::TaskModel> model, const Options& options)
    : model_(std::move(model)), options_(options), memo_(std::make_unique<Memo>()) {
  if (!model_) throw std::invalid_argument("NavigatorCore needs a task model");
  if (!(options_.cell > 0)) throw std::invalid_argument("navigator: the cell size must be > 0");
  const task::EnvelopeProfile profile = task::envelopeProfile(model_->manikin());
  envelope_mesh_ = task::envelopeMesh(profile, options_.cell * M_SQRT1_2, 0.0);
  envelope_ = std::make_unique<collision::PrismStack>(
      task::envelopePrisms(profile, options_.cell * M_SQRT1_2, 0.0));
}

NavigatorCore::~NavigatorCore() = default;

void NavigatorCore::checkOptions(const std::vector<std::string>& args) { (void)parseOptions(args); }

std::unique_ptr<const agent::Agent> NavigatorCore::make(const agent::Context& context) {
  const Options o = parseOptions(context.args);
  return std::make_unique<NavigatorCore>(
      std::make_shared<const task::TaskModel>(
          task::TaskModel::fromScene(context.scene, context.environment)),
      o);
}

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
    for (const task::ReachSpot& r :
         task::reachSpotCandidates(model, s, grid, start, banned, kBanRadius)) {
      Cand k;
      k.p = r.p;
      k.theta = r.theta;
      k.dist = r.dist;
      cands.push_back(k);
    }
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
  auto reachAt = [&](std::size_t ci, int cls) -> const Memo::ReachAt& {
    const Cand& k = cands[ci];
    Memo::ReachAt& known = memo_->reach_at.try_emplace({k.p.x(), k.p.y(), k.theta})
                               .first->second[static_cast<std::size_t>(cls)];
    if (known.holds < 0) {
      bb::DynamicState at = s;
      at.x = k.p.x();
      at.y = k.p.y();
      at.theta = k.theta;
      const auto pose = task::reachPoseAt(model, at, static_cast<manikin::Posture>(cls));
      known.holds = pose ? 1 : 0;
      known.pose = pose;
      if (pose) {
        const task::BodyComfort comfort = task::bodyComfortOf(model.manikin(), pose->state);
        known.rula = static_cast<std::int8_t>(comfort.rula.grand);
        known.reba = static_cast<std::int8_t>(comfort.reba.final_score);
        known.narrow_view =
            !s.reach_only && !model.coneFree(pose->state, p.cone_max) ? std::int8_t{1} : 0;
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
    Memo::ReachAt& known = memo_->reach_at.try_emplace({k.p.x(), k.p.y(), k.theta})
                               .first->second[static_cast<std::size_t>(cls)];
    if (known.way < 0 && known.pose) {
      known.way = task::directWay(model, *known.pose) ? 1 : 0;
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
        if (const auto [ti, tj] = grid.cellOf(k.p); nearExplored(ti, tj))
          found_corners = searchTo(k.p);
        // A reach spot in a slot (between a rail and a machine, say) that no route enters facing
        // along it: a straight step out of it at the spot's heading, sideways or back, to where
        // the body can turn round, and a route to there.
        if (!found_corners && reach) {
          for (const Eigen::Vector2d& mouth : slotMouths(k.p, k.theta)) {
            if (searches >= kMaxRouteSearches) break;
            if (const auto [mi, mj] = grid.cellOf(mouth); !nearExplored(mi, mj)) continue;
            found_corners = searchTo(mouth);
            if (found_corners && found_corners->size() < bb::kMaxWaypoints) {
              via = mouth;
              break;
            }
            found_corners.reset();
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
    for (const task::ReachSpot& r : task::reachSpotCandidates(
             model, s, grid, start, banned, kBanRadius, {-kReachTurn, kReachTurn})) {
      Cand k;
      k.p = r.p;
      k.theta = r.theta;
      k.dist = r.dist;
      cands.push_back(k);
    }
    wide_ok.resize(cands.size(), 0);
    body_free.resize(cands.size(), -1);
    routeToCandidates();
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

namespace {

double distanceToSegment(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

}  // namespace

namespace {
/// The navigator walks the manikin along its own route: a step toward the current intermediate
/// target, or toward its standing spot once they are passed (raw; the master scales it to Δ_pos),
/// and the trunk's turn, with attraction's rule (toward the intermediate target, then facing the
/// target: the floor projection of the eye-target line; or the heading given on the blackboard),
/// both at half attraction's gain. The route
/// was checked with the body's envelope, and the turn at the spot with the real body, so the walk
/// needs no care of its own; near the spot, repulsion still answers for the contacts.
void walkAlong(const bb::DynamicState& s, const NavMemory& m, bool ours,
               const manikin::Manikin& manikin, bb::Contribution& c) {
  if (!m.have_plan || !m.seen || !ours) return;
  Eigen::Vector2d goal;
  // Given with the point: turn to it first (bb::kAlignedTurn); else along the way, or facing the
  // target at the spot.
  const std::optional<double> given = task::givenHeading(s);
  std::optional<double> heading = given;
  if (s.waypoint_active < s.waypoint_count && s.waypoint_active < bb::kMaxWaypoints) {
    goal = {s.waypoints[s.waypoint_active][0], s.waypoints[s.waypoint_active][1]};
  } else if (s.spot_set &&
             ((s.spot[0] == m.spot[0] && s.spot[1] == m.spot[1]) || s.reach_only != 0)) {
    // Someone else's spot too (the comfort agent's) with a reach alone: attraction walks
    // nowhere then (the reach agent walks the trunk in).
    goal = {s.spot[0], s.spot[1]};
    if (!given) heading = task::eyeFacingHeading(manikin, s, kMinFacingDistance);
  } else {
    return;  // someone else (the comfort agent) moved the spot: attraction walks there
  }
  // Half the remaining step and heading error: attraction posts the whole of them on its ticks,
  // and the two together must not overshoot the spot (an error e becomes -e/2 on attraction's
  // ticks and e/2 on the others: it settles). Along the route both are far beyond Δ anyway.
  const Eigen::Vector2d way = goal - Eigen::Vector2d(s.x, s.y);
  if (!heading && way.norm() > 1e-9) heading = task::headingToward(way.x(), way.y());
  const double turn = heading ? std::remainder(*heading - s.theta, 2 * M_PI) : 0.0;
  c.v[bb::kTheta] = 0.5 * turn;
  if (given && std::abs(turn) > bb::kAlignedTurn) return;  // as attraction: turn, then walk
  c.v[bb::kX] = 0.5 * way.x();
  c.v[bb::kY] = 0.5 * way.y();
}
}  // namespace

agent::Output NavigatorCore::compute(const bb::DynamicState& s, const agent::Memory& memory) const {
  agent::Output out;
  NavMemory m = memory.as<NavMemory>();
  const Eigen::Vector2d pos(s.x, s.y);
  auto finish = [&]() {
    out.memory = agent::Memory::of(m);
    return out;
  };
  // With a reach, the hand's distance to its point: at the spot the arm works while the trunk
  // stands, and a hand coming nearer is progress.
  // Its error counts the hand's misalignment with an asked approach too (kHandAngleWeight m per
  // rad): lining the forearm up with a hole is progress, while the hand backs off to do it.
  double hand = 0.0;
  if (s.reach_set) {
    const task::HandReach r = task::handReach(model_->manikin(), s);
    hand = r.distance + kHandAngleWeight * r.angle;
  }
  auto anchorHere = [&]() {
    m.anchor[0] = s.x;
    m.anchor[1] = s.y;
    m.anchor_theta = static_cast<float>(s.theta);
    m.anchor_hand = static_cast<float>(hand);
    m.anchor_tick = s.tick;
  };

  bool replan = false;
  const bool target_changed =
      m.started && (m.target[0] != s.target[0] || m.target[1] != s.target[1] ||
                    m.target[2] != s.target[2] || m.reach_key != reachKey(s));
  if (!m.started || target_changed || m.delta_pos != s.delta_pos || m.delta_or != s.delta_or) {
    replan = true;
    m.planning = 0;  // from here, not from where a search under way began
    if (target_changed) m.banned_count = 0;
  }
  m.started = 1;
  std::memcpy(m.target, s.target, sizeof m.target);
  m.reach_key = reachKey(s);
  m.delta_pos = s.delta_pos;
  m.delta_or = s.delta_or;

  // Whose intermediate targets are on the blackboard?
  const std::uint32_t count = std::min<std::uint32_t>(s.waypoint_count, bb::kMaxWaypoints);
  const bool ours = m.have_plan && count == m.route_count &&
                    (count == 0 || (s.waypoints[count - 1][0] == m.route_last[0] &&
                                    s.waypoints[count - 1][1] == m.route_last[1]));
  if (m.have_plan && !m.seen) {
    if (ours && s.spot_set && s.spot[0] == m.spot[0] && s.spot[1] == m.spot[1]) {
      m.seen = 1;
    } else if (s.tick >= m.post_tick + kRepostTicks) {
      replan = true;  // refused or late: post again (memoised: same plan from the same origin)
    }
  }
  // Someone else's (the operator's, the scene's) intermediate targets: follow them; plan again
  // once they are all passed.
  const bool pending = m.have_plan && !m.seen;
  const bool foreign = count > 0 && !ours && !pending;
  if (foreign) {
    if (s.waypoint_active < count) {
      anchorHere();
      return finish();
    }
    if (m.have_plan || !m.no_spot || s.tick >= m.plan_tick + kRetryTicks) replan = true;
    m.have_plan = 0;
  }

  if (m.planning) replan = true;  // go on with the search under way
  // With a reach, a spot someone else (the comfort agent) moved ours to is theirs to give up
  // first (they go back to ours, kForeignSpotStall): meanwhile a stall takes that much longer,
  // and it would ban ours, which held.
  const bool foreign_spot = s.reach_set && m.have_plan && m.seen && s.spot_set &&
                            (s.spot[0] != m.spot[0] || s.spot[1] != m.spot[1]);
  const std::uint64_t stall_window =
      stallWindow(s, options_.stall_ticks) * (foreign_spot ? kForeignSpotStall : 1);
  // Progress watchdog.
  if (!replan) {
    if ((pos - Eigen::Vector2d(m.anchor[0], m.anchor[1])).norm() > kProgress ||
        std::abs(std::remainder(s.theta - m.anchor_theta, 2 * M_PI)) > kTurnProgress ||
        hand < m.anchor_hand - kHandProgress) {
      anchorHere();
    } else if (s.tick >= m.anchor_tick + stall_window) {
      m.anchor_tick = s.tick;
      if (!task::evaluate(*model_, s, 0, true).solved) {
        replan = true;
        const Eigen::Vector2d spot(m.spot[0], m.spot[1]);
        if (m.have_plan) {  // that spot did not work, wherever the manikin got stuck
          if (m.banned_count == kMaxBanned) {
            std::memmove(m.banned[0], m.banned[1], sizeof(m.banned[0]) * (kMaxBanned - 1));
            m.banned_count -= 1;
          }
          m.banned[m.banned_count][0] = spot.x();
          m.banned[m.banned_count][1] = spot.y();
          m.banned_count += 1;
        }
      }
    }
  }
  // Off the route (the operator moved the manikin, or it was pushed away).
  if (!replan && m.have_plan && m.seen && ours) {
    Eigen::Vector2d a = s.waypoint_active > 0 && s.waypoint_active <= count
                            ? Eigen::Vector2d(s.waypoints[s.waypoint_active - 1][0],
                                              s.waypoints[s.waypoint_active - 1][1])
                            : Eigen::Vector2d(m.origin[0], m.origin[1]);
    double d = std::numeric_limits<double>::infinity();
    for (std::uint32_t i = s.waypoint_active; i < count; ++i) {
      const Eigen::Vector2d b(s.waypoints[i][0], s.waypoints[i][1]);
      d = std::min(d, distanceToSegment(pos, a, b));
      a = b;
    }
    d = std::min(d, distanceToSegment(pos, a, Eigen::Vector2d(m.spot[0], m.spot[1])));
    if (d > options_.off_route) replan = true;
  }
  if (m.no_spot && !replan && s.tick >= m.plan_tick + kRetryTicks) replan = true;
  if (!replan) {
    walkAlong(s, m, ours, model_->manikin(), out.delta);
    return finish();
  }

  // Plan: from the pose of the last post when re-posting a lost proposal (memo hit), else from
  // here.
  bb::DynamicState from = s;
  if (pending || m.planning) {
    from.x = m.origin[0];
    from.y = m.origin[1];
    from.theta = m.origin_theta;
  }
  std::vector<Eigen::Vector2d> banned;
  for (std::uint32_t i = 0; i < m.banned_count; ++i)
    banned.emplace_back(m.banned[i][0], m.banned[i][1]);
  const Plan p = plan(from, banned);
  if (!m.planning) m.plans += 1;  // a search in parts is one plan
  anchorHere();
  // Withdraw what we had posted (the route led nowhere, or a search replaces it): the local
  // agents act meanwhile.
  auto withdraw = [&]() {
    if (m.have_plan) {
      if (ours) out.clearWaypoints();
      out.clearSpot();
    }
    m.have_plan = 0;
  };
  if (p.pending) {  // nothing to post yet; the watchdogs wait for the result
    m.planning = 1;
    m.origin[0] = from.x;
    m.origin[1] = from.y;
    m.origin_theta = from.theta;
    withdraw();
    return finish();
  }
  m.planning = 0;
  m.plan_tick = s.tick;
  m.post_tick = s.tick;
  if (p.found) {
    std::vector<std::pair<double, double>> route;
    for (const auto& w : p.route) route.emplace_back(w.x(), w.y());
    out.replaceWaypoints(route);
    for (std::size_t i = 0; i < p.route_headings.size() && i < route.size(); ++i)
      out.setWaypointHeading(i, p.route_headings[i]);
    out.setSpot(p.spot.x(), p.spot.y());
    if (p.spot_heading) out.setSpotHeading(*p.spot_heading);
    m.have_plan = 1;
    m.seen = 0;
    m.no_spot = 0;
    m.origin[0] = from.x;
    m.origin[1] = from.y;
    m.origin_theta = from.theta;
    m.spot[0] = p.spot.x();
    m.spot[1] = p.spot.y();
    m.route_count = static_cast<std::uint32_t>(route.size());
    m.route_last[0] = route.empty() ? 0.0 : route.back().first;
    m.route_last[1] = route.empty() ? 0.0 : route.back().second;
  } else {
    withdraw();
    m.no_spot = 1;
  }
  return finish();
}

}  // namespace mkp::agents
