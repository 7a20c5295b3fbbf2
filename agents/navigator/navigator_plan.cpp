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
constexpr int kClasses = static_cast<int>(kPostureClasses);

/// A candidate viewing spot (mkp/task/viewing_spots.hpp: the why-not analysis takes the same).
using Cand = task::ViewingSpot;
using Corners = std::vector<Eigen::Vector2d>;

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

/// One call of NavigatorCore::plan, memo_mutex_ held: the snapshot, the grid, the candidates and
/// what the stages learn of them. plan() runs the stages in the order of the header's steps:
/// the candidates (constructor), the routes to them (routeToCandidates, then the last resorts
/// 2b-2d), the narrow-place search (startNarrow) and the verdict (finish).
struct NavigatorCore::PlanRun {
  PlanRun(const NavigatorCore& core, const bb::DynamicState& snapshot,
          const std::vector<Eigen::Vector2d>& banned_spots, std::vector<double> reach_fields);

  /// Step 2: a route to the first candidate that holds, pass after pass; fills `out`.
  void routeToCandidates();
  /// 2b. The last resort where no candidate sees the target: the view may exist only past a head
  /// limit by less than the cone (a target high above an overhead opening, visible only from
  /// nearer than the pitch limit allows: the head held at its limit, the gaze a fraction of a
  /// degree off the target, which the solve predicate accepts within ε). Only then, so that every
  /// room a candidate aimed within the limits solves is planned as before.
  void viewsHeldAtLimits();
  /// 2c. With a reach and no spot facing the point: the same places turned from it both ways too
  /// (the shoulder, not the trunk's axis, must face a point beside a post or over a rail's end).
  /// The searches that failed have explored the start's component: only candidates next to it
  /// are searched again.
  void turnedReachSpots();
  /// 2d. With a reach through an opening and still no spot: the places that put the forearm
  /// along the approach line, an arm whose solve meets the edge of a tight hole slid clear of it
  /// (the arm beside it passes), as the other agents take the pose at a posted spot. Those places
  /// only: the slide costs a few arm-contact gradients at each failed setting, and the grid's
  /// places stand off the line. The searches that failed have explored the start's component.
  /// Without a spot there, the narrow-place search (3.) goes on as before, over the places and
  /// verdicts of the passes above.
  void approachLineSpots();
  /// 3. Where no route exists for the rotation envelope: the narrow-place search, toward every
  /// seeing spot at once (the nearest by the walk is taken), resumed call after call. Its second
  /// round's spots are those whose view is free facing the target, whatever the body meets there
  /// so (it may stand turned). With a reach: toward the reach spots that hold, in the order the
  /// passes take them, the first round only (a reach spot keeps the heading it was found at).
  /// Whether a search was started (into the memo; NavigatorCore::resumeNarrow runs it).
  bool startNarrow();
  /// The plan when no narrow-place search was started, its `why` given when nothing was found.
  Plan finish();

 private:
  class PassOrder;

  bool stopped() const { return !out.why.empty(); }  // a route search's budget ran out

  bool envelopeFree(int i, int j);
  bool realFree(const Eigen::Vector2d& q, double theta);
  Memo::Seen& seenAt(std::size_t ci);
  bool viewFrom(std::size_t ci, bool widest);  // gaze and cone, facing the target
  bool seesFrom(std::size_t ci, bool widest);  // and the body free there
  const Memo::ReachAt& reachAt(std::size_t ci, int cls);
  void wayAt(std::size_t ci, int cls);
  bool inPass(std::size_t ci, int pass);
  bool nearExplored(int ti, int tj) const;
  std::optional<Corners> searchTo(const Eigen::Vector2d& goal_p);
  bool tryRoute(std::size_t ci, int pass);
  bool turnFree(const Eigen::Vector2d& turn_at, const Corners& corners, double heading);

  const NavigatorCore& core_;
  Memo& memo_;
  const task::TaskModel& model_;
  const task::TaskParams& p_;
  const bb::DynamicState& s_;
  const std::vector<Eigen::Vector2d>& banned_;
  const bool reach_;
  const std::vector<double> reach_fields_;
  const Eigen::Vector2d start_;
  // The point the spots face: the target, or with a reach the reach point (the view, when also
  // asked, is part of a reach spot's test).
  const Eigen::Vector2d g_;
  // The grid: the environment's floor box with the start and the target, plus a margin.
  const task::FloorGrid grid_;
  const std::size_t n_;
  const int si_, sj_;  // the start's cell
  const int passes_;
  // With a reach, every pass's spots whose arm has a way to the pose before any without one: a
  // pose the arm has no checked way to is often never taken (the arm ends against the edge of
  // the hole or the rail it must pass), so a lower class with a way comes first.
  const int rounds_;

