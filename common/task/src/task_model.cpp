#include "mkp/task/task_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "mkp/task/reach_task.hpp"

namespace mkp::task {

namespace {
constexpr double kMaxHalfAngle = 89.9 * M_PI / 180.0;
constexpr double kMinHalfAngle = 1e-6;
constexpr double kDegenerateGradient = 1e-6;  // |dl/d(x, y)| + |dl/dθ| (1/m units) below: none
}  // namespace

manikin::TrunkPose trunkPose(const bb::DynamicState& s) { return {s.x, s.y, s.theta, s.z}; }
manikin::HeadAngles headAngles(const bb::DynamicState& s) { return {s.alpha, s.beta, s.theta_b}; }
Eigen::Vector3d targetOf(const bb::DynamicState& s) {
  return {s.target[0], s.target[1], s.target[2]};
}
double coneShortening(double target_radius) { return std::max(target_radius, kMinConeShortening); }
bool smallTarget(double target_radius) { return target_radius < kMinConeShortening; }
double coneAngleScale(double eye_target, double target_radius, double cone_min) {
  if (!smallTarget(target_radius)) return 1.0;
  const double h = eye_target - coneShortening(target_radius);
  if (!(h > 0.0) || !(cone_min > 0.0) || !std::isfinite(h)) return 1.0;
  return std::min(1.0, std::atan(target_radius / h) / cone_min);
}
// y_T = (-sin theta, cos theta): theta = atan2(-dx, dy).
double headingToward(double dx, double dy) { return std::atan2(-dx, dy); }

std::optional<double> waypointHeading(const bb::DynamicState& s, std::uint32_t i) {
  if (i >= s.waypoint_count || !bb::headingBit(s.waypoint_heading_mask, i)) return std::nullopt;
  return s.waypoint_headings[i];
}

std::optional<double> givenHeading(const bb::DynamicState& s) {
  if (s.waypoint_active < s.waypoint_count) return waypointHeading(s, s.waypoint_active);
  if (s.spot_set && s.spot_heading_set) return s.spot_heading;
  return std::nullopt;
}

std::optional<double> eyeFacingHeading(const manikin::Manikin& manikin, const bb::DynamicState& s,
                                       double min_distance) {
  const Eigen::Vector3d G = targetOf(s);
  const manikin::HeadAngles head = headAngles(s);
  // The eye's bearing of the target with the trunk at heading θ; nullopt within min_distance.
  auto bearing = [&](double theta) -> std::optional<double> {
    manikin::TrunkPose pose = trunkPose(s);
    pose.theta = theta;
    const Eigen::Vector3d eye = manikin.p_WE(pose, head, bodyPose(s));
    const Eigen::Vector2d u(G.x() - eye.x(), G.y() - eye.y());
    if (!(u.norm() >= min_distance)) return std::nullopt;
    return headingToward(u.x(), u.y());
  };
  // The error f(θ) = bearing(θ) - θ; its root is the heading.
  auto error = [&](double theta) -> std::optional<double> {
    const std::optional<double> b = bearing(theta);
    if (!b) return std::nullopt;
    return std::remainder(*b - theta, 2 * M_PI);
  };
  const std::optional<double> here = bearing(s.theta);
  if (!here) return std::nullopt;
  double theta = s.theta;
  std::optional<double> f = std::remainder(*here - theta, 2 * M_PI);
  constexpr double kProbe = 1e-4;  // rad, for the slope
  const std::optional<double> f_probe = error(theta + kProbe);
  if (!f_probe) return here;
  double slope = (*f_probe - *f) / kProbe;  // -1 for an eye on the trunk's axis
  // A slope near 0 means the bearing follows the trunk round: an eye about as far from the
  // target as from the trunk's axis, with no heading to settle on.
  if (!(slope < -0.2)) return here;
  for (int k = 0; k < 12 && std::abs(*f) > 1e-13; ++k) {  // secant steps
    const double next = theta - *f / slope;
    const std::optional<double> f_next = error(next);
    if (!f_next) return here;
    if (std::abs(next - theta) > 1e-15) {
      const double secant = (*f_next - *f) / (next - theta);
      if (secant < -0.2) slope = secant;
    }
    theta = next;
    f = f_next;
  }
  if (std::abs(*f) > 1e-6) return here;
  return std::remainder(theta, 2 * M_PI);
}

VisionCone makeVisionCone(const Eigen::Vector3d& p_WE, const Eigen::Vector3d& p_WG,
                          double target_radius, double eps, int facets) {
  VisionCone c;
  c.p_WE = p_WE;
  const Eigen::Vector3d d = p_WG - p_WE;
  c.eye_target = d.norm();
  const double s = coneShortening(target_radius);
  // Eye at the target: nothing can hide it; a distance beyond double range: no cone to build.
  if (!(c.eye_target > s + 1e-6) || !std::isfinite(c.eye_target)) return c;
  c.u_W = d / c.eye_target;
  c.height = c.eye_target - s;
  c.p_WB = p_WE + c.height * c.u_W;
  c.half_angle = std::clamp(eps, kMinHalfAngle, kMaxHalfAngle);
  c.mesh_W = mesh::makeFacetedCone(p_WE, c.p_WB, c.half_angle, facets);
  c.valid = true;
  return c;
}

Eigen::Vector3d coneHelper(const Eigen::Vector3d& u) {
  return std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
}

std::vector<Eigen::Vector3d> coneVertices(const Eigen::Vector3d& p_WE, const Eigen::Vector3d& p_WG,
                                          double target_radius, double eps, int facets,
                                          const Eigen::Vector3d& helper) {
  const Eigen::Vector3d d = p_WG - p_WE;
  const double dist = d.norm();
  const Eigen::Vector3d u = d / dist;
  const double height = dist - coneShortening(target_radius);
  const Eigen::Vector3d p_WB = p_WE + height * u;
  const Eigen::Vector3d e1 = u.cross(helper).normalized();
  const Eigen::Vector3d e2 = u.cross(e1);
  const double r_vertex =
      height * std::tan(std::clamp(eps, kMinHalfAngle, kMaxHalfAngle)) / std::cos(M_PI / facets);
  std::vector<Eigen::Vector3d> v;
  v.reserve(static_cast<std::size_t>(facets) + 2);
  v.push_back(p_WE);
  v.push_back(p_WB);
  for (int i = 0; i < facets; ++i) {
    const double a = 2.0 * M_PI * i / facets;
    v.push_back(p_WB + r_vertex * (std::cos(a) * e1 + std::sin(a) * e2));
  }
  return v;
}

namespace {
/// A trunk-carried member's collision mesh with everything below z_T = kSupportTolerance raised
/// to it (the soles become flat there), so that a floor, platform or panel whose top face lies
/// at the soles is support, not collision, while the side of a step higher than the tolerance
/// still meets the foot. Triangles that the raise makes degenerate are dropped.
mesh::TriMesh supportedMesh(const manikin::Member& m) {
  if (m.carrier != manikin::Carrier::kTrunk) return m.mesh_M;
  mesh::TriMesh out = m.mesh_M;
  const Eigen::Isometry3d X_MC = m.X_CM.inverse();
  bool raised = false;
  for (auto& v : out.vertices) {
    Eigen::Vector3d p_C = m.X_CM * v;
    if (p_C.z() < kSupportTolerance) {
      p_C.z() = kSupportTolerance;
      v = X_MC * p_C;
      raised = true;
    }
  }
  if (!raised) return out;
  std::erase_if(out.triangles, [&](const auto& t) {
    const Eigen::Vector3d a = out.vertices[t[0]], b = out.vertices[t[1]], c = out.vertices[t[2]];
    return (b - a).cross(c - a).norm() < 1e-12;
  });
  return out;
}
}  // namespace

struct TaskModel::Impl {
  Impl(std::shared_ptr<const collision::CollisionEnvironment> environment, const TaskParams& p,
       std::vector<std::string> names)
      : params(p),
        shared(std::move(environment)),
        env(*shared),
        man(p.stature),
        names(std::move(names)) {
    // Computed with the model (once a session): a part of millions of triangles is not read here.
    footprints.reserve(env.obstacleCount());
    for (std::size_t o = 0; o < env.obstacleCount(); ++o)
      footprints.push_back(env.obstacleFootprint(o));
    bodies.reserve(man.members().size());
    for (const auto& m : man.members()) bodies.emplace_back(supportedMesh(m));
  }
  TaskParams params;
  // The environment's collision model, maybe shared with other models or mapped from the
  // session's segment: the only copy of the mesh a task model holds.
  std::shared_ptr<const collision::CollisionEnvironment> shared;
  const collision::CollisionEnvironment& env;
  std::vector<std::vector<Eigen::Vector2d>> footprints;  // per obstacle
  manikin::Manikin man;
  std::vector<collision::CollisionBody> bodies;
  std::vector<std::string> names;  // per obstacle, may be shorter than the obstacle count
  // The last touchedObstacles answer and its ball (centre, radius): asked for every arm query of
  // a reach, and a ball's collision body costs a bounding-volume tree to build.
  std::mutex touched_mutex;
  std::array<double, 4> touched_key{std::numeric_limits<double>::quiet_NaN()};
  std::vector<std::uint32_t> touched;
};

namespace {
void checkParams(const TaskParams& params) {
  if (!(params.cone_facets >= 3)) {
    throw std::invalid_argument("task model: cone facets must be >= 3, got " +
                                std::to_string(params.cone_facets));
  }
}
}  // namespace

TaskModel::TaskModel(std::shared_ptr<const collision::CollisionEnvironment> environment,
                     const TaskParams& params, std::vector<std::string> obstacle_names) {
  if (!environment) throw std::invalid_argument("task model: no environment");
  checkParams(params);
  impl_ = std::make_unique<Impl>(std::move(environment), params, std::move(obstacle_names));
}

TaskModel::TaskModel(const mesh::TriMesh& env_W, std::vector<std::uint32_t> obstacle_of_triangle,
                     const TaskParams& params, std::vector<std::string> obstacle_names,
                     std::vector<std::uint8_t> bounds_solid,
                     std::shared_ptr<const collision::CollisionEnvironment> environment) {
  if (env_W.empty()) throw std::invalid_argument("task model: the environment has no triangles");
  checkParams(params);
  if (environment && environment->triangleCount() != env_W.triangles.size()) {
    throw std::invalid_argument("task model: the shared collision model has " +
                                std::to_string(environment->triangleCount()) +
                                " triangles, the scene " + std::to_string(env_W.triangles.size()));
  }
  if (!environment) {
    environment = std::make_shared<const collision::CollisionEnvironment>(
        env_W, std::move(obstacle_of_triangle), std::move(bounds_solid));
  }
  impl_ = std::make_unique<Impl>(std::move(environment), params, std::move(obstacle_names));
}

TaskParams TaskModel::paramsOf(const scene::Scene& scene) {
  TaskParams tp;
  tp.stature = scene.manikin.stature;
  tp.head_limits = scene.manikin.head_limits;
  tp.cone_min = scene.cone.min_rad;
  tp.cone_max = scene.cone.max_rad;
  tp.cone_facets = scene.cone.facets;
  tp.standing_distance = scene.standing_distance;
  tp.viewing_min = scene.viewing_min;
  tp.viewing_max = scene.viewing_max;
  return tp;
}

TaskModel::EnvironmentInputs TaskModel::environmentInputs(const scene::Scene& scene) {
  EnvironmentInputs in;
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const scene::Obstacle& o = scene.obstacles[i];
    mesh::append(in.mesh_W, o.mesh_W);
    in.obstacle_of_triangle.resize(in.mesh_W.triangles.size(), static_cast<std::uint32_t>(i));
    in.names.push_back(o.name);
    if (o.bounds_solid.size() == o.mesh_W.triangles.size()) {
      in.bounds_solid.insert(in.bounds_solid.end(), o.bounds_solid.begin(), o.bounds_solid.end());
    } else {
      const auto shells = scene::shellsOf(o);
      in.bounds_solid.insert(in.bounds_solid.end(), shells.bounds_solid.begin(),
                             shells.bounds_solid.end());
    }
  }
  return in;
}

