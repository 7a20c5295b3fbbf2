#include "mkp/task/why_not.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include "mkp/task/viewing_spots.hpp"

namespace mkp::task {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kPlatformSide = 0.8;      // m, a step's footprint
constexpr double kBodyReach = 1.2;         // m, round the trunk axis: the arms held out
constexpr double kOpeningStep = 0.01;      // m, marching along the sheet
constexpr double kSheetBand = 0.05;        // m, what covers the sheet's plane at a point
constexpr double kCutMargin = 0.03;        // m, each side of the cone's footprint
constexpr int kOpeningDirections = 16;     // floor directions an opening is sought along
constexpr std::size_t kOpeningSpots = 24;  // spots an opening is measured from, best first
constexpr std::size_t kMaxRemovals = 3;    // parts each of whose removal alone gives a view
constexpr int kAimPasses = 20;             // fixed-point passes of a head aimed far off level

Eigen::AlignedBox3d boxOf(const mesh::TriMesh& m) {
  Eigen::AlignedBox3d b;
  for (const auto& v : m.vertices) b.extend(v);
  return b;
}

/// The box the solve predicate at `pose` can see: the body (its trunk axis, arms' reach, soles
/// to above the head) and the cone (eye to target, widened by its radius and the target's).
Eigen::AlignedBox3d predicateBox(const scene::Scene& scene, const bb::DynamicState& pose) {
  const manikin::Manikin man(scene.manikin.stature);
  Eigen::AlignedBox3d b;
  b.extend(Eigen::Vector3d(pose.x - kBodyReach, pose.y - kBodyReach, pose.z - 0.05));
  b.extend(Eigen::Vector3d(pose.x + kBodyReach, pose.y + kBodyReach,
                           pose.z + 1.2 * scene.manikin.stature));
  const Eigen::Vector3d E = man.p_WE(trunkPose(pose), headAngles(pose));
  const Eigen::Vector3d G = targetOf(pose);
  const double eps = std::max(pose.eps, scene.cone.min_rad);
  const double widen = (G - E).norm() * std::tan(std::min(eps, 1.5)) + pose.target_radius + 0.05;
  for (const Eigen::Vector3d& p : {E, G}) {
    b.extend(p - Eigen::Vector3d::Constant(widen));
    b.extend(p + Eigen::Vector3d::Constant(widen));
  }
  return b;
}

/// The obstacles of `scene` whose box meets `region`, in a scene otherwise the same.
scene::Scene near(const scene::Scene& scene, const Eigen::AlignedBox3d& region) {
  scene::Scene out;
  out.name = scene.name;
  out.manikin = scene.manikin;
  out.cone = scene.cone;
  out.target_W = scene.target_W;
  out.target_radius = scene.target_radius;
  out.viewing_min = scene.viewing_min;
  out.viewing_max = scene.viewing_max;
  out.standing_distance = scene.standing_distance;
  for (const auto& o : scene.obstacles) {
    if (!o.mesh_W.empty() && boxOf(o.mesh_W).intersects(region)) out.obstacles.push_back(o);
  }
  if (out.obstacles.empty()) {
    // A task model needs an environment: one small triangle a kilometre under the floor, which
    // no pose can meet, stands for "nothing near".
    scene::Obstacle none;
    none.name = "nothing_near";
    none.kind = "mesh";
    none.mesh_W.vertices = {{0, 0, -1000}, {0.01, 0, -1000}, {0, 0.01, -1000}};
    none.mesh_W.triangles = {{0, 1, 2}};
    none.solid = false;
    scene::classify(none);
    out.obstacles.push_back(std::move(none));
  }
  return out;
}

/// Sutherland-Hodgman of a convex polygon against a.x >= c (a in the floor plane).
std::vector<Eigen::Vector3d> clipHalf(const std::vector<Eigen::Vector3d>& poly,
                                      const Eigen::Vector2d& a, double c) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& p = poly[i];
    const Eigen::Vector3d& q = poly[(i + 1) % poly.size()];
    const double dp = a.dot(p.head<2>()) - c, dq = a.dot(q.head<2>()) - c;
    if (dp >= 0) out.push_back(p);
    if ((dp >= 0) != (dq >= 0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
  }
  return out;
}

struct Spot {
  ViewingSpot spot;
  std::vector<std::uint32_t> blockers;  // the cone's obstacles there
};

/// What covers a sheet's plane round a point, for marching along it: the triangles (of every
/// obstacle) over a square round the point that reach the plane's band, bucketed on a 2-D grid so
/// that a query tests the few over its cell, not the scene's million.
class SheetCover {
 public:
  SheetCover(const collision::CollisionEnvironment& env, const Eigen::Vector3d& centre,
             double half_side)
      : lo_(centre.head<2>() - Eigen::Vector2d::Constant(half_side)),
        z_(centre.z()),
        n_(static_cast<int>(std::ceil(2 * half_side / kBucket))),
        buckets_(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_)) {
    for (std::size_t i = 0; i < env.triangleCount(); ++i) {
      const auto t = env.triangle(i);
      const std::array<Eigen::Vector3d, 3> v = {env.vertex(t[0]), env.vertex(t[1]),
                                                env.vertex(t[2])};
      const double zlo = std::min({v[0].z(), v[1].z(), v[2].z()});
      const double zhi = std::max({v[0].z(), v[1].z(), v[2].z()});
      if (zhi < z_ - kSheetBand || zlo > z_ + kSheetBand) continue;
      Eigen::AlignedBox2d box;
      for (const auto& p : v) box.extend(p.head<2>());
      const auto [i0, j0] = cellOf(box.min());
      const auto [i1, j1] = cellOf(box.max());
      if (i1 < 0 || j1 < 0 || i0 >= n_ || j0 >= n_) continue;
      const auto index = static_cast<std::uint32_t>(triangles_.size());
      triangles_.push_back(v);
      for (int j = std::max(j0, 0); j <= std::min(j1, n_ - 1); ++j)
        for (int i = std::max(i0, 0); i <= std::min(i1, n_ - 1); ++i)
          buckets_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_) +
                   static_cast<std::size_t>(i)]
              .push_back(index);
    }
  }
  /// Some triangle lies over floor point q within kSheetBand of the plane's height.
  [[nodiscard]] bool covered(const Eigen::Vector2d& q) const {
    const auto [i, j] = cellOf(q);
    if (i < 0 || j < 0 || i >= n_ || j >= n_) return false;
    const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
      return u.x() * v.y() - u.y() * v.x();
    };
    for (const auto k : buckets_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_) +
                                 static_cast<std::size_t>(i)]) {
      const auto& t = triangles_[k];
      const Eigen::Vector2d a = t[0].head<2>(), b = t[1].head<2>(), c = t[2].head<2>();
      const double area = cross(b - a, c - a);
      if (std::abs(area) < 1e-14) continue;
      // q - a = l0 (b - a) + l1 (c - a)
      const double l0 = cross(q - a, c - a) / area;
      const double l1 = cross(b - a, q - a) / area;
      if (l0 < 0 || l1 < 0 || l0 + l1 > 1) continue;
      const double zq = t[0].z() + l0 * (t[1].z() - t[0].z()) + l1 * (t[2].z() - t[0].z());
      if (std::abs(zq - z_) <= kSheetBand) return true;
    }
    return false;
  }

 private:
  static constexpr double kBucket = 0.05;  // m
  [[nodiscard]] std::pair<int, int> cellOf(const Eigen::Vector2d& q) const {
    return {static_cast<int>(std::floor((q.x() - lo_.x()) / kBucket)),
            static_cast<int>(std::floor((q.y() - lo_.y()) / kBucket))};
  }
  Eigen::Vector2d lo_;
  double z_;
  int n_;
  std::vector<std::array<Eigen::Vector3d, 3>> triangles_;
  std::vector<std::vector<std::uint32_t>> buckets_;
};

