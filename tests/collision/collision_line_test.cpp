#include "mkp/collision/collision_line.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include "mkp/collision/triangle_intersection.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision {
namespace {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Translation3d;
using Eigen::Vector3d;
using ::testing::ElementsAre;
using Jacobian = Eigen::Matrix<double, 3, Eigen::Dynamic>;

mesh::TriMesh boxAt(const Vector3d& size, const Vector3d& p_WO) {
  return mesh::transformed(mesh::makeBox(size), Isometry3d(Translation3d(p_WO)));
}

// Single-sided square [x0, x1] x [y0, y1] in the plane z = 0 (two triangles, normal +z).
mesh::TriMesh square(double x0, double x1, double y0, double y1) {
  mesh::TriMesh m;
  m.vertices = {Vector3d(x0, y0, 0), Vector3d(x1, y0, 0), Vector3d(x1, y1, 0), Vector3d(x0, y1, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Isometry3d translation(const Vector3d& p) { return Isometry3d(Translation3d(p)); }

// The pose after a small world twist of size eps about p_WC (rotation about axis w, then
// translation v), as used by the finite-difference checks.
Isometry3d twisted(const Isometry3d& X_WM, const Vector3d& p_WC, const Vector3d& w,
                   const Vector3d& v, double eps) {
  Isometry3d R = Isometry3d::Identity();
  if (w.norm() > 0) {
    R = Translation3d(p_WC) * AngleAxisd(eps * w.norm(), w.normalized()) * Translation3d(-p_WC);
  }
  return Translation3d(eps * v) * R * X_WM;
}

// Central differences of l over the six twist components (w then v).
Eigen::Matrix<double, 6, 1> finiteDifferenceTwist(const CollisionEnvironment& env,
                                                  const CollisionBody& body, const Isometry3d& X_WM,
                                                  const Vector3d& p_WC, double h) {
  Eigen::Matrix<double, 6, 1> fd;
  for (int i = 0; i < 6; ++i) {
    Vector3d w = Vector3d::Zero();
    Vector3d v = Vector3d::Zero();
    (i < 3 ? w : v)[i % 3] = 1.0;
    const double lp = collisionLine(env, body, twisted(X_WM, p_WC, w, v, h)).length;
    const double lm = collisionLine(env, body, twisted(X_WM, p_WC, w, v, -h)).length;
    fd[i] = (lp - lm) / (2 * h);
  }
  return fd;
}

Eigen::Matrix<double, 6, 1> stacked(const TwistGradient& g) {
  Eigen::Matrix<double, 6, 1> s;
  s << g.w, g.v;
  return s;
}

const CollisionEnvironment& unitBoxEnv() {
  static const CollisionEnvironment env =
      CollisionEnvironment::fromObstacles({mesh::makeBox(Vector3d::Ones())});
  return env;
}

// --- Lengths against analytic values -----------------------------------------------------------

TEST(collision_Line, SquareThroughUnitBoxGivesSectionPerimeter) {
  // A 4 x 4 square at z = 0 cuts all four side faces of the unit box: perimeter 4 m.
  const CollisionBody plate(square(-2, 2, -2, 2));
  const auto line = collisionLine(unitBoxEnv(), plate, Isometry3d::Identity());
  EXPECT_NEAR(line.length, 4.0, 1e-12);
  EXPECT_GT(line.pairs, 0u);
  EXPECT_FALSE(line.inside);
  EXPECT_TRUE(line.collides());
}

TEST(collision_Line, ThinPlateBoxGivesTwoSections) {
  // A 2 x 2 x 0.001 plate: its top and bottom faces each cut the unit box in a 1 x 1 square,
  // its side faces (at |x|, |y| = 1) are outside: l = 2 x 4 = 8 m.
  const CollisionBody plate(mesh::makeBox(Vector3d(2, 2, 0.001)));
  const auto line = collisionLine(unitBoxEnv(), plate, translation(Vector3d(0.1, -0.2, 0.05)));
  EXPECT_NEAR(line.length, 8.0, 1e-12);
}

TEST(collision_Line, TiltedSquareGivesRectangleSection) {
  // Plane through the centre tilted by alpha about x: section is a 1 x 1/cos(alpha) rectangle,
  // l = 2 + 2/cos(alpha); rotating further about x: dl/dalpha = 2 sin(alpha)/cos^2(alpha).
  const double alpha = 0.3;
  const CollisionBody plate(square(-2, 2, -2, 2));
  const Isometry3d X_WM(AngleAxisd(alpha, Vector3d::UnitX()));
  const auto line = collisionLineRigid(unitBoxEnv(), plate, X_WM, Vector3d::Zero());
  EXPECT_NEAR(line.length, 2.0 + 2.0 / std::cos(alpha), 1e-12);
  const double c = std::cos(alpha);
  EXPECT_NEAR(line.gradient.w.x(), 2.0 * std::sin(alpha) / (c * c), 1e-9);
  EXPECT_NEAR(line.gradient.w.y(), 0.0, 1e-9);
  EXPECT_NEAR(line.gradient.w.z(), 0.0, 1e-9);
  EXPECT_TRUE(line.gradient.v.isZero(1e-9)) << line.gradient.v.transpose();
}

TEST(collision_Line, CubesOffsetOnThreeAxesMeetAlongSixEdges) {
  // Unit cubes at 0 and (0.5, 0.5, 0.5): the overlap is a 0.5 cube and the surfaces cross
  // along six of its edges (a skew hexagon): l = 6 x 0.5 = 3 m.
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d::Ones(), Vector3d(0.5, 0.5, 0.5))});
  const CollisionBody cube(mesh::makeBox(Vector3d::Ones()));
  EXPECT_NEAR(collisionLine(env, cube, Isometry3d::Identity()).length, 3.0, 1e-12);
}

TEST(collision_Line, CubesOffsetInPlaneMeetAlongAPolygon) {
  // Body cube [-.5,.5]^3, environment cube [0,1]^2 x [-.5+d, .5+d]. Crossing curve: two
  // vertical edges (x=.5,y=0) and (x=0,y=.5) of length 1-d, the body top z=.5 crossing the two
  // environment side faces x=0, y=0 over 0.5 each, and the environment bottom crossing the two
  // body side faces over 0.5 each: l = 2 (1 - d) + 4 x 0.5 = 4 - 2d.
  const CollisionBody cube(mesh::makeBox(Vector3d::Ones()));
  for (double d : {1e-3, -1e-3, 0.25}) {
    const auto env =
        CollisionEnvironment::fromObstacles({boxAt(Vector3d::Ones(), Vector3d(0.5, 0.5, d))});
    EXPECT_NEAR(collisionLine(env, cube, Isometry3d::Identity()).length, 4.0 - 2.0 * std::abs(d),
                1e-12)
        << "d = " << d;
  }
  // Shorter environment box, height 0.8, centred: 2 x 0.8 + 4 x 0.5 = 3.6 m.
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d(1, 1, 0.8), Vector3d(0.5, 0.5, 0))});
  EXPECT_NEAR(collisionLine(env, cube, Isometry3d::Identity()).length, 3.6, 1e-12);
}