std::pair<std::uint64_t, std::size_t> TaskModel::environmentHash(const scene::Scene& scene) {
  // The same pieces, in the same order, as environmentInputs() merges them.
  collision::GeometryHasher h;
  for (const auto& o : scene.obstacles) h.vertices(o.mesh_W.vertices);
  std::uint32_t first_vertex = 0;
  std::size_t triangles = 0;
  for (const auto& o : scene.obstacles) {
    h.triangles(o.mesh_W.triangles, first_vertex);
    first_vertex += static_cast<std::uint32_t>(o.mesh_W.vertices.size());
    triangles += o.mesh_W.triangles.size();
  }
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i)
    h.obstacle(static_cast<std::uint32_t>(i), scene.obstacles[i].mesh_W.triangles.size());
  for (const auto& o : scene.obstacles) {
    if (o.bounds_solid.size() == o.mesh_W.triangles.size()) {
      h.boundsSolid(o.bounds_solid);
    } else {
      h.boundsSolid(scene::shellsOf(o).bounds_solid);
    }
  }
  return {h.finish(), triangles};
}

TaskModel TaskModel::fromScene(const scene::Scene& scene,
                               std::shared_ptr<const collision::CollisionEnvironment> environment) {
  if (environment) {
    // The scene may come without its meshes (an agent whose session shares the model): then
    // only the obstacle count can be checked.
    std::size_t triangles = 0;
    std::vector<std::string> names;
    for (const auto& o : scene.obstacles) {
      triangles += o.mesh_W.triangles.size();
      names.push_back(o.name);
    }
    if ((triangles > 0 && triangles != environment->triangleCount()) ||
        environment->obstacleCount() > scene.obstacles.size()) {
      throw std::invalid_argument("task model: the shared collision model (" +
                                  std::to_string(environment->triangleCount()) + " triangles, " +
                                  std::to_string(environment->obstacleCount()) +
                                  " obstacles) is not the scene's (" + std::to_string(triangles) +
                                  " triangles, " + std::to_string(scene.obstacles.size()) +
                                  " obstacles)");
    }
    return TaskModel(std::move(environment), paramsOf(scene), std::move(names));
  }
  EnvironmentInputs in = environmentInputs(scene);
  return TaskModel(in.mesh_W, std::move(in.obstacle_of_triangle), paramsOf(scene),
                   std::move(in.names), std::move(in.bounds_solid));
}

