// The environment's flat model: a view of its bytes answers as the environment that built it,
// both answer as brute force over every triangle pair, and damaged bytes are refused.
#include "mkp/collision/environment_model.hpp"

#include <fcl/narrowphase/detail/primitive_shape_algorithm/triangle_distance.h>
#include <fcl/narrowphase/detail/traversal/collision/intersect.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>

#include "mkp/collision/collision_line.hpp"
#include "mkp/collision/floor_hull.hpp"
#include "mkp/collision/triangle_intersection.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::collision {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using ::testing::HasSubstr;

mesh::TriMesh boxAt(const Vector3d& size, const Vector3d& p_WO) {
  return mesh::transformed(mesh::makeBox(size), Isometry3d(Eigen::Translation3d(p_WO)));
}

// A cluttered scene of several obstacles: a refined block, a sphere, an open sheet (a surface),
// a thin slab, so that every query meets leaves of many triangles and all kinds of boxes.
struct Clutter {
  mesh::TriMesh mesh;
  std::vector<std::uint32_t> obstacle;
  std::vector<std::uint8_t> solid;
};

Clutter clutter(int refine) {
  Clutter c;
  auto add = [&](const mesh::TriMesh& m, bool solid) {
    const auto k = c.obstacle.empty() ? 0u : c.obstacle.back() + 1;
    mesh::append(c.mesh, m);
    c.obstacle.resize(c.mesh.triangles.size(), k);
    c.solid.resize(c.mesh.triangles.size(), solid ? 1 : 0);
  };
  add(mesh::refined(boxAt(Vector3d(1.0, 0.8, 1.2), Vector3d(0.0, 0.0, 0.6)), refine), true);
  add(mesh::transformed(mesh::makeSphere(0.4, 2 + refine),
                        Isometry3d(Eigen::Translation3d(1.5, 0.3, 0.5))),
      true);
  mesh::TriMesh sheet =
      mesh::refined(boxAt(Vector3d(2.0, 0.02, 1.0), Vector3d(0.5, -1.0, 0.5)), refine);
  sheet.triangles.resize(sheet.triangles.size() / 2);  // half a box: open
  add(sheet, false);
  add(boxAt(Vector3d(3.0, 3.0, 0.05), Vector3d(0.5, 0.0, -0.025)), true);
  return c;
}

// A copy of a model in fresh storage, as another process maps it.
struct Mapped {
  std::shared_ptr<std::uint64_t[]> words;
  std::span<const std::byte> bytes;
};
Mapped copyOf(std::span<const std::byte> model) {
  Mapped m;
  m.words = std::shared_ptr<std::uint64_t[]>(new std::uint64_t[(model.size() + 7) / 8]);
  std::memcpy(m.words.get(), model.data(), model.size());
  m.bytes = {reinterpret_cast<const std::byte*>(m.words.get()), model.size()};
  return m;
}

// A copy of `model` after `edit(header, bytes)`, its payload hash made to match again: damage that
// only the deep check's index tests can see.
template <class Edit>
Mapped resealed(std::span<const std::byte> model, Edit edit) {
  Mapped m = copyOf(model);
  ModelHeader h;
  std::memcpy(&h, m.bytes.data(), sizeof(h));
  edit(h, reinterpret_cast<std::byte*>(m.words.get()));
  h.payload_hash = hashBytes(m.bytes.data() + sizeof(h), m.bytes.size() - sizeof(h));
  std::memcpy(m.words.get(), &h, sizeof(h));
  return m;
}

Triangle3 triangleOf(const mesh::TriMesh& m, std::size_t i) {
  const auto& t = m.triangles[i];
  return {m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]};
}

struct Brute {
  double length = 0.0;
  bool touches = false;  // FCL's triangle test on some pair
  double distance = std::numeric_limits<double>::infinity();
};

