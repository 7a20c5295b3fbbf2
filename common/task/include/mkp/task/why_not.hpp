#pragma once
// Why a target is not seen, and the smallest change that would let the manikin see it (issue 26).
//
// Asked of the scene, not of the last pose: the navigator's candidate viewing spots round the
// target (mkp/task/viewing_spots.hpp, the spots its plan tries) are each tested with the task
// model, and
//   * the parts that hide the target are the obstacles in the vision cone (at its narrowest,
//     TaskModel::coneObstacles) from those spots, ranked by how many spots each one blocks;
//   * each change is a pose found for the changed scene and then CHECKED by the solve predicate
//     (task::evaluate, all conditions but stillness: collision-free, target visible, gaze in the
//     cone, head within limits) on a model of the scene so changed:
//       remove_part   one part taken out (the most blocking ones first);
//       step          a platform of that height under the feet (0.8 x 0.8 m, its top the soles);
//       neck_extension / neck_flexion / neck_rotation / neck_bend
//                     the head's angle it would take beyond the scene's joint limit;
//       opening       the opening of a sheet (a hatch, a trap, a skin) grown along the line of
//                     sight until the cone passes: its length along the sight then;
//       viewing_spot  none: the unchanged scene has a pose that sees it (the agents missed it).
//     Which manikin of a family sees it is the study's to say (it ran them all).
// A check builds a model of the obstacles near the pose only (those whose box meets the box of
// the body and the cone): the predicate at that pose cannot see the others, so the answer is
// the whole scene's, at a fraction of the cost of rebuilding a million-triangle model.
//
// Bounded in time: `budget_s` (default 3 s) over the whole analysis; past it the phases left are
// skipped and `truncated` says so. Cost (Release, the 2-core VM): 0.17 s on the bundled
// aircraft_trap's hidden frame_bracket (1232 spots, a full cone query each, then 20 step heights'
// early-exit cone queries and a dozen local models); 0.46 s on scenes/lower_fuselage.json (1.14 M
// triangles, harness_W1's clamp behind the skin: 1024 spots); 0.07-0.25 s on the test scenes. The
// cone queries grow with the crossing pairs, not with the scene (collision_line.hpp), and the
// opening's march looks only at the triangles near the sheet, bucketed; `progress` names each
// phase as it begins, for a log.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mkp/scene/scene.hpp"
#include "mkp/state/state.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::task {

struct WhyNotOptions {
  double cell = 0.10;                // m, the viewing spots' grid (the navigator's default)
  double budget_s = 3.0;             // s, the whole analysis
  std::size_t parts_to_try = 5;      // blocking parts whose removal is checked, most blocking first
  std::size_t spots_per_change = 4;  // poses checked per candidate change
  double step_max = 1.0;             // m, highest platform tried
  double step_increment = 0.05;      // m
  double opening_max = 3.0;          // m, longest opening tried along the sight
  /// Called with a phase name and the seconds spent so far, when a phase begins (progress).
  std::function<void(const std::string&, double)> progress;
};

struct BlockingPart {
  std::string name;
  std::uint32_t obstacle = 0;
  std::size_t spots_blocked = 0;  // of the candidate spots, those whose cone it crosses
};

struct WhyNotChange {
  std::string kind;  // remove_part, step, neck_*, opening, viewing_spot (see the file comment)
  std::string part;  // the part concerned (remove_part, opening), else empty
  std::optional<double> value;  // step m, neck deg, opening m; none for remove_part/viewing_spot
  std::string unit;             // "m", "deg" or empty
  std::string text;             // one phrase for people
  bb::DynamicState pose;        // the pose the predicate accepted (x, y, z, theta, head, eps)
  bool checked = false;         // the solve predicate accepted `pose` in the changed scene
  /// Opening only: the cut, a rectangle in the floor plane across the sheet (centre, the unit
  /// direction of its length, length and width, m).
  Eigen::Vector2d cut_centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d cut_axis = Eigen::Vector2d::UnitX();
  double cut_length = 0.0, cut_width = 0.0;
};

struct WhyNot {
  std::size_t spots = 0;                     // candidate viewing spots tested
  std::size_t spots_seeing = 0;              // of them, those where the unchanged scene solves
  std::vector<BlockingPart> blocking_parts;  // most blocking first
  std::vector<WhyNotChange> changes;         // checked ones only, in the order of the file comment
  /// When `changes` is empty: that none of the changes tried gives a view (names them).
  std::string none;
  bool truncated = false;  // the time budget ran out before every phase ran
  double seconds = 0.0;
};

/// The analysis for the target of `s` (its target point, radius and trunk z). `scene` must be
/// the scene `model` was built from (its obstacles in the same order). Throws
/// std::invalid_argument when the obstacle counts differ.
[[nodiscard]] WhyNot whyNot(const scene::Scene& scene, const TaskModel& model,
                            const bb::DynamicState& s, const WhyNotOptions& options = {});

/// The scene with obstacle `part` removed, for a check from outside (tests): a copy.
[[nodiscard]] scene::Scene withoutPart(const scene::Scene& scene, std::size_t part);
/// The scene with a platform of height `height` under the feet at (x, y) (floor at `z0`).
[[nodiscard]] scene::Scene withPlatform(const scene::Scene& scene, const Eigen::Vector2d& xy,
                                        double z0, double height);
/// The scene with the rectangle of an opening change cut out of obstacle `part`.
[[nodiscard]] scene::Scene withOpening(const scene::Scene& scene, std::size_t part,
                                       const WhyNotChange& opening);
/// The solve predicate but stillness for `pose` in `scene` (a model of its obstacles near the
/// pose, see the file comment): what `checked` means.
[[nodiscard]] bool solvesIn(const scene::Scene& scene, const bb::DynamicState& pose);

}  // namespace mkp::task