  Plan out;
  bb::DynamicState probe_;  // realFree's pose
  task::ViewingSpotQuery query_;
  nav::ViewingBand band_;
  std::vector<Cand> cands_;
  std::vector<std::int8_t> closed_any_;  // cells reached by some failed search
  // The real body near the start (at the start's heading) and near a spot (facing the target),
  // per cell: the same for every search, so evaluated once per plan.
  std::vector<std::int8_t> real_free_as_start_, real_free_facing_;
  bool any_failed_ = false;
  std::size_t searches_ = 0;
  // Two passes: first the spots seen through the widest cone (cone_max), where the visibility
  // agent, which widens ε wherever the cone is free, has nothing to push against; then those seen
  // only through a narrower one.
  std::vector<std::int8_t> wide_ok_;
  // The solve predicate apart from stillness at a candidate, for cone half-angle `eps`: the
  // conditions of task::evaluate (the head limits held when the candidate was made), cheapest
  // and most often failing first (the cone, one query, before the body, sixteen), and the body's
  // verdict kept for the second pass (it does not depend on the cone).
  std::vector<std::int8_t> body_free_;
  bool any_view_ = false;  // some candidate's gaze and cone are free (one cone or the other)
  // The navigator screens its candidates without the arm's slide (task::ArmSlide), which costs
  // a few arm-contact gradients at every place whose solved arm meets something; only the last
  // resort (2d) asks with it.
  task::ArmSlide slide_ = task::ArmSlide::kNo;
};

/// The order a pass tries the candidates in, one at a time (next(ci) false at the end): as
/// sorted; with a reach, those whose pose holds in the pass's class and whose arm has a way to
/// it (`with_way`) or has none, nearest the manikin first, by groups of kComfortChoices; with a
/// way, the most comfortable of a group first (RULA grand score, then REBA: the nearest place is
/// often the one at arm's length); without, nearest first (without a checked way, comfort would
/// pick the place tightest against what the arm must pass). A group bounds the poses solved
/// before the first route is tried.
class NavigatorCore::PlanRun::PassOrder {
 public:
  PassOrder(PlanRun& run, int pass, bool with_way) : run_(run), pass_(pass), with_way_(with_way) {}
  bool next(std::size_t& ci) {
    if (at_ == group_.size()) {
      group_.clear();
      at_ = 0;
      const int cls = pass_ % kClasses;
      while (scan_ < run_.cands_.size() && group_.size() < (run_.reach_ ? kComfortChoices : 1)) {
        const std::size_t c = scan_++;
        if (!run_.reach_) {
          group_.push_back(c);
        } else if (run_.inPass(c, pass_)) {
          run_.wayAt(c, cls);
          if ((run_.reachAt(c, cls).way == 1) == with_way_) group_.push_back(c);
        }
      }
      if (run_.reach_ && with_way_) {
        std::stable_sort(group_.begin(), group_.end(), [&](std::size_t x, std::size_t y) {
          const Memo::ReachAt &rx = run_.reachAt(x, cls), &ry = run_.reachAt(y, cls);
          return rx.rula != ry.rula ? rx.rula < ry.rula : rx.reba < ry.reba;
        });
      }
      if (group_.empty()) return false;
    }
    ci = group_[at_++];
    return true;
  }

 private:
  PlanRun& run_;
  const int pass_;
  const bool with_way_;
  std::size_t scan_ = 0;
  std::vector<std::size_t> group_;
  std::size_t at_ = 0;
};

