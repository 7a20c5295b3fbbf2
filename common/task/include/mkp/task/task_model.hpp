#pragma once
// mkp::task: the geometric model of the access-and-visibility task (Bidault, Chablat, Chedmail,
// Pino, section 3), shared by the four agents and by the server's solve predicate, so that all
// of them see the same manikin, the same environment and the same vision cone.
//
// Frames and names follow mkp/manikin/manikin.hpp: W world (z up), T trunk, H head, E the eye
// point (centre between the eyes). T is taken by the trunk, so the target point is G ("goal"):
// p_WG.
//
// The vision cone C (paper fig. 8): apex at the eye E, axis u = (G - E)/|G - E|, base in the
// plane orthogonal to u. The base is NOT at the target itself but shortened by
// s = max(target_radius, 2 cm) towards the eye: a target mounted on a surface (a gauge on a
// panel, a connector on a box) would otherwise always be "occluded" by its own support, whose
// surface the base disc would touch or cross. 2 cm is a floor for targets given with a tiny
// radius; a target is thus declared visible when the cone reaches the front of its sphere.
//
// A small target (radius below that 2 cm floor: a connector pin, a nut face) is seen when:
//   * the line of sight reaches it: the segment from the eye to r short of G meets nothing (the
//     cone, which ends 2 cm short, does not cover its last part); and
//   * the cone is free, its half-angles scaled by k = min(1, atan(r / h) / cone_min) (h the cone's
//     height): at ε = cone_min the cone's end is no wider than the target. Seen obliquely, the
//     face the target lies on would otherwise always cross the end of a cone wider than the
//     target (a 1 cm target at 1.5 m: a 1° cone ends 2.6 cm wide, 2 cm in front of the face).
// The gaze tolerance stays ε (gaze_in_cone). Targets of 2 cm and more are seen as before.
//
// Solve conditions (evaluate()), in the order they are tested:
//   still            the blackboard's still counter >= K (K = kDefaultStillTicks = 30 unless
//                    configured): every applied step has stayed below 5% of its Δ for K ticks,
//                    i.e. the agents are in equilibrium and the pose is a result, not a transit;
//   collision_free   no manikin member crosses an obstacle's surface nor lies inside one (or
//                    contains one): collision::collides with containment detection;
//   target_visible   the cone at the current ε (never below cone_min) is free of obstacles,
//                    containment included;
//   gaze_in_cone     angle(y_s, u) <= ε (the vision axis inside C);
//   head_within_limits  α, β, θ_b inside the scene's joint limits (1e-9 rad tolerance);
//   hand_at_target   when the task asks a reach: the reaching hand at its point (reach_task.hpp).
// The view's conditions (target_visible, gaze_in_cone) are tested only when the task asks that the
// target be seen (not bb::DynamicState::reach_only); a task of a reach alone is solved without
// them. Cost: "still" is a counter test, so while the agents move the per-tick check is free; the
// geometric tests (16 early-exit collides() plus one small cone query) run only on still ticks.
//
// TaskModel is move-only (it owns FCL BVHs) and thread-compatible: its const functions only read.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/collision/collision_line.hpp"
#include "mkp/comfort/comfort.hpp"
#include "mkp/manikin/manikin.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/state/state.hpp"
#include "mkp/task/reach_task.hpp"