TEST(collision_Line, CoincidentFacesFollowTheShrinkEnvironmentConvention) {
  // d = 0 exactly: the top and bottom faces coincide. The documented symbolic perturbation
  // (environment shrunk, body grown) gives the limit of the generic case: 4 m.
  const CollisionBody cube(mesh::makeBox(Vector3d::Ones()));
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d::Ones(), Vector3d(0.5, 0.5, 0))});
  EXPECT_NEAR(collisionLine(env, cube, Isometry3d::Identity()).length, 4.0, 1e-12);
}

TEST(collision_Line, SeparatedBodiesGiveZero) {
  const CollisionBody cube(mesh::makeBox(Vector3d::Ones()));
  const auto line =
      collisionLineRigid(unitBoxEnv(), cube, translation(Vector3d(1.3, 0, 0)), Vector3d::Zero());
  EXPECT_EQ(line.length, 0.0);
  EXPECT_EQ(line.pairs, 0u);
  EXPECT_FALSE(line.inside);
  EXPECT_FALSE(line.collides());
  EXPECT_TRUE(stacked(line.gradient).isZero());
  EXPECT_TRUE(stacked(line.fallback_gradient).isZero());
  EXPECT_FALSE(collides(unitBoxEnv(), cube, translation(Vector3d(1.3, 0, 0))));
  EXPECT_TRUE(collides(unitBoxEnv(), cube, translation(Vector3d(0.9, 0, 0))));

  const DistanceResult d = minimumDistance(unitBoxEnv(), cube, translation(Vector3d(1.3, 0, 0)));
  EXPECT_NEAR(d.distance, 0.3, 1e-9);
  EXPECT_NEAR(d.p_WB.x(), 0.8, 1e-9);
  EXPECT_NEAR(d.p_WE.x(), 0.5, 1e-9);
  EXPECT_EQ(d.obstacle, 0u);
  EXPECT_NEAR(minimumDistance(unitBoxEnv(), cube, translation(Vector3d(0.9, 0, 0))).distance, 0.0,
              1e-12);
}

