#pragma once
// What NavigatorCore::plan remembers between calls (navigator_plan.cpp): the envelope's grid, the
// last plans, the candidates' verdicts and a narrow-place search under way. Internal to the
// navigator's sources.
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "mkp/task/reach_spots.hpp"
#include "navigator_core.hpp"
#include "navigator_narrow.hpp"

namespace mkp::agents {

namespace nav {
inline constexpr std::size_t kPostureClasses = 4;  // stand, stoop, squat, kneel (manikin::Posture)
}  // namespace nav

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
    double walk_in = 0;           // that way's walk-in distance (m)
    // The pose, until `way` is known; apart, as most candidates hold none (inline, four poses
    // made each map node 5 kB, and thousands of fresh nodes cost a page fault each).
    std::unique_ptr<const task::ReachPose> pose;
  };
  // Keyed by (x, y, θ, task::ArmSlide).
  std::map<std::array<double, 4>, std::array<ReachAt, nav::kPostureClasses>> reach_at;
  // The class the posture agent takes at a candidate (x, y, θ): reachPoseAt with no class and
  // the arm's slide; -1: none holds. Asked in the navigator's last resort only.
  std::map<std::array<double, 3>, std::int8_t> agents_class;
  std::unique_ptr<Narrow> narrow;  // a narrow-place search under way, for the inputs below
  std::vector<Narrow::Goal> narrow_reach_goals;  // its goals when they are reach spots
  std::vector<double> narrow_key;
};

}  // namespace mkp::agents