NavigatorCore::PlanRun::PlanRun(const NavigatorCore& core, const bb::DynamicState& snapshot,
                                const std::vector<Eigen::Vector2d>& banned_spots,
                                std::vector<double> reach_fields)
    : core_(core),
      memo_(*core.memo_),
      model_(*core.model_),
      p_(model_.params()),
      s_(snapshot),
      banned_(banned_spots),
      reach_(snapshot.reach_set != 0),
      reach_fields_(std::move(reach_fields)),
      start_(snapshot.x, snapshot.y),
      g_(reach_ ? Eigen::Vector2d(snapshot.reach[0], snapshot.reach[1])
                : task::targetOf(snapshot).head<2>()),
      grid_(task::floorGridFor(model_, start_, g_, core.options_.cell)),
      n_(grid_.size()),
      si_(grid_.cellOf(start_).first),
      sj_(grid_.cellOf(start_).second),
      passes_(reach_ ? (snapshot.reach_only ? kClasses : 2 * kClasses) : 2),
      rounds_(reach_ ? 2 : 1),
      probe_(snapshot),
      closed_any_(n_, 0),
      real_free_as_start_(n_, -1),
      real_free_facing_(n_, -1) {
  if (memo_.grid_z != s_.z || memo_.envelope_free.size() != n_) {
    memo_.grid_z = s_.z;
    memo_.envelope_free.assign(n_, -1);
  }
  // 1. Viewing spots (mkp/task/viewing_spots.hpp): grid cells within reach of the viewing
  // distance and the spots just past the head's pitch limit, best ISO class first, then nearest
  // to the manikin. The neck's pitch limit can keep every aim farther than the task's viewing
  // distance (a target high above the eyes): then the band is moved out to begin there, its
  // width kept, rather than no spot at all: the comfort agent ranks a smaller excess first too,
  // and the run report says that the distance was not met.
  query_.start = start_;
  query_.banned = banned_;
  query_.ban_radius = kBanRadius;
  if (reach_) {
    // Reach spots (mkp/task/reach_spots.hpp): trunk places round the reach point, nearest first;
    // which of them hold is asked class by class below.
    appendReachSpots(cands_,
                     task::reachSpotCandidates(model_, s_, grid_, start_, banned_, kBanRadius));
  } else {
    cands_ =
        task::viewingSpotsForTask(model_, s_, grid_, query_, &band_, &out.beyond_viewing_distance);
  }
  wide_ok_.assign(cands_.size(), 0);
  body_free_.assign(cands_.size(), -1);
  if (std::vector<double> seen_key = {s_.z, s_.target[0], s_.target[1], s_.target[2],
                                      s_.target_radius, grid_.lo.x(), grid_.lo.y(), grid_.c,
                                      static_cast<double>(grid_.nx), static_cast<double>(grid_.ny)};
      seen_key.insert(seen_key.end(), reach_fields_.begin(), reach_fields_.end()),
      memo_.seen_key != seen_key) {
    memo_.seen_key = seen_key;
    memo_.seen_at_cell.assign(n_, {});
    memo_.seen_off_grid.clear();
    memo_.reach_at.clear();
    memo_.agents_class.clear();
  }
}

bool NavigatorCore::PlanRun::envelopeFree(int i, int j) {
  return envelopeFreeAt(grid_, model_.environment(), *core_.envelope_, s_.z, memo_.envelope_free, i,
                        j, out.cells_checked);
}

bool NavigatorCore::PlanRun::realFree(const Eigen::Vector2d& q, double theta) {
  probe_.x = q.x();
  probe_.y = q.y();
  probe_.theta = theta;
  probe_.alpha = probe_.beta = probe_.theta_b = 0;
  return model_.collisionFree(probe_);
}

NavigatorCore::Memo::Seen& NavigatorCore::PlanRun::seenAt(std::size_t ci) {
  const Cand& k = cands_[ci];
  return k.cell >= 0 ? memo_.seen_at_cell[static_cast<std::size_t>(k.cell)]
                     : memo_.seen_off_grid[{k.p.x(), k.p.y()}];
}

bool NavigatorCore::PlanRun::viewFrom(std::size_t ci, bool widest) {
  std::int8_t& view = widest ? seenAt(ci).wide : seenAt(ci).narrow;
  if (view < 0) {
    const double eps = widest ? p_.cone_max : p_.cone_min;
    const bb::DynamicState at = cands_[ci].aimed(s_, eps);
    const double tested = std::max(eps, p_.cone_min);
    view = nav::viewFree(model_, at, tested) ? 1 : 0;
    out.views_queried += 1;
  }
  any_view_ = any_view_ || view == 1;
  return view == 1;
}