TEST(collision_Line, PerObstacleAttributionAndSegments) {
  // Square through the unit box (obstacle 0, perimeter 4) and a 0.5 box at x = 1.2
  // (obstacle 1, perimeter 2); obstacle 2 is far away.
  const auto env = CollisionEnvironment::fromObstacles(
      {mesh::makeBox(Vector3d::Ones()), boxAt(Vector3d(0.5, 0.5, 0.5), Vector3d(1.2, 0, 0)),
       boxAt(Vector3d::Ones(), Vector3d(10, 0, 0))});
  const CollisionBody plate(square(-2, 2, -2, 2));
  QueryOptions options;
  options.keep_segments = true;
  const auto line = collisionLine(env, plate, Isometry3d::Identity(), options);
  ASSERT_EQ(line.length_per_obstacle.size(), 3u);
  EXPECT_NEAR(line.length_per_obstacle[0], 4.0, 1e-12);
  EXPECT_NEAR(line.length_per_obstacle[1], 2.0, 1e-12);
  EXPECT_EQ(line.length_per_obstacle[2], 0.0);
  EXPECT_NEAR(line.length, 6.0, 1e-12);
  ASSERT_EQ(line.segments.size(), line.pairs);
  double sum[2] = {0, 0};
  for (const LineSegment& s : line.segments) {
    ASSERT_LT(s.obstacle, 2u);
    EXPECT_EQ(env.obstacleOfTriangle(s.env_triangle), s.obstacle);
    EXPECT_NEAR(s.p_WA.z(), 0.0, 1e-12);
    sum[s.obstacle] += (s.p_WB - s.p_WA).norm();
  }
  EXPECT_NEAR(sum[0], 4.0, 1e-12);
  EXPECT_NEAR(sum[1], 2.0, 1e-12);
}

// --- Containment -------------------------------------------------------------------------------

TEST(collision_Line, BodyInsideObstacleGetsFallbackTowardNearestFace) {
  // 0.2 cube at (0.7, 0, 0) inside a 2 x 2 x 2 box: nearest face is x = +1. The fallback
  // gradient points where the gap grows (-x), so repulsion (-grad) heads out through x = +1.
  const auto env = CollisionEnvironment::fromObstacles({mesh::makeBox(Vector3d(2, 2, 2))});
  const CollisionBody cube(mesh::makeBox(Vector3d::Constant(0.2)));
  const Isometry3d X_WM = translation(Vector3d(0.7, 0, 0));
  const auto line = collisionLineRigid(env, cube, X_WM, Vector3d(0.7, 0, 0));
  EXPECT_EQ(line.length, 0.0);
  EXPECT_TRUE(line.inside);
  EXPECT_THAT(line.inside_obstacles, ElementsAre(0u));
  EXPECT_TRUE(line.collides());
  EXPECT_TRUE(stacked(line.gradient).isZero());
  EXPECT_TRUE(line.fallback_gradient.v.isApprox(Vector3d(-1, 0, 0), 1e-9))
      << line.fallback_gradient.v.transpose();
  EXPECT_TRUE(collides(env, cube, X_WM));
  EXPECT_FALSE(collides(env, cube, X_WM, /*detect_containment=*/false));
  QueryOptions no_containment;
  no_containment.detect_containment = false;
  EXPECT_FALSE(collisionLine(env, cube, X_WM, no_containment).collides());
  // Clearance is a surface distance: 0.2 m to the wall.
  EXPECT_NEAR(minimumDistance(env, cube, X_WM).distance, 0.2, 1e-9);
}

TEST(collision_Line, ObstacleInsideBodyGetsFallbackThatUncoversIt) {
  // Obstacle: 0.2 cube at (0.7, 0, 0); body: 2 x 2 x 2 box at the origin. The body's wall
  // x = +1 is nearest; moving the body along -x (= -grad) slides that wall over the obstacle.
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d::Constant(0.2), Vector3d(0.7, 0, 0))});
  const CollisionBody big(mesh::makeBox(Vector3d(2, 2, 2)));
  const auto line = collisionLineRigid(env, big, Isometry3d::Identity(), Vector3d::Zero());
  EXPECT_EQ(line.length, 0.0);
  EXPECT_TRUE(line.inside);
  EXPECT_TRUE(line.fallback_gradient.v.isApprox(Vector3d(1, 0, 0), 1e-9))
      << line.fallback_gradient.v.transpose();
  EXPECT_TRUE(collides(env, big, Isometry3d::Identity()));
}

