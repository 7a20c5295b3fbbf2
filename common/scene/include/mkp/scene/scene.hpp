#pragma once
// The scene file contract (JSON, metres, degrees in the file, radians in memory; world z up,
// floor z = 0; rpy_deg in the URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mkp/json_reader/json_reader.hpp"
#include "mkp/mesh/shells.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::scene {

/// Thrown for a bad scene file; what() is one line: "<file>: <field or line>: <problem>".
class SceneError : public json_reader::Error {
 public:
  using json_reader::Error::Error;
};

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

// ---- Defaults and ranges: the one source (documented in scenes/README.md). A Scene built in code
// carries the same values as a scene file that leaves the fields out.
inline constexpr double kDefaultTargetRadius = 0.03;  // m
inline constexpr double kDefaultStature = 1.75;       // m
inline constexpr double kMinStature = 1.0;            // m
inline constexpr double kMaxStature = 2.3;            // m
inline constexpr double kDefaultConeMinDeg =
    1.0;  // half-angle at the start of the visibility agent
inline constexpr double kDefaultConeMaxDeg = 8.0;
inline constexpr int kDefaultConeFacets = 8;
inline constexpr int kMaxConeFacets = 256;
inline constexpr double kDefaultDeltaPos = 0.01;  // m
inline constexpr double kDefaultDeltaOrDeg = 0.5;
// The master's automatic Δ_pos (mkp::master::tick): in the clear it scales Δ_pos with the
// manikin's clearance up to this factor; 1 keeps the paper's fixed Δ_pos.
inline constexpr double kDefaultDeltaAutoMax = 8.0;
inline constexpr double kMaxDeltaAutoMax = 100.0;
inline constexpr double kDefaultStandingDistance = 0.5;  // m
inline constexpr double kHeadLimitDeg = 180.0;  // head limits are given within [-180, 180] deg

/// Longest obstacle name (bytes): names given in the file are checked, CAD part names are
/// shortened to it (the blackboard's ObstacleRecord holds this many plus a terminator).
inline constexpr std::size_t kMaxObstacleNameBytes = 127;

struct Obstacle {
  std::string name;
  std::string kind;      // "mesh" (a mesh file or one of its bodies), "box", "cylinder",
                         // "sphere", "step" (one part of a STEP file)
  mesh::TriMesh mesh_W;  // tessellated, scaled and posed: world coordinates
  /// The scene's "solid": true | false, when given: overrides the classification of every
  /// component (mesh/shells.hpp).
  std::optional<bool> solid;
  /// Per triangle of mesh_W, 1 when it bounds a solid (containment counts), else 0: the
  /// classification (loadScene and bb::sceneOf fill it; empty in a scene built in code until
  /// classify() runs: TaskModel::fromScene classifies such obstacles itself).
  std::vector<std::uint8_t> bounds_solid;
  /// What containment sees of the whole obstacle: solid, surface, hollow; std::nullopt when its
  /// components differ or it is not classified yet.
  std::optional<mesh::ShellKind> shell_kind;
  /// One phrase for logs and reports (mesh::ShellClassification::summary); empty until classified.
  std::string shells;
};

/// The classification of an obstacle's mesh, or the one its `solid` override forces.
[[nodiscard]] mesh::ShellClassification shellsOf(const Obstacle& obstacle);
/// Fills bounds_solid, shell_kind and shells from shellsOf(obstacle).
void classify(Obstacle& obstacle);

struct HeadLimits {  // radians; alpha = flexion(+)/extension(-), beta = lateral bend, theta = axial
  double alpha_min, alpha_max, beta_min, beta_max, theta_min, theta_max;
};

/// Default head joint limits (radians). Active range of motion of the cervical spine (head
/// relative to trunk), average adult, from the American Academy of Orthopaedic Surgeons, "Joint
/// Motion: Method of Measuring and Recording" (AAOS, Chicago, 1965), reproduced in most ergonomics
/// handbooks: flexion 45 deg, extension 45 deg, lateral bending 45 deg each side, rotation 60 deg
/// each side. Kapandji (The Physiology of the Joints, vol. 3) and NASA-STD-3000 (Man-Systems
/// Integration Standards, vol. I, sec. 3.3, joint motion) report ranges of the same order, with a
/// larger axial rotation (70-80 deg); AAOS is the conservative choice for a comfort-seeking
/// manikin. alpha: flexion (+) / extension (-); beta: lateral bend; theta: axial rotation.
constexpr HeadLimits defaultHeadLimits() {
  constexpr double d = kDegToRad;
  return HeadLimits{-45.0 * d, 45.0 * d, -45.0 * d, 45.0 * d, -60.0 * d, 60.0 * d};
}

struct ManikinParams {
  double stature = kDefaultStature;                               // m
  double start_x = 0, start_y = 0, start_theta = 0, start_z = 0;  // m, rad
  HeadLimits head_limits = defaultHeadLimits();
};