Brute bruteForce(const Clutter& c, const mesh::TriMesh& body_M, const Isometry3d& X) {
  Brute b;
  const mesh::TriMesh body_W = mesh::transformed(body_M, X);
  for (std::size_t i = 0; i < body_W.triangles.size(); ++i) {
    const Triangle3 B = triangleOf(body_W, i);
    for (std::size_t j = 0; j < c.mesh.triangles.size(); ++j) {
      const Triangle3 E = triangleOf(c.mesh, j);
      if (const auto seg = intersectTriangles(B, E); seg && seg->length() > 0.0)
        b.length += seg->length();
      b.touches = b.touches || fcl::detail::Intersect<double>::intersect_Triangle(B[0], B[1], B[2],
                                                                                  E[0], E[1], E[2]);
      Vector3d P, Q;
      b.distance = std::min(b.distance, fcl::detail::TriangleDistance<double>::triDistance(
                                            B[0], B[1], B[2], E[0], E[1], E[2], P, Q));
    }
  }
  return b;
}

TEST(collision_Model, AViewOfTheBytesAnswersAsTheBuilderAndAsBruteForce) {
  const Clutter c = clutter(1);
  const CollisionEnvironment built(c.mesh, c.obstacle, c.solid);
  const Mapped mapped = copyOf(built.model());
  const auto view = CollisionEnvironment::view(mapped.bytes, mapped.words, ModelCheck::kDeep);
  EXPECT_EQ(view.triangleCount(), c.mesh.triangles.size());
  EXPECT_EQ(view.obstacleCount(), 4u);
  EXPECT_EQ(view.geometryHash(), built.geometryHash());
  const mesh::TriMesh capsule = mesh::makeCapsule(0.06, 0.2, 10, 4);
  const CollisionBody body(capsule);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-1.0, 2.5), y(-1.5, 1.5), z(-0.2, 1.5), a(-3.2, 3.2);
  int crossing = 0, clear = 0, inside = 0;
  for (int trial = 0; trial < 80; ++trial) {
    // Every tenth pose near the centre of the block or the sphere: wholly inside a solid.
    const Vector3d centre = trial % 20 == 0   ? Vector3d(0.0, 0.0, 0.6)
                            : trial % 10 == 0 ? Vector3d(1.5, 0.3, 0.5)
                                              : Vector3d(x(rng), y(rng), z(rng));
    const Isometry3d X = Eigen::Translation3d(centre + (trial % 10 == 0 ? 0.05 : 0.0) *
                                                           Vector3d(x(rng), y(rng), z(rng))) *
                         Eigen::AngleAxisd(a(rng), Vector3d(0.3, 1.0, 0.2).normalized());
    const Brute brute = bruteForce(c, capsule, X);
    for (const CollisionEnvironment* env : {&built, &view}) {
      const auto line = collisionLineRigid(*env, body, X, X.translation());
      EXPECT_NEAR(line.length, brute.length, 1e-12 * (1.0 + brute.length)) << "trial " << trial;
      const bool hit = collides(*env, body, X, false);
      EXPECT_EQ(hit, brute.touches) << "trial " << trial;
      const auto d = minimumDistance(*env, body, X);
      EXPECT_NEAR(d.distance, std::max(0.0, brute.distance), 1e-9) << "trial " << trial;
      EXPECT_EQ(d.obstacle, env->obstacleOfTriangle(d.env_triangle));
      const Vector3d p = X.translation();
      EXPECT_EQ(env->obstaclesContaining(p), built.obstaclesContaining(p));
    }
    const auto a_line = collisionLine(built, body, X), b_line = collisionLine(view, body, X);
    EXPECT_EQ(a_line.inside_obstacles, b_line.inside_obstacles);
    EXPECT_EQ(a_line.pairs, b_line.pairs);
    (brute.length > 0 ? crossing : clear) += 1;
    inside += a_line.inside;
  }
  EXPECT_GT(crossing, 10);
  EXPECT_GT(clear, 10);
  EXPECT_GT(inside, 2);  // inside the block or the sphere, crossing nothing
}