TEST(collision_Line, PartialPenetrationIsNotContainment) {
  const auto env = CollisionEnvironment::fromObstacles({mesh::makeBox(Vector3d(2, 2, 2))});
  const CollisionBody cube(mesh::makeBox(Vector3d::Constant(0.2)));
  const auto line = collisionLine(env, cube, translation(Vector3d(0.95, 0, 0)));
  EXPECT_NEAR(line.length, 0.8, 1e-12);  // the wall x = 1 cuts the 0.2 cube: a square section
  EXPECT_FALSE(line.inside);
}

// --- Gradient -----------------------------------------------------------------------------------

TEST(collision_Gradient, HalfPlateGradientByHand) {
  // Square [0,2] x [-2,2] at z = 0: inside the unit box it covers x in [0, 0.5]; l = 0.5 + 0.5
  // (faces y = +-0.5) + 1 (face x = 0.5) = 2. Sliding +x shortens both 0.5 pieces: dl/dx = -2.
  // Spinning about z around the box centre keeps l = 2 (central symmetry), so about
  // C = (0, 1, 0): dl/dtheta = g_w(0) + (g_v x C).z = -2.
  const CollisionBody plate(square(0, 2, -2, 2));
  const auto at0 =
      collisionLineRigid(unitBoxEnv(), plate, Isometry3d::Identity(), Vector3d::Zero());
  EXPECT_NEAR(at0.length, 2.0, 1e-12);
  EXPECT_TRUE(at0.gradient.v.isApprox(Vector3d(-2, 0, 0), 1e-12)) << at0.gradient.v.transpose();
  EXPECT_NEAR(at0.gradient.w.z(), 0.0, 1e-12);
  const auto at1 =
      collisionLineRigid(unitBoxEnv(), plate, Isometry3d::Identity(), Vector3d(0, 1, 0));
  EXPECT_NEAR(at1.gradient.w.z(), -2.0, 1e-12);
}

TEST(collision_Gradient, SlidingThinPlateKeepsLengthConstant) {
  // The thin plate's section does not change under x, y, z slides or spins about z.
  const CollisionBody plate(mesh::makeBox(Vector3d(2, 2, 0.001)));
  const auto line = collisionLineRigid(unitBoxEnv(), plate, translation(Vector3d(0.1, 0.2, 0.1)),
                                       Vector3d(0.1, 0.2, 0));
  EXPECT_NEAR(line.length, 8.0, 1e-12);
  EXPECT_TRUE(line.gradient.v.isZero(1e-9)) << line.gradient.v.transpose();
  EXPECT_NEAR(line.gradient.w.z(), 0.0, 1e-9);
}

TEST(collision_Gradient, SphereLeavingAPlaneShortensTheLine) {
  // Sphere of radius R = 0.5 with its centre h = 0.2 above the top face z = 0 of a big box:
  // the crossing is a circle of radius sqrt(R^2 - h^2): l = 2 pi sqrt(R^2 - h^2) and
  // dl/dh = -2 pi h / sqrt(R^2 - h^2) = -2.742 (an icosphere approximates both).
  const double R = 0.5;
  const double h = 0.2;
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d(4, 4, 1), Vector3d(0, 0, -0.5))});
  const CollisionBody sphere(mesh::makeSphere(R, 4));
  const auto line =
      collisionLineRigid(env, sphere, translation(Vector3d(0, 0, h)), Vector3d(0, 0, h));
  const double rho = std::sqrt(R * R - h * h);
  EXPECT_NEAR(line.length, 2 * std::numbers::pi * rho, 0.03 * 2 * std::numbers::pi * rho);
  EXPECT_LT(line.gradient.v.z(), 0.0);
  EXPECT_NEAR(line.gradient.v.z(), -2 * std::numbers::pi * h / rho, 0.15 * 2.742);
  EXPECT_NEAR(line.gradient.v.x(), 0.0, 0.05);
}