TaskModel::TaskModel(TaskModel&&) noexcept = default;
TaskModel& TaskModel::operator=(TaskModel&&) noexcept = default;
TaskModel::~TaskModel() = default;

const collision::CollisionEnvironment& TaskModel::environment() const { return impl_->env; }
const manikin::Manikin& TaskModel::manikin() const { return impl_->man; }
std::size_t TaskModel::memberCount() const { return impl_->bodies.size(); }
const collision::CollisionBody& TaskModel::body(std::size_t member) const {
  return impl_->bodies.at(member);
}
const TaskParams& TaskModel::params() const { return impl_->params; }

std::size_t TaskModel::obstacleCount() const { return impl_->env.obstacleCount(); }
std::span<const std::uint32_t> TaskModel::obstacleTriangles(std::size_t obstacle) const {
  return impl_->env.obstacleTriangles(obstacle);
}

const std::vector<Eigen::Vector2d>& TaskModel::obstacleFootprint(std::size_t obstacle) const {
  return impl_->footprints.at(obstacle);
}

Eigen::Vector3d TaskModel::eye(const bb::DynamicState& s) const {
  return impl_->man.p_WE(trunkPose(s), headAngles(s), bodyPose(s));
}
// A member like eye(), although the vision axis needs no member of the model: callers ask the model
// for both and it keeps the freedom to (e.g. for a manikin with other eye geometry).
// NOLINTNEXTLINE(readability-convert-member-functions-to-static)
Eigen::Vector3d TaskModel::gaze(const bb::DynamicState& s) const {
  return manikin::Manikin::gazeDir_W(trunkPose(s), headAngles(s), bodyPose(s));
}

