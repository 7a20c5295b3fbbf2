#include "random_rooms.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "mkp/master/master.hpp"
#include "mkp/mesh/mesh_file.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/scene/scene_file.hpp"
#include "ompl_baseline.hpp"

namespace mkp::bench {
namespace {

/// splitmix64: a tiny, fully specified generator (same sequence everywhere).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
  }
  int integer(int lo, int hi) {
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  std::uint64_t state_;
};

constexpr double kWallThickness = 0.1;
constexpr double kWallHeight = 2.5;
constexpr double kStartClearance = 0.35;  // m between the start and an item's footprint disc
constexpr double kStatureMin = 1.55, kStatureMax = 1.95;

/// Per-family stream salts (clutter's is the first benchmark's: its seeds keep their rooms).
std::uint64_t saltOf(RoomFamily f) {
  switch (f) {
    case RoomFamily::kClutter:
      return 17;
    case RoomFamily::kWallGap:
      return 1017;
    case RoomFamily::kPocket:
      return 2017;
    case RoomFamily::kOverheadHatch:
      return 3017;
    case RoomFamily::kFloorPanel:
      return 4017;
    case RoomFamily::kMix:
      return 5017;
    case RoomFamily::kFuselage:
      return 6017;
    case RoomFamily::kReachHole:
      return 7017;
    case RoomFamily::kReachRail:
      return 8017;
    case RoomFamily::kReachBeam:
      return 9017;
    case RoomFamily::kSeeReach:
      return 10017;
    case RoomFamily::kReachMix:
      return 11017;
  }
  return 0;
}

enum class FloorMode { kNone, kPanel, kPlatform };

struct Footprint {  // a disc bounding an item on the floor, for placing the start
  Eigen::Vector2d c;
  double r;
};

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translate(Eigen::Vector3d(x, y, z));
  X.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return X;
}

mesh::TriMesh meshOf(const Primitive& p) {
  if (p.shape == Primitive::Shape::kMesh) return p.mesh_W;
  const auto X = pose(p.p_WO.x(), p.p_WO.y(), p.p_WO.z(), p.yaw);
  return p.shape == Primitive::Shape::kBox
             ? mesh::transformed(mesh::makeBox(p.size), X)
             : mesh::transformed(mesh::makeCylinder(p.size.x(), p.size.z()), X);
}

/// `m` with its vertices renumbered in the order of their first use by its triangles (unused
/// ones dropped): the order in which the OBJ reader gives them back (assimp joins identical
/// vertices in the order it meets them, mesh::loadMeshParts welds in triangle order).
mesh::TriMesh inFirstUseOrder(const mesh::TriMesh& m) {
  constexpr auto kUnset = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> to(m.vertices.size(), kUnset);
  mesh::TriMesh out;
  out.triangles.reserve(m.triangles.size());
  for (const auto& t : m.triangles) {
    std::array<std::uint32_t, 3> u{};
    for (std::size_t k = 0; k < 3; ++k) {
      std::uint32_t& slot = to.at(t[k]);
      if (slot == kUnset) {
        slot = static_cast<std::uint32_t>(out.vertices.size());
        out.vertices.push_back(m.vertices[t[k]]);
      }
      u[k] = slot;
    }
    out.triangles.push_back(u);
  }
  return out;
}

/// What a family body builds: obstacles, footprints, target, start.
struct Body {
  std::vector<Primitive> prims;
  std::vector<Footprint> feet;
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  bool placed = false;
  double start_x = 0, start_y = 0, start_theta = 0;
  double stature = 1.75;
  bool floor_panels = false;  // the body laid its own floor panels ("floor_*")
  std::string what;           // one sentence for the scene's description
  // The reach families: the point a hand reaches, its approach (zero: none), and whether the
  // target (target_W) must be seen as well.
  bool has_reach = false;
  Eigen::Vector3d reach_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_W = Eigen::Vector3d::Zero();
  double reach_tolerance = scene::kDefaultReachTolerance;
  bool see_target = true;

  void box(std::string name, const Eigen::Vector3d& size, double x, double y, double z, double yaw,
           bool foot = true) {
    prims.push_back({std::move(name), Primitive::Shape::kBox, size, {x, y, z}, yaw, {}});
    if (foot) feet.push_back({{x, y}, 0.5 * std::hypot(size.x(), size.y())});
  }
  void cylinder(std::string name, double r, double len, double x, double y, double z, double yaw) {
    prims.push_back(
        {std::move(name), Primitive::Shape::kCylinder, {r, r, len}, {x, y, z}, yaw, {}});
    feet.push_back({{x, y}, r});
  }
  /// A triangle mesh in W (no footprint: the fuselage's meshes are its shell, not items).
  void surface(std::string name, const mesh::TriMesh& m_W) {
    Primitive p;
    p.name = std::move(name);
    p.shape = Primitive::Shape::kMesh;
    p.mesh_W = inFirstUseOrder(m_W);
    prims.push_back(std::move(p));
  }
  [[nodiscard]] bool clearOfFeet(const Eigen::Vector2d& p, double margin) const {
    return std::all_of(feet.begin(), feet.end(),
                       [&](const Footprint& f) { return (p - f.c).norm() > f.r + margin; });
  }
  /// Four wall slabs around [0, W] x [0, D], standing on z_f.
  void walls(double W, double D, double z_f, double h) {
    const double t = kWallThickness;
    box("wall_south", {W + 2 * t, t, h}, W / 2, -t / 2, z_f + h / 2, 0, false);
    box("wall_north", {W + 2 * t, t, h}, W / 2, D + t / 2, z_f + h / 2, 0, false);
    box("wall_west", {t, D, h}, -t / 2, D / 2, z_f + h / 2, 0, false);
    box("wall_east", {t, D, h}, W + t / 2, D / 2, z_f + h / 2, 0, false);
  }
};

/// A tall box carrying the target on one face; `face` as in the clutter generator (+x, -x, +y,
/// -y of the box frame), the target height z above the floor z_f.
Eigen::Vector3d carrierTarget(Body& b, const Eigen::Vector3d& size, double x, double y, double z_f,
                              double yaw, int face, double z, double lateral,
                              double target_radius) {
  const double sx = size.x(), sy = size.y(), sz = size.z();
  const auto X_WB = pose(x, y, z_f + sz / 2, yaw);
  b.box("carrier", size, x, y, z_f + sz / 2, yaw);
  const double off = target_radius + 0.01;
  Eigen::Vector3d p_B;
  if (face < 2) {
    p_B = {(face == 0 ? 1 : -1) * (sx / 2 + off), lateral * sy, z - sz / 2};
  } else {
    p_B = {lateral * sx, (face == 2 ? 1 : -1) * (sy / 2 + off), z - sz / 2};
  }
  return X_WB * p_B;
}

/// `count` items of equipment (boxes two times in three, else cylinders) at most `max_h` high,
/// each where `allowed(centre, footprint radius)` holds (30 tries, else left out).
void clutterItems(Rng& rng, Body& b, int count, double W, double D, double z_f, double max_h,
                  const std::function<bool(const Eigen::Vector2d&, double)>& allowed) {
  for (int i = 0; i < count; ++i) {
    for (int k = 0; k < 30; ++k) {
      const double x = rng.uniform(0.3, W - 0.3), y = rng.uniform(0.3, D - 0.3),
                   yaw = rng.uniform(-M_PI, M_PI);
      const double sz = rng.uniform(0.4, max_h);
      const bool is_box = rng.integer(0, 2) < 2;
      const double sx = rng.uniform(0.3, 1.0), sy = rng.uniform(0.3, 1.0),
                   r = rng.uniform(0.15, 0.4);
      const double foot = is_box ? 0.5 * std::hypot(sx, sy) : r;
      if (!allowed({x, y}, foot)) continue;
      if (is_box) {
        b.box("box_" + std::to_string(i), {sx, sy, sz}, x, y, z_f + sz / 2, yaw);
      } else {
        b.cylinder("cylinder_" + std::to_string(i), r, sz, x, y, z_f + sz / 2, yaw);
      }
      break;
    }
  }
}