bool NavigatorCore::PlanRun::seesFrom(std::size_t ci, bool widest) {
  if (!viewFrom(ci, widest)) return false;
  Memo::Seen& known = seenAt(ci);
  if (known.body < 0) {
    const bb::DynamicState at = cands_[ci].aimed(s_, widest ? p_.cone_max : p_.cone_min);
    known.body = model_.collisionFree(at) ? 1 : 0;
    out.views_queried += 1;
  }
  body_free_[ci] = known.body;
  return body_free_[ci] == 1;
}

// With a reach, a pass per posture class, the most comfortable first: a spot holds in a pass
// when a reach pose of that class does there (task::reachPoseAt, memoised per candidate).
// With a view asked too, twice over: first the spots seen through the widest cone (as for the
// viewing spots: there the visibility agent, which widens the cone wherever it is free, has
// nothing to push the trunk against), then those seen only through a narrower one.
const NavigatorCore::Memo::ReachAt& NavigatorCore::PlanRun::reachAt(std::size_t ci, int cls) {
  const Cand& k = cands_[ci];
  Memo::ReachAt& known =
      memo_.reach_at.try_emplace({k.p.x(), k.p.y(), k.theta, static_cast<double>(slide_)})
          .first->second[static_cast<std::size_t>(cls)];
  if (known.holds < 0) {
    bb::DynamicState at = s_;
    at.x = k.p.x();
    at.y = k.p.y();
    at.theta = k.theta;
    auto pose = task::reachPoseAt(model_, at, static_cast<manikin::Posture>(cls), slide_);
    // With the slide, a class's slid pose comes before a higher class's solved one here, but
    // not for the posture agent, which asks every class without the slide first: the place
    // holds in this class only if the class it takes there is this one.
    if (pose && slide_ == task::ArmSlide::kWhenNoneHolds) {
      const auto [first, unknown] =
          memo_.agents_class.try_emplace({k.p.x(), k.p.y(), k.theta}, std::int8_t{-1});
      if (unknown) {
        if (const auto taken = task::reachPoseAt(model_, at, std::nullopt, slide_))
          first->second = static_cast<std::int8_t>(taken->posture());
      }
      if (first->second != static_cast<std::int8_t>(pose->posture())) pose.reset();
    }
    known.holds = pose ? 1 : 0;
    if (pose) {
      const task::BodyComfort comfort = task::bodyComfortOf(model_.manikin(), pose->state);
      known.rula = static_cast<std::int8_t>(comfort.rula.grand);
      known.reba = static_cast<std::int8_t>(comfort.reba.final_score);
      known.narrow_view =
          !s_.reach_only && !model_.coneFree(pose->state, p_.cone_max) ? std::int8_t{1} : 0;
      known.pose = std::make_unique<const task::ReachPose>(std::move(*pose));
    }
    out.views_queried += 1;
  }
  any_view_ = any_view_ || known.holds == 1;
  return known;
}

// Whether the arm has a direct way to the reach pose of class `cls` at candidate ci
// (task::directWay: straight from rest, or raised first), memoised: the agents' arm follows it
// clear; without one it goes straight and may end against a rail or an edge. From the pose
// reachAt solved (kept only until this asks).
void NavigatorCore::PlanRun::wayAt(std::size_t ci, int cls) {
  const Cand& k = cands_[ci];
  Memo::ReachAt& known =
      memo_.reach_at.try_emplace({k.p.x(), k.p.y(), k.theta, static_cast<double>(slide_)})
          .first->second[static_cast<std::size_t>(cls)];
  if (known.way < 0 && known.pose) {
    const std::optional<double> way = task::directWay(model_, *known.pose);
    known.way = way ? 1 : 0;
    known.walk_in = way.value_or(0.0);
    known.pose.reset();
  }
}

// Whether candidate ci is one of reach pass `pass`'s.
bool NavigatorCore::PlanRun::inPass(std::size_t ci, int pass) {
  const Memo::ReachAt& r = reachAt(ci, pass % kClasses);
  return r.holds == 1 && (r.narrow_view == 1) == (pass >= kClasses);
}

