// collision::PrismStack: its own exact test of a solid of vertical prisms against the environment
// must give the answers of collides() on the solid's boundary mesh.
#include "mkp/collision/prism_stack.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "mkp/collision/collision_line.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision {
namespace {

using Eigen::Isometry3d;
using Eigen::Translation3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

mesh::TriMesh boxAt(const Vector3d& size, const Vector3d& p_WO) {
  return mesh::transformed(mesh::makeBox(size), Isometry3d(Translation3d(p_WO)));
}

// A regular n-gon of circumradius r turned by phi, counter-clockwise.
std::vector<Vector2d> polygon(int n, double r, double phi) {
  std::vector<Vector2d> p;
  for (int i = 0; i < n; ++i) {
    const double a = phi + 2 * std::numbers::pi * i / n;
    p.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return p;
}

// The closed boundary mesh of one prism: its two caps (fans) and its sides.
mesh::TriMesh prismMesh(const PrismStack::Layer& l) {
  mesh::TriMesh m;
  const auto n = static_cast<std::uint32_t>(l.section.size());
  for (const auto& v : l.section) m.vertices.emplace_back(v.x(), v.y(), l.z_bottom);
  for (const auto& v : l.section) m.vertices.emplace_back(v.x(), v.y(), l.z_top);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
    if (i > 0 && j > 0) {
      m.triangles.push_back({0, j, i});
      m.triangles.push_back({n, n + i, n + j});
    }
  }
  return m;
}

// Obstacles of every kind the test meets: tall walls, a finely meshed block (a prism can stand
// inside it), a small box (it can stand inside a prism), a thin floor panel and a slanted
// triangle.
CollisionEnvironment clutter() {
  mesh::TriMesh slanted;
  slanted.vertices = {Vector3d(-1.0, -1.2, 0.0), Vector3d(0.6, -1.4, 0.9),
                      Vector3d(0.2, -0.6, 1.6)};
  slanted.triangles = {{0, 1, 2}};
  return CollisionEnvironment::fromObstacles({
      boxAt(Vector3d(0.2, 1.2, 1.0), Vector3d(-0.5, 0, 0.5)),
      boxAt(Vector3d(1.0, 0.2, 1.0), Vector3d(0, 0.7, 0.5)),
      mesh::refined(boxAt(Vector3d(1.2, 1.2, 1.2), Vector3d(2.0, 0, 0.6)), 3),
      boxAt(Vector3d(0.05, 0.05, 0.05), Vector3d(0.9, 1.2, 0.3)),
      boxAt(Vector3d(1.0, 1.0, 0.02), Vector3d(0.8, -0.3, 0.01)),
      slanted,
  });
}

TEST(collision_PrismStack, AnswersAsItsMeshDoes) {
  const auto env = clutter();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-1.2, 3.0), y(-1.6, 1.6), z(-0.3, 1.4), r(0.03, 0.45),
      h(0.02, 0.6), phi(0, 1);
  std::uniform_int_distribution<int> sides(3, 16);
  int yes = 0, no = 0, inside = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    PrismStack::Layer l;
    l.z_bottom = 0.0;
    l.z_top = h(rng);
    l.section = polygon(sides(rng), r(rng), phi(rng));
    const PrismStack stack({l});
    const CollisionBody body(prismMesh(l));
    const Vector3d at(x(rng), y(rng), z(rng));
    const bool mesh_says = collides(env, body, Isometry3d(Translation3d(at)), true);
    EXPECT_EQ(collides(env, stack, at, true), mesh_says) << "trial " << trial;
    const auto line = collisionLine(env, body, Isometry3d(Translation3d(at)));
    (mesh_says ? yes : no) += 1;
    inside += line.length == 0.0 && mesh_says && !collides(env, stack, at, false);
  }
  EXPECT_GT(yes, 200);
  EXPECT_GT(no, 200);
  EXPECT_GT(inside, 5);  // stacks inside the block or parity-inside the open sheet: rays alone
  // The small box wholly inside a stack: the stack meets it with no crossing of surfaces, where
  // the mesh needs its containment rays.
  PrismStack::Layer round_box{0.0, 0.3, polygon(8, 0.2, 0.0)};
  const Vector3d around(0.9, 1.2, 0.15);
  const CollisionBody round_box_mesh(prismMesh(round_box));
  EXPECT_TRUE(collides(env, PrismStack({round_box}), around, false));
  EXPECT_TRUE(collides(env, round_box_mesh, Isometry3d(Translation3d(around)), true));
  EXPECT_FALSE(collides(env, round_box_mesh, Isometry3d(Translation3d(around)), false));
}