TEST(collision_Model, ContainmentRaysCountOnlySolidsAsBruteForceDoes) {
  const Clutter c = clutter(1);
  const CollisionEnvironment env(c.mesh, c.obstacle, c.solid);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-0.8, 2.2), y(-1.2, 1.0), z(-0.1, 1.3);
  int inside = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vector3d p(x(rng), y(rng), z(rng));
    // Brute force: the majority of the three parity rays, over each solid's triangles.
    std::vector<std::uint32_t> expected;
    const std::array<Vector3d, 3> dirs{Vector3d(1.0, 0.3157, 0.2213).normalized(),
                                       Vector3d(-0.2718, 1.0, 0.1414).normalized(),
                                       Vector3d(0.1732, -0.2236, 1.0).normalized()};
    for (std::uint32_t k = 0; k < 4; ++k) {
      int votes = 0;
      for (const Vector3d& d : dirs) {
        int hits = 0;
        for (std::size_t t = 0; t < c.mesh.triangles.size(); ++t) {
          if (c.obstacle[t] != k || !c.solid[t]) continue;
          const Triangle3 T = triangleOf(c.mesh, t);
          // Moller-Trumbore, as the library counts.
          const Vector3d e1 = T[1] - T[0], e2 = T[2] - T[0], h = d.cross(e2);
          const double det = e1.dot(h);
          if (det == 0.0) continue;
          const Vector3d s = p - T[0];
          const double u = s.dot(h) / det;
          if (u < 0.0 || u > 1.0) continue;
          const Vector3d q = s.cross(e1);
          const double v = d.dot(q) / det;
          if (v < 0.0 || u + v > 1.0) continue;
          hits += e2.dot(q) / det > 0.0;
        }
        votes += hits % 2;
      }
      if (votes >= 2) expected.push_back(k);
    }
    EXPECT_EQ(env.obstaclesContaining(p), expected) << "trial " << trial;
    inside += !expected.empty();
  }
  EXPECT_GT(inside, 30);
}

TEST(collision_Model, ParallelAndSequentialBuildsAreValidAndAgree) {
  const Clutter c = clutter(4);  // ~50k triangles: the parallel build splits its top levels
  ASSERT_GT(c.mesh.triangles.size(), 40000u);
  std::vector<double> seen;
  ModelBuildOptions one;
  one.threads = 1;
  one.progress = [&](double f) { seen.push_back(f); };
  ModelBuildOptions four;
  four.threads = 4;
  const ModelBuild a(c.mesh, c.obstacle, c.solid, one), b(c.mesh, c.obstacle, c.solid, four);
  ASSERT_FALSE(seen.empty());
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  std::vector<std::uint64_t> wa((a.bytes() + 7) / 8), wb((b.bytes() + 7) / 8);
  const std::span<std::byte> sa(reinterpret_cast<std::byte*>(wa.data()), a.bytes());
  const std::span<std::byte> sb(reinterpret_cast<std::byte*>(wb.data()), b.bytes());
  a.write(sa);
  b.write(sb);
  EXPECT_EQ(checkModel(sa, ModelCheck::kDeep), "");
  EXPECT_EQ(checkModel(sb, ModelCheck::kDeep), "");
  const auto ea = CollisionEnvironment::view(sa, nullptr),
             eb = CollisionEnvironment::view(sb, nullptr);
  const CollisionBody body(mesh::makeCapsule(0.1, 0.5, 10, 5));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-1.0, 2.5), y(-1.5, 1.5), z(-0.2, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    const Isometry3d X(Eigen::Translation3d(x(rng), y(rng), z(rng)));
    EXPECT_DOUBLE_EQ(collisionLine(ea, body, X).length, collisionLine(eb, body, X).length);
    EXPECT_EQ(collides(ea, body, X), collides(eb, body, X));
  }
}

TEST(collision_Model, MovingTheBuildIntoABufferWritesWhatACopyWrites) {
  const Clutter c = clutter(1);
  const ModelBuild kept(c.mesh, c.obstacle, c.solid);
  ModelBuild moved(c.mesh, c.obstacle, c.solid);
  ASSERT_EQ(kept.bytes(), moved.bytes());
  // The buffers hold other bytes first: every byte of the model is written, gaps included.
  std::vector<std::uint64_t> wa((kept.bytes() + 7) / 8, ~0ULL),
      wb((kept.bytes() + 7) / 8, 0x5a5a5a5a5a5a5a5aULL);
  const std::span<std::byte> sa(reinterpret_cast<std::byte*>(wa.data()), kept.bytes());
  const std::span<std::byte> sb(reinterpret_cast<std::byte*>(wb.data()), kept.bytes());
  kept.write(sa);
  std::move(moved).moveInto(sb);
  EXPECT_TRUE(std::equal(sa.begin(), sa.end(), sb.begin()));
  EXPECT_EQ(checkModel(sb, ModelCheck::kDeep), "");
  // The copy's bytes are what a fresh zeroed buffer gets.
  std::vector<std::uint64_t> wz((kept.bytes() + 7) / 8, 0ULL);
  const std::span<std::byte> sz(reinterpret_cast<std::byte*>(wz.data()), kept.bytes());
  kept.write(sz);
  EXPECT_TRUE(std::equal(sa.begin(), sa.end(), sz.begin()));
}

