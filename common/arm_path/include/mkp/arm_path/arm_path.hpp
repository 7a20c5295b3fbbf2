#pragma once
// An arm's path in joint space between two clear arms, for when the direct ways (straight, or
// raised with the elbow folded) meet something: a hand raised to a hole over a stooped body, an
// arm brought round the side of a panel.
//
// RRT-Connect (OMPL) in the 7 arm joints within manikin::armLimits, then shortcut and resampled.
// Deterministic: the sampler is seeded from the query itself and the search stops after a
// number of validity checks, not after a time, so the navigator (which asks whether a way
// exists) and the reach agent (which follows it), each in its own process, find the same path.
#include <cstddef>
#include <functional>
#include <vector>

#include "mkp/manikin/manikin.hpp"

namespace mkp::arm_path {

struct Options {
  std::size_t max_checks = 3000;  // validity checks before the search gives up
  double resolution = 0.03;       // rad (joint-space distance) between the checks along a motion
  double spacing = 0.05;          // rad between the arms of the path returned
  /// Shorten the path found (passes of shortcuts, each joint straightened: several thousand
  /// checks more); false where only whether a path exists matters.
  bool shorten = true;
};

/// Whether an arm is clear (the caller's collision test; the joint limits are held already).
using Clear = std::function<bool(const manikin::ArmAngles&)>;

/// The arms from `from` to `to`, both included, `spacing` apart or less, every arm and the
/// motion between neighbours checked at `resolution`; empty when either end is not clear or
/// none is found within `max_checks`.
[[nodiscard]] std::vector<manikin::ArmAngles> plan(const manikin::ArmAngles& from,
                                                   const manikin::ArmAngles& to, const Clear& clear,
                                                   const Options& options = {});

}  // namespace mkp::arm_path