VisionCone TaskModel::cone(const bb::DynamicState& s, double eps) const {
  const Eigen::Vector3d E = eye(s), G = targetOf(s);
  const double r = s.target_radius;
  const double k = coneAngleScale((G - E).norm(), r, impl_->params.cone_min);
  VisionCone c = makeVisionCone(E, G, r, k == 1.0 ? eps : eps * k, impl_->params.cone_facets);
  if (c.valid && smallTarget(r)) {
    // A needle: thin enough to stand for the segment, a triangle in section.
    constexpr double kSightHalfAngle = 1e-4;  // rad
    c.has_sight = true;
    c.sight_W = mesh::makeFacetedCone(E, G - r * c.u_W, kSightHalfAngle, 3);
  }
  return c;
}

ManikinContact TaskModel::contact(const bb::DynamicState& s, const ArmMembers& skip) const {
  ManikinContact out;
  const auto pose = trunkPose(s);
  const auto head = headAngles(s);
  const auto body = bodyPose(s);
  const Eigen::Vector3d p_WC(s.x, s.y, s.z);  // on the trunk's vertical axis
  collision::QueryOptions opt;
  opt.keep_segments = true;
  const collision::CollisionEnvironment& env = impl_->env;
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    if (std::find(skip.begin(), skip.end(), i) != skip.end()) continue;
    const Eigen::Isometry3d X_WM = impl_->man.X_WM(i, pose, head, body);
    auto r = collision::collisionLineRigid(impl_->env, impl_->bodies[i], X_WM, p_WC);
    if (!r.collides()) continue;
    const bool flat = r.length > 0 &&
                      std::hypot(r.gradient.v.x(), r.gradient.v.y()) + std::abs(r.gradient.w.z()) <
                          kDegenerateGradient;
    if (flat)
      r = collision::collisionLineRigid(impl_->env, impl_->bodies[i], X_WM, p_WC, opt);  // segments
    out.members_in_contact += 1;
    out.length += r.length;
    TrunkGradient g{r.gradient.v.x(), r.gradient.v.y(), r.gradient.w.z()};
    if (r.length > 0 && std::hypot(g.x, g.y) + std::abs(g.theta) < kDegenerateGradient) {
      // A prismatic member crossing a face at right angles: its section, hence l, does not change
      // with depth. Stand-in gradient: into the environment's faces met, weighted by length.
      g = {};
      for (const auto& seg : r.segments) {
        const auto t = env.triangle(seg.env_triangle);
        const Eigen::Vector3d v0 = env.vertex(t[0]);
        Eigen::Vector3d n = (env.vertex(t[1]) - v0).cross(env.vertex(t[2]) - v0);
        if (!(n.norm() > 0)) continue;
        n.normalize();
        const double l = (seg.p_WB - seg.p_WA).norm();
        const Eigen::Vector3d f = -l * n;  // pointing into the obstacle, like a gradient
        const Eigen::Vector3d arm = 0.5 * (seg.p_WA + seg.p_WB) - p_WC;
        g.x += f.x();
        g.y += f.y();
        g.theta += arm.cross(f).z();
      }
      out.degenerate = true;
    }
    out.gradient.x += g.x;
    out.gradient.y += g.y;
    out.gradient.theta += g.theta;
    for (std::size_t o = 0; o < r.length_per_obstacle.size(); ++o) {
      if (r.length_per_obstacle[o] > 0) out.obstacles.push_back(static_cast<std::uint32_t>(o));
    }
    for (auto o : r.inside_obstacles) out.obstacles.push_back(o);
    Eigen::Vector2d gm(g.x + r.fallback_gradient.v.x(), g.y + r.fallback_gradient.v.y());
    if (gm.norm() > 1e-12) out.member_normals.push_back(gm.normalized());
    if (r.inside) {
      out.inside = true;
      out.fallback.x += r.fallback_gradient.v.x();
      out.fallback.y += r.fallback_gradient.v.y();
      out.fallback.theta += r.fallback_gradient.w.z();
    }
  }
  std::sort(out.obstacles.begin(), out.obstacles.end());
  out.obstacles.erase(std::unique(out.obstacles.begin(), out.obstacles.end()), out.obstacles.end());
  return out;
}