TEST(collision_Model, DamagedOrForeignBytesAreRefusedWithOneLine) {
  const Clutter c = clutter(0);
  const CollisionEnvironment env(c.mesh, c.obstacle, c.solid);
  const auto model = env.model();
  EXPECT_EQ(checkModel(model, ModelCheck::kDeep), "");
  {  // truncated
    const Mapped m = copyOf(model.first(model.size() - 8));
    EXPECT_THAT(checkModel(m.bytes, ModelCheck::kHeader), HasSubstr("truncated"));
    EXPECT_THROW((void)CollisionEnvironment::view(m.bytes, m.words), std::invalid_argument);
  }
  {  // one byte of a vertex changed: only the deep check (the payload hash) sees it
    Mapped m = copyOf(model);
    ModelHeader h;
    std::memcpy(&h, m.bytes.data(), sizeof(h));
    reinterpret_cast<unsigned char*>(m.words.get())[h.vertices.offset + 3] ^= 0x10;
    EXPECT_EQ(checkModel(m.bytes, ModelCheck::kHeader), "");
    EXPECT_THAT(checkModel(m.bytes, ModelCheck::kDeep), HasSubstr("payload hash"));
  }
  {  // another version
    Mapped m = copyOf(model);
    ModelHeader h;
    std::memcpy(&h, m.bytes.data(), sizeof(h));
    h.version = kModelVersion + 1;
    std::memcpy(m.words.get(), &h, sizeof(h));
    EXPECT_THAT(checkModel(m.bytes, ModelCheck::kHeader), HasSubstr("version"));
  }
  {  // not a model
    std::vector<std::uint64_t> zeros(64, 0);
    const std::span<const std::byte> z(reinterpret_cast<const std::byte*>(zeros.data()), 512);
    EXPECT_THAT(checkModel(z, ModelCheck::kHeader), HasSubstr("magic"));
    EXPECT_THAT(checkModel(z.first(16), ModelCheck::kHeader), HasSubstr("shorter"));
  }
  {  // a node pointing back up the tree, its payload hash made to match: the index checks see it
    std::uint32_t root_count = 1;
    const Mapped m = resealed(model, [&](const ModelHeader& h, std::byte* bytes) {
      auto* nodes = reinterpret_cast<ModelNode*>(bytes + h.nodes.offset);
      root_count = nodes[0].count;
      nodes[0].first = 0;
    });
    ASSERT_EQ(root_count, 0u);
    EXPECT_THAT(checkModel(m.bytes, ModelCheck::kDeep), HasSubstr("children out of order"));
  }
}