/// A start drawn by `sample` (200 tries) clear of the footprints and where `ok` holds.
void placeStart(Rng& rng, Body& b, const std::function<Eigen::Vector2d(Rng&)>& sample,
                const std::function<bool(const Eigen::Vector2d&)>& ok) {
  for (int k = 0; k < 200 && !b.placed; ++k) {
    const Eigen::Vector2d p = sample(rng);
    if (!ok(p) || !b.clearOfFeet(p, kStartClearance)) continue;
    b.start_x = p.x();
    b.start_y = p.y();
    b.start_theta = rng.uniform(-M_PI, M_PI);
    b.placed = true;
  }
}

// ---- the families ------------------------------------------------------------------------

/// The first benchmark's generator, draw for draw (only z_f added, 0 for the clutter family).
Body clutterBody(Rng& rng, double z_f, double target_radius) {
  Body b;
  const double W = rng.uniform(4.0, 7.0), D = rng.uniform(4.0, 7.0);
  b.walls(W, D, z_f, kWallHeight);
  {
    const double sx = rng.uniform(0.4, 1.0), sy = rng.uniform(0.4, 1.0), sz = rng.uniform(1.2, 2.2);
    const double x = rng.uniform(0.8, W - 0.8), y = rng.uniform(0.8, D - 0.8),
                 yaw = rng.uniform(-M_PI, M_PI);
    const int face = rng.integer(0, 3);
    const double z = rng.uniform(1.0, std::min(sz, 2.2) - 0.05);
    const double lateral = rng.uniform(-0.4, 0.4);
    b.target_W = carrierTarget(b, {sx, sy, sz}, x, y, z_f, yaw, face, z, lateral, target_radius);
  }
  const int items = rng.integer(4, 10);
  for (int i = 0; i < items; ++i) {
    const double x = rng.uniform(0.3, W - 0.3), y = rng.uniform(0.3, D - 0.3),
                 yaw = rng.uniform(-M_PI, M_PI);
    const double sz = rng.uniform(0.4, 2.0);
    if (rng.integer(0, 2) < 2) {
      const double sx = rng.uniform(0.3, 1.2), sy = rng.uniform(0.3, 1.2);
      b.box("box_" + std::to_string(i), {sx, sy, sz}, x, y, z_f + sz / 2, yaw);
    } else {
      const double r = rng.uniform(0.15, 0.4);
      b.cylinder("cylinder_" + std::to_string(i), r, sz, x, y, z_f + sz / 2, yaw);
    }
  }
  const Eigen::Vector2d g(b.target_W.x(), b.target_W.y());
  placeStart(
      rng, b,
      [&](Rng& r) {
        // y before x: the first benchmark drew them as Vector2d(uniform(x), uniform(y)), whose
        // arguments GCC evaluates right to left (the order is unspecified); explicit now.
        const double py = r.uniform(0.45, D - 0.45);
        return Eigen::Vector2d(r.uniform(0.45, W - 0.45), py);
      },
      [&](const Eigen::Vector2d& p) { return (p - g).norm() >= 1.5; });
  b.what = fmt::format("{:.2f} x {:.2f} m room, {} items of clutter", W, D, items);
  return b;
}

Body wallGapBody(Rng& rng, double z_f, double target_radius) {
  Body b;
  const double W = rng.uniform(5.0, 8.0), D = rng.uniform(5.5, 8.5);
  b.walls(W, D, z_f, kWallHeight);
  const double y_w = rng.uniform(0.4, 0.5) * D, tw = rng.uniform(0.1, 0.2),
               hw = rng.uniform(2.1, 2.4), gap = rng.uniform(0.9, 1.4);
  const bool gap_east = rng.integer(0, 1) == 1;
  const double len = W - gap;
  const double x_mid = gap_east ? len / 2 : W - len / 2;
  b.box("long_wall", {len, tw, hw}, x_mid, y_w, z_f + hw / 2, 0, false);
  const double x_gap = gap_east ? W - gap / 2 : gap / 2;
  // The carrier in the half away from the gap, its front 1.3-2.3 m behind the wall.
  const double sx = rng.uniform(0.4, 1.0), sy = rng.uniform(0.3, 0.6), sz = rng.uniform(1.2, 2.2);
  const double x_c = gap_east ? rng.uniform(0.8, W / 2) : rng.uniform(W / 2, W - 0.8);
  const double front = std::min(y_w + tw / 2 + rng.uniform(1.3, 2.3), D - 0.5 - sy);
  const double y_c = front + sy / 2;
  const double yaw_c = rng.uniform(-0.3, 0.3);
  const double z = rng.uniform(1.0, std::min(sz, hw - 0.1) - 0.05);
  const double lateral = rng.uniform(-0.4, 0.4);
  b.target_W = carrierTarget(b, {sx, sy, sz}, x_c, y_c, z_f, yaw_c, 3, z, lateral, target_radius);
  const Eigen::Vector2d g(b.target_W.x(), b.target_W.y()), gap_c(x_gap, y_w);
  const Eigen::Vector2d s0(x_c + rng.uniform(-1.5, 1.5), 0);
  clutterItems(rng, b, rng.integer(2, 4), W, D, z_f, 2.0, [&](const Eigen::Vector2d& p, double r) {
    return std::abs(p.y() - y_w) > 1.1 + r + tw / 2 && (p - gap_c).norm() > 1.5 + r &&
           (p - g).norm() > 1.4 + r && b.clearOfFeet(p, 0.1) &&
           !(p.y() < y_w && std::abs(p.x() - s0.x()) < 0.9 + r);
  });
  // The start on the near side, within 1.6 m of the wall (close to the free corridor).
  placeStart(
      rng, b,
      [&](Rng& r) {
        const double px = std::clamp(s0.x() + r.uniform(-0.3, 0.3), 0.5, W - 0.5);
        return Eigen::Vector2d(px, r.uniform(std::max(0.6, y_w - 1.6), y_w - tw / 2 - 0.6));
      },
      [](const Eigen::Vector2d&) { return true; });
  b.stature = rng.uniform(kStatureMin, kStatureMax);
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room cut by a {:.2f} m high wall with a {:.2f} m gap at its {} end; the "
      "target on a carrier {:.2f} m behind it",
      W, D, hw, gap, gap_east ? "east" : "west", front - y_w - tw / 2);
  return b;
}

