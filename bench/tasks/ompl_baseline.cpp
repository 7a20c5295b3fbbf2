#include "ompl_baseline.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace mkp::bench {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kMargin = 1.0;       // m around the floor bounding box
constexpr double kMotionStep = 0.03;  // validity checks along motions, in the space's distance
constexpr double kHeadWeight = 0.3;   // weight of (α_b, θ_b) in the compound distance
constexpr double kGoalRadiusMin = 0.3, kGoalRadiusMax = 2.0;  // m, goal samples around the target
constexpr double kGoalHeadingSpread = 30.0 * M_PI / 180;
constexpr int kGoalTries = 50;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

const char* toString(OmplPlanner p) {
  switch (p) {
    case OmplPlanner::kRrtConnect:
      return "rrtconnect";
    case OmplPlanner::kRrtStar:
      return "rrtstar";
    case OmplPlanner::kRrtStarFirst:
      return "rrtstar_first";
  }
  return "?";
}

struct OmplBaseline::Impl {
  bb::DynamicState initial;
  std::shared_ptr<const task::TaskModel> model;
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;

  [[nodiscard]] bb::DynamicState stateOf(double x, double y, double theta, double alpha,
                                         double theta_b) const {
    bb::DynamicState s = initial;
    s.x = x;
    s.y = y;
    s.theta = theta;
    s.alpha = alpha;
    s.beta = 0.0;
    s.theta_b = theta_b;
    s.eps = model->params().cone_min;
    s.still_ticks = 0;
    s.waypoint_count = 0;
    return s;
  }
  [[nodiscard]] bb::DynamicState toState(const ob::State* st) const {
    const auto* cs = st->as<ob::CompoundState>();
    const auto* p = cs->as<ob::SE2StateSpace::StateType>(0);
    const auto* h = cs->as<ob::RealVectorStateSpace::StateType>(1);
    return stateOf(p->getX(), p->getY(), p->getYaw(), h->values[0], h->values[1]);
  }
  static void write(ob::State* st, double x, double y, double theta, double alpha, double theta_b) {
    auto* cs = st->as<ob::CompoundState>();
    auto* p = cs->as<ob::SE2StateSpace::StateType>(0);
    auto* h = cs->as<ob::RealVectorStateSpace::StateType>(1);
    p->setXY(x, y);
    p->setYaw(std::remainder(theta, 2 * M_PI));
    h->values[0] = alpha;
    h->values[1] = theta_b;
  }
  [[nodiscard]] bool goalSatisfied(const bb::DynamicState& s) const {
    // The solve predicate with 0 still ticks needed: "still" always holds, the rest is the same.
    return task::evaluate(*model, s, 0, true).solved;
  }
  /// Head angles aimed at the target (the eye moves with the head: a few fixed-point steps).
  void aim(bb::DynamicState& s) const {
    const auto& lim = model->params().head_limits;
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector3d u_T = manikin::Manikin::X_WT(task::trunkPose(s)).linear().transpose() *
                                  (task::targetOf(s) - model->eye(s));
      const auto h = manikin::headAnglesToward(u_T);
      s.alpha = std::clamp(h.alpha, lim.alpha_min, lim.alpha_max);
      s.theta_b = std::clamp(h.theta_b, lim.theta_min, lim.theta_max);
    }
  }
};

namespace {

class TaskGoal : public ob::GoalSampleableRegion {
 public:
  TaskGoal(const ob::SpaceInformationPtr& si, const OmplBaseline::Impl& impl)
      : ob::GoalSampleableRegion(si), impl_(impl) {
    setThreshold(0.0);
  }
  bool isSatisfied(const ob::State* st) const override {
    return impl_.goalSatisfied(impl_.toState(st));
  }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    const bool ok = isSatisfied(st);
    if (distance != nullptr) *distance = ok ? 0.0 : distanceGoal(st);
    return ok;
  }
  /// Horizontal distance to the target plus the gaze error (rad): a guide for approximate
  /// solutions only; isSatisfied is the predicate.
  double distanceGoal(const ob::State* st) const override {
    const auto s = impl_.toState(st);
    const auto e = task::evaluate(*impl_.model, s, 0, false);
    return std::hypot(s.x - s.target[0], s.y - s.target[1]) + e.gaze_error_rad;
  }
  void sampleGoal(ob::State* st) const override {
    const double gx = impl_.initial.target[0], gy = impl_.initial.target[1];
    for (int k = 0; k < kGoalTries; ++k) {
      const double r = rng_.uniformReal(kGoalRadiusMin, kGoalRadiusMax),
                   phi = rng_.uniformReal(-M_PI, M_PI);
      const double x = gx + r * std::cos(phi), y = gy + r * std::sin(phi);
      if (x < impl_.x_lo || x > impl_.x_hi || y < impl_.y_lo || y > impl_.y_hi) continue;
      auto s = impl_.stateOf(x, y,
                             task::headingToward(gx - x, gy - y) +
                                 rng_.uniformReal(-kGoalHeadingSpread, kGoalHeadingSpread),
                             0.0, 0.0);
      impl_.aim(s);
      if (impl_.goalSatisfied(s)) {
        OmplBaseline::Impl::write(st, s.x, s.y, s.theta, s.alpha, s.theta_b);
        return;
      }
    }
    // No goal found this time: an out-of-bounds state, which the planner's input rejects
    // (satisfiesBounds) instead of taking a non-goal as a goal-tree root.
    OmplBaseline::Impl::write(st, impl_.x_hi + 1.0, impl_.y_hi + 1.0, 0.0, 0.0, 0.0);
  }
  unsigned int maxSampleCount() const override { return std::numeric_limits<unsigned int>::max(); }

 private:
  const OmplBaseline::Impl& impl_;
  mutable ompl::RNG rng_;
};

}  // namespace