namespace mkp::task {

/// Consecutive still ticks required by the solve predicate unless configured otherwise.
inline constexpr std::uint32_t kDefaultStillTicks = 30;
/// Least shortening of the cone in front of the target (m), see the file comment.
inline constexpr double kMinConeShortening = 0.02;
/// Support surfaces (m): the manikin's collision model starts this far above its soles, so that
/// any surface whose top lies within it under the feet (a floor, a platform, a thin floor panel,
/// the coplanar faces of a mesh floor from a DMU, with their millimetre joins) carries the
/// manikin instead of colliding with it; the side of a step or a kerb higher than this still
/// meets the feet. Recognised from the geometry, so a scene need not mark its supports.
inline constexpr double kSupportTolerance = 0.01;
/// Round the reach point, beyond the reach's tolerance, what the reaching hand may touch (m): half
/// a hand's thickness, the palm centre being inside the hand.
inline constexpr double kTouchMargin = 0.02;
/// Tolerance on the head joint limits (rad).
inline constexpr double kLimitTolerance = 1e-9;

/// The static task parameters (from the scene).
struct TaskParams {  // defaults: the scene library's (a TaskParams{} is paramsOf(Scene{}))
  double stature = scene::kDefaultStature;                         // m
  scene::HeadLimits head_limits = scene::defaultHeadLimits();      // rad
  double cone_min = scene::kDefaultConeMinDeg * scene::kDegToRad;  // half-angle range, rad
  double cone_max = scene::kDefaultConeMaxDeg * scene::kDegToRad;
  int cone_facets = scene::kDefaultConeFacets;
  double standing_distance = scene::kDefaultStandingDistance;  // m, where attraction stops
  double viewing_min = scene::kDefaultViewingMin;  // m, the task's eye-target viewing distance
  double viewing_max = scene::kDefaultViewingMax;
};

[[nodiscard]] manikin::TrunkPose trunkPose(const bb::DynamicState& s);
[[nodiscard]] manikin::HeadAngles headAngles(const bb::DynamicState& s);
[[nodiscard]] Eigen::Vector3d targetOf(const bb::DynamicState& s);
/// s = max(target_radius, kMinConeShortening).
[[nodiscard]] double coneShortening(double target_radius);
/// A target smaller than kMinConeShortening (see the file comment).
[[nodiscard]] bool smallTarget(double target_radius);
/// The factor the cone's half-angles are scaled by (see the file comment): 1 unless the target is
/// small, else min(1, atan(r / h) / cone_min) for the eye-target distance `eye_target`.
[[nodiscard]] double coneAngleScale(double eye_target, double target_radius, double cone_min);
/// Heading angle theta that makes y_T point along the horizontal direction (dx, dy).
[[nodiscard]] double headingToward(double dx, double dy);
/// The trunk heading given for intermediate target i on the blackboard, if any (else the trunk
/// faces the target it walks to).
[[nodiscard]] std::optional<double> waypointHeading(const bb::DynamicState& s, std::uint32_t i);
/// The trunk heading given with what attraction walks to now: the active intermediate target's,
/// or once they are passed the standing spot's (std::nullopt: none given, the trunk faces its way).
[[nodiscard]] std::optional<double> givenHeading(const bb::DynamicState& s);

/// The trunk heading at which the eye faces the target: the floor projection of the eye-target
/// line along the trunk's forward axis, the trunk at the state's position and the head at its
/// angles. The eye sits ahead of the trunk's axis, so turning the trunk moves it, and the eye's
/// bearing of the target turns back by about e/d of the turn (e the eye's offset, d its distance
/// to the target: a third at 0.3 m); an agent re-taking that bearing every tick overshoots the
/// heading, and two agents posting it at once (attraction and the navigator) met a limit cycle.
/// The heading is the fixed point of that bearing, found by secant steps; where none is found,
/// the bearing itself. std::nullopt when the eye is within `min_distance` of the target's floor
/// point (its bearing is noise there).
[[nodiscard]] std::optional<double> eyeFacingHeading(const manikin::Manikin& manikin,
                                                     const bb::DynamicState& s,
                                                     double min_distance);

/// The faceted vision cone C in world coordinates.
struct VisionCone {
  bool valid = false;  // false when the eye is within the shortening of the target (no cone)
  Eigen::Vector3d p_WE = Eigen::Vector3d::Zero();  // apex (eye)
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // base centre
  Eigen::Vector3d u_W = Eigen::Vector3d::UnitY();  // unit axis, eye -> target
  double height = 0.0;                             // |B - E|, m
  double eye_target = 0.0;                         // |G - E|, m
  double half_angle = 0.0;                         // of mesh_W, rad (ε, scaled for a small target)
  mesh::TriMesh mesh_W;                            // mesh::makeFacetedCone layout
  /// A small target's line of sight: a needle from the eye to r short of the target.
  bool has_sight = false;
  mesh::TriMesh sight_W;
};

/// Builds C for an eye point, a target and a half-angle (clamped into (0, 89.9 deg)).
[[nodiscard]] VisionCone makeVisionCone(const Eigen::Vector3d& p_WE, const Eigen::Vector3d& p_WG,
                                        double target_radius, double eps, int facets);

/// The cone's vertices in mesh::makeFacetedCone's order (apex, base centre, ring), with the base
/// frame built from `helper` (the one makeFacetedCone picks: unit x unless |u_x| >= 0.9, then
/// unit y). Lets a caller differentiate the vertices with the frame held fixed.
[[nodiscard]] std::vector<Eigen::Vector3d> coneVertices(const Eigen::Vector3d& p_WE,
                                                        const Eigen::Vector3d& p_WG,
                                                        double target_radius, double eps,
                                                        int facets, const Eigen::Vector3d& helper);
/// The helper axis makeFacetedCone uses for the unit axis u.
[[nodiscard]] Eigen::Vector3d coneHelper(const Eigen::Vector3d& u);

/// d(length)/d(trunk x, y, theta): m/m, m/m, m/rad.
struct TrunkGradient {
  double x = 0.0, y = 0.0, theta = 0.0;
};

/// Collision of all manikin members with the environment.
struct ManikinContact {
  double length = 0.0;                 // sum of the members' collision-line lengths, m
  bool inside = false;                 // some member contained in / containing an obstacle
  std::size_t members_in_contact = 0;  // members that collide either way
  /// Sum of the crossing members' gradients. A member whose gradient vanishes although it
  /// crosses (a prismatic part through a face at right angles: its section, hence l, does not
  /// change with depth) gets a stand-in: -Σ l_seg n_env over its segments (into the faces met).
  TrunkGradient gradient;
  bool degenerate = false;               // some member needed that stand-in
  TrunkGradient fallback;                // sum of the contained members' fallback gradients
  std::vector<std::uint32_t> obstacles;  // obstacles in contact (either way), ascending
  /// Unit floor directions (x, y) of each colliding member's gradient (fallback when contained).
  std::vector<Eigen::Vector2d> member_normals;
  /// True when moving the trunk along the floor direction `dir` increases no member's collision
  /// by more than `tolerance` (cosine with each member's gradient): a slide tangent to every
  /// contact, never into a corner.
  [[nodiscard]] bool slideAllowed(const Eigen::Vector2d& dir, double tolerance = 0.3) const {
    const double n = dir.norm();
    if (!(n > 0)) return false;
    return std::none_of(member_normals.begin(), member_normals.end(),
                        [&](const Eigen::Vector2d& m) { return m.dot(dir) / n > tolerance; });
  }
  [[nodiscard]] bool collides() const { return length > 0.0 || inside; }
};

/// The members of one arm (upper arm, forearm, hand), as indices into the manikin's members.
using ArmMembers = std::array<std::size_t, 3>;

/// The collision of one arm's members with the environment and its gradient in the arm's joints
/// (the paper's collision-line gradient, taken with respect to the arm: the forearm slides round
/// the edge of an access hole instead of the trunk backing away from it).
struct ArmContact {
  double length = 0.0;                                 // the arm members' collision-line lengths, m
  bool inside = false;                                 // some arm member lies in an obstacle
  std::array<double, manikin::kArmJoints> gradient{};  // d(length)/d(joint), m/rad
  [[nodiscard]] bool collides() const { return length > 0.0 || inside; }
};

/// A colliding manikin member and the obstacles it crosses or lies in (for reports).
struct MemberCollision {
  std::string member;
  std::vector<std::uint32_t> obstacles;  // ascending
};

class TaskModel {
 public:
  /// Builds the environment BVH and the manikin's members. Throws std::invalid_argument for an
  /// empty environment or a bad stature (message names the value). `obstacle_names[i]` names
  /// obstacle i in reports; missing ones are "obstacle_<i>". `bounds_solid[t]`: whether triangle
  /// t bounds a solid (collision::CollisionEnvironment; empty: all do).
  /// `environment`, when given, is that environment's collision model built elsewhere (the
  /// session's shared model): it is used instead of building one, after checking that its
  /// triangle count is env_W's (std::invalid_argument otherwise).
  TaskModel(const mesh::TriMesh& env_W, std::vector<std::uint32_t> obstacle_of_triangle,
            const TaskParams& params, std::vector<std::string> obstacle_names = {},
            std::vector<std::uint8_t> bounds_solid = {},
            std::shared_ptr<const collision::CollisionEnvironment> environment = nullptr);
  /// Over an environment's collision model built elsewhere (shared, or mapped from the
  /// session's model segment): no mesh is copied.
  TaskModel(std::shared_ptr<const collision::CollisionEnvironment> environment,
            const TaskParams& params, std::vector<std::string> obstacle_names = {});
  /// The scene's obstacles with their classification (scene::Obstacle::bounds_solid; an obstacle
  /// not classified yet, as in a scene built in code, is classified here by the same rule).
  /// `environment`: as above (built from environmentInputs(scene)).
  [[nodiscard]] static TaskModel fromScene(
      const scene::Scene& scene,
      std::shared_ptr<const collision::CollisionEnvironment> environment = nullptr);
  /// What the environment's collision model is built from: the scene's obstacles merged in
  /// order, the obstacle of each triangle, whether each bounds a solid.
  struct EnvironmentInputs {
    mesh::TriMesh mesh_W;
    std::vector<std::uint32_t> obstacle_of_triangle;
    std::vector<std::uint8_t> bounds_solid;
    std::vector<std::string> names;
  };
  [[nodiscard]] static EnvironmentInputs environmentInputs(const scene::Scene& scene);
  /// collision::geometryHash of environmentInputs(scene), without merging the meshes: the key
  /// a session looks its model up by. Also the triangle count (0: no environment).
  [[nodiscard]] static std::pair<std::uint64_t, std::size_t> environmentHash(
      const scene::Scene& scene);
  /// Parameters of a scene file, without the environment (for tests and tools).
  [[nodiscard]] static TaskParams paramsOf(const scene::Scene& scene);

