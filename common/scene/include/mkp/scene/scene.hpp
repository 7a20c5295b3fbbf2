#pragma once
// The scene file contract (JSON, metres, degrees in the file, radians in memory; world z up,
// floor z = 0; rpy_deg in the URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)).

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::scene {

/// Thrown for a bad scene file; what() is one line: "<file>: <field or line>: <problem>".
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Longest obstacle name (bytes): names given in the file are checked, CAD part names are
/// shortened to it (the blackboard's ObstacleRecord holds this many plus a terminator).
inline constexpr std::size_t kMaxObstacleNameBytes = 127;

struct Obstacle {
  std::string name;
  std::string kind;      // "mesh", "box", "cylinder", "sphere", "step" (one part of a STEP file)
  mesh::TriMesh mesh_W;  // tessellated, scaled and posed: world coordinates
};

struct HeadLimits {  // radians; alpha = flexion(+)/extension(-), beta = lateral bend, theta = axial
  double alpha_min, alpha_max, beta_min, beta_max, theta_min, theta_max;
};

struct ManikinParams {
  double stature = 1.75;                                          // m
  double start_x = 0, start_y = 0, start_theta = 0, start_z = 0;  // m, rad
  HeadLimits head_limits{};  // defaults documented in scene.cpp
};

struct ConeParams {
  double min_rad = 0, max_rad = 0;  // half-angle ε_c range
  int facets = 8;
};

struct Deltas {
  double pos = 0.01;  // m
  double or_rad = 0;  // rad
};

// Viewing distance, eye to target, when the scene gives none: from a comfortable near-reading
// distance (0.4 m) to the 2 m within which the benchmark's planners place their goal poses, so
// that the comfort agent and the planners choose in the same region. A task states its own.
inline constexpr double kDefaultViewingMin = 0.4;  // m
inline constexpr double kDefaultViewingMax = 2.0;  // m

struct Scene {
  std::filesystem::path source;  // the file it was read from
  std::string name;
  std::string description;  // optional free text from the file (added field)
  std::vector<Obstacle> obstacles;
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  double target_radius = 0.03;
  ManikinParams manikin;
  ConeParams cone;
  Deltas deltas;
  std::vector<Eigen::Vector2d> waypoints;  // intermediate targets on the floor (x, y)
  double standing_distance = 0.0;          // m, attraction stops at this horizontal distance
  /// The task's viewing distance, eye to target (m): the comfort agent and the navigator's
  /// viewing spots keep within it.
  double viewing_min = kDefaultViewingMin, viewing_max = kDefaultViewingMax;
  /// One line per STEP file: parts kept, triangles, cache use and time (for logs).
  std::vector<std::string> notes;
};

/// Reads and validates a scene file. Throws SceneError (one line naming file and field).
Scene loadScene(const std::filesystem::path& path);

/// Default head joint limits (radians), from ergonomic data cited in scene.cpp.
HeadLimits defaultHeadLimits();

}  // namespace mkp::scene