bool TaskModel::collisionFree(const bb::DynamicState& s) const {
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    if (memberCollides(s, i)) return false;
  }
  return true;
}

namespace {
std::vector<std::uint32_t> obstaclesIn(const collision::CollisionLine& r);  // defined below
}  // namespace

std::vector<std::uint32_t> TaskModel::touchedObstacles(const bb::DynamicState& s) const {
  if (!s.reach_set) return {};
  const double r = s.reach_tolerance + kTouchMargin + 0.5 * impl_->man.handLength();
  const Eigen::Vector3d centre = reachPointOf(s);
  const std::array<double, 4> key{centre.x(), centre.y(), centre.z(), r};
  {
    const std::lock_guard lock(impl_->touched_mutex);
    if (impl_->touched_key == key) return impl_->touched;
  }
  const collision::CollisionBody ball(mesh::makeSphere(r, 1));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = centre;
  std::vector<std::uint32_t> touched = obstaclesIn(collision::collisionLine(impl_->env, ball, X));
  const std::lock_guard lock(impl_->touched_mutex);
  impl_->touched_key = key;
  impl_->touched = touched;
  return touched;
}

namespace {
/// Whether a collision line meets an obstacle not in `allowed` (ascending).
bool meetsOtherThan(const collision::CollisionLine& r, const std::vector<std::uint32_t>& allowed) {
  for (std::size_t o = 0; o < r.length_per_obstacle.size(); ++o) {
    if (r.length_per_obstacle[o] > 0 &&
        !std::binary_search(allowed.begin(), allowed.end(), static_cast<std::uint32_t>(o)))
      return true;
  }
  for (const auto o : r.inside_obstacles) {
    if (!std::binary_search(allowed.begin(), allowed.end(), o)) return true;
  }
  return false;
}
}  // namespace

bool TaskModel::memberCollides(const bb::DynamicState& s, std::size_t member) const {
  const Eigen::Isometry3d X_WM = impl_->man.X_WM(member, trunkPose(s), headAngles(s), bodyPose(s));
  if (!collision::collides(impl_->env, impl_->bodies.at(member), X_WM, true)) return false;
  // The reaching hand may touch what its point lies on (reach_task.hpp).
  if (!s.reach_set || member != armMembers(reachingSide(impl_->man, s))[2]) return true;
  const std::vector<std::uint32_t> touched = touchedObstacles(s);
  if (touched.empty()) return true;
  return meetsOtherThan(collision::collisionLine(impl_->env, impl_->bodies[member], X_WM), touched);
}

ArmMembers TaskModel::armMembers(manikin::Side side) const {
  const std::string s = side == manikin::Side::kLeft ? "_l" : "_r";
  return {impl_->man.memberIndex("upper_arm" + s), impl_->man.memberIndex("forearm" + s),
          impl_->man.memberIndex("hand" + s)};
}

