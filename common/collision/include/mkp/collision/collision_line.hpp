#pragma once
// The paper's collision criterion (Bidault et al., section 3.2 "Repulsion agent"): the length l
// of the collision line, i.e. of the intersection curve between a body's surface and the
// environment's surface, l = sum_i l_i over intersecting triangle pairs, and its gradient.
//
// Units: metres and radians. l is in m; dl/dv (translation) is dimensionless, dl/domega is in
// m/rad. Sign convention: every gradient points where l GROWS; a repulsion moves along -grad.
//
// How: a descent of the two FCL OBBRSS trees yields the triangle pairs whose boxes overlap (our
// own, not fcl::collide: no second triangle test, no Contact per pair), each segment is computed
// by intersectTriangles() (triangle_intersection.hpp; coplanar pairs give nothing), and the
// gradient is the analytic derivative of each segment endpoint under the motion of the body's
// vertices, from the same single query (no finite differences).
//
// Containment: surfaces that do not cross give l = 0 even when a member is wholly inside an
// obstacle or an obstacle wholly inside the member. When detect_containment is on, both cases
// are detected (ray parity, see CollisionEnvironment::obstaclesContaining) for the obstacles
// with zero length, `inside` is set, and `fallback_gradient` gives a way out: it is the
// gradient of the distance |p_body - q_env| between the nearest surface points (an FCL distance
// query), i.e. a unit translational direction pointing away from the nearest way out, so that
// moving along -fallback_gradient takes the body's surface toward the obstacle's nearest
// surface and out (same "repulse along -grad" rule as the main gradient).
//
// Semantics to keep in mind: coplanar contact (a sole flat on the floor) gives no length, while
// collides() (FCL's test) reports it; a room modelled as one closed box counts as containing
// everything inside it -- model walls as slabs.
//
// Costs (bench/geometry, quiet 2-core 2.1 GHz VM, capsule of 256 triangles): clear of the
// environment 1-2 us whatever its size (1k..1.3M triangles); in contact 40-130 us (1k-200k),
// 0.2-0.5 ms (0.8-1.3M), growing with the number of crossing pairs; a 12-triangle cone rebuilt per
// call 3 us clear, 10-70 us in contact; lineCollides stops at the first crossing, and for a body
// of at most 64 triangles builds no tree for it (the environment's tree against the body's box).
// Every query with detect_containment also scans the obstacles' bounding boxes (O(obstacles)),
// and casts parity rays only where a box could hold the body or the body's box an obstacle.
// Thread-compatible: all functions here are const on their inputs (see collision_geometry.hpp).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision {

/// Gradient with respect to a world-frame twist (omega, v) about a world point C: a body point
/// at p_WP moves by v + omega x (p_WP - p_WC). For the trunk (x, y, theta) with C on its
/// vertical axis: dl/dx = v.x(), dl/dy = v.y(), dl/dtheta = w.z().
struct TwistGradient {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< dl/domega, m/rad
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< dl/dv, m/m
};

/// One piece of the collision line (world frame), for drawing.
struct LineSegment {
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  std::uint32_t body_triangle = 0;
  std::uint32_t env_triangle = 0;
  std::uint32_t obstacle = 0;
};

struct QueryOptions {
  bool keep_segments = false;      ///< fill CollisionLine::segments
  bool detect_containment = true;  ///< run the containment test (see the file comment)
  /// Cap on crossing triangle pairs; hitting it stops the query and sets `truncated`.
  std::size_t max_pairs = 1u << 20;
  /// Obstacles (ascending) whose crossings add to the lengths but not to a gradient: those a
  /// caller leaves out of the length it descends (a hand's touch of the part it reaches). The
  /// containment fallback gradient ignores it.
  std::span<const std::uint32_t> gradient_skip{};
};