TEST(collision_Gradient, RigidMatchesFiniteDifferencesOnRandomPoses) {
  const auto env = CollisionEnvironment::fromObstacles(
      {mesh::makeBox(Vector3d::Ones()),
       mesh::transformed(mesh::makeSphere(0.4, 2), translation(Vector3d(1.0, 0.2, 0)))});
  const CollisionBody capsule(mesh::makeCapsule(0.15, 0.6));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 200 && checked < 12; ++trial) {
    const Vector3d p(0.5 + 0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
    const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
    Isometry3d X_WM = Translation3d(p) * q;
    const Vector3d p_WC(p.x() + 0.3 * u(rng), p.y() + 0.3 * u(rng), 0.0);
    const auto line = collisionLineRigid(env, capsule, X_WM, p_WC);
    if (line.length < 0.05) continue;
    const auto fd = finiteDifferenceTwist(env, capsule, X_WM, p_WC, 1e-6);
    const auto g = stacked(line.gradient);
    EXPECT_LE((g - fd).norm(), 1e-4 * g.norm() + 1e-6)
        << "trial " << trial << "\n analytic " << g.transpose() << "\n fd       " << fd.transpose();
    EXPECT_NEAR(line.length, collisionLine(env, capsule, X_WM).length, 1e-12);
    ++checked;
  }
  EXPECT_GE(checked, 12);
}

// Vertices of the faceted vision cone as a function of (half angle, base centre x, base centre y).
mesh::TriMesh visionCone(const Eigen::Vector3d& params) {
  return mesh::makeFacetedCone(Vector3d(-2.0, 0.05, 0.02), Vector3d(1.5, params[1], params[2]),
                               params[0], 8);
}

std::vector<Jacobian> coneJacobian(const Eigen::Vector3d& params) {
  const double h = 1e-6;
  const std::size_t n = visionCone(params).vertices.size();
  std::vector<Jacobian> J(n, Jacobian::Zero(3, 3));
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d pp = params, pm = params;
    pp[i] += h;
    pm[i] -= h;
    const auto mp = visionCone(pp);
    const auto mm = visionCone(pm);
    for (std::size_t j = 0; j < n; ++j) J[j].col(i) = (mp.vertices[j] - mm.vertices[j]) / (2 * h);
  }
  return J;
}

TEST(collision_Gradient, GeneralJacobianMatchesFiniteDifferences) {
  const auto env = CollisionEnvironment::fromObstacles(
      {mesh::makeBox(Vector3d::Ones()), boxAt(Vector3d(0.3, 0.3, 0.3), Vector3d(1.0, 0.25, 0))});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 50 && checked < 8; ++trial) {
    const Eigen::Vector3d params(0.12 + 0.05 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
    const auto line = collisionLineGeneral(env, visionCone(params), coneJacobian(params));
    if (line.length < 0.05) continue;
    ASSERT_EQ(line.gradient.size(), 3);
    Eigen::Vector3d fd;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d pp = params, pm = params;
      pp[i] += h;
      pm[i] -= h;
      fd[i] = (collisionLineGeneral(env, visionCone(pp), {}).length -
               collisionLineGeneral(env, visionCone(pm), {}).length) /
              (2 * h);
    }
    EXPECT_LE((line.gradient - fd).norm(), 1e-4 * fd.norm() + 1e-6)
        << "trial " << trial << "\n analytic " << line.gradient.transpose() << "\n fd       "
        << fd.transpose();
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

TEST(collision_Gradient, GeneralWithRigidJacobianEqualsRigid) {
  const auto env = CollisionEnvironment::fromObstacles({mesh::makeBox(Vector3d::Ones())});
  const mesh::TriMesh capsule_M = mesh::makeCapsule(0.15, 0.6);
  const CollisionBody capsule(capsule_M);
  const Isometry3d X_WM =
      Translation3d(0.5, 0.1, -0.2) * AngleAxisd(0.7, Vector3d(1, 2, 3).normalized());
  const Vector3d p_WC(0.3, -0.1, 0.0);
  const mesh::TriMesh capsule_W = mesh::transformed(capsule_M, X_WM);
  std::vector<Jacobian> J;
  for (const Vector3d& p : capsule_W.vertices) {
    Jacobian Jj(3, 6);
    const Vector3d r = p - p_WC;
    Matrix3d minus_skew_r;  // omega x r = -[r]x omega
    minus_skew_r << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;
    Jj << minus_skew_r, Matrix3d::Identity();
    J.push_back(Jj);
  }
  const auto general = collisionLineGeneral(env, capsule_W, J);
  const auto rigid = collisionLineRigid(env, capsule, X_WM, p_WC);
  ASSERT_GT(rigid.length, 0.1);
  EXPECT_NEAR(general.length, rigid.length, 1e-9);
  EXPECT_TRUE(general.gradient.isApprox(stacked(rigid.gradient), 1e-9))
      << general.gradient.transpose() << "\n"
      << stacked(rigid.gradient).transpose();
}

TEST(collision_Gradient, ObstacleInsideVisionConeAsksToNarrowIt) {
  // A small cube wholly inside the cone: l = 0 but inside; the fallback gradient with respect
  // to the half angle is positive, so repulsion (-grad) narrows the cone.
  const Eigen::Vector3d params(0.3, 0.0, 0.0);
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d::Constant(0.1), Vector3d(0.5, 0.05, 0))});
  const auto line = collisionLineGeneral(env, visionCone(params), coneJacobian(params));
  EXPECT_EQ(line.length, 0.0);
  EXPECT_TRUE(line.inside);
  ASSERT_EQ(line.fallback_gradient.size(), 3);
  EXPECT_GT(line.fallback_gradient[0], 0.0) << line.fallback_gradient.transpose();
}

