#pragma once
// Candidate viewing spots round a target: where the manikin could stand, facing the target with
// the head aimed at it, to see it. The navigator plans its route to the first of them that the
// solve predicate accepts (agents/navigator/navigator_core.hpp, step 1); the why-not analysis
// (mkp/task/why_not.hpp) asks what hides the target from all of them. Both take the same spots
// from here, so that "no viewing spot" means the same thing in the plan and in the report.
//
// The spots: the centres of a floor grid's cells within reach of the viewing band round the
// target's floor point, and, on each of 72 rays from that point, the spot 2 mm beyond the head's
// pitch limit (under an overhead opening the views can lie in a band narrower than a cell,
// between that limit and the edge that hides the target further out). Each spot keeps the trunk
// heading and head angles of task::facingTarget, and is ranked by the ISO 11226 class of that
// head posture (mkp::comfort::rankPosture), then by its distance from a start point.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "mkp/state/state.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::task {

/// A floor grid: cell (i, j) centred at lo + c (i, j), indexed row by row. `hi` is the far corner
/// of the box it was made for (spots beyond it are not candidates).
struct FloorGrid {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();
  double c = 0.1;
  int nx = 0, ny = 0;
  Eigen::Vector2d hi = Eigen::Vector2d::Zero();
  [[nodiscard]] Eigen::Vector2d centre(int i, int j) const {
    return {lo.x() + i * c, lo.y() + j * c};
  }
  [[nodiscard]] Eigen::Vector2d centre(std::size_t cell) const {
    return centre(static_cast<int>(cell % static_cast<std::size_t>(nx)),
                  static_cast<int>(cell / static_cast<std::size_t>(nx)));
  }
  [[nodiscard]] std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
  }
  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  }
  [[nodiscard]] std::pair<int, int> cellOf(const Eigen::Vector2d& q) const {
    return {std::clamp(static_cast<int>(std::lround((q.x() - lo.x()) / c)), 0, nx - 1),
            std::clamp(static_cast<int>(std::lround((q.y() - lo.y()) / c)), 0, ny - 1)};
  }
};

/// The grid over the environment's floor box together with `start` and the target's floor point
/// `target_xy`, one metre of margin, cells of `cell` metres (coarser for a very large scene: at
/// most 400 x 400 cells).
[[nodiscard]] FloorGrid floorGridFor(const TaskModel& model, const Eigen::Vector2d& start,
                                     const Eigen::Vector2d& target_xy, double cell);

/// The eye-target distances viewing spots are sought within: the task's, or moved out beyond it
/// where the neck cannot aim from within (bandBeyondPitchLimit).
struct ViewingBand {
  double min = 0.0, max = 0.0;
  [[nodiscard]] bool holds(double d_eye) const { return d_eye >= min && d_eye <= max; }
};
[[nodiscard]] inline ViewingBand taskViewingBand(const TaskParams& p) {
  ViewingBand band;
  band.min = p.viewing_min;
  band.max = p.viewing_max;
  return band;
}

/// A candidate viewing spot: standing at p facing the target, the head aimed at it (kept small,
/// there are thousands).
struct ViewingSpot {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  std::int64_t cell = -1;  // the grid cell p is the centre of; -1 off the grid's centres
  double theta = 0, alpha = 0, beta = 0, theta_b = 0;
  int iso = 0;                // ISO 11226 class of the head posture, 0 best
  double dist = 0.0;          // m, from the start point
  bool within_limits = true;  // the head's aim is within its joint limits
  /// `s` standing there, the head aimed, the cone at half-angle `eps`.
  [[nodiscard]] bb::DynamicState aimed(const bb::DynamicState& s, double eps) const {
    bb::DynamicState at = s;
    at.x = p.x();
    at.y = p.y();
    at.theta = theta;
    at.alpha = alpha;
    at.beta = beta;
    at.theta_b = theta_b;
    at.eps = eps;
    return at;
  }
};

/// How the head's aim at a spot is taken against its joint limits.
enum class HeadAim {
  kWithinLimits,  // only spots the head can aim from within its limits
  /// Also spots just past a limit, the head held at it, when the gaze is then within half the
  /// narrowest cone of the target (the navigator's last resort).
  kHeldAtLimits,
  kAnyAim,  // every spot, the aim as it is (within_limits says which): what the neck would need
};

struct ViewingSpotQuery {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // spots are ranked by their distance from it
  HeadAim aim = HeadAim::kWithinLimits;
  std::vector<Eigen::Vector2d> banned;  // spots within ban_radius of these are skipped
  double ban_radius = 0.0;
};

/// The candidate spots for the target of `s` (its trunk z, target and radius), sorted: ISO class,
/// then distance from the start, then position. Pure; cost: a facingTarget per grid cell within
/// reach and a bisection per ray, no collision query.
[[nodiscard]] std::vector<ViewingSpot> viewingSpots(const TaskModel& model,
                                                    const bb::DynamicState& s,
                                                    const FloorGrid& grid, const ViewingBand& band,
                                                    const ViewingSpotQuery& query);

/// The neck's pitch limit can keep every aim farther than the band (a target high above the
/// eyes needs |h| / sin(limit) of eye distance at least): the band moved out to begin there, its
/// width kept; std::nullopt when that would not move it out.
[[nodiscard]] std::optional<ViewingBand> bandBeyondPitchLimit(const TaskModel& model,
                                                              const bb::DynamicState& s,
                                                              const ViewingBand& band);

/// The spots of the navigator's plan (step 1) for `s`: within the task's band, else within the
/// band moved beyond the pitch limit; `beyond` (if given) says whether it was moved.
[[nodiscard]] std::vector<ViewingSpot> viewingSpotsForTask(
    const TaskModel& model, const bb::DynamicState& s, const FloorGrid& grid,
    const ViewingSpotQuery& query, ViewingBand* band_used = nullptr, bool* beyond = nullptr);

}  // namespace mkp::task
