#include "random_rooms.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "mkp/master/master.hpp"
#include "mkp/mesh/tri_mesh.hpp"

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

}  // namespace

std::optional<RandomRoom> makeRandomRoom(std::uint64_t seed) {
  Rng rng(seed * 0x100000001B3ULL + 17);
  scene::Scene sc;
  sc.name = "room_" + std::to_string(seed);
  sc.description = "random cluttered room, seed " + std::to_string(seed);
  const double W = rng.uniform(4.0, 7.0), D = rng.uniform(4.0, 7.0);
  auto add = [&sc](std::string name, std::string kind, mesh::TriMesh m) {
    sc.obstacles.push_back(scene::Obstacle{std::move(name), std::move(kind), std::move(m)});
  };
  // Walls: four slabs around [0, W] x [0, D].
  const double t = kWallThickness, h = kWallHeight;
  add("wall_south", "box",
      mesh::transformed(mesh::makeBox({W + 2 * t, t, h}), pose(W / 2, -t / 2, h / 2, 0)));
  add("wall_north", "box",
      mesh::transformed(mesh::makeBox({W + 2 * t, t, h}), pose(W / 2, D + t / 2, h / 2, 0)));
  add("wall_west", "box",
      mesh::transformed(mesh::makeBox({t, D, h}), pose(-t / 2, D / 2, h / 2, 0)));
  add("wall_east", "box",
      mesh::transformed(mesh::makeBox({t, D, h}), pose(W + t / 2, D / 2, h / 2, 0)));

  std::vector<Footprint> feet;
  // The target carrier: a tall box, the target on one of its side faces.
  {
    const double sx = rng.uniform(0.4, 1.0), sy = rng.uniform(0.4, 1.0), sz = rng.uniform(1.2, 2.2);
    const double x = rng.uniform(0.8, W - 0.8), y = rng.uniform(0.8, D - 0.8),
                 yaw = rng.uniform(-M_PI, M_PI);
    const auto X_WB = pose(x, y, sz / 2, yaw);
    add("carrier", "box", mesh::transformed(mesh::makeBox({sx, sy, sz}), X_WB));
    feet.push_back({{x, y}, 0.5 * std::hypot(sx, sy)});
    const int face = rng.integer(0, 3);  // +x, -x, +y, -y of the box frame
    const double z = rng.uniform(1.0, std::min(sz, 2.2) - 0.05);
    const double off = sc.target_radius + 0.01;
    Eigen::Vector3d p_B;
    if (face < 2) {
      p_B = {(face == 0 ? 1 : -1) * (sx / 2 + off), rng.uniform(-0.4, 0.4) * sy, z - sz / 2};
    } else {
      p_B = {rng.uniform(-0.4, 0.4) * sx, (face == 2 ? 1 : -1) * (sy / 2 + off), z - sz / 2};
    }
    sc.target_W = X_WB * p_B;
  }
  // Equipment.
  const int items = rng.integer(4, 10);
  for (int i = 0; i < items; ++i) {
    const double x = rng.uniform(0.3, W - 0.3), y = rng.uniform(0.3, D - 0.3),
                 yaw = rng.uniform(-M_PI, M_PI);
    const double sz = rng.uniform(0.4, 2.0);
    if (rng.integer(0, 2) < 2) {
      const double sx = rng.uniform(0.3, 1.2), sy = rng.uniform(0.3, 1.2);
      add("box_" + std::to_string(i), "box",
          mesh::transformed(mesh::makeBox({sx, sy, sz}), pose(x, y, sz / 2, yaw)));
      feet.push_back({{x, y}, 0.5 * std::hypot(sx, sy)});
    } else {
      const double r = rng.uniform(0.15, 0.4);
      add("cylinder_" + std::to_string(i), "cylinder",
          mesh::transformed(mesh::makeCylinder(r, sz), pose(x, y, sz / 2, yaw)));
      feet.push_back({{x, y}, r});
    }
  }
  // Start: away from the walls, the items' footprints (0.35 m clearance) and the target.
  const Eigen::Vector2d g(sc.target_W.x(), sc.target_W.y());
  bool placed = false;
  for (int k = 0; k < 200 && !placed; ++k) {
    const Eigen::Vector2d p(rng.uniform(0.45, W - 0.45), rng.uniform(0.45, D - 0.45));
    if ((p - g).norm() < 1.5) continue;
    bool clear = true;
    for (const auto& f : feet) clear = clear && (p - f.c).norm() > f.r + 0.35;
    if (!clear) continue;
    sc.manikin.start_x = p.x();
    sc.manikin.start_y = p.y();
    sc.manikin.start_theta = rng.uniform(-M_PI, M_PI);
    placed = true;
  }
  if (!placed) return std::nullopt;
  // Stature, head limits, cone, deltas and standing distance: the scene format's defaults
  // (scene.hpp), as for a scene file that leaves them out.

  RandomRoom room;
  room.seed = seed;
  room.model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
  room.scene = std::move(sc);
  if (!room.model->collisionFree(master::initialState(room.scene))) return std::nullopt;
  return room;
}

}  // namespace mkp::bench