// Whether a failed search has explored round cell (ti, tj): it has explored the whole start
// component, so a goal away from it is not searched again.
bool NavigatorCore::PlanRun::nearExplored(int ti, int tj) const {
  if (!any_failed_) return true;
  const int r = static_cast<int>(std::ceil(kNearRadius / grid_.c));
  for (int dj = -r; dj <= r; ++dj)
    for (int di = -r; di <= r; ++di) {
      const int i = ti + di, j = tj + dj;
      if (i >= 0 && j >= 0 && i < grid_.nx && j < grid_.ny && closed_any_[grid_.index(i, j)])
        return true;
    }
  return false;
}

// The route's corners from the start to goal_p (the goal's cell left out), by A* over the
// envelope's grid and the real body's cells near the start and the goal; none when no path is
// found.
std::optional<Corners> NavigatorCore::PlanRun::searchTo(const Eigen::Vector2d& goal_p) {
  const auto [ti, tj] = grid_.cellOf(goal_p);
  searches_ += 1;
  // A* with lazily evaluated cells.
  auto traversable = [&, ti = ti, tj = tj](int i, int j) {
    if ((i == si_ && j == sj_) || (i == ti && j == tj)) return true;
    if (envelopeFree(i, j)) return true;
    const Eigen::Vector2d q = grid_.centre(i, j);
    const bool by_start = (q - start_).norm() <= kNearRadius;
    const bool by_spot = (q - goal_p).norm() <= kNearRadius;
    if (!by_start && !by_spot) return false;
    const Eigen::Vector2d to = g_ - q;
    const bool facing = by_spot && to.norm() > 1e-9;
    auto& f = (facing ? real_free_facing_ : real_free_as_start_)[grid_.index(i, j)];
    if (f < 0) {
      f = realFree(q, facing ? task::headingToward(to.x(), to.y()) : s_.theta) ? 1 : 0;
      out.cells_checked += 1;
    }
    return f == 1;
  };
  auto corners = nav::routeCorners(grid_, start_, goal_p, traversable,
                                   core_.options_.max_expansions, closed_any_);
  if (!corners) any_failed_ = true;
  return corners;
}

// The manikin arrives heading along the last leg and must then turn to `heading`: the real body
// must be free all along that turn (else repulsion undoes the turn in contact, every tick, and
// the posture is never reached).
bool NavigatorCore::PlanRun::turnFree(const Eigen::Vector2d& turn_at, const Corners& corners,
                                      double heading) {
  const Eigen::Vector2d last = corners.empty() ? start_ : corners.back();
  const Eigen::Vector2d leg = turn_at - last;
  const double arrive = leg.norm() > 1e-6 ? task::headingToward(leg.x(), leg.y()) : s_.theta;
  const double turn = std::remainder(heading - arrive, 2 * M_PI);
  const int steps = 1 + static_cast<int>(std::abs(turn) / kTurnCheck);
  for (int q = 0; q < steps; ++q) {
    out.cells_checked += 1;
    if (!realFree(turn_at, arrive + turn * q / steps)) return false;
  }
  return true;
}

// A route to candidate ci of pass `pass` into `out`; whether one was found.
bool NavigatorCore::PlanRun::tryRoute(std::size_t ci, int pass) {
  const Cand& k = cands_[ci];
  std::optional<Corners> found_corners;
  std::optional<Eigen::Vector2d> via;  // a slot's mouth, walked to before the side step
  // A route to `point` that leaves a waypoint for it (the walk's start, a slot's mouth): taken as
  // the route's last leg, `via`.
  auto routeVia = [&](const Eigen::Vector2d& point) {
    found_corners = searchTo(point);
    if (found_corners && found_corners->size() < bb::kMaxWaypoints) {
      via = point;
      return true;
    }
    found_corners.reset();
    return false;
  };
  // A reach spot whose arm's way walks the trunk in: the route goes to the walk's start, the
  // trunk turns there, and the walk on (checked by task::directWay) is straight.
  double walk_in = 0.0;
  if (reach_) {
    wayAt(ci, pass % kClasses);
    walk_in = reachAt(ci, pass % kClasses).walk_in;
  }
  if (walk_in > 0) {
    bb::DynamicState at = s_;
    at.x = k.p.x();
    at.y = k.p.y();
    const Eigen::Vector2d walk_start = task::walkInStart(at, walk_in);
    if (const auto [ti, tj] = grid_.cellOf(walk_start); nearExplored(ti, tj)) routeVia(walk_start);
  } else if (const auto [ti, tj] = grid_.cellOf(k.p); nearExplored(ti, tj)) {
    found_corners = searchTo(k.p);
  }
  // A reach spot in a slot (between a rail and a machine, say) that no route enters facing along
  // it: a straight step out of it at the spot's heading, sideways or back, to where the body can
  // turn round, and a route to there.
  if (!found_corners && reach_ && walk_in == 0) {
    const auto mouths = nav::slotMouths(
        grid_, k.p, k.theta,
        [this](const Eigen::Vector2d& q, double theta) { return realFree(q, theta); },
        [this](int i, int j) { return envelopeFree(i, j); }, out.cells_checked);
    for (const Eigen::Vector2d& mouth : mouths) {
      if (searches_ >= kMaxRouteSearches) break;
      if (const auto [mi, mj] = grid_.cellOf(mouth); !nearExplored(mi, mj)) continue;
      if (routeVia(mouth)) break;
    }
  }
  if (!found_corners) return false;
  Corners corners = std::move(*found_corners);
  // The turn to face the target at the spot; into a slot, the turn is at its mouth, and the side
  // step from there keeps the spot's heading (checked by slotMouths).
  if (!turnFree(via ? *via : k.p, corners, k.theta)) return false;
  if (via) corners.push_back(*via);
  out.found = true;
  out.spot = k.p;
  out.route = std::move(corners);
  if (reach_) out.spot_heading = k.theta;  // the heading the reach pose was found at
  out.walk_in = walk_in;
  out.why.clear();
  return true;
}