Body pocketBody(Rng& rng, double z_f, double target_radius) {
  Body b;
  const double W = rng.uniform(6.0, 9.0), D = rng.uniform(7.0, 10.0);
  b.walls(W, D, z_f, kWallHeight);
  const double w = rng.uniform(1.1, 1.7), p = rng.uniform(1.0, 1.6), hp = rng.uniform(2.1, 2.4);
  const double t = kWallThickness;
  const double L = rng.uniform(1.0, 2.5);
  const double sx = rng.uniform(0.4, 1.0), sy = rng.uniform(0.3, 0.6), sz = rng.uniform(1.2, 2.2);
  const double x_p = W / 2 + rng.uniform(-0.5, 0.5);
  const double y_b = rng.uniform(1.7 + p, D - t - L - sy - 0.5);  // inner face of the bottom
  b.box("pocket_west", {t, p, hp}, x_p - w / 2 - t / 2, y_b - p / 2, z_f + hp / 2, 0, false);
  b.box("pocket_east", {t, p, hp}, x_p + w / 2 + t / 2, y_b - p / 2, z_f + hp / 2, 0, false);
  b.box("pocket_bottom", {w + 2 * t, t, hp}, x_p, y_b + t / 2, z_f + hp / 2, 0, false);
  const double x_c = x_p + rng.uniform(-0.4, 0.4) * w, y_c = y_b + t + L + sy / 2;
  const double z = rng.uniform(1.0, std::min(sz, hp - 0.1) - 0.05);
  const double yaw_c = rng.uniform(-0.3, 0.3), lateral = rng.uniform(-0.4, 0.4);
  b.target_W = carrierTarget(b, {sx, sy, sz}, x_c, y_c, z_f, yaw_c, 3, z, lateral, target_radius);
  const Eigen::Vector2d g(b.target_W.x(), b.target_W.y());
  // The pocket's outline inflated by `m`: [x_p -+ (w/2 + t + m)] x [y_b - p - m, y_b + t + m].
  auto nearPocket = [&](const Eigen::Vector2d& q, double m) {
    return std::abs(q.x() - x_p) < w / 2 + t + m && q.y() > y_b - p - m && q.y() < y_b + t + m;
  };
  clutterItems(rng, b, rng.integer(2, 5), W, D, z_f, 2.0, [&](const Eigen::Vector2d& q, double r) {
    return !nearPocket(q, 1.3 + r) && (q - g).norm() > 1.5 + r && b.clearOfFeet(q, 0.1);
  });
  placeStart(
      rng, b,
      [&](Rng& r) {
        const double px = x_p + r.uniform(-1.0, 1.0) * (w / 2 - 0.35);
        return Eigen::Vector2d(px, r.uniform(y_b - p + 0.3, y_b - 0.35));
      },
      [](const Eigen::Vector2d&) { return true; });
  b.stature = rng.uniform(kStatureMin, kStatureMax);
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room; the start inside a {:.2f} m high U ({:.2f} m wide, {:.2f} m deep) "
      "open away from the target, which is {:.2f} m behind the U's bottom",
      W, D, hp, w, p, L);
  return b;
}

Body hatchBody(Rng& rng, double z_f, double target_radius) {
  Body b;
  b.stature = rng.uniform(kStatureMin, kStatureMax);
  const double W = rng.uniform(4.5, 7.0), D = rng.uniform(4.5, 7.0);
  const double c = rng.uniform(std::max(1.9, b.stature + 0.1), 2.4);  // ceiling underside
  const double ts = rng.uniform(0.04, 0.15);
  const double hx = rng.uniform(0.5, 0.9), hy = rng.uniform(0.5, 0.9);
  const double x_h = rng.uniform(1.5, W - 1.5), y_h = rng.uniform(1.5, D - 1.5);
  const double a = rng.uniform(0.2, 0.6);  // target above the slab's top face
  const double z_t = c + ts + a;
  const double x_t = x_h + rng.uniform(-0.45, 0.45) * hx, y_t = y_h + rng.uniform(-0.45, 0.45) * hy;
  const double bracket_h = rng.uniform(0.15, 0.5), bracket_w = rng.uniform(0.1, 0.3);
  const double bracket_bottom = z_t + target_radius + 0.01;
  const double z_u = bracket_bottom + bracket_h;  // upper slab's underside
  const double top = z_u + 0.1;
  b.walls(W, D, z_f, top);
  const double c_mid = z_f + c + ts / 2;
  const double x0 = x_h - hx / 2, x1 = x_h + hx / 2, y0 = y_h - hy / 2, y1 = y_h + hy / 2;
  b.box("ceiling_south", {W, y0, ts}, W / 2, y0 / 2, c_mid, 0, false);
  b.box("ceiling_north", {W, D - y1, ts}, W / 2, (y1 + D) / 2, c_mid, 0, false);
  b.box("ceiling_west", {x0, hy, ts}, x0 / 2, y_h, c_mid, 0, false);
  b.box("ceiling_east", {W - x1, hy, ts}, (x1 + W) / 2, y_h, c_mid, 0, false);
  b.box("upper_slab", {W, D, 0.1}, W / 2, D / 2, z_f + z_u + 0.05, 0, false);
  b.box("bracket", {bracket_w, bracket_w, bracket_h}, x_t, y_t,
        z_f + bracket_bottom + bracket_h / 2, rng.uniform(-M_PI, M_PI), false);
  b.target_W = {x_t, y_t, z_f + z_t};
  const Eigen::Vector2d h_c(x_h, y_h);
  clutterItems(rng, b, rng.integer(2, 5), W, D, z_f, std::min(2.0, c - 0.1),
               [&](const Eigen::Vector2d& q, double r) {
                 return (q - h_c).norm() > 1.6 + r && b.clearOfFeet(q, 0.1);
               });
  placeStart(
      rng, b,
      [&](Rng& r) {
        const double px = r.uniform(0.45, W - 0.45);
        return Eigen::Vector2d(px, r.uniform(0.45, D - 0.45));
      },
      [&](const Eigen::Vector2d& q) { return (q - h_c).norm() >= 1.5; });
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room under a {:.2f} m thick ceiling at {:.2f} m with a {:.2f} x {:.2f} m "
      "hatch; the target {:.2f} m above the slab, under a bracket",
      W, D, ts, c, hx, hy, a);
  return b;
}

