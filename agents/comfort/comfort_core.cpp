#include "comfort_core.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "mkp/comfort/reba.hpp"
#include "mkp/comfort/rula.hpp"
#include "mkp/task/body_comfort.hpp"
#include "mkp/task/reach_spots.hpp"
#include "mkp/task/reach_task.hpp"

namespace mkp::agents {

namespace {
constexpr double kSteps[] = {0.1, 0.2, 0.4};  // m, radial and round the target
constexpr double kArrived = 0.05;             // m, the trunk stands on the spot within this
constexpr double kMinRadius = 0.05;           // m, no search on the target's own floor point
constexpr std::uint32_t kSettledTicks = 6;    // still ticks before judging the posture
constexpr double kFacingTolerance = 5.0 * M_PI / 180.0;  // |θ_b|: the head nearly straight
constexpr double kWalkCheck = 0.05;  // m, spacing of the body checks on the way there
// A proposed spot not reached within this many ticks per Δ_pos of its distance (at least
// kReachMinTicks) is given up: the agent set has come to a balance on the way (the cone's flank
// against an edge, say) and would move to and fro there for ever, short of a posture it had.
constexpr double kReachTicksPerDelta = 12.0;
constexpr double kReachMinTicks = 300.0;
// With a reach, the whole task must hold again at the proposed spot, and the arm may have to go
// back to rest and out again along the pose's way, at Δ_or a tick: π/Δ_or ticks more (the
// navigator's own allowance at a reach spot).
constexpr double kReachArmTurn = M_PI;
constexpr std::size_t kMaxGivenUp = 4;
constexpr double kGivenUpRadius = 0.05;  // m, candidates this close to a spot given up are skipped

// The candidates are ranked a few per activation, the search's state kept in the agent's memory:
// all of them in one activation took 25-60 ms under ASan, more than a 40 ms realtime period, so
// every such post came late, was dropped with the memory it carried, and the slot went silent.
constexpr std::uint32_t kCandidatesPerActivation = 4;
constexpr std::size_t kMaxCandidates = 12;
// The search goes on while the settled manikin drifts less than this from where it started.
constexpr double kOriginDrift = 0.01;               // m
constexpr double kOriginTurn = 1.0 * M_PI / 180.0;  // rad
enum SearchPhase : std::uint32_t { kNoSearch = 0, kSearching = 1, kExhausted = 2 };

/// What the agent keeps between its ticks: its last proposal, where it was made from, the spots
/// it gave up, and the search in progress (or the last one, which found nothing better).
struct ComfortMemory {
  std::uint32_t proposed;  // 1: `to` is our proposal, not yet reached
  std::uint32_t given_up_count;
  std::uint64_t proposal_tick;
  double from[2], to[2];
  double given_up[kMaxGivenUp][2];
  std::uint32_t phase;      // SearchPhase
  std::uint32_t next;       // the next candidate to rank
  double origin[3];         // x, y, θ searched from
  double origin_target[3];  // the target then (with a reach: the reach point)
  std::uint32_t origin_given_up;
  std::uint32_t improved;  // 1: `best` is a candidate's, at best_p
  // The best so far, the current posture's at first; with a reach, every candidate it may
  // become keeps the current pose's body setting, so best.setting is that setting.
  ComfortCore::Rank best;
  std::int32_t current[3];  // the current posture's RULA, REBA and ISO class (with a reach)
  double best_p[2];
};
static_assert(std::is_trivially_copyable_v<ComfortMemory> &&
              sizeof(ComfortMemory) <= agent::Memory::kBytes);

/// The candidates round `origin` for the target's floor point `g`, in a fixed order.
std::size_t candidatesAround(const Eigen::Vector2d& origin, const Eigen::Vector2d& g,
                             std::array<Eigen::Vector2d, kMaxCandidates>& out) {
  const Eigen::Vector2d radial = origin - g;
  const double d = radial.norm();
  if (d < kMinRadius) return 0;
  const Eigen::Vector2d u = radial / d;
  const double bearing = std::atan2(u.y(), u.x());
  std::size_t n = 0;
  for (const double step : kSteps) {
    for (const double sign : {-1.0, 1.0}) {
      if (d + sign * step > kMinRadius) out[n++] = g + (d + sign * step) * u;
      const double a = bearing + sign * step / d;  // an arc of `step` round the target
      out[n++] = g + d * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
  }
  return n;
}

/// The search in memory was started from (about) this state, for the same point `aim` (the
/// target, or the reach point), and is still its search.
bool sameOrigin(const ComfortMemory& m, const bb::DynamicState& s, const double* aim) {
  return std::hypot(s.x - m.origin[0], s.y - m.origin[1]) <= kOriginDrift &&
         std::abs(std::remainder(s.theta - m.origin[2], 2 * M_PI)) <= kOriginTurn &&
         aim[0] == m.origin_target[0] && aim[1] == m.origin_target[1] &&
         aim[2] == m.origin_target[2] && m.given_up_count == m.origin_given_up;
}
}  // namespace

bool ComfortCore::Rank::betterThan(const Rank& o) const {
  if (valid != o.valid) return valid;
  if (!valid) return false;
  const bool inside = distance_excess <= 0, o_inside = o.distance_excess <= 0;
  if (inside != o_inside) return inside;
  if (!inside && std::abs(distance_excess - o.distance_excess) > 1e-6)
    return distance_excess < o.distance_excess;
  if (rula != o.rula) return rula < o.rula;
  if (reba != o.reba) return reba < o.reba;
  return posture.betterThan(o.posture, 1e-6);
}

bool ComfortCore::Rank::worthMovingFrom(const std::int32_t (&current)[3]) const {
  const int mine[3] = {comfort::rulaActionLevel(rula), comfort::rebaRiskLevel(reba), posture.iso};
  const int now[3] = {comfort::rulaActionLevel(current[0]), comfort::rebaRiskLevel(current[1]),
                      current[2]};
  for (int i = 0; i < 3; ++i) {
    if (mine[i] != now[i]) return mine[i] < now[i];
  }
  return false;
}

ComfortCore::ComfortCore(std::shared_ptr<const task::TaskModel> model) : model_(std::move(model)) {
  if (!model_) throw std::invalid_argument("ComfortCore needs a task model");
  ranges_ = task::headRanges(model_->params().head_limits);
}

std::unique_ptr<const agent::Agent> ComfortCore::make(const agent::Context& context) {
  agent::rejectOptions("comfort", context.args);
  return std::make_unique<ComfortCore>(std::make_shared<const task::TaskModel>(
      task::TaskModel::fromScene(context.scene, context.environment)));
}

ComfortCore::Rank ComfortCore::rankAt(const bb::DynamicState& s, double x, double y) const {
  Rank r;
  // Seen through the widest cone: the visibility agent widens ε up to cone_max wherever the cone
  // is free and steps away from anything its flanks touch, so only such a spot is a rest point.
  bb::DynamicState aimed = task::facingTarget(*model_, s, x, y);
  aimed.eps = model_->params().cone_max;
  if (!task::headWithinLimits(*model_, aimed)) return r;
  const auto& p = model_->params();
  const double d_eye = (task::targetOf(s) - model_->eye(aimed)).norm();
  r.distance_excess = std::max({p.viewing_min - d_eye, d_eye - p.viewing_max, 0.0});
  r.posture = comfort::rankPosture(task::headAngles(aimed), ranges_);
  r.valid = task::evaluate(*model_, aimed, 0, true).solved;
  return r;
}

namespace {
/// `s` with a spot posted at (x, y), the heading of the spot on the blackboard kept.
bb::DynamicState spotAt(const bb::DynamicState& s, double x, double y) {
  bb::DynamicState at = s;
  at.spot_set = 1;
  at.spot[0] = x;
  at.spot[1] = y;
  return task::atSpot(at);
}
}  // namespace

ComfortCore::Rank ComfortCore::reachRankAt(const bb::DynamicState& s, double x, double y) const {
  Rank r;
  const std::optional<task::ReachPose> pose =
      task::reachPoseAt(*model_, spotAt(s, x, y), std::nullopt, task::ArmSlide::kNo);
  if (!pose) return r;
  const task::BodyComfort whole = task::bodyComfortOf(model_->manikin(), pose->state);
  r.rula = whole.rula.grand;
  r.reba = whole.reba.final_score;
  r.posture = comfort::rankPosture(task::headAngles(pose->state), ranges_);
  r.setting = static_cast<std::int32_t>(pose->setting);
  r.valid = true;
  return r;
}

bool ComfortCore::clearReachWalk(const bb::DynamicState& s, const Eigen::Vector2d& from,
                                 const Eigen::Vector2d& to, std::int32_t setting) const {
  const auto holds = [&](const std::optional<task::ReachPose>& pose) {
    return pose && static_cast<std::int32_t>(pose->setting) == setting;
  };
  const std::optional<task::ReachPose> pose =
      task::reachPoseAt(*model_, spotAt(s, to.x(), to.y()), std::nullopt, task::ArmSlide::kNo);
  if (!holds(pose) || !task::directWay(*model_, *pose)) return false;
  const int steps = 1 + static_cast<int>((to - from).norm() / kWalkCheck);
  for (int k = 1; k < steps; ++k) {
    const Eigen::Vector2d q = from + (to - from) * (static_cast<double>(k) / steps);
    if (!holds(
            task::reachPoseAt(*model_, spotAt(s, q.x(), q.y()), std::nullopt, task::ArmSlide::kNo)))
      return false;
  }
  return true;
}

bool ComfortCore::clearWalk(const bb::DynamicState& s, const Eigen::Vector2d& from,
                            const Eigen::Vector2d& to) const {
  const int steps = 1 + static_cast<int>((to - from).norm() / kWalkCheck);
  for (int k = 1; k < steps; ++k) {
    const Eigen::Vector2d q = from + (to - from) * (static_cast<double>(k) / steps);
    const bb::DynamicState at = task::facingTarget(*model_, s, q.x(), q.y());
    if (!model_->collisionFree(at) || !model_->coneFree(at, model_->params().cone_max))
      return false;
  }
  return true;
}

agent::Output ComfortCore::compute(const bb::DynamicState& s, const agent::Memory& memory) const {
  agent::Output out;
  // With a reach, the whole body's comfort at reach spots (the header); an arm in a hole along an
  // asked approach stays where the navigator put it.
  const bool reach = s.reach_set != 0;
  if (reach && task::approachOf(s)) {
    out.memory = memory;
    return out;
  }
  ComfortMemory m = memory.as<ComfortMemory>();
  auto finish = [&]() {
    out.memory = agent::Memory::of(m);
    return out;
  };
  // A spot of ours; with a reach, at the heading of the spot it replaces (the navigator's).
  auto postSpot = [&](const Eigen::Vector2d& q) {
    out.setSpot(q.x(), q.y());
    if (reach && s.spot_heading_set) out.setSpotHeading(s.spot_heading);
  };
  auto giveUp = [&m](const Eigen::Vector2d& q) {
    if (m.given_up_count < kMaxGivenUp) {
      m.given_up[m.given_up_count][0] = q.x();
      m.given_up[m.given_up_count][1] = q.y();
      m.given_up_count += 1;
    }
    m.proposed = 0;
  };
  const Eigen::Vector2d pos(s.x, s.y);
  if (m.proposed) {
    const Eigen::Vector2d to(m.to[0], m.to[1]), from(m.from[0], m.from[1]);
    const bool ours = s.spot_set && s.spot[0] == m.to[0] && s.spot[1] == m.to[1];
    // Reached: the trunk on the spot and, with a reach, the whole task holding there again.
    const bool arrived =
        (pos - to).norm() <= kArrived && (!reach || task::evaluate(*model_, s, 0, true).solved);
    if (!ours && reach) {
      giveUp(to);  // the navigator took its spot back (its walk, or a replan): not again
    } else if (!ours || arrived) {
      m.proposed = 0;  // reached, or someone else set the spot since
    } else {
      const double allowed = std::max(kReachMinTicks, kReachTicksPerDelta * (to - from).norm() /
                                                          std::max(s.delta_pos, 1e-9)) +
                             (reach ? kReachArmTurn / std::max(s.delta_or, 1e-9) : 0.0);
      if (static_cast<double>(s.tick - m.proposal_tick) <= allowed) return finish();
      // Given up: back to the spot it was proposed from, where the posture held.
      giveUp(to);
      postSpot(from);
      return finish();
    }
  }
  if (m.given_up_count >= kMaxGivenUp) return finish();       // it has done what it could
  if (s.waypoint_active < s.waypoint_count) return finish();  // still on the way
  // Settled first (trunk turned, head aimed): candidates are judged facing the target, and a
  // manikin still turning would meet the next spot with its eye, hence its cone, elsewhere.
  if (s.still_ticks < kSettledTicks) return finish();
  // ... and facing the target: candidates are judged, and their walk checked, with the trunk
  // facing it; a trunk still turning would sweep its arms through what the checks did not see.
  // (A reach pose faces the reach point, and its head may be turned toward a target elsewhere.)
  if (!reach && std::abs(s.theta_b) > kFacingTolerance) return finish();
  if (s.spot_set && (pos - Eigen::Vector2d(s.spot[0], s.spot[1])).norm() > kArrived)
    return finish();
  // The point the candidates turn round: the target's, or the reach point's.
  const double* aim = reach ? s.reach : s.target;
  const Eigen::Vector2d g(aim[0], aim[1]);
  if (m.phase != kNoSearch && sameOrigin(m, s, aim)) {
    if (m.phase == kExhausted) return finish();  // searched from here already: nothing better
  } else {
    // A new search. The whole task holds in the current posture (the predicate apart from
    // stillness).
    m.phase = kNoSearch;
    if (!task::evaluate(*model_, s, 0, true).solved) return finish();
    if ((pos - g).norm() < kMinRadius) return finish();
    const Rank here = reach ? reachRankAt(s, s.x, s.y) : rankAt(s, s.x, s.y);
    m.phase = kSearching;
    m.next = 0;
    m.origin[0] = s.x;
    m.origin[1] = s.y;
    m.origin[2] = s.theta;
    for (int i = 0; i < 3; ++i) m.origin_target[i] = aim[i];
    m.origin_given_up = m.given_up_count;
    m.best = here;
    m.current[0] = here.rula;
    m.current[1] = here.reba;
    m.current[2] = here.posture.iso;
    m.best_p[0] = s.x;
    m.best_p[1] = s.y;
    m.improved = 0;
    // The agents hold the task here in a pose of their own (not the pose of the spot, whose body
    // setting a move keeps): nothing to weigh it against.
    if (reach && !here.valid) {
      m.phase = kExhausted;
      return finish();
    }
  }

  const Eigen::Vector2d origin(m.origin[0], m.origin[1]);
  std::array<Eigen::Vector2d, kMaxCandidates> candidates;
  const std::size_t count = candidatesAround(origin, g, candidates);
  auto givenUp = [&m](const Eigen::Vector2d& q) {
    for (std::uint32_t i = 0; i < m.given_up_count; ++i) {
      if ((q - Eigen::Vector2d(m.given_up[i][0], m.given_up[i][1])).norm() < kGivenUpRadius)
        return true;
    }
    return false;
  };
  const std::size_t stop = std::min<std::size_t>(count, m.next + kCandidatesPerActivation);
  for (; m.next < stop; ++m.next) {
    const Eigen::Vector2d& q = candidates[m.next];
    if (givenUp(q)) continue;
    const Rank r = reach ? reachRankAt(s, q.x(), q.y()) : rankAt(s, q.x(), q.y());
    const bool candidate = !reach || (r.setting == m.best.setting && r.worthMovingFrom(m.current));
    if (candidate && r.betterThan(m.best) &&
        (reach ? clearReachWalk(s, origin, q, m.best.setting) : clearWalk(s, origin, q))) {
      m.best = r;
      m.best_p[0] = q.x();
      m.best_p[1] = q.y();
      m.improved = 1;
    }
  }
  if (m.next < count) return finish();  // the rest at the next activations

  if (!m.improved) {
    m.phase = kExhausted;
    return finish();
  }
  m.phase = kNoSearch;
  postSpot(Eigen::Vector2d(m.best_p[0], m.best_p[1]));
  m.proposed = 1;
  m.proposal_tick = s.tick;
  m.from[0] = origin.x();
  m.from[1] = origin.y();
  m.to[0] = m.best_p[0];
  m.to[1] = m.best_p[1];
  return finish();
}

}  // namespace mkp::agents