void NavigatorCore::PlanRun::routeToCandidates() {
  for (int turn = 0; turn < rounds_ * passes_ && !out.found; ++turn) {
    const int round = turn / passes_, pass = turn % passes_;
    searches_ = 0;
    PassOrder order(*this, pass, !reach_ || round == 0);
    for (std::size_t ci = 0; order.next(ci);) {
      if (searches_ >= kMaxRouteSearches) {
        out.why = reach_ ? "no route to the first reach spots found"
                         : "no route to the first viewing spots found";
        break;
      }
      if (!reach_ && pass == 1 && (wide_ok_[ci] || body_free_[ci] == 0)) continue;  // tried already
      out.spots_tested += 1;
      if (!reach_ && !seesFrom(ci, pass == 0)) continue;
      if (pass == 0) wide_ok_[ci] = 1;
      if (tryRoute(ci, pass)) break;
    }
  }
}

void NavigatorCore::PlanRun::viewsHeldAtLimits() {
  if (reach_ || out.found || any_view_ || stopped()) return;
  query_.aim = task::HeadAim::kHeldAtLimits;
  cands_ = task::viewingSpots(model_, s_, grid_, band_, query_);
  wide_ok_.assign(cands_.size(), 0);
  body_free_.assign(cands_.size(), -1);
  any_failed_ = false;
  std::fill(closed_any_.begin(), closed_any_.end(), std::int8_t{0});
  out.at_limit = !cands_.empty();
  routeToCandidates();
}

void NavigatorCore::PlanRun::turnedReachSpots() {
  if (!reach_ || out.found || stopped()) return;
  appendReachSpots(cands_, task::reachSpotCandidates(model_, s_, grid_, start_, banned_, kBanRadius,
                                                     {-kReachTurn, kReachTurn}));
  wide_ok_.resize(cands_.size(), 0);
  body_free_.resize(cands_.size(), -1);
  routeToCandidates();
}

void NavigatorCore::PlanRun::approachLineSpots() {
  if (!reach_ || out.found || stopped()) return;
  std::vector<Cand> on_line;
  appendReachSpots(on_line,
                   task::approachLineSpots(model_, s_, grid_, start_, banned_, kBanRadius));
  if (on_line.empty()) return;
  const bool any_view_screened = any_view_;
  std::swap(cands_, on_line);
  std::vector<std::int8_t> wide_screened(cands_.size(), 0), body_screened(cands_.size(), -1);
  std::swap(wide_ok_, wide_screened);
  std::swap(body_free_, body_screened);
  slide_ = task::ArmSlide::kWhenNoneHolds;
  routeToCandidates();
  if (!out.found) {
    std::swap(cands_, on_line);
    std::swap(wide_ok_, wide_screened);
    std::swap(body_free_, body_screened);
    slide_ = task::ArmSlide::kNo;
    out.why.clear();
    any_view_ = any_view_screened;
  }
}