struct ConeParams {
  double min_rad = kDefaultConeMinDeg * kDegToRad;  // half-angle ε_c range
  double max_rad = kDefaultConeMaxDeg * kDegToRad;
  int facets = kDefaultConeFacets;
};

struct Deltas {
  double pos = kDefaultDeltaPos;                   // m
  double or_rad = kDefaultDeltaOrDeg * kDegToRad;  // rad
  double auto_max = kDefaultDeltaAutoMax;  // most the master scales Δ_pos by in the clear; 1: fixed
};

// Viewing distance, eye to target, when the scene gives none: from a comfortable near-reading
// distance (0.4 m) to the 2 m within which the benchmark's planners place their goal poses, so
// that the comfort agent and the planners choose in the same region. A task states its own.
inline constexpr double kDefaultViewingMin = 0.4;  // m
inline constexpr double kDefaultViewingMax = 2.0;  // m

// ---- Reach tasks: a hand reaches a point, within a tolerance, optionally pointing along an
// approach direction (which point of the hand is the reach agent's, with the manikin's arms).
// The scene, the study and the control commands read them with the same rules (readReach,
// mkp/scene/scene_file.hpp).
inline constexpr double kDefaultReachTolerance = 0.02;  // m
inline constexpr double kMaxReachTolerance = 0.5;       // m: beyond, it is no reach of a point

/// Which hand the reach task asks for. The values are stable (a future blackboard field).
enum class Hand : std::uint32_t { kEither = 0, kLeft, kRight };

/// "either", "left", "right": the scene file's spelling.
[[nodiscard]] std::string_view toString(Hand hand);
/// The Hand a scene file's spelling names; std::nullopt for any other text.
[[nodiscard]] std::optional<Hand> handFromString(std::string_view text);

struct ReachTask {
  Eigen::Vector3d xyz_W = Eigen::Vector3d::Zero();  // the point the hand reaches (world, m)
  Hand hand = Hand::kEither;
  double tolerance = kDefaultReachTolerance;  // m, the hand to xyz_W
  bool has_approach = false;
  /// Unit direction the hand points along toward the point (normalised at load); zero without.
  Eigen::Vector3d approach_W = Eigen::Vector3d::Zero();
  /// The obstacle the point lies on ("reach": {"part": ...}), its full name; empty: none.
  std::string part;
};

struct Scene {
  std::filesystem::path source;  // the file it was read from
  std::string name;
  std::string description;  // optional free text from the file (added field)
  std::vector<Obstacle> obstacles;
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  double target_radius = kDefaultTargetRadius;
  /// The obstacle the target lies on ("target": {"part": ...}), its full name; empty when the
  /// scene names none. Reports name it.
  std::string target_part;
  /// The reach task ("reach"), when the scene has one.
  std::optional<ReachTask> reach;
  /// Whether the target must be seen: true when the file has a "target". A scene with a reach
  /// alone still fills target_W (the reach point) and target_radius (the default), so that code
  /// that needs a point of interest keeps working, and the solve predicate skips the view.
  bool see_target = true;
  ManikinParams manikin;
  ConeParams cone;
  Deltas deltas;
  std::vector<Eigen::Vector2d> waypoints;               // intermediate targets on the floor (x, y)
  double standing_distance = kDefaultStandingDistance;  // m, attraction stops at this distance
  /// The task's viewing distance, eye to target (m): the comfort agent and the navigator's
  /// viewing spots keep within it.
  double viewing_min = kDefaultViewingMin, viewing_max = kDefaultViewingMax;
  /// One line per STEP file (parts kept, triangles, cache use and time) and per mesh file with
  /// several bodies (parts kept, triangles), for logs.
  std::vector<std::string> notes;
};

/// The obstacles a target's `part` names: the one with that exact name, else every one whose name
/// the glob matches (fnmatch, as the parts filter), in scene order.
[[nodiscard]] std::vector<std::size_t> partsNamed(const std::vector<Obstacle>& obstacles,
                                                  const std::string& name);

/// A target point on a part when the scene gives the part and no point: the centre of the part's
/// largest planar face that open space sees (its outward side free of every obstacle for 5 cm).
struct PartTarget {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  // the face's outward normal
  double face_area = 0.0;                               // m^2
  bool found = false;  // false: no face of the part is seen from open space
};
[[nodiscard]] PartTarget targetOnPart(const std::vector<Obstacle>& obstacles, std::size_t part);
/// The target radius a part gives when the scene gives none: a quarter of the part's middle
/// extent (a 20 mm nut gives 5 mm), within [kMinPartTargetRadius, kDefaultTargetRadius].
inline constexpr double kMinPartTargetRadius = 0.002;  // m
[[nodiscard]] double partTargetRadius(const Obstacle& part);

/// The reach object that readReach reads back as `task` (xyz, hand, tolerance, the normalised
/// approach when there is one, part when there is one): for writers of scene files.
[[nodiscard]] json_reader::json reachJson(const ReachTask& task);

}  // namespace mkp::scene
