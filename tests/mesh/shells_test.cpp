#include "mkp/mesh/shells.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <numeric>
#include <random>

#include "mkp/mesh/tri_mesh.hpp"
#include "shell_meshes.hpp"

namespace mkp::mesh {
namespace {

using Eigen::Vector3d;
using ::testing::Each;
using ::testing::HasSubstr;

std::size_t solidTriangles(const ShellClassification& c) {
  return static_cast<std::size_t>(
      std::accumulate(c.bounds_solid.begin(), c.bounds_solid.end(), std::size_t{0}));
}

TEST(mesh_Shells, AClosedOutwardBoxIsASolid) {
  const auto c = classifyShells(makeBox(Vector3d(1, 2, 3)));
  ASSERT_EQ(c.component_kind.size(), 1u);
  EXPECT_EQ(c.component_kind[0], ShellKind::kSolid);
  EXPECT_EQ(c.overall(), ShellKind::kSolid);
  EXPECT_THAT(c.bounds_solid, Each(1));
  EXPECT_EQ(c.summary(), "solid");
  // The primitives the scenes use are solids too.
  EXPECT_EQ(classifyShells(makeCylinder(0.3, 1.0, 24)).overall(), ShellKind::kSolid);
  EXPECT_EQ(classifyShells(makeSphere(0.5, 2)).overall(), ShellKind::kSolid);
}

TEST(mesh_Shells, ATubeOpenAtBothEndsIsASurface) {
  const auto c = classifyShells(test::openTube(1.0, 4.0, 48, 8));
  ASSERT_EQ(c.component_kind.size(), 1u);
  EXPECT_EQ(c.overall(), ShellKind::kSurface);
  EXPECT_EQ(solidTriangles(c), 0u);
  EXPECT_EQ(c.summary(), "surface");
}

TEST(mesh_Shells, ARectangularDuctIsASurface) {
  const auto c = classifyShells(test::duct(0.6, 0.4, 3.0));
  EXPECT_EQ(c.overall(), ShellKind::kSurface);
  EXPECT_EQ(solidTriangles(c), 0u);
}

TEST(mesh_Shells, AClosedLiningWithInwardNormalsIsAHollow) {
  const auto c = classifyShells(test::flipped(makeBox(Vector3d(4, 3, 2.5))));
  EXPECT_EQ(c.overall(), ShellKind::kHollow);
  EXPECT_EQ(solidTriangles(c), 0u);
  EXPECT_EQ(c.inconsistent_components, 0u);
}

TEST(mesh_Shells, MixedNormalsOnAClosedMeshAreTakenAsASolid) {
  TriMesh box = makeBox(Vector3d(1, 1, 1));
  for (std::size_t t = 0; t < box.triangles.size(); t += 3)
    std::swap(box.triangles[t][1], box.triangles[t][2]);
  const auto c = classifyShells(box);
  EXPECT_EQ(c.overall(), ShellKind::kSolid);
  EXPECT_EQ(c.inconsistent_components, 1u);
  EXPECT_THAT(c.summary(), HasSubstr("1 closed with mixed normals taken as solid"));
  EXPECT_THAT(c.bounds_solid, Each(1));
}

TEST(mesh_Shells, DuplicatedFacesCountOnceForContainment) {
  // Every triangle twice (and once more flipped): the parity test would see each face two or
  // three times; the copies join their first and bound nothing.
  const TriMesh box = makeBox(Vector3d(1, 1, 1));
  TriMesh doubled = box;
  append(doubled, box);
  append(doubled, test::flipped(box));
  const auto c = classifyShells(doubled);
  // append() keeps the copies' vertices apart; welding joins them into one box.
  ASSERT_EQ(c.component_kind.size(), 1u);
  EXPECT_EQ(c.overall(), ShellKind::kSolid);
  EXPECT_EQ(c.duplicate_triangles, 24u);
  EXPECT_EQ(solidTriangles(c), 12u);
  EXPECT_THAT(c.summary(), HasSubstr("24 duplicated triangles counted once"));
}

TEST(mesh_Shells, ATriangleSoupIsWeldedBeforeItIsClassified) {
  // An STL keeps every facet's vertices apart, here with rounding noise of 1e-9 m.
  TriMesh soup;
  const TriMesh box = makeBox(Vector3d(2, 1, 0.5));
  std::uint32_t next = 0;
  for (const auto& t : box.triangles) {
    for (int k = 0; k < 3; ++k)
      soup.vertices.push_back(box.vertices[t[k]] + Vector3d::Constant(1e-9 * (k + 1)));
    soup.triangles.push_back({next, next + 1, next + 2});
    next += 3;
  }
  const auto c = classifyShells(soup);
  ASSERT_EQ(c.component_kind.size(), 1u);
  EXPECT_EQ(c.overall(), ShellKind::kSolid);
  // Without welding every facet is a component of its own, open.
  const auto unwelded = classifyShells(soup, 1e-12);
  EXPECT_EQ(unwelded.component_kind.size(), 12u);
  EXPECT_EQ(unwelded.overall(), ShellKind::kSurface);
}

TEST(mesh_Shells, WeldingFindsCopiesAcrossEveryCellFace) {
  // A refined box as a soup, each facet's vertices moved by up to 0.45 tol in a random direction:
  // every corner's copies lie within 0.9 tol of each other, and many corners sit on the welding
  // grid's cell faces (coordinates on multiples of 0.05 m, tol 1e-4 m), so a copy is often in a
  // neighbouring cell. Missing one would split or open the box.
  const double tol = 1e-4;
  const TriMesh box = refined(makeBox(Vector3d(1.6, 1.0, 1.2)), 3);
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 0.45 * tol);
  TriMesh soup;
  for (const auto& t : box.triangles) {
    const auto base = static_cast<std::uint32_t>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) {
      const Vector3d dir = Vector3d(g(rng), g(rng), g(rng)).normalized();
      soup.vertices.push_back(box.vertices[t[k]] + u(rng) * dir);
    }
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  const auto c = classifyShells(soup, tol);
  ASSERT_EQ(c.component_kind.size(), 1u);
  EXPECT_EQ(c.overall(), ShellKind::kSolid);
  EXPECT_EQ(c.degenerate_triangles, 0u);
  EXPECT_EQ(c.duplicate_triangles, 0u);
}

TEST(mesh_Shells, ComponentsOfOneMeshAreClassifiedApart) {
  TriMesh m = makeBox(Vector3d(1, 1, 1));
  append(m, transformed(test::openTube(0.5, 2.0, 16, 2),
                        Eigen::Isometry3d(Eigen::Translation3d(5, 0, 0))));
  append(m, transformed(test::flipped(makeBox(Vector3d(1, 1, 1))),
                        Eigen::Isometry3d(Eigen::Translation3d(-5, 0, 0))));
  const auto c = classifyShells(m);
  ASSERT_EQ(c.component_kind.size(), 3u);
  EXPECT_EQ(c.component_kind[0], ShellKind::kSolid);
  EXPECT_EQ(c.component_kind[1], ShellKind::kSurface);
  EXPECT_EQ(c.component_kind[2], ShellKind::kHollow);
  EXPECT_FALSE(c.overall().has_value());
  EXPECT_EQ(solidTriangles(c), 12u);
  for (std::size_t t = 0; t < 12; ++t) EXPECT_EQ(c.bounds_solid[t], 1) << t;
  EXPECT_EQ(c.summary(), "1 solid, 1 surface, 1 hollow components");
}

TEST(mesh_Shells, TheOverrideForcesEveryComponent) {
  const auto tube = classifyShellsAs(test::openTube(1.0, 4.0, 16, 2), true);
  EXPECT_EQ(tube.overall(), ShellKind::kSolid);
  EXPECT_THAT(tube.bounds_solid, Each(1));
  EXPECT_TRUE(tube.overridden);
  EXPECT_THAT(tube.summary(), HasSubstr("as the scene says"));
  const auto box = classifyShellsAs(makeBox(Vector3d(1, 1, 1)), false);
  EXPECT_EQ(box.overall(), ShellKind::kSurface);
  EXPECT_EQ(solidTriangles(box), 0u);
}

TEST(mesh_Shells, HugeCoordinatesAreClassifiedWithoutOverflow) {
  // Far beyond the weld grid's integer range (a fuzzed scene's 1e300 m box).
  const TriMesh far = transformed(makeBox(Vector3d(1, 1, 1)),
                                  Eigen::Isometry3d(Eigen::Translation3d(1e300, -1e300, 0)));
  EXPECT_EQ(classifyShells(far).bounds_solid.size(), 12u);
  const TriMesh huge = makeBox(Vector3d(1e300, 1e300, 1e300));
  EXPECT_EQ(classifyShells(huge).overall(), ShellKind::kSolid);
}

TEST(mesh_Shells, DegenerateTrianglesBoundNothing) {
  TriMesh box = makeBox(Vector3d(1, 1, 1));
  box.triangles.push_back({0, 0, 1});
  const auto c = classifyShells(box);
  EXPECT_EQ(c.degenerate_triangles, 1u);
  EXPECT_EQ(c.bounds_solid.back(), 0);
  EXPECT_EQ(c.component_of_triangle.back(), kNoComponent);
  EXPECT_EQ(c.overall(), ShellKind::kSolid);
  EXPECT_EQ(classifyShells(TriMesh{}).component_kind.size(), 0u);
}

}  // namespace
}  // namespace mkp::mesh
