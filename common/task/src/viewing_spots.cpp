#include "mkp/task/viewing_spots.hpp"

#include <array>

#include "mkp/comfort/comfort.hpp"

namespace mkp::task {

namespace {
constexpr std::size_t kMaxGridCells = std::size_t{400} * 400;
constexpr int kLimitDirections = 72;        // rays for the candidates at the head's pitch limit
constexpr double kLimitResolution = 0.002;  // m, bisection of the pitch limit along a ray
// A spot past a head limit is a last-resort candidate when the head held at the limit leaves the
// gaze within this fraction of cone_min of the target: head orientation steps back only beyond
// half the cone's half-angle, so the manikin stays there.
constexpr double kAtLimitGaze = 0.5;
// The last resort's rays: its band is narrow across too (between the hatch's edges).
constexpr int kAtLimitDirections = 720;
constexpr std::array<double, 5> kAtLimitSteps = {0.0, 0.005, 0.01, 0.015, 0.02};  // m

/// `s` with its head angles brought within the model's joint limits.
bb::DynamicState heldAtLimits(const TaskModel& model, bb::DynamicState s) {
  const auto& l = model.params().head_limits;
  s.alpha = std::clamp(s.alpha, l.alpha_min, l.alpha_max);
  s.beta = std::clamp(s.beta, l.beta_min, l.beta_max);
  s.theta_b = std::clamp(s.theta_b, l.theta_min, l.theta_max);
  return s;
}
}  // namespace

FloorGrid floorGridFor(const TaskModel& model, const Eigen::Vector2d& start,
                       const Eigen::Vector2d& target_xy, double cell) {
  Eigen::Vector2d lo = start.cwiseMin(target_xy), hi = start.cwiseMax(target_xy);
  if (const Eigen::AlignedBox3d box = model.environment().box(); !box.isEmpty()) {
    lo = lo.cwiseMin(box.min().head<2>());
    hi = hi.cwiseMax(box.max().head<2>());
  }
  lo -= Eigen::Vector2d::Constant(1.0);
  hi += Eigen::Vector2d::Constant(1.0);
  double c = cell;
  while (((hi.x() - lo.x()) / c + 1) * ((hi.y() - lo.y()) / c + 1) >
         static_cast<double>(kMaxGridCells))
    c *= 1.25;  // a very large scene: coarser cells
  FloorGrid grid;
  grid.lo = lo;
  grid.hi = hi;
  grid.c = c;
  grid.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / c)) + 1;
  grid.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / c)) + 1;
  return grid;
}