/// The fuselage family (the header's description): x along the axis from 0 to L, y across (0 on
/// the axis), the cabin floor at z = 0 (the family has no platform). Primitives in the order
/// skin, floor panels, frames (the meshes, one after the other as sceneJson wants them), then
/// the carrier and the other items.
Body fuselageBody(Rng& rng, double target_radius) {
  Body b;
  b.stature = rng.uniform(kStatureMin, kStatureMax);
  const double R = rng.uniform(1.9, 2.3), L = rng.uniform(5.0, 8.0), h = rng.uniform(0.6, 1.0);
  static constexpr std::array<int, 3> kAround{64, 96, 128};
  const int around = kAround.at(static_cast<std::size_t>(rng.integer(0, 2)));
  const int along = rng.integer(8, 16);
  const double r_in = R * std::cos(M_PI / around);  // the faceted skin's inner radius
  // x of station i of n along the section: exactly 0 and L at the ends (the skin's open rims
  // and the floor's ends coincide).
  auto station = [L](int i, int n) { return i == n ? L : L * i / n; };
  {
    // The skin: `along` + 1 rings of `around` vertices, two triangles per quad, normals outward
    // ((a, b, c) counter-clockwise seen from outside), open at x = 0 and x = L.
    mesh::TriMesh m;
    for (int i = 0; i <= along; ++i) {
      for (int j = 0; j < around; ++j) {
        const double a = 2 * M_PI * j / around;
        m.vertices.emplace_back(station(i, along), R * std::cos(a), h + R * std::sin(a));
      }
    }
    auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * around + j % around); };
    for (int i = 0; i < along; ++i) {
      for (int j = 0; j < around; ++j) {
        m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
        m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
      }
    }
    b.surface("skin", m);
  }
  // The floor: nx x ny single faces at z = 0 over [0, L] x [-w, w], w 2 cm inside the faceted
  // skin's section; neighbours share their edges' coordinates exactly.
  const double w = std::sqrt(r_in * r_in - h * h) - 0.02;
  const int nx = rng.integer(3, 5), ny = rng.integer(2, 3);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x0 = station(i, nx), x1 = station(i + 1, nx);
      const double y0 = j == 0 ? -w : -w + 2 * w * j / ny,
                   y1 = j + 1 == ny ? w : -w + 2 * w * (j + 1) / ny;
      mesh::TriMesh m;
      m.vertices = {{x0, y0, 0.0}, {x1, y0, 0.0}, {x1, y1, 0.0}, {x0, y1, 0.0}};
      m.triangles = {{0, 1, 2}, {0, 2, 3}};  // normal up
      b.surface(fmt::format("floor_{}_{}", i, j), m);
    }
  }
  b.floor_panels = true;
  // Frames: open annular strips in planes x = const, 1 cm inside the skin, their lowest point
  // (the outer edge's) 5 cm above the floor, over the top.
  const int frames = rng.integer(0, 4);
  const double depth = rng.uniform(0.08, 0.12);
  for (int k = 0; k < frames; ++k) {
    const double x = L * (k + 1) / (frames + 1) + rng.uniform(-0.2, 0.2);
    const double r_o = r_in - 0.01, r_i = r_o - depth;
    const double lo = std::asin((0.05 - h) / r_o), hi = M_PI - lo;
    const int n = static_cast<int>(std::ceil(around * (hi - lo) / (2 * M_PI)));
    mesh::TriMesh m;
    for (int s = 0; s <= n; ++s) {
      const double a = lo + (hi - lo) * s / n;
      m.vertices.emplace_back(x, r_i * std::cos(a), h + r_i * std::sin(a));
      m.vertices.emplace_back(x, r_o * std::cos(a), h + r_o * std::sin(a));
    }
    for (int s = 0; s < n; ++s) {
      const auto in0 = static_cast<std::uint32_t>(2 * s), in1 = in0 + 2;
      m.triangles.push_back({in0, in0 + 1, in1 + 1});  // normal along +x
      m.triangles.push_back({in0, in1 + 1, in1});
    }
    b.surface(fmt::format("frame_{}", k), m);
  }

  // Racks and seat rows: axis-aligned boxes on the floor against the skin (side +1: y > 0),
  // every corner within r_in - 0.15 of the axis (clear of the frames), their aisle face at
  // least `aisle` from the axis. `outer(sz)`: the largest |y| of a box sz high.
  const double r_box = r_in - 0.15, aisle = rng.uniform(0.4, 0.5);
  auto outer = [&](double sz) {
    return std::sqrt(r_box * r_box - std::max(h * h, (sz - h) * (sz - h)));
  };
  struct Slot {  // an x interval on one side, taken by an item or kept free
    double x0, x1;
    int side;
  };
  std::vector<Slot> taken;
  auto free = [&](double x0, double x1, int side) {
    return std::none_of(taken.begin(), taken.end(), [&](const Slot& t) {
      return t.side == side && x0 < t.x1 + 0.1 && t.x0 - 0.1 < x1;
    });
  };
  // The carrier; the target on its aisle face, or on a face along x with 1 m free before it.
  const int side_t = rng.integer(0, 1) == 0 ? 1 : -1;
  const double z_t = rng.uniform(1.0, 1.9);
  const double sz_t = rng.uniform(z_t + 0.1, 2.0);
  const double sx_t = rng.uniform(0.4, 0.8);
  const double y_out_t = outer(sz_t) - rng.uniform(0.0, 0.1);
  const double sy_t = std::min(rng.uniform(0.4, 0.8), y_out_t - aisle);
  const int pick = rng.integer(0, 2);  // 0: +x face, 1: -x face, 2: the aisle face
  const double room_before = pick < 2 ? 1.0 : 0.0;
  const double x_t = rng.uniform(0.3 + sx_t / 2 + (pick == 1 ? room_before : 0.0),
                                 L - 0.3 - sx_t / 2 - (pick == 0 ? room_before : 0.0));
  const double y_t = side_t * (y_out_t - sy_t / 2);
  const int face = pick < 2 ? pick : (side_t > 0 ? 3 : 2);
  const double lateral = rng.uniform(-0.35, 0.35);
  b.target_W =
      carrierTarget(b, {sx_t, sy_t, sz_t}, x_t, y_t, 0.0, 0.0, face, z_t, lateral, target_radius);
  taken.push_back({x_t - sx_t / 2 - (pick == 1 ? room_before : 0.0),
                   x_t + sx_t / 2 + (pick == 0 ? room_before : 0.0), side_t});
  const int items = rng.integer(2, 6);  // the carrier among them
  int placed_items = 1;
  for (int i = 1; i < items; ++i) {
    for (int k = 0; k < 30; ++k) {
      const bool rack = rng.integer(0, 1) == 0;
      const int side = rng.integer(0, 1) == 0 ? 1 : -1;
      const double sx = rack ? rng.uniform(0.4, 0.9) : rng.uniform(0.5, 0.8);
      const double sy0 = rack ? rng.uniform(0.4, 0.8) : rng.uniform(1.0, 1.5);
      const double sz = rack ? rng.uniform(1.2, 2.0) : rng.uniform(0.9, 1.2);
      const double y_out = outer(sz) - rng.uniform(0.0, 0.1);
      const double sy = std::min(sy0, y_out - aisle);
      const double x = rng.uniform(0.3 + sx / 2, L - 0.3 - sx / 2);
      if (sy < 0.3 || !free(x - sx / 2, x + sx / 2, side)) continue;
      b.box(fmt::format("{}_{}", rack ? "rack" : "seat_row", i), {sx, sy, sz}, x,
            side * (y_out - sy / 2), sz / 2, 0.0);
      taken.push_back({x - sx / 2, x + sx / 2, side});
      ++placed_items;
      break;
    }
  }
  // The start in the cabin: its head clear of the skin, at least 1.5 m from the target.
  const double top = b.stature - h;
  const double y_s = std::min(w, std::sqrt(r_in * r_in - top * top)) - 0.35;
  const Eigen::Vector2d g(b.target_W.x(), b.target_W.y());
  placeStart(
      rng, b,
      [&](Rng& r) {
        const double px = r.uniform(0.5, L - 0.5);
        return Eigen::Vector2d(px, r.uniform(-y_s, y_s));
      },
      [&](const Eigen::Vector2d& q) { return (q - g).norm() >= 1.5; });
  static constexpr std::array<const char*, 4> kFace{"+x face", "-x face", "aisle face",
                                                    "aisle face"};
  b.what = fmt::format(
      "{:.2f} m fuselage section, an open skin of radius {:.2f} m ({} x {} quads), its axis "
      "{:.2f} m above the floor; {} floor panels as single faces, {} frames, {} racks and seat "
      "rows; the target ({:.0f} mm) on a rack's {} at {:.2f} m",
      L, R, around, along, h, nx * ny, frames, placed_items, 1000 * target_radius,
      kFace.at(static_cast<std::size_t>(face)), z_t);
  return b;
}

// ---- the reach families (issue 25 section 7) ------------------------------------------------
// A room of 4-6 x 4-6 m (walls 2.5 m), the fixture against the north side with its front face
// at y_f, 1-3 items of clutter kept 1.3 m off the fixture's outline (the approach to it) and
// the start at least 1.5 m in front of it; statures 1.55-1.95 m; the room turned by a random
// yaw. The fixture's local frame: x across, the front face towards -y (the start's side).

