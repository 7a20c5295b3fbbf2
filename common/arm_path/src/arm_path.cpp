#include "mkp/arm_path/arm_path.hpp"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>

namespace mkp::arm_path {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using manikin::ArmAngles;
using manikin::kArmJoints;

/// The uniform sampler with its own seed: OMPL's default draws its seed from a process-wide
/// sequence, which differs between the agents' processes.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

double distance(const ArmAngles& a, const ArmAngles& b) {
  double d2 = 0;
  for (std::size_t j = 0; j < kArmJoints; ++j)
    d2 += (a.value(j) - b.value(j)) * (a.value(j) - b.value(j));
  return std::sqrt(d2);
}

ArmAngles lerp(const ArmAngles& a, const ArmAngles& b, double u) {
  ArmAngles q = a;
  for (std::size_t j = 0; j < kArmJoints; ++j) q.setValue(j, (1 - u) * a.value(j) + u * b.value(j));
  return q;
}

/// The straight motion from a to b clear at every `resolution` (b included, a not).
bool clearMotion(const ArmAngles& a, const ArmAngles& b, const Clear& clear, double resolution) {
  const int steps = std::max(1, static_cast<int>(std::ceil(distance(a, b) / resolution)));
  for (int i = 1; i <= steps; ++i)
    if (!clear(lerp(a, b, static_cast<double>(i) / steps))) return false;
  return true;
}

/// A seed from the query's bits: the same query, the same search.
std::uint_fast32_t seedOf(const ArmAngles& from, const ArmAngles& to) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the joint values' bits
  for (const ArmAngles* q : {&from, &to})
    for (std::size_t j = 0; j < kArmJoints; ++j) {
      h ^= std::bit_cast<std::uint64_t>(q->value(j));
      h *= 1099511628211ULL;
    }
  return static_cast<std::uint_fast32_t>((h ^ (h >> 32)) & 0xffffffffU) | 1U;
}

}  // namespace

std::vector<ArmAngles> plan(const ArmAngles& from, const ArmAngles& to, const Clear& clear,
                            const Options& options) {
  if (!clear(from) || !clear(to)) return {};
  if (clearMotion(from, to, clear, options.resolution)) {
    std::vector<ArmAngles> straight = {from};
    const int steps =
        std::max(1, static_cast<int>(std::ceil(distance(from, to) / options.spacing)));
    for (int i = 1; i <= steps; ++i) straight.push_back(lerp(from, to, double(i) / steps));
    return straight;
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const manikin::ArmLimits& limits = manikin::armLimits();
  auto space = std::make_shared<ob::RealVectorStateSpace>(kArmJoints);
  ob::RealVectorBounds bounds(kArmJoints);
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    bounds.setLow(j, limits.lo.at(j));
    bounds.setHigh(j, limits.hi.at(j));
  }
  space->setBounds(bounds);
  const std::uint_fast32_t seed = seedOf(from, to);
  space->setStateSamplerAllocator([seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed);
  });
  const auto toArm = [](const ob::State* state) {
    const auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    ArmAngles q;
    for (std::size_t j = 0; j < kArmJoints; ++j) q.setValue(j, v->values[j]);
    return q;
  };
  std::size_t checks = 0;
  og::SimpleSetup setup(space);
  setup.setStateValidityChecker([&](const ob::State* state) {
    ++checks;
    return clear(toArm(state));
  });
  setup.getSpaceInformation()->setStateValidityCheckingResolution(options.resolution /
                                                                  space->getMaximumExtent());
  ob::ScopedState<> start(space), goal(space);
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    start[j] = from.value(j);
    goal[j] = to.value(j);
  }
  setup.setStartAndGoalStates(start, goal, 1e-9);
  setup.setPlanner(std::make_shared<og::RRTConnect>(setup.getSpaceInformation()));
  const ob::PlannerTerminationCondition budget(
      [&checks, &options] { return checks >= options.max_checks; });
  if (!setup.solve(budget) || !setup.haveExactSolutionPath()) return {};
  std::vector<ArmAngles> found;
  for (const ob::State* state : setup.getSolutionPath().getStates()) found.push_back(toArm(state));
  found.front() = from;  // exact ends
  found.back() = to;
  // Shortcut: from each kept arm, the farthest found arm reached by a clear straight motion.
  std::vector<ArmAngles> kept = {from};
  for (std::size_t at = 0; at + 1 < found.size();) {
    std::size_t next = at + 1;
    for (std::size_t j = found.size() - 1; j > at + 1; --j) {
      if (clearMotion(found[at], found[j], clear, options.resolution)) {
        next = j;
        break;
      }
    }
    kept.push_back(found[next]);
    at = next;
  }
  std::vector<ArmAngles> path = {from};
  for (std::size_t i = 1; i < kept.size(); ++i) {
    const int steps =
        std::max(1, static_cast<int>(std::ceil(distance(kept[i - 1], kept[i]) / options.spacing)));
    for (int k = 1; k <= steps; ++k) path.push_back(lerp(kept[i - 1], kept[i], double(k) / steps));
  }
  return path;
}

}  // namespace mkp::arm_path
