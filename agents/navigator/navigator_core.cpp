#include "navigator_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "mkp/task/envelope.hpp"
#include "mkp/task/reach_spots.hpp"
#include "navigator_memo.hpp"

namespace mkp::agents {

namespace {

constexpr double kProgress = 0.10;         // m, less than this over stall_ticks is no progress
constexpr double kTurnProgress = 0.2;      // rad, ... unless the trunk turned by more than this
constexpr double kHandProgress = 0.02;     // m, ... or the hand came this much nearer its point
constexpr double kHandAngleWeight = 0.25;  // m per rad of the hand's angle to the approach

/// Ticks without progress before a replan: `stall_ticks`, and at a reach spot at least the time
/// the arm needs to swing through half a turn at Δ_or (the arm's joints move at Δ_or a tick,
/// all together, while the trunk stands: 360 ticks at 0.5°).
std::uint64_t stallWindow(const bb::DynamicState& s, std::uint64_t stall_ticks) {
  if (!task::nearOrBehindPostedSpot(s) || !(s.delta_or > 0)) return stall_ticks;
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
constexpr double kMinFacingDistance = 0.10;  // m, as attraction: nearer, u's floor part is noise
// The body of a walk-in's pose held within these (rad, m) before the trunk walks in (the arm:
// task::kHeldArm), and the hand this near its point (m) finishing it.
constexpr double kHeldFlexion = 0.02;
constexpr double kHeldDrop = 0.01;
constexpr double kWalkInFinish = 0.06;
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
  std::uint8_t walking_in;  // 1: the arm held the pose's at the walk's start (or the hand was
                            // nearly on the point): the trunk walks in
  double banned[kMaxBanned][2];
  float anchor_theta;       // heading at the anchor (turning in place is progress too)
  float anchor_hand;        // with a reach: the hand's distance to its point at the anchor (m)
  double origin_theta;      // heading the current plan started from (with `origin`: its memo key)
  std::uint32_t reach_key;  // reachKey of the task planned for (a new reach point: a new plan)
  float walk_in;            // the plan's Plan::walk_in (m)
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
               const manikin::Manikin& manikin, const std::optional<Eigen::Vector2d>& hold_at,
               bb::Contribution& c) {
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
    goal = hold_at ? *hold_at : Eigen::Vector2d(s.spot[0], s.spot[1]);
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

NavigatorCore::WalkInHold NavigatorCore::walkInHold(const bb::DynamicState& s) const {
  WalkInHold out;
  if (!task::nearOrBehindPostedSpot(s)) return out;
  // The class the posture agent takes there (the first that holds), with its way.
  const std::optional<task::ReachPose> pose =
      walk_pose_.atWithWay(*model_, task::atSpot(s), std::nullopt);
  if (!pose || !(pose->way_in.walk_in > 0)) return out;
  out.applies = true;
  const manikin::BodyPose want = task::bodyPose(pose->state);
  const manikin::BodyPose now = task::bodyPose(s);
  const bool held =
      now.posture == want.posture &&
      manikin::armDistance(now.armOf(pose->side), want.armOf(pose->side)) <= task::kHeldArm &&
      std::abs(now.trunk_flexion - want.trunk_flexion) <= kHeldFlexion &&
      std::abs(now.pelvis_drop - want.pelvis_drop) <= kHeldDrop;
  // Once the hand is nearly on the point the reach agent finishes it by steps on its error, which
  // moves the arm off the held one: the walk goes on then.
  const bool finishing = task::handReach(model_->manikin(), s).distance <= kWalkInFinish;
  if (!held && !finishing) out.at = task::walkInStart(pose->state, pose->way_in.walk_in);
  return out;
}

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
    const bool on_spot_leg = ours && s.waypoint_active >= count && m.walk_in > 0;
    // Once the arm and body have held the pose's at the start, the walk in goes on: a nudge of
    // the arm on the way in (repulsion's, at a hole's edge) does not send the trunk back.
    std::optional<Eigen::Vector2d> hold_at;
    if (on_spot_leg && !m.walking_in) {
      const WalkInHold hold = walkInHold(s);
      hold_at = hold.at;
      if (hold.applies && !hold.at) m.walking_in = 1;
    }
    walkAlong(s, m, ours, model_->manikin(), hold_at, out.delta);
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
    m.walk_in = static_cast<float>(p.walk_in);
    m.walking_in = 0;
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
