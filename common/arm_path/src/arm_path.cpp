#include "mkp/arm_path/arm_path.hpp"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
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

using manikin::armDistance;

ArmAngles lerp(const ArmAngles& a, const ArmAngles& b, double u) {
  ArmAngles q = a;
  for (std::size_t j = 0; j < kArmJoints; ++j) q.setValue(j, (1 - u) * a.value(j) + u * b.value(j));
  return q;
}

/// The straight motion from a to b clear at every `resolution` (b included, a not). The arms are
/// checked b first, then by bisection (the middle, the quarters, ...): the same arms and verdict as
/// in order, but most shortcuts tried are blocked, and a motion is blocked more often in its
/// middle than next to its ends, which are arms of a clear path.
bool clearMotion(const ArmAngles& a, const ArmAngles& b, const Clear& clear, double resolution) {
  const int steps = std::max(1, static_cast<int>(std::ceil(armDistance(a, b) / resolution)));
  if (!clear(b)) return false;
  // Every i in [1, steps) is (2m + 1) 2^k for one k: visited once, at stride 2^(k+1).
  for (int stride = static_cast<int>(std::bit_ceil(static_cast<unsigned>(steps))); stride > 1;
       stride /= 2)
    for (int i = stride / 2; i < steps; i += stride)
      if (!clear(lerp(a, b, static_cast<double>(i) / steps))) return false;
  return true;
}

constexpr int kShortcutPasses = 4;

/// The arms `spacing` apart or less along the straight motions between `corners`.
std::vector<ArmAngles> resampled(const std::vector<ArmAngles>& corners, double spacing) {
  std::vector<ArmAngles> path = {corners.front()};
  for (std::size_t i = 1; i < corners.size(); ++i) {
    const int steps =
        std::max(1, static_cast<int>(std::ceil(armDistance(corners[i - 1], corners[i]) / spacing)));
    for (int k = 1; k <= steps; ++k)
      path.push_back(lerp(corners[i - 1], corners[i], static_cast<double>(k) / steps));
  }
  return path;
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
  if (clearMotion(from, to, clear, options.resolution))
    return resampled({from, to}, options.spacing);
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
  // Only whether a way exists matters: the search's own path, its states joined straight (each
  // motion between them was checked by the search), without the shortcuts' thousands of checks.
  if (!options.shorten) return resampled(found, options.spacing);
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
  // RRT-Connect's corners are where its trees happened to grow: cutting from points between
  // them shortens the path again (an arm that goes the long way round a rail keeps the
  // navigator's stall watchdog waiting, and it gives up on the spot). A few passes of the path
  // resampled, each arm joined to the farthest one ahead it sees straight (the distance ahead
  // doubled while the motion stays clear, then bisected).
  std::vector<ArmAngles> path = resampled(kept, options.spacing);
  for (int pass = 0; pass < kShortcutPasses; ++pass) {
    std::vector<ArmAngles> cut = {path.front()};
    for (std::size_t at = 0; at + 1 < path.size();) {
      std::size_t next = at + 1, blocked = path.size();
      for (std::size_t ahead = 2;; ahead *= 2) {
        const std::size_t j = std::min(at + ahead, path.size() - 1);
        if (!clearMotion(path[at], path[j], clear, options.resolution)) {
          blocked = j;
          break;
        }
        next = j;
        if (j == path.size() - 1) break;
      }
      while (blocked - next > 1) {  // the farthest clear one between, by bisection
        const std::size_t j = next + (blocked - next) / 2;
        (clearMotion(path[at], path[j], clear, options.resolution) ? next : blocked) = j;
      }
      cut.push_back(path[next]);
      at = next;
    }
    path = resampled(cut, options.spacing);
  }
  // The joints the obstacles did not constrain still wander as the trees grew: each joint in
  // turn straightened over the whole path, then its halves, quarters and eighths, where the arms
  // stay clear and the motions between them too.
  for (std::size_t joint = 0; joint < kArmJoints; ++joint) {
    for (std::size_t parts = 1; parts <= 8; parts *= 2) {
      const std::size_t n = path.size() - 1;
      for (std::size_t p = 0; p < parts; ++p) {
        const std::size_t a = n * p / parts, b = n * (p + 1) / parts;
        if (b <= a + 1) continue;
        std::vector<ArmAngles> straightened(path.begin() + a, path.begin() + b + 1);
        const double va = path[a].value(joint), vb = path[b].value(joint);
        for (std::size_t i = 1; i + 1 < straightened.size(); ++i)
          straightened[i].setValue(joint, va + (vb - va) * i / (straightened.size() - 1));
        bool ok = true;
        for (std::size_t i = 1; i < straightened.size() && ok; ++i)
          ok = clearMotion(straightened[i - 1], straightened[i], clear, options.resolution);
        if (ok) std::copy(straightened.begin(), straightened.end(), path.begin() + a);
      }
    }
  }
  return resampled(path, options.spacing);
}

}  // namespace mkp::arm_path