TEST(collision_Model, TheMeshComesBackFromTheModelObstacleByObstacle) {
  const Clutter c = clutter(0);
  const CollisionEnvironment env(c.mesh, c.obstacle, c.solid);
  ASSERT_EQ(env.vertexCount(), c.mesh.vertices.size());
  for (std::size_t v = 0; v < c.mesh.vertices.size(); ++v)
    EXPECT_EQ(env.vertex(v), c.mesh.vertices[v]);
  Eigen::AlignedBox3d all;
  for (std::size_t k = 0; k < env.obstacleCount(); ++k) {
    std::vector<std::uint32_t> expected;
    Eigen::AlignedBox3d box;
    for (std::size_t t = 0; t < c.obstacle.size(); ++t) {
      if (c.obstacle[t] != k) continue;
      expected.push_back(static_cast<std::uint32_t>(t));
      for (auto v : c.mesh.triangles[t]) box.extend(c.mesh.vertices[v]);
    }
    const auto got = env.obstacleTriangles(k);
    EXPECT_EQ(std::vector<std::uint32_t>(got.begin(), got.end()), expected) << "obstacle " << k;
    EXPECT_TRUE(env.obstacleBox(k).isApprox(box)) << "obstacle " << k;
    all.extend(box);
    for (auto t : got) EXPECT_EQ(env.triangle(t), c.mesh.triangles[t]);
  }
  EXPECT_TRUE(env.box().isApprox(all));
  EXPECT_THROW((void)env.vertex(env.vertexCount()), std::out_of_range);
  EXPECT_THROW((void)env.triangle(env.triangleCount()), std::out_of_range);
  EXPECT_THROW((void)env.obstacleTriangles(env.obstacleCount()), std::out_of_range);
}

// The stored hull against the hull of every corner (no octagon filter), and a damaged hull table
// refused by the deep check.
TEST(collision_Model, EveryObstaclesFloorHullIsStoredInTheModel) {
  const Clutter c = clutter(0);
  const CollisionEnvironment env(c.mesh, c.obstacle, c.solid);
  std::size_t hulls = 0;
  for (std::size_t k = 0; k < env.obstacleCount(); ++k) {
    std::vector<Eigen::Vector2d> corners;
    for (std::size_t t = 0; t < c.obstacle.size(); ++t)
      if (c.obstacle[t] == k)
        for (auto v : c.mesh.triangles[t])
          corners.emplace_back(c.mesh.vertices[v].x(), c.mesh.vertices[v].y());
    const auto expected = convexHull(corners);
    const auto got = env.obstacleFootprint(k);
    ASSERT_EQ(got.size(), expected.size()) << "obstacle " << k;
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "obstacle " << k;
    if (got.size() >= 3) ++hulls;
  }
  EXPECT_GE(hulls, 2u);
  EXPECT_THROW((void)env.obstacleFootprint(env.obstacleCount()), std::out_of_range);

  const Mapped m = resealed(env.model(), [](const ModelHeader& h, std::byte* bytes) {
    auto* first = reinterpret_cast<std::uint32_t*>(bytes + h.footprint_first.offset);
    std::swap(first[1], first[2]);
  });
  EXPECT_THAT(checkModel(m.bytes, ModelCheck::kDeep), HasSubstr("floor hull"));
}

TEST(collision_Model, SlabQueriesFindEveryTriangleThatBruteForceFinds) {
  // Every triangle whose vertices reach each slab lies in a leaf whose box does: the query
  // must report it (a superset is allowed), for planes (lo == hi), thick slabs and pairs.
  const Clutter c = clutter(2);
  const CollisionEnvironment env(c.mesh, c.obstacle, c.solid);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t found_total = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Slab> slabs;
    for (int k = 0; k < 1 + trial % 2; ++k) {
      const Vector3d axis = Vector3d(u(rng), u(rng), u(rng)).normalized();
      const double at = axis.dot(Vector3d(0.5 + 0.8 * u(rng), 0.8 * u(rng), 0.5 + 0.5 * u(rng)));
      const double width = trial % 3 == 0 ? 0.0 : 0.05 * (1.0 + u(rng));
      slabs.push_back({axis, at, at + width});
    }
    std::vector<char> reported(c.mesh.triangles.size(), 0);
    std::size_t calls = 0;
    env.forEachTriangleInSlabs(slabs, [&](std::uint32_t t) {
      EXPECT_LT(t, reported.size());
      EXPECT_EQ(reported[t], 0) << "triangle " << t << " reported twice";
      reported[t] = 1;
      ++calls;
      return false;
    });
    for (std::size_t t = 0; t < c.mesh.triangles.size(); ++t) {
      bool reaches = true;
      for (const Slab& sl : slabs) {
        double lo = 1e300, hi = -1e300;
        for (auto v : c.mesh.triangles[t]) {
          lo = std::min(lo, sl.axis.dot(c.mesh.vertices[v]));
          hi = std::max(hi, sl.axis.dot(c.mesh.vertices[v]));
        }
        reaches = reaches && hi >= sl.lo && lo <= sl.hi;
      }
      if (reaches) {
        EXPECT_EQ(reported[t], 1) << "trial " << trial << ": triangle " << t << " missed";
        ++found_total;
      }
    }
    // A plane through the clutter meets a curve of it, not its whole area.
    if (trial % 3 == 0 && slabs.size() == 1) {
      EXPECT_LT(calls, c.mesh.triangles.size() / 2);
    }
  }
  EXPECT_GT(found_total, 100u);  // the slabs do pass through the clutter
  // The callback stops the descent.
  std::size_t seen = 0;
  const Slab all{Vector3d::UnitZ(), -10.0, 10.0};
  EXPECT_TRUE(env.forEachTriangleInSlabs(std::span<const Slab>(&all, 1),
                                         [&](std::uint32_t) { return ++seen == 3; }));
  EXPECT_EQ(seen, 3u);
}