TEST(collision_Gradient, GeneralRejectsMismatchedJacobian) {
  const mesh::TriMesh cone = visionCone(Eigen::Vector3d(0.2, 0, 0));
  std::vector<Jacobian> J(cone.vertices.size() - 1, Jacobian::Zero(3, 2));
  try {
    (void)collisionLineGeneral(unitBoxEnv(), cone, J);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("entries for"));
  }
  J.resize(cone.vertices.size(), Jacobian::Zero(3, 2));
  J.back() = Jacobian::Zero(3, 1);
  EXPECT_THROW((void)collisionLineGeneral(unitBoxEnv(), cone, J), std::invalid_argument);
}

TEST(collision_Line, ConstQueriesFromSeveralThreadsAgree) {
  // Thread-compatibility: concurrent const queries on shared objects give the serial answers.
  const auto env = CollisionEnvironment::fromObstacles(
      {mesh::makeBox(Vector3d::Ones()), boxAt(Vector3d(0.5, 0.5, 0.5), Vector3d(1.2, 0, 0))});
  const CollisionBody capsule(mesh::makeCapsule(0.15, 0.6));
  std::vector<Isometry3d> poses;
  for (int i = 0; i < 16; ++i) {
    poses.push_back(Translation3d(0.3 + 0.06 * i, 0.1, 0.0) *
                    AngleAxisd(0.2 * i, Vector3d(1, 1, 0).normalized()));
  }
  std::vector<double> serial;
  for (const auto& X : poses) serial.push_back(collisionLine(env, capsule, X).length);
  std::vector<std::vector<double>> parallel(4, std::vector<double>(poses.size()));
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < parallel.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 20; ++rep) {
        for (std::size_t i = 0; i < poses.size(); ++i) {
          parallel[t][i] = collisionLineRigid(env, capsule, poses[i], Vector3d::Zero()).length;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (const auto& p : parallel) EXPECT_EQ(p, serial);
}

// The descent must find every crossing pair: compare with intersecting all triangle pairs.
TEST(collision_Line, DescentFindsEveryPairThatBruteForceFinds) {
  std::vector<mesh::TriMesh> obstacles = {
      mesh::refined(mesh::makeBox(Vector3d(1.0, 0.8, 0.6)), 2),
      mesh::refined(boxAt(Vector3d(0.3, 1.5, 0.3), Vector3d(0.9, 0.2, 0.1)), 1),
      mesh::transformed(mesh::makeSphere(0.4), translation(Vector3d(-0.8, 0.3, 0.2)))};
  mesh::TriMesh all;
  for (const auto& o : obstacles) mesh::append(all, o);
  const auto env = CollisionEnvironment::fromObstacles(obstacles);
  const auto capsule_M = mesh::makeCapsule(0.12, 0.7);
  const CollisionBody capsule(capsule_M);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-1.2, 1.4), ang(-3.0, 3.0);
  int crossing = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Isometry3d X = Translation3d(pos(rng), pos(rng), 0.5 * pos(rng)) *
                         AngleAxisd(ang(rng), Vector3d(pos(rng), pos(rng), 1.0).normalized());
    const auto body_W = mesh::transformed(capsule_M, X);
    double brute = 0.0;
    std::size_t brute_pairs = 0;
    for (const auto& tb : body_W.triangles) {
      const Triangle3 A{body_W.vertices[tb[0]], body_W.vertices[tb[1]], body_W.vertices[tb[2]]};
      for (const auto& te : all.triangles) {
        const auto seg =
            intersectTriangles(A, {all.vertices[te[0]], all.vertices[te[1]], all.vertices[te[2]]});
        if (seg && seg->length() > 0.0) {
          brute += seg->length();
          ++brute_pairs;
        }
      }
    }
    const auto line =
        collisionLine(env, capsule, X, {.keep_segments = false, .detect_containment = false});
    EXPECT_NEAR(line.length, brute, 1e-9 * (1.0 + brute)) << "trial " << trial;
    EXPECT_EQ(line.pairs, brute_pairs) << "trial " << trial;
    EXPECT_FALSE(line.truncated);
    if (brute_pairs > 0) ++crossing;
  }
  EXPECT_GE(crossing, 10);  // the poses must exercise contact, not only clearance
}