struct ReachRoom {
  double W = 5, D = 5;
  double x_f = 2.5, y_f = 4;  // the fixture's centre across, its front face
  double half_w = 0.5;        // the fixture's half width
  double depth = 0.5;         // its depth behind y_f
};

ReachRoom reachRoom(Rng& rng, Body& b, double fixture_half_w, double fixture_depth) {
  ReachRoom r;
  r.W = rng.uniform(4.0, 6.0);
  r.D = rng.uniform(4.0, 6.0);
  r.half_w = fixture_half_w;
  r.depth = fixture_depth;
  r.x_f = rng.uniform(0.3 + r.half_w, r.W - 0.3 - r.half_w);
  r.y_f = r.D - 0.1 - r.depth;
  b.walls(r.W, r.D, 0.0, kWallHeight);
  b.stature = rng.uniform(kStatureMin, kStatureMax);
  return r;
}

/// The clutter and the start of a reach room (after the fixture's primitives).
void reachClutterAndStart(Rng& rng, Body& b, const ReachRoom& r) {
  const double x0 = r.x_f - r.half_w, x1 = r.x_f + r.half_w;
  auto nearFixture = [&](const Eigen::Vector2d& q, double m) {
    return q.x() > x0 - m && q.x() < x1 + m && q.y() > r.y_f - m;
  };
  // The fixture's own parts carry no footprint: the items keep off its outline instead.
  clutterItems(rng, b, rng.integer(1, 3), r.W, r.D, 0.0, 2.0,
               [&](const Eigen::Vector2d& q, double rad) {
                 return !nearFixture(q, 1.3 + rad) && b.clearOfFeet(q, 0.1);
               });
  const Eigen::Vector2d front(r.x_f, r.y_f);
  placeStart(
      rng, b,
      [&](Rng& g) {
        const double px = g.uniform(0.45, r.W - 0.45);
        return Eigen::Vector2d(px, g.uniform(0.45, r.D - 0.45));
      },
      [&](const Eigen::Vector2d& q) { return (q - front).norm() >= 1.5 && !nearFixture(q, 0.6); });
}

/// reach_hole: an enclosure on a plinth, its front panel cut by an access hole of 100-200 mm
/// (width and height drawn apart) at 0.9-1.5 m; a connector on a bracket from the back wall, its
/// free end 0.15-0.35 m behind the panel's front face, reached along +y through the hole
/// (like scenes/reach_panel.json).
Body reachHoleBody(Rng& rng) {
  Body b;
  const double wp = rng.uniform(0.8, 1.4), he = rng.uniform(0.8, 1.2);
  const double ax = rng.uniform(0.10, 0.20), az = rng.uniform(0.10, 0.20);
  const double zh = rng.uniform(0.9, 1.5), d = rng.uniform(0.15, 0.35);
  const double de = d + 0.2;  // the enclosure's depth
  const auto r = reachRoom(rng, b, wp / 2, de);
  const double xo = rng.uniform(-1.0, 1.0) * (wp / 2 - ax / 2 - 0.1);
  const double z0 = zh - he / 2, z1 = zh + he / 2, t = 0.02;
  const double xc = r.x_f, yf = r.y_f;
  const double xh = xc + xo;
  const double left_w = (xh - ax / 2) - (xc - wp / 2), right_w = (xc + wp / 2) - (xh + ax / 2);
  b.box("plinth", {wp, de, z0}, xc, yf + de / 2, z0 / 2, 0, false);
  b.box("panel_left", {left_w, t, he}, xc - wp / 2 + left_w / 2, yf + t / 2, zh, 0, false);
  b.box("panel_right", {right_w, t, he}, xc + wp / 2 - right_w / 2, yf + t / 2, zh, 0, false);
  const double below_h = zh - az / 2 - z0, above_h = z1 - (zh + az / 2);
  b.box("panel_below", {ax, t, below_h}, xh, yf + t / 2, z0 + below_h / 2, 0, false);
  b.box("panel_above", {ax, t, above_h}, xh, yf + t / 2, z1 - above_h / 2, 0, false);
  b.box("side_west", {t, de - 2 * t, he}, xc - wp / 2 + t / 2, yf + de / 2, zh, 0, false);
  b.box("side_east", {t, de - 2 * t, he}, xc + wp / 2 - t / 2, yf + de / 2, zh, 0, false);
  b.box("back_wall", {wp, t, he}, xc, yf + de - t / 2, zh, 0, false);
  b.box("top", {wp - 2 * t, de - 2 * t, t}, xc, yf + de / 2, z1 - t / 2, 0, false);
  const double y_end = yf + d, conn = 0.04;
  const double br_len = (yf + de - t) - (y_end + conn);
  b.box("bracket", {0.06, br_len, 0.05}, xh, y_end + conn + br_len / 2, zh, 0, false);
  b.box("connector", {0.024, conn, 0.024}, xh, y_end + conn / 2, zh, 0, false);
  b.has_reach = true;
  b.see_target = false;
  b.reach_W = {xh, y_end, zh};
  b.target_W = b.reach_W;
  b.approach_W = Eigen::Vector3d::UnitY();
  reachClutterAndStart(rng, b, r);
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room; a {:.2f} m wide enclosure on a {:.2f} m plinth, its front panel "
      "cut by a {:.0f} x {:.0f} mm access hole at {:.2f} m; the connector's free end {:.2f} m "
      "behind the panel, reached along the hole's axis (either hand, 2 cm), nothing to see",
      r.W, r.D, wp, z0, 1000 * ax, 1000 * az, zh, d);
  return b;
}

/// reach_rail: a guard rail (a 50 mm bar at 0.9-1.3 m on two posts) in front of a machine whose
/// front face stands 0.3-0.6 m behind it; a valve on that face 0.15-0.6 m above the bar.
Body reachRailBody(Rng& rng) {
  Body b;
  const double wm = rng.uniform(0.8, 1.4), dm = rng.uniform(0.5, 0.8);
  const double zr = rng.uniform(0.9, 1.3), gap = rng.uniform(0.3, 0.6);
  const double zv = zr + rng.uniform(0.15, 0.6);
  const double hm = std::max(zv + 0.2, rng.uniform(1.4, 2.0));
  const double rail_len = wm + rng.uniform(0.3, 0.8), bar = 0.05;
  const auto r = reachRoom(rng, b, rail_len / 2, gap + bar + dm);
  const double xc = r.x_f, y_rail = r.y_f + bar / 2, y_m = r.y_f + bar + gap;
  b.box("rail", {rail_len, bar, bar}, xc, y_rail, zr, 0, false);
  b.box("post_west", {bar, bar, zr - bar / 2}, xc - rail_len / 2 + bar / 2, y_rail,
        (zr - bar / 2) / 2, 0, false);
  b.box("post_east", {bar, bar, zr - bar / 2}, xc + rail_len / 2 - bar / 2, y_rail,
        (zr - bar / 2) / 2, 0, false);
  b.box("machine", {wm, dm, hm}, xc, y_m + dm / 2, hm / 2, 0, false);
  const double xv = xc + rng.uniform(-0.35, 0.35) * wm, vd = 0.06;
  b.box("valve", {0.12, vd, 0.12}, xv, y_m - vd / 2, zv, 0, false);
  b.has_reach = true;
  b.see_target = false;
  b.reach_W = {xv, y_m - vd, zv};
  b.target_W = b.reach_W;
  reachClutterAndStart(rng, b, r);
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room; a {:.2f} m guard rail at {:.2f} m, {:.2f} m in front of a "
      "{:.2f} m high machine; the valve on its face at {:.2f} m (either hand, 2 cm), nothing to "
      "see",
      r.W, r.D, rail_len, zr, gap, hm, zv);
  return b;
}