bool NavigatorCore::PlanRun::startNarrow() {
  memo_.narrow_reach_goals.clear();
  if (out.found) return false;
  std::vector<std::int32_t> goal_of(n_, -1);  // cell -> the first spot standing there
  std::vector<Narrow::Goal> goals, wider_goals;
  if (reach_) {
    for (int turn = 0; turn < rounds_ * passes_ && goals.size() < kMaxNarrowGoals; ++turn) {
      const int pass = turn % passes_;
      PassOrder order(*this, pass, turn < passes_);
      for (std::size_t ci = 0; order.next(ci);) {
        if (goals.size() >= kMaxNarrowGoals) break;
        // The narrow-place route ends on the spot itself: not one whose way walks the trunk in.
        if (reachAt(ci, pass % kClasses).walk_in > 0) continue;
        const auto [gi, gj] = grid_.cellOf(cands_[ci].p);
        const std::size_t gc = grid_.index(gi, gj);
        if (goal_of[gc] >= 0) continue;
        goal_of[gc] = static_cast<std::int32_t>(goals.size());
        goals.push_back({cands_[ci].p, cands_[ci].theta});
      }
    }
    if (goals.empty()) return false;
    memo_.narrow_reach_goals = goals;
  } else {
    // The first round: the best seeing candidate of each cell.
    for (std::size_t ci = 0; ci < cands_.size() && goals.size() < kMaxNarrowGoals; ++ci) {
      const auto [gi, gj] = grid_.cellOf(cands_[ci].p);
      const std::size_t gc = grid_.index(gi, gj);
      if (goal_of[gc] >= 0 || body_free_[ci] == 0) continue;
      if (!seesFrom(ci, false)) continue;
      goal_of[gc] = static_cast<std::int32_t>(goals.size());
      goals.push_back({cands_[ci].p, cands_[ci].theta});
    }
    std::vector<std::int8_t> wider_at(n_, 0);
    for (std::size_t ci = 0; ci < cands_.size() && wider_goals.size() < kMaxNarrowGoals; ++ci) {
      const auto [gi, gj] = grid_.cellOf(cands_[ci].p);
      const std::size_t gc = grid_.index(gi, gj);
      if (wider_at[gc] || !viewFrom(ci, false)) continue;
      wider_at[gc] = 1;
      wider_goals.push_back({cands_[ci].p, cands_[ci].theta});
    }
    if (goals.empty() && wider_goals.empty()) return false;
  }
  memo_.narrow =
      std::make_unique<Narrow>(model_, *core_.envelope_, memo_.envelope_free, s_, grid_, band_,
                               std::move(goal_of), std::move(goals), std::move(wider_goals), out);
  return true;
}

NavigatorCore::Plan NavigatorCore::PlanRun::finish() {
  if (!out.found && out.why.empty()) {
    if (reach_) {
      out.why = !any_view_ ? "no place round the reach point where the hand reaches it"
                           : "no reach spot reachable";
    } else {
      out.why = cands_.empty() ? "no candidate viewing spot within the task's viewing distance"
                               : "no viewing spot reachable";
    }
  }
  return std::move(out);
}

NavigatorCore::Plan NavigatorCore::plan(const bb::DynamicState& s,
                                        const std::vector<Eigen::Vector2d>& banned) const {
  std::lock_guard lock(memo_mutex_);
  std::vector<double> key = {s.x,         s.y,         s.theta,     s.z,
                             s.target[0], s.target[1], s.target[2], s.target_radius};
  for (const auto& b : banned) key.insert(key.end(), {b.x(), b.y()});
  std::vector<double> reach_fields = task::reachFields(s);
  key.insert(key.end(), reach_fields.begin(), reach_fields.end());
  for (const auto& e : memo_->plans) {
    if (e.key == key) return e.plan;
  }
  if (memo_->narrow) {
    if (memo_->narrow_key == key) return resumeNarrow();
    memo_->narrow.reset();  // asked for another plan: that search is moot
  }

  PlanRun run(*this, s, banned, std::move(reach_fields));
  run.routeToCandidates();
  run.viewsHeldAtLimits();
  run.turnedReachSpots();
  run.approachLineSpots();
  if (run.startNarrow()) {
    memo_->narrow_key = std::move(key);
    return resumeNarrow();
  }
  Plan out = run.finish();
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