TEST(collision_Line, MaxPairsStopsTheQueryAndSaysSo) {
  const auto env =
      CollisionEnvironment::fromObstacles({mesh::refined(mesh::makeBox(Vector3d::Ones()), 2)});
  const CollisionBody plate(square(-2, 2, -2, 2));
  const auto full = collisionLine(env, plate, Isometry3d::Identity());
  ASSERT_GT(full.pairs, 3U);
  EXPECT_FALSE(full.truncated);
  const auto capped = collisionLine(env, plate, Isometry3d::Identity(), {.max_pairs = 3});
  EXPECT_TRUE(capped.truncated);
  EXPECT_EQ(capped.pairs, 3U);
  EXPECT_LT(capped.length, full.length);
}

// lineCollides is the early-exit form of collisionLineGeneral(...).collides(): same answers,
// containment included.
TEST(collision_Line, LineCollidesAgreesWithTheFullQuery) {
  const auto env = CollisionEnvironment::fromObstacles(
      {mesh::makeBox(Vector3d(2, 2, 2)), boxAt(Vector3d(0.4, 0.4, 0.4), Vector3d(2.5, 0, 0))});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-1.5, 3.5), ang(-3.0, 3.0);
  int yes = 0, no = 0, inside = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Isometry3d X = Translation3d(pos(rng), 0.5 * pos(rng), 0.3 * pos(rng)) *
                         AngleAxisd(ang(rng), Vector3d(pos(rng), 1.0, pos(rng)).normalized());
    const auto body_W = mesh::transformed(mesh::makeCapsule(0.1, 0.3), X);
    const auto full = collisionLineGeneral(env, body_W, {});
    EXPECT_EQ(lineCollides(env, body_W), full.collides()) << "trial " << trial;
    EXPECT_EQ(lineCollides(env, body_W, false), full.length > 0.0) << "trial " << trial;
    (full.collides() ? yes : no) += 1;
    if (full.inside) ++inside;
  }
  EXPECT_GT(yes, 5);
  EXPECT_GT(no, 5);
  EXPECT_GT(inside, 0);
  EXPECT_THROW((void)lineCollides(env, mesh::TriMesh{}), std::invalid_argument);
}

// One obstacle in three separate boxes (a U, open on +x): its box holds what stands in the U
// without the U holding it, so containment must cast its parity rays.
mesh::TriMesh uShape() {
  mesh::TriMesh u = boxAt(Vector3d(0.2, 1.2, 1.0), Vector3d(-0.5, 0, 0));
  mesh::append(u, boxAt(Vector3d(1.0, 0.2, 1.0), Vector3d(0, 0.5, 0)));
  mesh::append(u, boxAt(Vector3d(1.0, 0.2, 1.0), Vector3d(0, -0.5, 0)));
  return u;
}

// A small body (the vision cone: a dozen triangles) is tested without a tree of its own, and its
// containment against obstacles with few triangles by rays cast at them one by one: the same
// answers as the full query, in a U, inside its walls, inside a finely meshed block and clear.
TEST(collision_Line, SmallBodiesWithoutATreeAgreeWithTheFullQuery) {
  const auto env = CollisionEnvironment::fromObstacles(
      {uShape(), mesh::refined(boxAt(Vector3d(1.2, 1.2, 1.2), Vector3d(2.0, 0, 0)), 3)});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-0.8, 2.8), y(-0.8, 0.8), z(-0.6, 0.6), len(0.02, 0.9),
      unit(-1.0, 1.0);
  int yes = 0, no = 0, inside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vector3d apex(x(rng), y(rng), z(rng));
    const Vector3d axis = Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
    const auto cone = mesh::makeFacetedCone(apex, apex + len(rng) * axis, 0.2, 6);
    ASSERT_LE(cone.triangles.size(), 64U);
    const auto full = collisionLineGeneral(env, cone, {});
    EXPECT_EQ(lineCollides(env, cone), full.collides()) << "trial " << trial;
    EXPECT_EQ(lineCollides(env, cone, false), full.length > 0.0) << "trial " << trial;
    (full.collides() ? yes : no) += 1;
    inside += full.inside;
  }
  EXPECT_GT(yes, 20);
  EXPECT_GT(no, 20);
  EXPECT_GT(inside, 5);
}

