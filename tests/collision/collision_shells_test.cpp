// Containment counts only the triangles that bound a solid (mesh::classifyShells): a body inside
// an open skin, a duct or a hollow lining is free, a body crossing any of them collides, a body
// inside a solid is contained. Every query type answers the same.
#include <gtest/gtest.h>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/collision/collision_line.hpp"
#include "mkp/collision/prism_stack.hpp"
#include "mkp/mesh/shells.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "shell_meshes.hpp"

namespace mkp::collision {
namespace {

using Eigen::Vector3d;

CollisionEnvironment classified(const mesh::TriMesh& m) {
  return CollisionEnvironment(m, std::vector<std::uint32_t>(m.triangles.size(), 0),
                              mesh::classifyShells(m).bounds_solid);
}

Eigen::Isometry3d at(const Vector3d& p) { return Eigen::Isometry3d(Eigen::Translation3d(p)); }

PrismStack column(double half, double height) {
  PrismStack::Layer l;
  l.z_bottom = -height / 2;
  l.z_top = height / 2;
  l.section = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  return PrismStack({l});
}

// Every containment-aware query about a body at p, as the agents ask them.
struct Answers {
  bool boolean, line, rigid, stack, point;
};
Answers ask(const CollisionEnvironment& env, const Vector3d& p) {
  const CollisionBody body(mesh::makeBox(Vector3d::Constant(0.2)));
  Answers a{};
  a.boolean = collides(env, body, at(p), true);
  a.line = collisionLine(env, body, at(p)).collides();
  a.rigid = collisionLineRigid(env, body, at(p), p).collides();
  a.stack = collides(env, column(0.1, 0.2), p, true);
  a.point = !env.obstaclesContaining(p).empty();
  return a;
}

void expectAll(const Answers& a, bool value, const char* where) {
  EXPECT_EQ(a.boolean, value) << where << ": collides()";
  EXPECT_EQ(a.line, value) << where << ": collisionLine";
  EXPECT_EQ(a.rigid, value) << where << ": collisionLineRigid";
  EXPECT_EQ(a.stack, value) << where << ": PrismStack";
}

TEST(collision_Shells, InsideAnOpenTubeIsFreeAndItsWallStillCollides) {
  const mesh::TriMesh tube = test::openTube(1.0, 4.0, 64, 8);
  const auto env = classified(tube);
  const Answers inside = ask(env, Vector3d(2, 0, 0));
  expectAll(inside, false, "inside the tube");
  EXPECT_FALSE(inside.point);
  expectAll(ask(env, Vector3d(2, 0, 1.0)), true, "across the wall");
  // The old rule (every mesh a solid) took the inside of the tube for material.
  const CollisionEnvironment all_solid(tube, std::vector<std::uint32_t>(tube.triangles.size(), 0));
  EXPECT_TRUE(ask(all_solid, Vector3d(2, 0, 0)).boolean);
}

TEST(collision_Shells, InsideADuctIsFree) {
  const auto env = classified(test::duct(0.8, 0.6, 3.0));
  expectAll(ask(env, Vector3d(1.5, 0, 0)), false, "inside the duct");
  expectAll(ask(env, Vector3d(1.5, 0.4, 0)), true, "across its side");
}

TEST(collision_Shells, InsideAHollowLiningIsFree) {
  const auto env = classified(test::flipped(mesh::makeBox(Vector3d(4, 3, 2.5))));
  const Answers inside = ask(env, Vector3d(0.5, 0.2, 0.1));
  expectAll(inside, false, "inside the lining");
  EXPECT_FALSE(inside.point);
  expectAll(ask(env, Vector3d(2.0, 0, 0)), true, "across the lining");
}

TEST(collision_Shells, InsideASolidIsStillContained) {
  const auto env = classified(mesh::makeBox(Vector3d(2, 2, 2)));
  const Answers inside = ask(env, Vector3d(0.1, 0.2, 0.3));
  expectAll(inside, true, "inside the solid");
  EXPECT_TRUE(inside.point);
  expectAll(ask(env, Vector3d(3, 0, 0)), false, "beside it");
}

TEST(collision_Shells, DuplicatedFacesDoNotHideASolid) {
  mesh::TriMesh box = mesh::makeBox(Vector3d(2, 2, 2));
  mesh::append(box, mesh::makeBox(Vector3d(2, 2, 2)));
  const auto env = classified(box);
  expectAll(ask(env, Vector3d(0.1, 0.2, 0.3)), true, "inside the doubled solid");
  // Counting both copies, every ray crosses each face twice: the solid looked empty.
  const CollisionEnvironment all_counted(box, std::vector<std::uint32_t>(box.triangles.size(), 0));
  EXPECT_TRUE(all_counted.obstaclesContaining(Vector3d(0.1, 0.2, 0.3)).empty());
}

TEST(collision_Shells, AMixOfComponentsInOneObstacle) {
  // A solid box inside an open tube, both one obstacle: inside the box is contained, between the
  // box and the tube is free.
  mesh::TriMesh m = test::openTube(1.5, 4.0, 64, 8);
  mesh::append(m, mesh::transformed(mesh::makeBox(Vector3d(1, 1, 1)), at(Vector3d(2, 0, 0))));
  const auto env = classified(m);
  EXPECT_TRUE(ask(env, Vector3d(2, 0.1, 0.1)).boolean);
  expectAll(ask(env, Vector3d(2, 0, -0.95)), false, "between box and tube");
}

TEST(collision_Shells, BoundsSolidMustMatchTheTriangles) {
  const mesh::TriMesh box = mesh::makeBox(Vector3d(1, 1, 1));
  EXPECT_THROW(
      CollisionEnvironment(box, std::vector<std::uint32_t>(12, 0), std::vector<std::uint8_t>(5, 1)),
      std::invalid_argument);
  const CollisionEnvironment env(box, std::vector<std::uint32_t>(12, 0));
  EXPECT_TRUE(env.boundsSolid(11));
  EXPECT_THROW((void)env.boundsSolid(12), std::out_of_range);
}

}  // namespace
}  // namespace mkp::collision