class Analysis {
 public:
  Analysis(const scene::Scene& scene, const TaskModel& model, const bb::DynamicState& s,
           const WhyNotOptions& options)
      : scene_(scene), model_(model), s_(s), options_(options), began_(Clock::now()) {
    if (scene.obstacles.size() != model.obstacleCount()) {
      throw std::invalid_argument(
          fmt::format("why-not: the scene has {} obstacles, its task model {}",
                      scene.obstacles.size(), model.obstacleCount()));
    }
    const Eigen::Vector3d G = targetOf(s);
    grid_ = floorGridFor(model, Eigen::Vector2d(s.x, s.y), G.head<2>(), options.cell);
    query_.start = Eigen::Vector2d(s.x, s.y);
  }

  WhyNot run() {
    phase("blocking parts");
    rankBlockers();
    if (out_.spots_seeing == 0) {
      if (phase("remove a part")) removeParts();
      if (phase("step")) step();
      if (phase("neck")) neck();
      if (phase("opening")) opening();
    }
    if (out_.changes.empty()) {
      out_.none = out_.spots == 0
                      ? "no candidate viewing spot within the task's viewing distance"
                      : "no change among removing one part, a step up to " +
                            fmt::format("{:.2f}", options_.step_max) +
                            " m, the neck beyond its limits and a larger opening gives a view";
      if (out_.truncated) out_.none += " (the time budget ran out before every change was tried)";
    }
    out_.seconds = elapsed();
    return out_;
  }