/// reach_beam: a shelf or beam (0.05-0.1 m thick, its underside at 0.6-1.0 m, 0.6-1.2 m deep)
/// between two side panels; a bolt under it, 0.15-0.5 m behind its front edge, its top at
/// 0.08-0.3 m on a base block.
Body reachBeamBody(Rng& rng) {
  Body b;
  const double ws = rng.uniform(1.0, 2.0), ds = rng.uniform(0.6, 1.2);
  const double zb = rng.uniform(0.6, 1.0), ts = rng.uniform(0.05, 0.1);
  const double e = rng.uniform(0.15, std::min(0.5, ds - 0.15));
  const double zt = rng.uniform(0.08, 0.3);
  const auto r = reachRoom(rng, b, ws / 2, ds);
  const double xc = r.x_f, yf = r.y_f, t = 0.03;
  b.box("shelf", {ws, ds, ts}, xc, yf + ds / 2, zb + ts / 2, 0, false);
  b.box("side_west", {t, ds, zb}, xc - ws / 2 + t / 2, yf + ds / 2, zb / 2, 0, false);
  b.box("side_east", {t, ds, zb}, xc + ws / 2 - t / 2, yf + ds / 2, zb / 2, 0, false);
  const double xb = xc + rng.uniform(-0.3, 0.3) * ws, bolt = 0.03;
  const double base_h = zt - bolt;
  b.box("base", {0.2, 0.2, base_h}, xb, yf + e, base_h / 2, 0, false);
  b.box("bolt", {bolt, bolt, bolt}, xb, yf + e, base_h + bolt / 2, 0, false);
  b.has_reach = true;
  b.see_target = false;
  b.reach_W = {xb, yf + e, zt};
  b.target_W = b.reach_W;
  reachClutterAndStart(rng, b, r);
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room; a {:.2f} m wide, {:.2f} m deep shelf with its underside at {:.2f} "
      "m; the bolt's top at {:.2f} m, {:.2f} m behind its front edge (either hand, 2 cm), nothing "
      "to see",
      r.W, r.D, ws, ds, zb, zt, e);
  return b;
}

/// see_reach: a panel across the whole room (the far side cannot be walked to) with a trap of
/// 0.3-0.5 m at 1.1-1.6 m; the target on a carrier 0.4-1.2 m behind it, to be seen through the
/// trap; a handle on the panel's front face 0.15-0.3 m beside the trap, to be reached.
Body seeReachBody(Rng& rng, double target_radius) {
  Body b;
  b.stature = rng.uniform(kStatureMin, kStatureMax);
  const double W = rng.uniform(4.0, 6.0), D = rng.uniform(5.0, 7.0);
  b.walls(W, D, 0.0, kWallHeight);
  const double tx = rng.uniform(0.3, 0.5), tz = rng.uniform(0.3, 0.5);
  const double zc = rng.uniform(1.1, 1.6), xt = rng.uniform(1.2, W - 1.2);
  const double y_p = rng.uniform(0.55, 0.7) * D, t = 0.05;
  const double L = rng.uniform(0.4, 1.2);
  const double x0 = xt - tx / 2, x1 = xt + tx / 2, h = kWallHeight;
  b.box("panel_west", {x0, t, h}, x0 / 2, y_p + t / 2, h / 2, 0, false);
  b.box("panel_east", {W - x1, t, h}, (x1 + W) / 2, y_p + t / 2, h / 2, 0, false);
  const double below = zc - tz / 2, above = h - (zc + tz / 2);
  b.box("panel_below", {tx, t, below}, xt, y_p + t / 2, below / 2, 0, false);
  b.box("panel_above", {tx, t, above}, xt, y_p + t / 2, h - above / 2, 0, false);
  const double sx = rng.uniform(0.4, 0.8), sy = rng.uniform(0.3, 0.5);
  const double sz = std::max(zc + 0.3, rng.uniform(1.4, 2.0));
  const double y_c = std::min(y_p + t + L + sy / 2, D - 0.1 - sy / 2);
  const double z_t = zc + rng.uniform(-0.3, 0.3) * tz, lat = rng.uniform(-0.3, 0.3) * tx;
  b.target_W = carrierTarget(b, {sx, sy, sz}, xt + lat, y_c, 0.0, 0.0, 3, z_t, 0.0, target_radius);
  const int side = rng.integer(0, 1) == 0 ? -1 : 1;
  const double xh = xt + side * (tx / 2 + rng.uniform(0.15, 0.3));
  const double zh = zc + rng.uniform(-0.2, 0.2), hd = 0.04;
  b.box("handle", {0.03, hd, 0.14}, xh, y_p - hd / 2, zh, 0, false);
  b.has_reach = true;
  b.see_target = true;
  b.reach_W = {xh, y_p - hd, zh};
  // Clutter on the start's side only, 1.3 m off the panel.
  const Eigen::Vector2d trap(xt, y_p);
  clutterItems(rng, b, rng.integer(1, 3), W, D, 0.0, 2.0,
               [&](const Eigen::Vector2d& q, double rad) {
                 return q.y() < y_p - 1.3 - rad && b.clearOfFeet(q, 0.1);
               });
  placeStart(
      rng, b,
      [&](Rng& g) {
        const double px = g.uniform(0.45, W - 0.45);
        return Eigen::Vector2d(px, g.uniform(0.45, y_p - 0.6));
      },
      [&](const Eigen::Vector2d& q) { return (q - trap).norm() >= 1.5; });
  b.what = fmt::format(
      "{:.2f} x {:.2f} m room cut by a panel with a {:.2f} x {:.2f} m trap at {:.2f} m; the "
      "target on a carrier {:.2f} m behind it, to be seen through the trap; a handle {:.2f} m "
      "beside the trap's centre at {:.2f} m, to be reached (either hand, 2 cm)",
      W, D, tx, tz, zc, y_c - sy / 2 - y_p - t, std::abs(xh - xt), zh);
  return b;
}

/// Coplanar floor tiles under everything: thin panels with their top at exactly 0 (centre at
/// -t/2, half-height t/2: the sum is exact) or a platform from 0 to h (top h/2 + h/2 = h, exact).
/// Axis-aligned (yaw 0: an identity rotation, exactly), covering [lo, hi].
void addFloor(Rng& rng, std::vector<Primitive>& prims, FloorMode mode, double h,
              const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const int nx = rng.integer(1, 3), ny = rng.integer(1, 3);
  const double t = mode == FloorMode::kPanel ? rng.uniform(0.02, 0.06) : h;
  const double zc = mode == FloorMode::kPanel ? -t / 2 : h / 2;
  const double dx = (hi.x() - lo.x()) / nx, dy = (hi.y() - lo.y()) / ny;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      prims.push_back({fmt::format("floor_{}_{}", i, j),
                       Primitive::Shape::kBox,
                       {dx, dy, t},
                       {lo.x() + (i + 0.5) * dx, lo.y() + (j + 0.5) * dy, zc},
                       0.0,
                       {}});
    }
  }
}