  TaskModel(TaskModel&&) noexcept;
  TaskModel& operator=(TaskModel&&) noexcept;
  TaskModel(const TaskModel&) = delete;
  TaskModel& operator=(const TaskModel&) = delete;
  ~TaskModel();

  [[nodiscard]] const collision::CollisionEnvironment& environment() const;
  [[nodiscard]] const manikin::Manikin& manikin() const;
  [[nodiscard]] std::size_t memberCount() const;
  [[nodiscard]] const collision::CollisionBody& body(std::size_t member) const;
  [[nodiscard]] const TaskParams& params() const;
  /// The triangles of each obstacle (indices into environment()'s triangles).
  [[nodiscard]] std::size_t obstacleCount() const;
  [[nodiscard]] std::span<const std::uint32_t> obstacleTriangles(std::size_t obstacle) const;
  /// Convex hull (counter-clockwise) of the floor projections (x, y) of an obstacle's vertices:
  /// extents of an obstacle along floor directions in O(hull) rather than O(triangles).
  [[nodiscard]] const std::vector<Eigen::Vector2d>& obstacleFootprint(std::size_t obstacle) const;

  [[nodiscard]] Eigen::Vector3d eye(const bb::DynamicState& s) const;
  [[nodiscard]] Eigen::Vector3d gaze(const bb::DynamicState& s) const;
  /// C for this state at half-angle eps (scaled for a small target, with its line of sight).
  [[nodiscard]] VisionCone cone(const bb::DynamicState& s, double eps) const;