 private:
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - began_).count(); }
  bool overBudget() {
    if (elapsed() > options_.budget_s) out_.truncated = true;
    return out_.truncated;
  }
  /// Announces a phase; false when the budget is spent.
  bool phase(const std::string& name) {
    if (overBudget()) return false;
    if (options_.progress) options_.progress(name, elapsed());
    return true;
  }
  [[nodiscard]] double coneMin() const { return model_.params().cone_min; }
  /// The gaze of `at` within the narrowest cone: facingTarget's two passes leave it off the
  /// target where the eye stands almost under it, and no change mends that.
  [[nodiscard]] bool aimedAt(const bb::DynamicState& at) const {
    return gazeError(model_, at) <= coneMin();
  }
  /// The target seen from `at` with nothing in the way of the cone nor of the body: what a
  /// change of the manikin (its height, its neck) needs of the unchanged scene.
  [[nodiscard]] bool seenFreely(const bb::DynamicState& at) const {
    return aimedAt(at) && !model_.coneBlocked(model_.cone(at, coneMin())) &&
           model_.collisionFree(at);
  }
  /// The body at `at` meets no obstacle but `part` (changing that part may free it): the spots
  /// worth a check of a change to `part`, the others failing on the body whatever the change.
  [[nodiscard]] bool bodyFreeBut(const bb::DynamicState& at, std::uint32_t part) const {
    if (model_.collisionFree(at)) return true;
    for (const auto& m : model_.memberCollisions(at)) {
      for (auto o : m.obstacles)
        if (o != part) return false;
    }
    return true;
  }

  void rankBlockers() {
    const std::vector<ViewingSpot> spots = viewingSpotsForTask(model_, s_, grid_, query_);
    std::map<std::uint32_t, std::size_t> count;
    for (const auto& k : spots) {
      if (overBudget()) break;
      const bb::DynamicState at = k.aimed(s_, coneMin());
      Spot sp{k, model_.coneObstacles(model_.cone(at, coneMin()))};
      ++out_.spots;
      for (auto o : sp.blockers) ++count[o];
      if (sp.blockers.empty() && gazeError(model_, at) <= coneMin() &&
          !model_.coneBlocked(model_.cone(at, coneMin())) && model_.collisionFree(at)) {
        if (out_.spots_seeing++ == 0) {
          WhyNotChange c;
          c.kind = "viewing_spot";
          c.text = fmt::format(
              "nothing: the target is seen standing at ({:.2f}, {:.2f}); the agents did not get "
              "there",
              k.p.x(), k.p.y());
          c.pose = at;
          // The scene is unchanged: the session's model answers without a copy of it.
          c.checked = evaluate(model_, at, 0, false).solved;
          if (c.checked) out_.changes.push_back(c);
        }
      }
      spots_.push_back(std::move(sp));
    }
    for (const auto& [o, n] : count) {
      BlockingPart b;
      b.name = model_.obstacleName(o);
      b.obstacle = o;
      b.spots_blocked = n;
      out_.blocking_parts.push_back(b);
    }
    std::stable_sort(out_.blocking_parts.begin(), out_.blocking_parts.end(),
                     [](const BlockingPart& a, const BlockingPart& b) {
                       return a.spots_blocked > b.spots_blocked;
                     });
  }

  void removeParts() {
    std::size_t found = 0;
    for (std::size_t r = 0; r < out_.blocking_parts.size() && r < options_.parts_to_try; ++r) {
      const std::uint32_t part = out_.blocking_parts[r].obstacle;
      const scene::Scene without = withoutPart(scene_, part);
      std::size_t tried = 0;
      bool opens = false;
      for (const auto& sp : spots_) {
        if (overBudget() || tried >= options_.spots_per_change) break;
        if (sp.blockers.size() != 1 || sp.blockers[0] != part) continue;
        const bb::DynamicState at = sp.spot.aimed(s_, coneMin());
        if (!aimedAt(at) || !bodyFreeBut(at, part)) continue;
        ++tried;
        if (!solvesIn(without, at)) continue;
        WhyNotChange c;
        c.kind = "remove_part";
        c.part = model_.obstacleName(part);
        c.text = fmt::format("remove {}: seen from ({:.2f}, {:.2f})", c.part, at.x, at.y);
        c.pose = at;
        c.checked = true;
        out_.changes.push_back(c);
        opens = true;
        break;  // this part does; the next one
      }
      if (opens && ++found >= kMaxRemovals) return;
    }
  }

  void step() {
    const int steps =
        static_cast<int>(std::floor(options_.step_max / options_.step_increment + 1e-9));
    for (int k = 1; k <= steps; ++k) {
      const double h = k * options_.step_increment;
      bb::DynamicState raised = s_;
      raised.z = s_.z + h;
      std::size_t tried = 0;
      for (const auto& spot : viewingSpotsForTask(model_, raised, grid_, query_)) {
        if (overBudget()) return;
        const bb::DynamicState at = spot.aimed(raised, coneMin());
        if (!seenFreely(at)) continue;
        if (tried++ >= options_.spots_per_change) break;
        const scene::Scene stepped = withPlatform(scene_, spot.p, s_.z, h);
        if (!solvesIn(stepped, at)) continue;
        WhyNotChange c;
        c.kind = "step";
        c.value = h;
        c.unit = "m";
        c.text = fmt::format("a step or platform {:.2f} m high at ({:.2f}, {:.2f})", h, at.x, at.y);
        c.pose = at;
        c.checked = true;
        out_.changes.push_back(c);
        return;
      }
    }
  }

  /// The joint the aim of `at` exceeds most, its name and how far (rad; 0 within limits).
  struct Excess {
    const char* kind = "";
    double angle = 0.0, limit = 0.0, by = 0.0;
  };
  [[nodiscard]] Excess excessOf(const bb::DynamicState& at) const {
    const auto& l = model_.params().head_limits;
    Excess worst;
    auto take = [&](const char* kind, double angle, double limit, double by) {
      if (by > worst.by) worst = {kind, angle, limit, by};
    };
    take("neck_extension", at.alpha, l.alpha_min, l.alpha_min - at.alpha);
    take("neck_flexion", at.alpha, l.alpha_max, at.alpha - l.alpha_max);
    take("neck_bend", at.beta, l.beta_min, l.beta_min - at.beta);
    take("neck_bend", at.beta, l.beta_max, at.beta - l.beta_max);
    take("neck_rotation", at.theta_b, l.theta_min, l.theta_min - at.theta_b);
    take("neck_rotation", at.theta_b, l.theta_max, at.theta_b - l.theta_max);
    return worst;
  }

  /// The head's aim at a spot carried on to its fixed point: facingTarget's two passes over the
  /// eye, which moves with the head, leave the gaze a few degrees off where the head is tilted
  /// far back (looking up a shaft), and the cone there would miss the target.
  /// A head turned more than a quarter turn from the trunk (the eye past the target's floor
  /// point: looking straight up, the eye moves back behind the neck) is a trunk turned round.
  void aimPrecisely(ViewingSpot& spot) const {
    const Eigen::Vector3d G = targetOf(s_);
    bb::DynamicState at = spot.aimed(s_, coneMin());
    if (std::abs(at.theta_b) > M_PI / 2) {
      at = aimedFrom(model_, s_, spot.p.x(), spot.p.y(), spot.theta + M_PI);
      spot.theta = std::remainder(at.theta, 2 * M_PI);
    }
    for (int pass = 0; pass < kAimPasses && gazeError(model_, at) > 1e-6; ++pass) {
      const Eigen::Vector3d u_W = G - model_.eye(at);
      if (!(u_W.norm() > 1e-9)) return;
      const auto h = manikin::headAnglesToward(
          manikin::Manikin::X_WT(trunkPose(at)).linear().transpose() * u_W);
      at.alpha = h.alpha;
      at.beta = h.beta;
      at.theta_b = h.theta_b;
    }
    spot.alpha = at.alpha;
    spot.beta = at.beta;
    spot.theta_b = at.theta_b;
  }

  void neck() {
    ViewingSpotQuery any = query_;
    any.aim = HeadAim::kAnyAim;
    std::vector<std::pair<Excess, ViewingSpot>> beyond;
    for (auto spot : viewingSpotsForTask(model_, s_, grid_, any)) {
      if (spot.within_limits) continue;
      aimPrecisely(spot);
      beyond.emplace_back(excessOf(spot.aimed(s_, coneMin())), spot);
    }
    std::stable_sort(beyond.begin(), beyond.end(),
                     [](const auto& a, const auto& b) { return a.first.by < b.first.by; });
    std::size_t tried = 0;
    for (const auto& [excess, spot] : beyond) {
      if (overBudget()) return;
      const bb::DynamicState at = spot.aimed(s_, coneMin());
      if (!seenFreely(at)) continue;
      if (tried++ >= options_.spots_per_change) break;
      scene::Scene wider = scene_;
      auto& l = wider.manikin.head_limits;
      l.alpha_min = std::min(l.alpha_min, at.alpha);
      l.alpha_max = std::max(l.alpha_max, at.alpha);
      l.beta_min = std::min(l.beta_min, at.beta);
      l.beta_max = std::max(l.beta_max, at.beta);
      l.theta_min = std::min(l.theta_min, at.theta_b);
      l.theta_max = std::max(l.theta_max, at.theta_b);
      if (!solvesIn(wider, at)) continue;
      WhyNotChange c;
      c.kind = excess.kind;
      c.value = excess.angle * kRadToDeg;
      c.unit = "deg";
      const std::string joint = c.kind.substr(5);  // after "neck_"
      c.text = fmt::format("a neck {} of {:.0f} deg (limit {:.0f} deg), from ({:.2f}, {:.2f})",
                           joint, std::abs(excess.angle) * kRadToDeg,
                           std::abs(excess.limit) * kRadToDeg, at.x, at.y);
      c.pose = at;
      c.checked = true;
      out_.changes.push_back(c);
      return;
    }
  }

  /// Where the segment E-G first crosses obstacle `part` from the target's side: the point and
  /// the crossed triangle's unit normal.
  [[nodiscard]] std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> crossing(
      std::uint32_t part, const Eigen::Vector3d& E, const Eigen::Vector3d& G) const {
    const collision::CollisionEnvironment& env = model_.environment();
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> best;
    double best_t = -1;
    const Eigen::Vector3d d = E - G;  // from the target toward the eye
    for (auto t : model_.obstacleTriangles(part)) {
      const auto tri = env.triangle(t);
      const Eigen::Vector3d a = env.vertex(tri[0]), b = env.vertex(tri[1]), c = env.vertex(tri[2]);
      const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-14) continue;
      const Eigen::Vector3d tv = G - a;
      const double u = tv.dot(p) / det;
      if (u < 0 || u > 1) continue;
      const Eigen::Vector3d q = tv.cross(e1);
      const double v = d.dot(q) / det;
      if (v < 0 || u + v > 1) continue;
      const double along = e2.dot(q) / det;
      if (along < 0 || along > 1) continue;
      if (!best || along < best_t) {
        best_t = along;
        best = std::pair{G + along * d, e1.cross(e2).normalized()};
      }
    }
    return best;
  }

  /// A sheet the sight crosses near the floor's plane (a hatch, a trap, a skin) whose opening
  /// lies along the sight: the cut from that opening's edge to past the cone's footprint.
  void opening() {
    if (out_.blocking_parts.empty()) return;
    const std::uint32_t part = out_.blocking_parts.front().obstacle;
    const collision::CollisionEnvironment& env = model_.environment();
    const Eigen::Vector3d G = targetOf(s_);
    struct Candidate {
      double extension;  // m the opening grows by
      double before, after;
      WhyNotChange change;
    };
    std::vector<Candidate> found;
    std::optional<SheetCover> cover;  // built at the first sheet crossing, for all the spots
    std::size_t considered = 0;
    for (const auto& sp : spots_) {
      if (overBudget()) return;
      if (considered >= kOpeningSpots) break;
      if (sp.blockers.size() != 1 || sp.blockers[0] != part) continue;
      const bb::DynamicState at = sp.spot.aimed(s_, coneMin());
      if (!aimedAt(at) || !bodyFreeBut(at, part)) continue;
      const Eigen::Vector3d E = model_.eye(at);
      const auto cross = crossing(part, E, G);
      if (!cross || std::abs(cross->second.z()) < 0.7) continue;  // not a floor-like sheet
      const Eigen::Vector3d X = cross->first;
      if (!cover) cover.emplace(env, X, options_.opening_max + 0.5);
      ++considered;
      // The cone's footprint on the sheet: its radius where it crosses.
      const double foot = (X - E).norm() * std::tan(coneMin()) + kCutMargin;
      // The opening nearest X: along each of 16 floor directions, the first point the sheet
      // leaves open, and past it the sheet again (a hole, not the sheet's outer edge).
      double edge = -1, before = 0;
      Eigen::Vector2d dir = Eigen::Vector2d::UnitX();
      for (int k = 0; k < kOpeningDirections; ++k) {
        const double phi = 2 * M_PI * k / kOpeningDirections;
        const Eigen::Vector2d d(std::cos(phi), std::sin(phi));
        auto open = [&](double t) { return !cover->covered(X.head<2>() + t * d); };
        double t = kOpeningStep;
        const double limit = edge < 0 ? options_.opening_max : edge;
        while (t < limit && !open(t)) t += kOpeningStep;
        if (t >= limit) continue;
        double length = 0;
        while (t + length <= options_.opening_max && open(t + length)) length += kOpeningStep;
        if (t + length > options_.opening_max) continue;  // open to the sheet's edge
        edge = t;
        before = length;
        dir = d;
      }
      if (edge < 0) continue;  // no opening near: removing the part says it
      // The cut: from past the cone's footprint on both faces of the sheet (where the sight
      // enters it and where it leaves) to the opening's edge along `dir`, as wide as those
      // footprints across it.
      const Eigen::Vector2d across(-dir.y(), dir.x());
      const auto leaves = crossing(part, G, E);  // the crossing nearest the eye
      double s_lo = -foot, s_hi = edge + kOpeningStep, t_lo = -foot, t_hi = foot;
      if (leaves) {
        const Eigen::Vector2d o = leaves->first.head<2>() - X.head<2>();
        s_lo = std::min(s_lo, dir.dot(o) - foot);
        s_hi = std::max(s_hi, dir.dot(o) + foot);
        t_lo = std::min(t_lo, across.dot(o) - foot);
        t_hi = std::max(t_hi, across.dot(o) + foot);
      }
      Candidate k;
      k.extension = edge - s_lo;
      k.before = before;
      k.after = before + k.extension;
      WhyNotChange& c = k.change;
      c.kind = "opening";
      c.part = model_.obstacleName(part);
      c.value = k.after;
      c.unit = "m";
      c.cut_axis = dir;
      c.cut_centre = X.head<2>() + dir * (0.5 * (s_lo + s_hi)) + across * (0.5 * (t_lo + t_hi));
      c.cut_length = s_hi - s_lo;
      c.cut_width = t_hi - t_lo;
      c.text = fmt::format(
          "the opening in {} {:.2f} m long toward the target (now {:.2f} m): cut {:.2f} x {:.2f} "
          "m toward ({:.2f}, {:.2f})",
          c.part, k.after, before, c.cut_length, c.cut_width, X.x(), X.y());
      c.pose = at;
      found.push_back(std::move(k));
    }
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& a, const auto& b) { return a.extension < b.extension; });
    std::size_t tried = 0;
    for (auto& k : found) {
      if (overBudget() || tried++ >= options_.spots_per_change) return;
      if (!solvesIn(withOpening(scene_, part, k.change), k.change.pose)) continue;
      k.change.checked = true;
      out_.changes.push_back(k.change);
      return;
    }
  }

  const scene::Scene& scene_;
  const TaskModel& model_;
  bb::DynamicState s_;
  WhyNotOptions options_;
  Clock::time_point began_;
  FloorGrid grid_;
  ViewingSpotQuery query_;
  std::vector<Spot> spots_;
  WhyNot out_;
};

}  // namespace