ArmContact TaskModel::armContact(const bb::DynamicState& s, manikin::Side side,
                                 bool gradient) const {
  ArmContact out;
  const ArmMembers members = armMembers(side);
  const auto pose = trunkPose(s);
  const auto head = headAngles(s);
  const manikin::BodyPose body = bodyPose(s);
  // The reaching hand's touch of what its point lies on does not count (reach_task.hpp).
  const bool reaching = s.reach_set && reachingSide(impl_->man, s) == side;
  const std::vector<std::uint32_t> touched =
      reaching ? touchedObstacles(s) : std::vector<std::uint32_t>{};
  // The gradient is analytic, from the same queries (collisionLineRigid): each member's twist
  // gradient about the shoulder, taken along the axes of the joints it is distal to. Central
  // differences took 14 more queries a member and were the navigator's main cost in holes.
  const manikin::Manikin::ArmJointAxes axes =
      gradient ? impl_->man.armJointAxes_W(side, pose, body) : manikin::Manikin::ArmJointAxes{};
  const Eigen::Vector3d p_WC = gradient ? Eigen::Vector3d(axes.at.col(0)) : Eigen::Vector3d::Zero();
  constexpr std::array<std::size_t, 3> kJointsMoving = {3, 5, 7};  // upper arm, forearm, hand
  for (std::size_t m = 0; m < members.size(); ++m) {
    const std::size_t i = members[m];
    const bool hand = m == 2;
    const Eigen::Isometry3d X_WM = impl_->man.X_WM(i, pose, head, body);
    collision::QueryOptions options;
    if (hand) options.gradient_skip = touched;
    collision::RigidCollisionLine rigid;
    collision::CollisionLine plain;
    if (gradient) {
      rigid = collision::collisionLineRigid(impl_->env, impl_->bodies[i], X_WM, p_WC, options);
    } else {
      plain = collision::collisionLine(impl_->env, impl_->bodies[i], X_WM, options);
    }
    const collision::CollisionLine& r = gradient ? rigid : plain;
    for (std::size_t o = 0; o < r.length_per_obstacle.size(); ++o) {
      if (!(hand &&
            std::binary_search(touched.begin(), touched.end(), static_cast<std::uint32_t>(o))))
        out.length += r.length_per_obstacle[o];
    }
    for (const auto o : r.inside_obstacles) {
      if (!(hand && std::binary_search(touched.begin(), touched.end(), o))) out.inside = true;
    }
    if (!gradient) continue;
    for (std::size_t j = 0; j < kJointsMoving[m]; ++j) {
      const auto c = static_cast<Eigen::Index>(j);
      const Eigen::Vector3d omega = axes.omega.col(c);
      out.gradient[j] +=
          rigid.gradient.w.dot(omega) + rigid.gradient.v.dot(omega.cross(p_WC - axes.at.col(c)));
    }
  }
  if (!(out.length > 0)) out.gradient = {};
  return out;
}

bool TaskModel::armClear(const bb::DynamicState& s, manikin::Side side) const {
  for (const std::size_t i : armMembers(side))
    if (memberCollides(s, i)) return false;
  return true;
}

std::vector<std::string> TaskModel::collidingMembers(const bb::DynamicState& s) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    if (memberCollides(s, i)) out.push_back(impl_->man.members()[i].name);
  }
  return out;
}