OmplBaseline::OmplBaseline(const bb::DynamicState& initial,
                           std::shared_ptr<const task::TaskModel> model)
    : impl_(std::make_unique<Impl>()) {
  impl_->initial = initial;
  impl_->model = std::move(model);
  const Eigen::AlignedBox3d box = impl_->model->environment().box();
  const Eigen::Vector3d lo = box.min(), hi = box.max();
  impl_->x_lo = std::min({lo.x(), initial.x, initial.target[0]}) - kMargin;
  impl_->x_hi = std::max({hi.x(), initial.x, initial.target[0]}) + kMargin;
  impl_->y_lo = std::min({lo.y(), initial.y, initial.target[1]}) - kMargin;
  impl_->y_hi = std::max({hi.y(), initial.y, initial.target[1]}) + kMargin;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
}
OmplBaseline::OmplBaseline(OmplBaseline&&) noexcept = default;
OmplBaseline& OmplBaseline::operator=(OmplBaseline&&) noexcept = default;
OmplBaseline::~OmplBaseline() = default;

bool OmplBaseline::goalSatisfied(const bb::DynamicState& s) const {
  return impl_->goalSatisfied(s);
}
std::optional<bb::DynamicState> OmplBaseline::findGoalPose() const {
  const Impl& im = *impl_;
  const double gx = im.initial.target[0], gy = im.initial.target[1];
  constexpr int kDirections = 48;
  constexpr double kTurn = 25.0 * M_PI / 180;
  for (int ir = 0; ir <= 17; ++ir) {
    const double r = kGoalRadiusMin + 0.1 * ir;
    for (int k = 0; k < kDirections; ++k) {
      const double phi = 2 * M_PI * k / kDirections;
      const double x = gx + r * std::cos(phi), y = gy + r * std::sin(phi);
      if (x < im.x_lo || x > im.x_hi || y < im.y_lo || y > im.y_hi) continue;
      for (const double turn : {0.0, -kTurn, kTurn}) {
        auto s = im.stateOf(x, y, task::headingToward(gx - x, gy - y) + turn, 0.0, 0.0);
        im.aim(s);
        if (im.goalSatisfied(s)) return s;
      }
    }
  }
  return std::nullopt;
}

bb::DynamicState OmplBaseline::stateOf(double x, double y, double theta, double alpha,
                                       double theta_b) const {
  return impl_->stateOf(x, y, theta, alpha, theta_b);
}

OmplResult OmplBaseline::solve(OmplPlanner planner_kind, double time_limit_s,
                               std::uint32_t seed) const {
  // Every RNG (samplers, planner, goal) is created after this: the query repeats for a seed.
  ompl::RNG::setSeed(seed == 0 ? 1 : seed);
  const Impl& im = *impl_;
  const auto& lim = im.model->params().head_limits;

  auto se2 = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds floor(2);
  floor.setLow(0, im.x_lo);
  floor.setHigh(0, im.x_hi);
  floor.setLow(1, im.y_lo);
  floor.setHigh(1, im.y_hi);
  se2->setBounds(floor);
  auto head = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds hb(2);
  hb.setLow(0, lim.alpha_min);
  hb.setHigh(0, lim.alpha_max);
  hb.setLow(1, lim.theta_min);
  hb.setHigh(1, lim.theta_max);
  head->setBounds(hb);
  auto space = std::make_shared<ob::CompoundStateSpace>();
  space->addSubspace(se2, 1.0);
  space->addSubspace(head, kHeadWeight);

  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&im, raw = si.get()](const ob::State* st) {
    return raw->satisfiesBounds(st) && im.model->collisionFree(im.toState(st));
  });
  si->setStateValidityCheckingResolution(kMotionStep / space->getMaximumExtent());
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<> start(space);
    Impl::write(start.get(), im.initial.x, im.initial.y, im.initial.theta,
                std::clamp(im.initial.alpha, lim.alpha_min, lim.alpha_max),
                std::clamp(im.initial.theta_b, lim.theta_min, lim.theta_max));
    pdef->addStartState(start);
  }
  pdef->setGoal(std::make_shared<TaskGoal>(si, im));
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  // Any finite cost satisfies an infinite threshold: RRT* then stops at its first solution.
  if (planner_kind == OmplPlanner::kRrtStarFirst) {
    objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  }
  pdef->setOptimizationObjective(objective);

  OmplResult r;
  bool have_first = false;
  const auto t0 = Clock::now();
  pdef->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost cost) {
        if (!have_first) {
          have_first = true;
          r.first_solution_s = secondsSince(t0);
          r.first_cost = cost.value();
        }
      });
  ob::PlannerPtr planner;
  if (planner_kind == OmplPlanner::kRrtConnect) {
    planner = std::make_shared<og::RRTConnect>(si);
  } else {
    planner = std::make_shared<og::RRTstar>(si);
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status =
      planner->solve(ob::timedPlannerTerminationCondition(time_limit_s));
  r.total_s = secondsSince(t0);
  r.status = status.asString();
  const bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (exact && pdef->getSolutionPath()) {
    const auto& path = static_cast<const og::PathGeometric&>(*pdef->getSolutionPath());
    r.path_states = path.getStateCount();
    if (r.path_states > 0) {
      r.final_state = im.toState(path.getState(r.path_states - 1));
      r.final_cost = path.length();
      r.solved = im.goalSatisfied(r.final_state);
    }
    if (!have_first) {  // RRT-Connect reports no intermediate solution: it stops at its first
      r.first_solution_s = r.total_s;
      r.first_cost = r.final_cost;
    }
  }
  if (exact && !r.solved) r.status += " (last state fails the goal predicate)";
  return r;
}

}  // namespace mkp::bench