struct CollisionLine {
  double length = 0.0;                      ///< l, m
  std::size_t pairs = 0;                    ///< triangle pairs with a segment of positive length
  std::vector<double> length_per_obstacle;  ///< size = env.obstacleCount(), m
  std::vector<LineSegment> segments;        ///< only with QueryOptions::keep_segments
  bool truncated = false;                   ///< max_pairs was reached: length is a lower bound
  /// Containment either way (body inside an obstacle or obstacle inside the body) for an
  /// obstacle whose surfaces do not cross the body's.
  bool inside = false;
  std::vector<std::uint32_t> inside_obstacles;  ///< the obstacles concerned, ascending

  [[nodiscard]] bool collides() const { return length > 0.0 || inside; }
};

struct RigidCollisionLine : CollisionLine {
  TwistGradient gradient;  ///< of l (less QueryOptions::gradient_skip's); zero when length == 0
  /// Non-zero only when inside: v is the unit direction (p_body - q_env) between the nearest
  /// surface points, w = (p_body - p_WC) x v.
  TwistGradient fallback_gradient;
};

struct GeneralCollisionLine : CollisionLine {
  Eigen::VectorXd gradient;           ///< dl/dparams, size k
  Eigen::VectorXd fallback_gradient;  ///< size k; non-zero only when inside
};

/// Length of the collision line of `body` at pose X_WM, without gradient.
CollisionLine collisionLine(const CollisionEnvironment& env, const CollisionBody& body,
                            const Eigen::Isometry3d& X_WM, const QueryOptions& options = {});

/// Length and rigid gradient: twist about the world point p_WC (see TwistGradient).
RigidCollisionLine collisionLineRigid(const CollisionEnvironment& env, const CollisionBody& body,
                                      const Eigen::Isometry3d& X_WM, const Eigen::Vector3d& p_WC,
                                      const QueryOptions& options = {});

/// Length and gradient for a body whose shape changes between calls (e.g. the faceted vision
/// cone): body_W is the body in world frame, rebuilt per call (its BVH is built here, cheap for
/// tens of triangles), and J_W[j] = d p_W(vertex j) / d params (3 x k, the same k for all; an
/// empty vector means k = 0, no gradient). Returns dl/dparams. Throws std::invalid_argument for
/// an empty mesh or when J_W's size or shapes do not match.
GeneralCollisionLine collisionLineGeneral(
    const CollisionEnvironment& env, const mesh::TriMesh& body_W,
    const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& J_W,
    const QueryOptions& options = {});

/// The answer of collisionLineGeneral(env, body_W, {}).collides() -- a crossing of positive
/// length or, with detect_containment, containment -- stopping at the first crossing pair. For a
/// body rebuilt per call (the vision cone) whose only question is "blocked or not".
bool lineCollides(const CollisionEnvironment& env, const mesh::TriMesh& body_W,
                  bool detect_containment = true);

/// Cheap boolean: surfaces cross (FCL, stops at the first pair) or, when nothing crosses and
/// detect_containment, one lies inside the other.
bool collides(const CollisionEnvironment& env, const CollisionBody& body,
              const Eigen::Isometry3d& X_WM, bool detect_containment = true);

struct DistanceResult {
  double distance = 0.0;                           ///< m; 0 when the surfaces touch or cross
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  ///< nearest point on the body
  Eigen::Vector3d p_WE = Eigen::Vector3d::Zero();  ///< nearest point on the environment
  std::uint32_t body_triangle = 0;
  std::uint32_t env_triangle = 0;
  std::uint32_t obstacle = 0;
};

/// Minimum distance between the body's surface and the environment's surface (FCL, OBBRSS), for
/// clearance reporting. Surface distance: a body wholly inside an obstacle gets its distance to
/// the obstacle's walls, not 0 (use collides() for that). Nearest points are meaningless when
/// the surfaces cross (distance 0).
DistanceResult minimumDistance(const CollisionEnvironment& env, const CollisionBody& body,
                               const Eigen::Isometry3d& X_WM);

}  // namespace mkp::collision