// A small body prunes the descent by those of its face planes that have the whole body on one
// side; in one that is not convex (here two cones apart, a V) some do not and must not prune:
// the same answers as the full query, on a finely meshed block whose leaves lie all round.
TEST(collision_Line, SmallBodiesThatAreNotConvexAgreeWithTheFullQuery) {
  const auto env = CollisionEnvironment::fromObstacles(
      {mesh::refined(boxAt(Vector3d(1.2, 1.2, 1.2), Vector3d(0.0, 0, 0)), 4)});
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> c(-1.0, 1.0), len(0.1, 0.8);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d apex(c(rng), c(rng), c(rng));
    auto body = mesh::makeFacetedCone(
        apex, apex + len(rng) * Vector3d(c(rng), c(rng), c(rng)).normalized(), 0.1, 6);
    mesh::append(
        body, mesh::makeFacetedCone(
                  apex, apex + len(rng) * Vector3d(c(rng), c(rng), c(rng)).normalized(), 0.1, 6));
    ASSERT_LE(body.triangles.size(), 64U);
    const auto full = collisionLineGeneral(env, body, {});
    EXPECT_EQ(lineCollides(env, body, false), full.length > 0.0) << "trial " << trial;
    (full.length > 0.0 ? yes : no) += 1;
  }
  EXPECT_GT(yes, 20);
  EXPECT_GT(no, 20);
}

// collides() skips containment where no obstacle's box could hold the body nor the body's box an
// obstacle's: the same answers as the collision line, clear, crossing and contained either way.
TEST(collision_Line, BooleanCollidesAgreesWithTheCollisionLine) {
  const auto env = CollisionEnvironment::fromObstacles(
      {uShape(), mesh::refined(boxAt(Vector3d(1.2, 1.2, 1.2), Vector3d(2.0, 0, 0)), 3),
       boxAt(Vector3d(0.05, 0.05, 0.05), Vector3d(0.9, 1.2, 0.0))});
  const CollisionBody cube(mesh::makeBox(Vector3d(0.12, 0.12, 0.12)));
  const CollisionBody crate(mesh::makeBox(Vector3d(0.4, 0.4, 0.4)));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> x(-0.8, 2.8), y(-0.8, 1.5), z(-0.6, 0.6), ang(-3, 3);
  int yes = 0, no = 0, inside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Isometry3d X = Translation3d(x(rng), y(rng), z(rng)) *
                         AngleAxisd(ang(rng), Vector3d(ang(rng), ang(rng), 1.0).normalized());
    for (const CollisionBody* body : {&cube, &crate}) {
      const auto line = collisionLine(env, *body, X);
      EXPECT_EQ(collides(env, *body, X), line.collides()) << "trial " << trial;
      (line.collides() ? yes : no) += 1;
      inside += line.inside;
    }
  }
  EXPECT_GT(yes, 40);
  EXPECT_GT(no, 40);
  EXPECT_GT(inside, 10);
  // Each kind of containment once, for certain: the cube in a wall of the U (rays cast at the U's
  // own triangles), in the finely meshed block (down the tree), standing in the U (its box holds
  // the cube, the U does not), and the crate round the small box.
  EXPECT_TRUE(collides(env, cube, translation(Vector3d(-0.5, 0.1, 0.1))));
  EXPECT_TRUE(collides(env, cube, translation(Vector3d(2.1, -0.1, 0.2))));
  EXPECT_FALSE(collides(env, cube, translation(Vector3d(0.0, 0.0, 0.0))));
  EXPECT_TRUE(collides(env, crate, translation(Vector3d(0.92, 1.18, 0.01))));
  EXPECT_FALSE(collides(env, crate, translation(Vector3d(0.92, 1.18, 0.01)), false));
}

}  // namespace
}  // namespace mkp::collision