// Ignoring obstacles (the clearance's supports) answers as an environment built without them,
// containment included (the block, obstacle 2, holds some stacks; obstacle 3 sits inside some).
TEST(collision_PrismStack, IgnoredObstaclesAnswerAsAnEnvironmentWithoutThem) {
  std::vector<mesh::TriMesh> parts = {
      boxAt(Vector3d(0.2, 1.2, 1.0), Vector3d(-0.5, 0, 0.5)),
      boxAt(Vector3d(1.0, 0.2, 1.0), Vector3d(0, 0.7, 0.5)),
      mesh::refined(boxAt(Vector3d(1.2, 1.2, 1.2), Vector3d(2.0, 0, 0.6)), 3),
      boxAt(Vector3d(0.05, 0.05, 0.05), Vector3d(0.9, 1.2, 0.3)),
      boxAt(Vector3d(1.0, 1.0, 0.02), Vector3d(0.8, -0.3, 0.01))};
  const auto all = CollisionEnvironment::fromObstacles(parts);
  for (const std::vector<std::uint8_t>& ignored :
       {std::vector<std::uint8_t>{0, 0, 0, 0, 1}, {1, 0, 1, 0, 0}, {0, 1, 0, 1, 1}}) {
    // The same obstacle indices, the ignored ones without triangles.
    mesh::TriMesh kept;
    std::vector<std::uint32_t> owner;
    for (std::uint32_t k = 0; k < parts.size(); ++k) {
      if (ignored[k]) continue;
      mesh::append(kept, parts[k]);
      owner.resize(kept.triangles.size(), k);
    }
    const CollisionEnvironment without(kept, owner);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(-1.2, 3.0), y(-1.6, 1.6), z(-0.3, 1.4), r(0.03, 0.45),
        h(0.02, 0.6), phi(0, 1);
    int yes = 0;
    for (int trial = 0; trial < 600; ++trial) {
      PrismStack::Layer l{0.0, h(rng), polygon(5, r(rng), phi(rng))};
      const PrismStack stack({l});
      const Vector3d at(x(rng), y(rng), z(rng));
      const bool expected = collides(without, stack, at, true);
      EXPECT_EQ(collides(all, stack, at, true, ignored), expected) << "trial " << trial;
      yes += expected;
    }
    EXPECT_GT(yes, 20);  // enough meetings for the equality to mean something
  }
  EXPECT_THROW((void)collides(all, PrismStack({{0.0, 1.0, polygon(4, 0.1, 0.0)}}), Vector3d::Zero(),
                              true, std::vector<std::uint8_t>(2, 0)),
               std::invalid_argument);
}

TEST(collision_PrismStack, StackedLayersAnswerAsTheirMeshes) {
  // Layers of different sections one above the other: the stack meets what one of them meets.
  const auto env = clutter();
  std::vector<PrismStack::Layer> layers;
  double z = 0.0;
  for (const auto& [height, radius, n] : std::vector<std::tuple<double, double, int>>{
           {0.3, 0.12, 8}, {0.05, 0.30, 16}, {0.5, 0.22, 5}, {0.2, 0.4, 12}}) {
    layers.push_back({z, z + height, polygon(n, radius, 0.1 * n)});
    z += height;
  }
  const PrismStack stack(layers);
  std::vector<CollisionBody> bodies;
  bodies.reserve(layers.size());
  for (const auto& l : layers) bodies.emplace_back(prismMesh(l));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> x(-1.2, 3.0), y(-1.6, 1.6), zr(-0.8, 1.4);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const Vector3d at(x(rng), y(rng), zr(rng));
    bool any = false;
    for (const auto& b : bodies)
      any = any || collides(env, b, Isometry3d(Translation3d(at)), false);
    // Without containment, the layers' meshes miss a small box wholly inside one of them; that is
    // where the stack must still say yes, and the only place the two may differ.
    const bool got = collides(env, stack, at, false);
    if (got != any) {
      EXPECT_TRUE(got) << "trial " << trial;
      EXPECT_TRUE(std::ranges::any_of(bodies,
                                      [&](const CollisionBody& b) {
                                        return collides(env, b, Isometry3d(Translation3d(at)),
                                                        true);
                                      }))
          << "trial " << trial;
    }
    (got ? yes : no) += 1;
  }
  EXPECT_GT(yes, 100);
  EXPECT_GT(no, 100);
}

TEST(collision_PrismStack, RejectsWhatIsNotAStackOfConvexPrisms) {
  const auto square = polygon(4, 1.0, 0.0);
  EXPECT_THROW(PrismStack({}), std::invalid_argument);
  EXPECT_THROW(PrismStack({{0.0, 1.0, {Vector2d(0, 0), Vector2d(1, 0)}}}), std::invalid_argument);
  EXPECT_THROW(PrismStack({{1.0, 0.0, square}}), std::invalid_argument);  // upside down
  EXPECT_THROW(PrismStack({{0.0, std::nan(""), square}}), std::invalid_argument);
  auto clockwise = square;
  std::reverse(clockwise.begin(), clockwise.end());
  EXPECT_THROW(PrismStack({{0.0, 1.0, clockwise}}), std::invalid_argument);
  auto dented = polygon(6, 1.0, 0.0);
  dented[2] *= 0.2;  // a reflex vertex
  EXPECT_THROW(PrismStack({{0.0, 1.0, dented}}), std::invalid_argument);
  const PrismStack ok({{0.0, 1.0, square}});
  const auto env = clutter();
  EXPECT_THROW((void)collides(env, ok, Vector3d(0, std::nan(""), 0), true), std::invalid_argument);
}

TEST(collision_PrismStack, TouchingCountsAndAGapDoesNot) {
  // A unit-square prism beside a box: flush against its face it meets it, 1 mm away it does not.
  const auto env =
      CollisionEnvironment::fromObstacles({boxAt(Vector3d(1, 1, 1), Vector3d(0, 0, 0.5))});
  const PrismStack stack(
      {{0.0,
        0.5,
        {Vector2d(-0.5, -0.5), Vector2d(0.5, -0.5), Vector2d(0.5, 0.5), Vector2d(-0.5, 0.5)}}});
  EXPECT_TRUE(collides(env, stack, Vector3d(1.0, 0.0, 0.2), false));
  EXPECT_FALSE(collides(env, stack, Vector3d(1.001, 0.0, 0.2), false));
  EXPECT_TRUE(collides(env, stack, Vector3d(0.0, 0.0, 1.0), false));     // resting on its top
  EXPECT_FALSE(collides(env, stack, Vector3d(0.0, 0.0, 1.001), false));  // just above it
  EXPECT_TRUE(collides(env, stack, Vector3d(0.2, 0.1, 0.3), false));     // crossing its faces
}

}  // namespace
}  // namespace mkp::collision