  /// Every member's collision line and the summed trunk gradient about the trunk axis; the
  /// members in `skip` are left out (the reaching arm, whose contact its joints resolve).
  [[nodiscard]] ManikinContact contact(const bb::DynamicState& s, const ArmMembers& skip) const;
  [[nodiscard]] ManikinContact contact(const bb::DynamicState& s) const {
    return contact(s, kNoMembers);
  }
  /// The members of one arm.
  [[nodiscard]] ArmMembers armMembers(manikin::Side side) const;
  /// One arm's collision and, with `gradient`, its gradient in the arm's joints (ArmContact;
  /// analytic, from the same three member queries; without it the gradient is zero).
  [[nodiscard]] ArmContact armContact(const bb::DynamicState& s, manikin::Side side,
                                      bool gradient = true) const;
  /// armContact(s, side).collides() == false, by early-exit member tests (memberCollides): the
  /// test of a way's arms, without the contact's length and gradient.
  [[nodiscard]] bool armClear(const bb::DynamicState& s, manikin::Side side) const;
  /// The obstacles the reach point lies on or in: those a ball round it meets, of the reach's
  /// tolerance plus kTouchMargin plus half a hand length (the fingers reach past the palm centre:
  /// a hand round a connector also touches its mount), ascending; empty without a reach. The
  /// reaching hand, and only it, may touch them.
  [[nodiscard]] std::vector<std::uint32_t> touchedObstacles(const bb::DynamicState& s) const;
  /// Whether member `member` crosses an obstacle or lies in one (or contains one); the reaching
  /// hand's touch of touchedObstacles() does not count.
  [[nodiscard]] bool memberCollides(const bb::DynamicState& s, std::size_t member) const;
  /// No member index: contact() skips nothing.
  static constexpr ArmMembers kNoMembers = {SIZE_MAX, SIZE_MAX, SIZE_MAX};
  /// No member collides (crossing or containment); stops at the first that does.
  [[nodiscard]] bool collisionFree(const bb::DynamicState& s) const;
  /// Names of the members that collide (for reports).
  [[nodiscard]] std::vector<std::string> collidingMembers(const bb::DynamicState& s) const;
  /// Each colliding member with the obstacles involved: those its surface crosses, those it lies
  /// in (or that lie in it), else, for a touch that gives no crossing length (coplanar faces),
  /// the nearest obstacle. Reports only: one full query per colliding member.
  [[nodiscard]] std::vector<MemberCollision> memberCollisions(const bb::DynamicState& s) const;
  /// The obstacles that block C or its line of sight (crossing or inside), ascending; empty when
  /// C is free.
  [[nodiscard]] std::vector<std::uint32_t> coneObstacles(const VisionCone& c) const;
  /// The name of obstacle i (from the scene), "obstacle_<i>" when the scene gave none.
  [[nodiscard]] std::string obstacleName(std::size_t obstacle) const;
  /// Collision line of C (no gradient); an invalid cone has length 0.
  [[nodiscard]] collision::CollisionLine coneCollision(const VisionCone& c) const;
  /// Whether C is blocked (coneCollision(c).collides()) or, for a small target, its line of
  /// sight; stops at the first crossing.
  [[nodiscard]] bool coneBlocked(const VisionCone& c) const;
  /// Whether a small target's line of sight is blocked (false when C has none).
  [[nodiscard]] bool sightBlocked(const VisionCone& c) const;
  [[nodiscard]] bool coneFree(const bb::DynamicState& s, double eps) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The shadow that obstacles cast, seen from the target G, on the eye's lateral line: the
/// horizontal line through the eye E perpendicular to the floor projection of u. Each obstacle
/// triangle is clipped to the slab between E and G (only what lies between them can hide G),
/// projected centrally from G onto the vertical plane through E, and cut by that line; the
/// union of the intervals is searched for the component containing E. Returns the lateral
/// offsets (m, along `lateral_W` = z x u_xy / |u_xy|) of its two ends, or nothing when E is not
/// in shadow on that line. Cost: linear in the given obstacles' triangles.
struct LateralShadow {
  bool in_shadow = false;
  Eigen::Vector3d lateral_W = Eigen::Vector3d::UnitX();
  double left = 0.0, right = 0.0;  // ends, left <= 0 <= right
};
[[nodiscard]] LateralShadow lateralShadow(const TaskModel& model, const Eigen::Vector3d& p_WE,
                                          const Eigen::Vector3d& p_WG,
                                          const std::vector<std::uint32_t>& obstacles);

/// The solve conditions for one state (see the file comment).
struct Evaluation {
  bool view_asked = true;       // the task asks that the target be seen (else the view conditions
                                // are not tested and stay false)
  bool reach_asked = false;     // the task asks that a hand reach its point
  bool hand_at_target = false;  // true too when no reach is asked
  HandReach hand;               // the reaching hand (with a reach)
  bool still = false;
  bool collision_free = false;
  bool target_visible = false;
  bool gaze_in_cone = false;
  bool head_within_limits = false;
  bool solved = false;
  bool evaluated = false;  // false when a short-circuit stopped before the geometric tests
  std::string failed;      // first failing condition's name, empty when solved
  double gaze_error_rad = 0.0;
  double eye_target_m = 0.0;
  Eigen::Vector3d eye_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d gaze_W = Eigen::Vector3d::UnitY();
};

/// Evaluates the solve conditions. With `short_circuit`, returns as soon as one fails (and skips
/// everything geometric when the state is not still): the per-tick path of the server. Without
/// it every condition is computed (reports).
[[nodiscard]] Evaluation evaluate(const TaskModel& model, const bb::DynamicState& s,
                                  std::uint32_t still_ticks_needed, bool short_circuit);

/// `s` with the trunk at (x, y) turned to face the target (floor direction trunk -> target) and the
/// head aimed at it (two fixed-point passes over the eye position, which moves with the head), the
/// joint limits NOT applied, and ε at the cone's minimum: the pose that viewing-spot searches
/// test with evaluate(). The trunk keeps its heading when it stands on the target's floor point.
[[nodiscard]] bb::DynamicState facingTarget(const TaskModel& model, const bb::DynamicState& s,
                                            double x, double y);
/// The same with the trunk at heading `theta`, turned from the target: the head's axial rotation
/// and flexion make up (manikin::headAnglesToward, beta = 0).
[[nodiscard]] bb::DynamicState aimedFrom(const TaskModel& model, const bb::DynamicState& s,
                                         double x, double y, double theta);
/// The rotation of the upper-body frame U in the world (the head's angles are relative to it).
[[nodiscard]] Eigen::Matrix3d upperBodyRotation(const manikin::Manikin& m,
                                                const bb::DynamicState& s);
/// The scene's head joint limits as the ranges of mkp::comfort's joint-range discomfort.
[[nodiscard]] comfort::HeadRanges headRanges(const scene::HeadLimits& limits);
/// Whether the head angles of `s` are within the model's joint limits (kLimitTolerance).
[[nodiscard]] bool headWithinLimits(const TaskModel& model, const bb::DynamicState& s);
/// The angle (rad) between the vision axis y_s of `s` and the eye-target line u; 0 when the eye is
/// on the target. The solve predicate's gaze_in_cone compares it with ε.
[[nodiscard]] double gazeError(const TaskModel& model, const bb::DynamicState& s);

/// Comfort of the head posture (mkp::comfort), trunk upright.
[[nodiscard]] comfort::ComfortReport comfortOf(const bb::DynamicState& s);

}  // namespace mkp::task