scene::Scene withoutPart(const scene::Scene& scene, std::size_t part) {
  scene::Scene out = scene;
  if (part < out.obstacles.size())
    out.obstacles.erase(out.obstacles.begin() + static_cast<std::ptrdiff_t>(part));
  return out;
}

scene::Scene withPlatform(const scene::Scene& scene, const Eigen::Vector2d& xy, double z0,
                          double height) {
  scene::Scene out = scene;
  scene::Obstacle p;
  p.name = "why_not_platform";
  p.kind = "box";
  p.mesh_W = mesh::makeBox(Eigen::Vector3d(kPlatformSide, kPlatformSide, height));
  for (auto& v : p.mesh_W.vertices) v += Eigen::Vector3d(xy.x(), xy.y(), z0 + height / 2);
  scene::classify(p);
  out.obstacles.push_back(std::move(p));
  return out;
}

scene::Scene withOpening(const scene::Scene& scene, std::size_t part, const WhyNotChange& opening) {
  scene::Scene out = scene;
  if (part >= out.obstacles.size()) return out;
  scene::Obstacle& o = out.obstacles[part];
  const Eigen::Vector2d a = opening.cut_axis.normalized();
  const Eigen::Vector2d b(-a.y(), a.x());
  const double ca = a.dot(opening.cut_centre), cb = b.dot(opening.cut_centre);
  const double hl = opening.cut_length / 2, hw = opening.cut_width / 2;
  // What is left of each triangle outside the rectangle: four convex pieces at most (beyond
  // either end along a, then beyond either side along b between the ends).
  mesh::TriMesh cut;
  for (const auto& t : o.mesh_W.triangles) {
    const std::vector<Eigen::Vector3d> tri = {o.mesh_W.vertices[t[0]], o.mesh_W.vertices[t[1]],
                                              o.mesh_W.vertices[t[2]]};
    std::vector<std::vector<Eigen::Vector3d>> pieces;
    pieces.push_back(clipHalf(tri, a, ca + hl));
    pieces.push_back(clipHalf(tri, -a, -(ca - hl)));
    const auto between = clipHalf(clipHalf(tri, -a, -(ca + hl)), a, ca - hl);
    pieces.push_back(clipHalf(between, b, cb + hw));
    pieces.push_back(clipHalf(between, -b, -(cb - hw)));
    for (const auto& poly : pieces) {
      if (poly.size() < 3) continue;
      const auto base = static_cast<std::uint32_t>(cut.vertices.size());
      for (const auto& v : poly) cut.vertices.push_back(v);
      for (std::uint32_t k = 1; k + 1 < poly.size(); ++k)
        cut.triangles.push_back({base, base + k, base + k + 1});
    }
  }
  std::erase_if(cut.triangles, [&](const auto& t) {
    return (cut.vertices[t[1]] - cut.vertices[t[0]])
               .cross(cut.vertices[t[2]] - cut.vertices[t[0]])
               .norm() < 1e-12;
  });
  o.mesh_W = std::move(cut);
  // A cut sheet is open at the cut: no inside to contain anything.
  o.solid = false;
  o.bounds_solid.clear();
  scene::classify(o);
  return out;
}

bool solvesIn(const scene::Scene& scene, const bb::DynamicState& pose) {
  const scene::Scene local = near(scene, predicateBox(scene, pose));
  const TaskModel model = TaskModel::fromScene(local);
  return evaluate(model, pose, 0, false).solved;
}

WhyNot whyNot(const scene::Scene& scene, const TaskModel& model, const bb::DynamicState& s,
              const WhyNotOptions& options) {
  return Analysis(scene, model, s, options).run();
}

}  // namespace mkp::task