// The streamed hash is the one-shot hash whatever the pieces (a key computed an obstacle at a
// time must find the entry a merged mesh wrote).
TEST(collision_Model, AHashFedInPiecesIsTheHashOfTheWhole) {
  std::mt19937 rng(5);
  std::vector<unsigned char> bytes(1000);
  for (auto& b : bytes) b = static_cast<unsigned char>(rng());
  std::uniform_int_distribution<std::size_t> cut(0, 40);
  for (const std::size_t size : {0u, 1u, 7u, 8u, 15u, 16u, 17u, 24u, 999u, 1000u}) {
    for (int trial = 0; trial < 20; ++trial) {
      StreamHash h(17);
      for (std::size_t at = 0; at < size;) {
        const std::size_t n = std::min(size - at, cut(rng));
        h.update(bytes.data() + at, n);
        at += n;
      }
      ASSERT_EQ(h.finish(), hashBytes(bytes.data(), size, 17)) << size << " trial " << trial;
    }
  }
  // Obstacle by obstacle: the hash of the merged inputs, with solid flags and without.
  const Clutter c = clutter(0);
  ASSERT_GT(c.obstacle.back(), 0u);
  for (const bool with_flags : {true, false}) {
    GeometryHasher g;
    g.vertices(std::span(c.mesh.vertices).first(10));
    g.vertices(std::span(c.mesh.vertices).subspan(10));
    g.triangles(std::span(c.mesh.triangles).first(5), 0);
    // The pieces' own indices, as an obstacle's mesh holds them: offset by first_vertex.
    std::vector<std::array<std::uint32_t, 3>> rest(c.mesh.triangles.begin() + 5,
                                                   c.mesh.triangles.end());
    for (auto& t : rest)
      for (auto& v : t) v -= 3;
    g.triangles(rest, 3);
    for (std::size_t i = 0; i < c.obstacle.size(); ++i) g.obstacle(c.obstacle[i], 1);
    if (with_flags) g.boundsSolid(c.solid);
    EXPECT_EQ(g.finish(),
              geometryHash(c.mesh, c.obstacle,
                           with_flags ? std::span(c.solid) : std::span<const std::uint8_t>()));
  }
}

TEST(collision_Model, TheGeometryHashFollowsEveryInput) {
  const Clutter c = clutter(0);
  const auto base = geometryHash(c.mesh, c.obstacle, c.solid);
  EXPECT_EQ(base, geometryHash(c.mesh, c.obstacle, c.solid));
  Clutter moved = c;
  moved.mesh.vertices[5].z() += 1e-9;
  EXPECT_NE(base, geometryHash(moved.mesh, moved.obstacle, moved.solid));
  Clutter renumbered = c;
  renumbered.obstacle.back() = 7;
  EXPECT_NE(base, geometryHash(renumbered.mesh, renumbered.obstacle, renumbered.solid));
  Clutter skin = c;
  skin.solid[0] = 0;
  EXPECT_NE(base, geometryHash(skin.mesh, skin.obstacle, skin.solid));
  EXPECT_EQ(base, CollisionEnvironment(c.mesh, c.obstacle, c.solid).geometryHash());
}

}  // namespace
}  // namespace mkp::collision