std::vector<ViewingSpot> viewingSpots(const TaskModel& model, const bb::DynamicState& s,
                                      const FloorGrid& grid, const ViewingBand& band,
                                      const ViewingSpotQuery& query) {
  const auto& p = model.params();
  const Eigen::Vector3d G = targetOf(s);
  const Eigen::Vector2d g(G.x(), G.y());
  const double eye_height = model.manikin().p_WE({0, 0, 0, s.z}, {}).z();
  const double h = G.z() - eye_height;
  const double reach = std::sqrt(std::max(band.max * band.max - h * h, 0.0)) + 0.3;
  const comfort::HeadRanges ranges = headRanges(p.head_limits);
  const bool at_limit = query.aim == HeadAim::kHeldAtLimits;
  std::vector<ViewingSpot> out;
  auto consider = [&](const Eigen::Vector2d& q, std::int64_t at_cell) {
    if ((q - g).norm() > reach) return;
    if (q.x() < grid.lo.x() || q.y() < grid.lo.y() || q.x() > grid.hi.x() || q.y() > grid.hi.y())
      return;
    for (const auto& b : query.banned) {
      if ((q - b).norm() < query.ban_radius) return;
    }
    bb::DynamicState aimed = facingTarget(model, s, q.x(), q.y());
    const bool within = headWithinLimits(model, aimed);
    if (!within && query.aim != HeadAim::kAnyAim) {
      if (!at_limit) return;
      aimed = heldAtLimits(model, aimed);
      if (!(gazeError(model, aimed) <= kAtLimitGaze * p.cone_min)) return;
    }
    const double d_eye = (G - model.eye(aimed)).norm();
    if (!band.holds(d_eye)) return;
    ViewingSpot k;
    k.p = q;
    k.cell = at_cell;
    k.theta = aimed.theta;
    k.alpha = aimed.alpha;
    k.beta = aimed.beta;
    k.theta_b = aimed.theta_b;
    k.within_limits = within;
    k.iso = comfort::rankPosture(headAngles(aimed), ranges).iso;
    k.dist = (q - query.start).norm();
    out.push_back(k);
  };
  const auto [gi, gj] = grid.cellOf(g);
  const int span = static_cast<int>(std::ceil(reach / grid.c));
  for (int j = std::max(0, gj - span); j <= std::min(grid.ny - 1, gj + span); ++j) {
    for (int i = std::max(0, gi - span); i <= std::min(grid.nx - 1, gi + span); ++i)
      consider(grid.centre(i, j), static_cast<std::int64_t>(grid.index(i, j)));
  }
  // Where the head's pitch limit sets the nearest view (a target above the eyes, seen through
  // an overhead opening), the views can lie in a band narrower than a cell between that limit
  // and an edge that hides the target further out; the grid would step over it. So, in every
  // direction from the target, the spot just outside the pitch limit is a candidate too.
  auto aimable = [&](double r, const Eigen::Vector2d& dir) {
    const Eigen::Vector2d q = g + r * dir;
    return headWithinLimits(model, facingTarget(model, s, q.x(), q.y()));
  };
  const int rays = at_limit ? kAtLimitDirections : kLimitDirections;
  for (int k = 0; k < rays; ++k) {
    const double phi = 2 * M_PI * k / rays;
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
    double near = 0.05, far = reach;
    if (aimable(near, dir) || !aimable(far, dir)) continue;  // no limit crossed on this ray
    while (far - near > kLimitResolution) {
      const double mid = 0.5 * (near + far);
      (aimable(mid, dir) ? far : near) = mid;
    }
    consider(g + (far + kLimitResolution) * dir, -1);
    // The last resort's spots just inside the limit: the views there are a band a few
    // centimetres wide (half a degree of pitch), which the grid steps over too.
    if (at_limit) {
      for (const double in : kAtLimitSteps) consider(g + (near - in) * dir, -1);
    }
  }
  std::sort(out.begin(), out.end(), [](const ViewingSpot& a, const ViewingSpot& b) {
    if (a.iso != b.iso) return a.iso < b.iso;
    if (a.dist != b.dist) return a.dist < b.dist;
    return a.p.x() != b.p.x() ? a.p.x() < b.p.x() : a.p.y() < b.p.y();
  });
  return out;
}

std::optional<ViewingBand> bandBeyondPitchLimit(const TaskModel& model, const bb::DynamicState& s,
                                                const ViewingBand& band) {
  const auto& p = model.params();
  const double eye_height = model.manikin().p_WE({0, 0, 0, s.z}, {}).z();
  const double h = targetOf(s).z() - eye_height;
  const auto& l = p.head_limits;
  const double limit = h > 0 ? -l.alpha_min : l.alpha_max;
  if (!(limit > 1e-3 && limit < M_PI / 2 - 1e-3)) return std::nullopt;
  const double moved = std::abs(h) / std::sin(limit) + (p.viewing_max - p.viewing_min);
  if (!(moved > band.max)) return std::nullopt;
  ViewingBand out = band;
  out.max = moved;
  return out;
}

std::vector<ViewingSpot> viewingSpotsForTask(const TaskModel& model, const bb::DynamicState& s,
                                             const FloorGrid& grid, const ViewingSpotQuery& query,
                                             ViewingBand* band_used, bool* beyond) {
  ViewingBand band = taskViewingBand(model.params());
  std::vector<ViewingSpot> spots = viewingSpots(model, s, grid, band, query);
  bool moved_out = false;
  if (spots.empty()) {
    if (const auto moved = bandBeyondPitchLimit(model, s, band)) {
      band = *moved;
      spots = viewingSpots(model, s, grid, band, query);
      moved_out = !spots.empty();
    }
  }
  if (band_used) *band_used = band;
  if (beyond) *beyond = moved_out;
  return spots;
}

}  // namespace mkp::task