namespace {
/// Obstacles with a crossing length or a containment in a collision line, ascending.
std::vector<std::uint32_t> obstaclesIn(const collision::CollisionLine& r) {
  std::vector<std::uint32_t> out(r.inside_obstacles.begin(), r.inside_obstacles.end());
  for (std::size_t o = 0; o < r.length_per_obstacle.size(); ++o) {
    if (r.length_per_obstacle[o] > 0) out.push_back(static_cast<std::uint32_t>(o));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}
}  // namespace

std::vector<MemberCollision> TaskModel::memberCollisions(const bb::DynamicState& s) const {
  std::vector<MemberCollision> out;
  const auto pose = trunkPose(s);
  const auto head = headAngles(s);
  const auto body = bodyPose(s);
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) {
    const Eigen::Isometry3d X_WM = impl_->man.X_WM(i, pose, head, body);
    if (!memberCollides(s, i)) continue;
    MemberCollision m{impl_->man.members()[i].name,
                      obstaclesIn(collision::collisionLine(impl_->env, impl_->bodies[i], X_WM))};
    if (m.obstacles.empty()) {
      m.obstacles.push_back(
          collision::minimumDistance(impl_->env, impl_->bodies[i], X_WM).obstacle);
    }
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<std::uint32_t> TaskModel::coneObstacles(const VisionCone& c) const {
  std::vector<std::uint32_t> out = obstaclesIn(coneCollision(c));
  if (c.valid && c.has_sight) {
    for (const auto o : obstaclesIn(collision::collisionLineGeneral(impl_->env, c.sight_W, {})))
      out.push_back(o);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  return out;
}

std::string TaskModel::obstacleName(std::size_t obstacle) const {
  if (obstacle < impl_->names.size() && !impl_->names[obstacle].empty()) {
    return impl_->names[obstacle];
  }
  return "obstacle_" + std::to_string(obstacle);
}

collision::CollisionLine TaskModel::coneCollision(const VisionCone& c) const {
  if (!c.valid) return {};
  return collision::collisionLineGeneral(impl_->env, c.mesh_W, {});
}

bool TaskModel::coneBlocked(const VisionCone& c) const {
  return c.valid && (collision::lineCollides(impl_->env, c.mesh_W) || sightBlocked(c));
}

bool TaskModel::sightBlocked(const VisionCone& c) const {
  return c.valid && c.has_sight && collision::lineCollides(impl_->env, c.sight_W);
}

bool TaskModel::coneFree(const bb::DynamicState& s, double eps) const {
  return !coneBlocked(cone(s, eps));
}

namespace {
// Sutherland-Hodgman against the half-space n.x >= c.
// A triangle clipped by two planes has at most 5 corners: fixed storage, no allocation per
// triangle.
struct SmallPolygon {
  std::array<Eigen::Vector3d, 5> p;
  std::size_t n = 0;
};

void clipAgainst(SmallPolygon& poly, const Eigen::Vector3d& n, double c) {
  SmallPolygon out;
  for (std::size_t i = 0; i < poly.n; ++i) {
    const Eigen::Vector3d& a = poly.p[i];
    const Eigen::Vector3d& b = poly.p[(i + 1) % poly.n];
    const double da = n.dot(a) - c, db = n.dot(b) - c;
    if (da >= 0 && out.n < out.p.size()) out.p[out.n++] = a;
    if ((da >= 0) != (db >= 0) && out.n < out.p.size())
      out.p[out.n++] = a + (b - a) * (da / (da - db));
  }
  poly = out;
}
}  // namespace

LateralShadow lateralShadow(const TaskModel& model, const Eigen::Vector3d& p_WE,
                            const Eigen::Vector3d& p_WG,
                            const std::vector<std::uint32_t>& obstacles) {
  LateralShadow out;
  Eigen::Vector3d n(p_WG.x() - p_WE.x(), p_WG.y() - p_WE.y(), 0.0);  // horizontal line of sight
  const double dist = n.norm();
  if (dist < 1e-6) return out;
  n /= dist;
  const Eigen::Vector3d lat = Eigen::Vector3d::UnitZ().cross(n);
  out.lateral_W = lat;
  const double cE = n.dot(p_WE), cG = n.dot(p_WG);
  const collision::CollisionEnvironment& env = model.environment();
  std::vector<std::pair<double, double>> intervals;
  // Central projection from G keeps the sides of the plane through G and the lateral line: a
  // triangle wholly on one side of it cannot reach the line, whatever the clipping.
  // (A zero normal, E straight above G, skips nothing.)
  const Eigen::Vector3d split = lat.cross(p_WE - p_WG);
  std::vector<std::uint32_t> occluders = obstacles;
  std::sort(occluders.begin(), occluders.end());
  const double front = cE + 1e-4, back = cG - 1e-4;
  // Only the triangles that reach the splitting plane between the eye and the target count: the
  // tree finds them along the plane's cut through the surfaces, where a scan of the occluders'
  // triangles grew with the mock-up's size (53 ms an activation at 3 M triangles).
  const collision::Slab slabs[] = {{split, split.dot(p_WG), split.dot(p_WG)}, {n, front, back}};
  SmallPolygon poly;
  env.forEachTriangleInSlabs(slabs, [&](std::uint32_t t) {
    if (!std::binary_search(occluders.begin(), occluders.end(), env.obstacleOfTriangle(t)))
      return false;
    const auto tri = env.triangle(t);
    const Eigen::Vector3d v0 = env.vertex(tri[0]);
    const Eigen::Vector3d v1 = env.vertex(tri[1]);
    const Eigen::Vector3d v2 = env.vertex(tri[2]);
    const double s0 = split.dot(v0 - p_WG), s1 = split.dot(v1 - p_WG), s2 = split.dot(v2 - p_WG);
    if ((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0)) return false;
    poly.p[0] = v0;
    poly.p[1] = v1;
    poly.p[2] = v2;
    poly.n = 3;
    clipAgainst(poly, n, front);  // in front of the eye
    if (poly.n < 3) return false;
    clipAgainst(poly, -n, -back);  // before the target
    if (poly.n < 3) return false;
    // Central projection from G onto the plane n.x = cE, in (lateral, z) coordinates.
    double lo = 1e300, hi = -1e300;
    const std::size_t m = poly.n;
    std::array<Eigen::Vector2d, 5> q;
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Vector3d d = poly.p[i] - p_WG;
      const double tpar = (cE - cG) / n.dot(d);
      const Eigen::Vector3d p = p_WG + tpar * d - p_WE;
      q[i] = Eigen::Vector2d(lat.dot(p), p.z());
    }
    // Cut the convex polygon q by the line z = 0 (eye height).
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Vector2d& a = q[i];
      const Eigen::Vector2d& b = q[(i + 1) % m];
      if (a.y() == 0) {
        lo = std::min(lo, a.x());
        hi = std::max(hi, a.x());
      }
      if ((a.y() < 0 && b.y() > 0) || (a.y() > 0 && b.y() < 0)) {
        const double x = a.x() + (b.x() - a.x()) * (-a.y() / (b.y() - a.y()));
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
    if (lo <= hi) intervals.emplace_back(lo, hi);
    return false;
  });
  if (intervals.empty()) return out;
  std::sort(intervals.begin(), intervals.end());
  // Merge and find the component containing 0.
  double lo = intervals[0].first, hi = intervals[0].second;
  constexpr double kJoin = 1e-6;
  for (std::size_t i = 1; i <= intervals.size(); ++i) {
    if (i < intervals.size() && intervals[i].first <= hi + kJoin) {
      hi = std::max(hi, intervals[i].second);
      continue;
    }
    if (lo <= 0.0 && hi >= 0.0) {
      out.in_shadow = true;
      out.left = lo;
      out.right = hi;
      return out;
    }
    if (i < intervals.size()) {
      lo = intervals[i].first;
      hi = intervals[i].second;
    }
  }
  return out;
}

namespace {
/// Angle between the unit vector `gaze_W` and `to`; 0 for a zero `to`.
double angleToward(const Eigen::Vector3d& gaze_W, const Eigen::Vector3d& to) {
  const double n = to.norm();
  return n > 0 ? std::acos(std::clamp(gaze_W.dot(to / n), -1.0, 1.0)) : 0.0;
}
}  // namespace

double gazeError(const TaskModel& model, const bb::DynamicState& s) {
  return angleToward(model.gaze(s), targetOf(s) - model.eye(s));
}

Evaluation evaluate(const TaskModel& model, const bb::DynamicState& s,
                    std::uint32_t still_ticks_needed, bool short_circuit) {
  Evaluation e;
  auto fail = [&e](const char* why) {
    if (e.failed.empty()) e.failed = why;
  };
  e.still = s.still_ticks >= still_ticks_needed;
  if (!e.still) {
    fail("not_still");
    if (short_circuit) return e;
  }
  e.evaluated = true;
  e.view_asked = s.reach_only == 0;
  e.reach_asked = s.reach_set != 0;
  e.head_within_limits = headWithinLimits(model, s);
  e.eye_W = model.eye(s);
  e.gaze_W = model.gaze(s);
  const Eigen::Vector3d d = targetOf(s) - e.eye_W;
  e.eye_target_m = d.norm();
  e.gaze_error_rad = angleToward(e.gaze_W, d);
  const double eps = std::max(s.eps, model.params().cone_min);
  e.gaze_in_cone = e.gaze_error_rad <= eps;
  // Cheap tests first on the per-tick path.
  if (!e.head_within_limits) {
    fail("head_outside_limits");
    if (short_circuit) return e;
  }
  if (e.view_asked && !e.gaze_in_cone) {
    fail("gaze_outside_cone");
    if (short_circuit) return e;
  }
  e.hand = handReach(model.manikin(), s);
  e.hand_at_target = !e.reach_asked || e.hand.reached;
  if (!e.hand_at_target) {
    fail("hand_not_at_target");
    if (short_circuit) return e;
  }
  e.collision_free = model.collisionFree(s);
  if (!e.collision_free) {
    fail("collision");
    if (short_circuit) return e;
  }
  if (e.view_asked) {
    e.target_visible = model.coneFree(s, eps);
    if (!e.target_visible) fail("target_hidden");
  }
  e.solved = e.still && e.collision_free && e.head_within_limits && e.hand_at_target &&
             (!e.view_asked || (e.target_visible && e.gaze_in_cone));
  return e;
}

bb::DynamicState facingTarget(const TaskModel& model, const bb::DynamicState& s, double x,
                              double y) {
  const Eigen::Vector3d G = targetOf(s);
  const Eigen::Vector2d to(G.x() - x, G.y() - y);
  return aimedFrom(model, s, x, y, to.norm() > 1e-9 ? headingToward(to.x(), to.y()) : s.theta);
}

bb::DynamicState aimedFrom(const TaskModel& model, const bb::DynamicState& s, double x, double y,
                           double theta) {
  bb::DynamicState out = s;
  out.x = x;
  out.y = y;
  out.theta = theta;
  out.alpha = out.beta = out.theta_b = 0;
  const Eigen::Vector3d G = targetOf(s);
  const auto& man = model.manikin();
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::Vector3d u_W = G - man.p_WE(trunkPose(out), headAngles(out), bodyPose(out));
    if (!(u_W.norm() > 1e-9) || !std::isfinite(u_W.norm())) break;
    const auto h = manikin::headAnglesToward(upperBodyRotation(man, out).transpose() * u_W);
    out.alpha = h.alpha;
    out.beta = h.beta;
    out.theta_b = h.theta_b;
  }
  out.eps = model.params().cone_min;
  return out;
}

Eigen::Matrix3d upperBodyRotation(const manikin::Manikin& m, const bb::DynamicState& s) {
  return (manikin::Manikin::X_WT(trunkPose(s)) * m.X_TU(bodyPose(s))).linear();
}

comfort::HeadRanges headRanges(const scene::HeadLimits& l) {
  return {{l.alpha_min, l.alpha_max}, {l.beta_min, l.beta_max}, {l.theta_min, l.theta_max}};
}

bool headWithinLimits(const TaskModel& model, const bb::DynamicState& s) {
  const auto& l = model.params().head_limits;
  const double t = kLimitTolerance;
  return s.alpha >= l.alpha_min - t && s.alpha <= l.alpha_max + t && s.beta >= l.beta_min - t &&
         s.beta <= l.beta_max + t && s.theta_b >= l.theta_min - t && s.theta_b <= l.theta_max + t;
}

comfort::ComfortReport comfortOf(const bb::DynamicState& s) {
  return comfort::assessHead(headAngles(s));
}

}  // namespace mkp::task