RandomRoom build(RoomFamily asked, RoomFamily family, std::uint64_t seed, std::uint64_t sub_seed,
                 FloorMode floor) {
  Rng rng(sub_seed * 0x100000001B3ULL + saltOf(family));
  scene::Scene sc;
  if (family == RoomFamily::kFloorPanel) {
    floor = rng.integer(0, 1) == 0 ? FloorMode::kPanel : FloorMode::kPlatform;
  }
  double z_f = 0;
  Rng floor_rng(sub_seed * 0x100000001B3ULL + 7001);  // floor draws apart: bodies keep theirs
  if (floor == FloorMode::kPlatform) z_f = floor_rng.uniform(0.1, 0.5);
  Body b;
  switch (family) {
    case RoomFamily::kClutter:
      b = clutterBody(rng, z_f, sc.target_radius);
      break;
    case RoomFamily::kFloorPanel:
      b = clutterBody(rng, z_f, sc.target_radius);
      b.stature = rng.uniform(kStatureMin, kStatureMax);
      break;
    case RoomFamily::kWallGap:
      b = wallGapBody(rng, z_f, sc.target_radius);
      break;
    case RoomFamily::kPocket:
      b = pocketBody(rng, z_f, sc.target_radius);
      break;
    case RoomFamily::kOverheadHatch:
      b = hatchBody(rng, z_f, sc.target_radius);
      break;
    case RoomFamily::kFuselage:
      sc.target_radius = rng.uniform(0.010, 0.030);  // a small target, drawn per room
      b = fuselageBody(rng, sc.target_radius);
      break;
    case RoomFamily::kReachHole:
      b = reachHoleBody(rng);
      break;
    case RoomFamily::kReachRail:
      b = reachRailBody(rng);
      break;
    case RoomFamily::kReachBeam:
      b = reachBeamBody(rng);
      break;
    case RoomFamily::kSeeReach:
      b = seeReachBody(rng, sc.target_radius);
      break;
    case RoomFamily::kMix:
    case RoomFamily::kReachMix:
      break;  // resolved by the caller
  }
  // The turned families: the whole room about the origin (after every draw of the body).
  if (family == RoomFamily::kWallGap || family == RoomFamily::kPocket ||
      family == RoomFamily::kOverheadHatch || b.has_reach) {
    const double g = rng.uniform(-M_PI, M_PI);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(g, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (auto& p : b.prims) {
      p.p_WO = R * p.p_WO;
      p.yaw = std::remainder(p.yaw + g, 2 * M_PI);
    }
    b.target_W = R * b.target_W;
    b.reach_W = R * b.reach_W;
    b.approach_W = R * b.approach_W;
    const Eigen::Vector3d s = R * Eigen::Vector3d(b.start_x, b.start_y, 0);
    b.start_x = s.x();
    b.start_y = s.y();
    b.start_theta = std::remainder(b.start_theta + g, 2 * M_PI);
  }
  if (floor != FloorMode::kNone) {
    // Cover the vertices of every primitive (box corners, cylinder discs) plus 0.05 m.
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (const auto& p : b.prims) {
      const auto [l, h] = mesh::bounds(meshOf(p));
      lo = lo.cwiseMin(l.head<2>());
      hi = hi.cwiseMax(h.head<2>());
    }
    addFloor(floor_rng, b.prims, floor, z_f, lo.array() - 0.05, hi.array() + 0.05);
  }

  RandomRoom room;
  room.family = asked;
  room.built = family;
  room.seed = seed;
  room.floor_z = z_f;
  room.has_floor = floor != FloorMode::kNone || b.floor_panels;
  sc.name = fmt::format("{}_{}", toString(asked), seed);
  std::string floor_text;
  if (floor == FloorMode::kPanel) floor_text = "; floor: thin panels, top at z = 0";
  if (floor == FloorMode::kPlatform) {
    floor_text = fmt::format("; floor: a {:.2f} m platform, the start on it", z_f);
  }
  sc.description = fmt::format("{} room, seed {}{}: {}{}; stature {:.2f} m", toString(asked), seed,
                               asked == family ? "" : fmt::format(" (as {})", toString(family)),
                               b.what, floor_text, b.stature);
  for (const auto& p : b.prims) {
    scene::Obstacle o;
    o.name = p.name;
    o.kind = p.shape == Primitive::Shape::kBox        ? "box"
             : p.shape == Primitive::Shape::kCylinder ? "cylinder"
                                                      : "mesh";
    o.mesh_W = meshOf(p);
    scene::classify(o);  // as loadScene does: solids, surfaces and hollows
    sc.obstacles.push_back(std::move(o));
  }
  sc.target_W = b.target_W;
  sc.see_target = b.see_target;
  if (b.has_reach) {
    scene::ReachTask task;
    task.xyz_W = b.reach_W;
    task.hand = scene::Hand::kEither;
    task.tolerance = b.reach_tolerance;
    task.has_approach = b.approach_W.norm() > 0;
    if (task.has_approach) task.approach_W = b.approach_W.normalized();
    sc.reach = task;
  }
  sc.manikin.stature = b.stature;
  sc.manikin.start_x = b.start_x;
  sc.manikin.start_y = b.start_y;
  sc.manikin.start_theta = b.start_theta;
  sc.manikin.start_z = z_f;
  sc.manikin.head_limits = scene::defaultHeadLimits();
  sc.cone.min_rad = 1.0 * M_PI / 180;
  sc.cone.max_rad = 8.0 * M_PI / 180;
  sc.cone.facets = 8;
  sc.deltas.pos = 0.01;
  sc.deltas.or_rad = 0.5 * M_PI / 180;
  sc.standing_distance = 0.5;
  room.primitives = std::move(b.prims);
  room.model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  room.scene = std::move(sc);
  if (!b.placed) {
    room.discard = Discard::kNoStart;
    return room;
  }
  const auto s0 = master::initialState(room.scene);
  if (!room.model->collisionFree(s0)) {
    room.discard = Discard::kStartCollides;
  } else {
    room.viewing_pose = OmplBaseline(s0, room.model).findGoalPose();
    if (!room.viewing_pose) {
      room.discard = room.scene.reach ? Discard::kNoReachPose : Discard::kNoViewingPose;
    }
  }
  if (room.discard != Discard::kKept && room.has_floor) {
    scene::Scene bare = room.scene;
    std::erase_if(bare.obstacles,
                  [](const scene::Obstacle& o) { return o.name.starts_with("floor_"); });
    auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(bare));
    room.solvable_without_floor =
        model->collisionFree(s0) && OmplBaseline(s0, model).findGoalPose().has_value();
  }
  return room;
}

}  // namespace

const char* toString(RoomFamily f) {
  switch (f) {
    case RoomFamily::kClutter:
      return "clutter";
    case RoomFamily::kWallGap:
      return "wall_gap";
    case RoomFamily::kPocket:
      return "pocket";
    case RoomFamily::kOverheadHatch:
      return "overhead_hatch";
    case RoomFamily::kFloorPanel:
      return "floor_panel";
    case RoomFamily::kMix:
      return "mix";
    case RoomFamily::kFuselage:
      return "fuselage";
    case RoomFamily::kReachHole:
      return "reach_hole";
    case RoomFamily::kReachRail:
      return "reach_rail";
    case RoomFamily::kReachBeam:
      return "reach_beam";
    case RoomFamily::kSeeReach:
      return "see_reach";
    case RoomFamily::kReachMix:
      return "reach_mix";
  }
  return "?";
}

