#include "comfort_core.hpp"

#include <cmath>
#include <stdexcept>

namespace mkp::agents {

namespace {
constexpr double kSteps[] = {0.1, 0.2, 0.4};  // m, radial and round the target
constexpr double kArrived = 0.05;             // m, the trunk stands on the spot within this
constexpr double kMinRadius = 0.05;           // m, no search on the target's own floor point
constexpr std::uint32_t kSettledTicks = 6;    // still ticks before judging the posture
constexpr double kFacingTolerance = 5.0 * M_PI / 180.0;  // |θ_b|: the head nearly straight
constexpr double kWalkCheck = 0.05;  // m, spacing of the body checks on the way there
}  // namespace

bool ComfortCore::Rank::betterThan(const Rank& o) const {
  if (valid != o.valid) return valid;
  if (!valid) return false;
  const bool inside = distance_excess <= 0, o_inside = o.distance_excess <= 0;
  if (inside != o_inside) return inside;
  if (!inside && std::abs(distance_excess - o.distance_excess) > 1e-6)
    return distance_excess < o.distance_excess;
  return posture.betterThan(o.posture, 1e-6);
}

ComfortCore::ComfortCore(std::shared_ptr<const task::TaskModel> model) : model_(std::move(model)) {
  if (!model_) throw std::invalid_argument("ComfortCore needs a task model");
  ranges_ = task::headRanges(model_->params().head_limits);
}

std::unique_ptr<const agent::Agent> ComfortCore::make(const agent::Context& context) {
  agent::rejectOptions("comfort", context.args);
  return std::make_unique<ComfortCore>(
      std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(context.scene)));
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

agent::Output ComfortCore::compute(const bb::DynamicState& s, const agent::Memory&) const {
  agent::Output out;
  if (s.waypoint_active < s.waypoint_count) return out;  // still on the way
  // Settled first (trunk turned, head aimed): candidates are judged facing the target, and a
  // manikin still turning would meet the next spot with its eye, hence its cone, elsewhere.
  if (s.still_ticks < kSettledTicks) return out;
  // ... and facing the target: candidates are judged, and their walk checked, with the trunk
  // facing it; a trunk still turning would sweep its arms through what the checks did not see.
  if (std::abs(s.theta_b) > kFacingTolerance) return out;
  const Eigen::Vector2d pos(s.x, s.y);
  if (s.spot_set && (pos - Eigen::Vector2d(s.spot[0], s.spot[1])).norm() > kArrived) return out;
  // The target is seen from the current posture (the predicate apart from stillness).
  if (!task::evaluate(*model_, s, 0, true).solved) return out;

  const Eigen::Vector2d g(s.target[0], s.target[1]);
  const Eigen::Vector2d radial = pos - g;
  const double d = radial.norm();
  if (d < kMinRadius) return out;
  const Eigen::Vector2d u = radial / d;
  const double bearing = std::atan2(u.y(), u.x());
  Rank best = rankAt(s, s.x, s.y);
  Eigen::Vector2d best_p = pos;
  bool improved = false;
  auto consider = [&](const Eigen::Vector2d& q) {
    const Rank r = rankAt(s, q.x(), q.y());
    if (r.betterThan(best) && clearWalk(s, pos, q)) {
      best = r;
      best_p = q;
      improved = true;
    }
  };
  for (const double step : kSteps) {
    for (const double sign : {-1.0, 1.0}) {
      if (d + sign * step > kMinRadius) consider(g + (d + sign * step) * u);
      const double a = bearing + sign * step / d;  // an arc of `step` round the target
      consider(g + d * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  if (improved) out.setSpot(best_p.x(), best_p.y());
  return out;
}

}  // namespace mkp::agents
