#pragma once
// The manikin's clearance, for the master's automatic Δ_pos (Bidault et al. set Δ_pos to "the
// scale of the environment"; where the manikin stands clear of everything a larger step is as
// safe as the paper's fixed one near obstacles, and the walk takes fewer ticks).
//
// The clearance at a state is a lower bound of the distance between the manikin's rotation
// envelope (task::rotationEnvelope, here with the head at every corner of its joint limits too, so
// that the body lies inside it at any heading and head angles) at the trunk's position and the
// obstacles that are not supports under its feet. A support is an obstacle lying wholly below the
// envelope's bottom (the soles plus the support tolerance): the floors, platforms and floor panels
// the manikin stands on. A horizontal step cannot meet one, and they would otherwise hold the
// clearance at the 1 cm of the support tolerance wherever the manikin stands on a floor; the
// master does not scale steps in z for that reason.
//
// The bound is the widest of kClearanceLevels at which the envelope, widened sideways and upward
// by it, is free of those obstacles (crossing or containment): boolean tests of the envelope as
// prisms (collision::PrismStack, 1-2 us each in the bench rooms), where a distance query costs
// several times a whole tick. So a translation of the trunk shorter than the clearance, with any
// turn of the trunk and any head angles, keeps every member off every obstacle but the supports.
//
// Deterministic in the state: every answer is the one a fresh search gives (or, above `enough`,
// one the master cannot tell from it), so that a resumed server and the in-process replica
// compute the same steps. What it keeps only saves tests: the last answer for the position it was
// computed at (the trunk stands still on many ticks); where the last search ran and the widest
// level free there, since a level moved sideways by less than its slack to a wider one lies inside
// that one (the sections are the same polygon, widened), so a few millimetres' walk is answered
// without a test; and which obstacles are supports, found again when the trunk's height changes
// (the queries skip them: no copy of the environment is built). Not thread-safe (one per tick
// loop).
#include <array>
#include <limits>
#include <memory>

#include "mkp/state/state.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::task {

/// m, the widths tested (doubling: the bound is within a factor 2 of the envelope's distance).
inline constexpr std::array<double, 8> kClearanceLevels = {0.01, 0.02, 0.04, 0.08,
                                                           0.16, 0.32, 0.64, 1.28};

class Clearance {
 public:
  explicit Clearance(std::shared_ptr<const TaskModel> model);
  ~Clearance();
  Clearance(Clearance&&) noexcept;
  Clearance& operator=(Clearance&&) noexcept;

  /// Metres: 0 when the envelope widened by the narrowest level meets an obstacle, else the
  /// widest free level; +infinity when only supports (or nothing) are there. Where the widest
  /// free level is at least `enough`, any free level of at least `enough` (the tests stop at the
  /// first such level: the master says how much it can use, master::clearanceEnough).
  [[nodiscard]] double at(const bb::DynamicState& s,
                          double enough = std::numeric_limits<double>::infinity());

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mkp::task