std::optional<RoomFamily> familyFromString(std::string_view name) {
  for (const auto f : kAllFamilies) {
    if (name == toString(f)) return f;
  }
  for (const auto f : kReachFamilies) {
    if (name == toString(f)) return f;
  }
  return std::nullopt;
}

const char* toString(Discard d) {
  switch (d) {
    case Discard::kKept:
      return "kept";
    case Discard::kNoStart:
      return "no_start";
    case Discard::kStartCollides:
      return "start_collides";
    case Discard::kNoViewingPose:
      return "no_viewing_pose";
    case Discard::kNoReachPose:
      return "no_reach_pose";
  }
  return "?";
}

RandomRoom generateRoom(RoomFamily family, std::uint64_t seed) {
  if (family == RoomFamily::kReachMix) {
    // One of the four reach families, on a derived seed (no floor: they stand on z = 0).
    Rng rng(seed * 0x100000001B3ULL + saltOf(RoomFamily::kReachMix));
    static constexpr std::array<RoomFamily, 4> kPick{RoomFamily::kReachHole, RoomFamily::kReachRail,
                                                     RoomFamily::kReachBeam, RoomFamily::kSeeReach};
    const RoomFamily f = kPick[static_cast<std::size_t>(rng.integer(0, 3))];
    return build(RoomFamily::kReachMix, f, seed, rng.next(), FloorMode::kNone);
  }
  if (family != RoomFamily::kMix) return build(family, family, seed, seed, FloorMode::kNone);
  Rng rng(seed * 0x100000001B3ULL + saltOf(RoomFamily::kMix));
  static constexpr std::array<RoomFamily, 5> kPick{RoomFamily::kClutter, RoomFamily::kWallGap,
                                                   RoomFamily::kPocket, RoomFamily::kOverheadHatch,
                                                   RoomFamily::kFloorPanel};
  const RoomFamily f = kPick[static_cast<std::size_t>(rng.integer(0, 4))];
  FloorMode floor = FloorMode::kNone;
  if (f != RoomFamily::kFloorPanel && rng.integer(0, 2) == 0) {
    floor = rng.integer(0, 1) == 0 ? FloorMode::kPanel : FloorMode::kPlatform;
  }
  const std::uint64_t sub = rng.next();
  return build(RoomFamily::kMix, f, seed, sub, floor);
}

std::optional<RandomRoom> makeRandomRoom(std::uint64_t seed) {
  auto r = generateRoom(RoomFamily::kClutter, seed);
  if (r.discard != Discard::kKept) return std::nullopt;
  return r;
}

std::string sceneJson(const RandomRoom& room, const std::string& name) {
  using nlohmann::ordered_json;
  const auto& sc = room.scene;
  const double deg = 180.0 / M_PI;
  std::string out = "{\n";
  auto field = [&out](const char* key, const ordered_json& v, bool last = false) {
    out += fmt::format("  \"{}\": {}{}\n", key, v.dump(), last ? "" : ",");
  };
  field("name", name.empty() ? sc.name : name);
  field("description",
        name.empty()
            ? sc.description
            : fmt::format("{}. Written by `bench_tasks --write-scene {} {} scenes/{}.json` "
                          "(bench/tasks/random_rooms.cpp).",
                          sc.description, toString(room.family), room.seed, name));
  out += "  \"obstacles\": [\n";
  const auto is_mesh = [](const Primitive& p) { return p.shape == Primitive::Shape::kMesh; };
  const auto& prims = room.primitives;
  const auto first_mesh = std::find_if(prims.begin(), prims.end(), is_mesh);
  const auto end_mesh = std::find_if_not(first_mesh, prims.end(), is_mesh);
  if (std::any_of(end_mesh, prims.end(), is_mesh)) {
    throw std::logic_error("sceneJson: the mesh primitives must come one after the other");
  }
  std::vector<std::string> entries;
  for (auto it = prims.begin(); it != prims.end(); ++it) {
    const auto& p = *it;
    ordered_json o;
    if (is_mesh(p)) {
      if (it != first_mesh) continue;  // one entry gives every body of the OBJ file
      if (end_mesh - first_mesh == 1) o["name"] = p.name;
      o["mesh"] = sceneMeshFile(room, name);
      entries.push_back(o.dump());
      continue;
    }
    o["name"] = p.name;
    if (p.shape == Primitive::Shape::kBox) {
      o["box"] = {p.size.x(), p.size.y(), p.size.z()};
    } else {
      o["cylinder"] = {{"radius", p.size.x()}, {"length", p.size.z()}};
    }
    o["pose"]["xyz"] = {p.p_WO.x(), p.p_WO.y(), p.p_WO.z()};
    if (p.yaw != 0.0) o["pose"]["rpy_deg"] = {0.0, 0.0, p.yaw * deg};
    entries.push_back(o.dump());
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    out += fmt::format("    {}{}\n", entries[i], i + 1 < entries.size() ? "," : "");
  }
  out += "  ],\n";
  if (sc.see_target) {
    field("target", {{"xyz", {sc.target_W.x(), sc.target_W.y(), sc.target_W.z()}},
                     {"radius", sc.target_radius}});
  }
  if (sc.reach) {
    const auto& r = *sc.reach;
    ordered_json j = {{"xyz", {r.xyz_W.x(), r.xyz_W.y(), r.xyz_W.z()}},
                      {"hand", std::string(scene::toString(r.hand))},
                      {"tolerance", r.tolerance}};
    if (r.has_approach) j["approach"] = {r.approach_W.x(), r.approach_W.y(), r.approach_W.z()};
    field("reach", j);
  }
  const auto& m = sc.manikin;
  field("manikin", {{"stature", m.stature},
                    {"start",
                     {{"x", m.start_x},
                      {"y", m.start_y},
                      {"theta_deg", m.start_theta * deg},
                      {"z", m.start_z}}}});
  field("cone", {{"min_deg", sc.cone.min_rad * deg},
                 {"max_deg", sc.cone.max_rad * deg},
                 {"facets", sc.cone.facets}});
  field("deltas", {{"pos", sc.deltas.pos}, {"or_deg", sc.deltas.or_rad * deg}});
  field("task", {{"standing_distance", sc.standing_distance}});
  field("waypoints", ordered_json::array(), true);
  out += "}\n";
  return out;
}

std::string sceneMeshFile(const RandomRoom& room, const std::string& name) {
  const bool any =
      std::any_of(room.primitives.begin(), room.primitives.end(),
                  [](const Primitive& p) { return p.shape == Primitive::Shape::kMesh; });
  if (!any) return "";
  return (name.empty() ? room.scene.name : name) + ".obj";
}

std::string sceneObj(const RandomRoom& room) {
  std::string out;
  std::size_t base = 1;  // OBJ indices are 1-based and count every vertex before them
  for (const auto& p : room.primitives) {
    if (p.shape != Primitive::Shape::kMesh) continue;
    if (out.empty()) {
      out =
          fmt::format("# {}: its mesh obstacles, one object each (bench/tasks/random_rooms.cpp)\n",
                      room.scene.name);
    }
    out += fmt::format("o {}\n", p.name);
    for (const auto& v : p.mesh_W.vertices) out += fmt::format("v {} {} {}\n", v.x(), v.y(), v.z());
    for (const auto& t : p.mesh_W.triangles) {
      out += fmt::format("f {} {} {}\n", base + t[0], base + t[1], base + t[2]);
    }
    base += p.mesh_W.vertices.size();
  }
  return out;
}

}  // namespace mkp::bench
