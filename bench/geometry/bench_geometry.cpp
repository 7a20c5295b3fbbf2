// bench_geometry: cost of the collision-line criterion (mkp::collision).
//   bench_geometry            full sizes (environments of ~1k, 10k, 100k, 1M triangles)
//   bench_geometry --smoke    smallest sizes, one iteration each (ctest smoke run)
// Other flags go to Google Benchmark (e.g. --benchmark_format=json, --benchmark_filter=...).
//
// Environments: one closed obstacle, either an icosphere "shell" of radius 2 m or a 4 m "box"
// refined with mesh::refined; the member is a capsule (r = 0.15 m, 0.5 m between centres)
// standing next to the surface (clear, 5 cm gap) or half through it (contact).
// Side by side in one run: our queries over the environment's flat model (Build, LineLength,
// Collides, Distance, ...) and the same questions asked of FCL's OBBRSS tree of the environment,
// which every agent built before the model was shared (FclBuild; FclLineLength: a descent of the
// two OBBRSS trees with the same triangle intersection; FclCollides: fcl::collide; FclDistance:
// fcl::distance).
// No timing is asserted anywhere.

#include <benchmark/benchmark.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mkp/collision/collision_line.hpp"
#include "mkp/collision/triangle_intersection.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using mkp::collision::CollisionBody;
using mkp::collision::CollisionEnvironment;

// Google Benchmark 1.7's DoNotOptimize(T&) ("+m,r") can clobber a double or bool with GCC 12;
// the const-reference overload is safe.
template <typename T>
void keep(const T& value) {
  benchmark::DoNotOptimize(value);
}

enum Kind : int { kShell = 0, kBox = 1 };
constexpr double kSurface = 2.0;  // the surface crosses the +x axis at x = 2 for both kinds

// level -> triangle count: shell 20 * 4^level, box 12 * 4^level.
mkp::mesh::TriMesh makeEnvMesh(int kind, int level) {
  if (kind == kShell) {
    // makeSphere stops at 7 subdivisions; beyond, refine the facets (same count law).
    const int direct = std::min(level, 6);
    const auto sphere = mkp::mesh::makeSphere(kSurface, direct);
    return level > direct ? mkp::mesh::refined(sphere, level - direct) : sphere;
  }
  return mkp::mesh::refined(mkp::mesh::makeBox(Vector3d::Constant(2 * kSurface)), level);
}

const char* kindName(int kind) { return kind == kShell ? "shell" : "box"; }

double residentBytes() {
  long pages_total = 0;
  long pages_resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0.0;
  if (std::fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) pages_resident = 0;
  std::fclose(f);
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

struct CachedEnv {
  std::unique_ptr<CollisionEnvironment> env;
  std::size_t triangles = 0;
};

const CachedEnv& environment(int kind, int level) {
  static std::map<std::pair<int, int>, CachedEnv> cache;
  auto it = cache.find({kind, level});
  if (it == cache.end()) {
    const auto mesh = makeEnvMesh(kind, level);
    CachedEnv c;
    c.triangles = mesh.triangles.size();
    c.env = std::make_unique<CollisionEnvironment>(
        mesh, std::vector<std::uint32_t>(mesh.triangles.size(), 0));
    it = cache.emplace(std::make_pair(kind, level), std::move(c)).first;
  }
  return it->second;
}

const mkp::mesh::TriMesh& capsuleMesh() {
  static const mkp::mesh::TriMesh m = mkp::mesh::makeCapsule(0.15, 0.5, 16, 4);
  return m;
}

enum Mode : int { kClear = 0, kContact = 1, kInside = 2 };
const char* modeName(int mode) {
  return mode == kClear ? "clear" : (mode == kContact ? "contact" : "inside");
}

// Capsule axis along z, slightly tilted; centre outside with a gap of >= 3.6 cm (clear), on the
// surface (contact), or 0.35 m inside the closed obstacle (inside: l = 0, containment path).
Isometry3d capsulePose(int mode) {
  const double x = mode == kClear     ? kSurface + 0.15 + 0.05 + 0.02
                   : mode == kContact ? kSurface
                                      : kSurface - 0.35;
  return Eigen::Translation3d(x, 0.013, 0.021) *
         Eigen::AngleAxisd(0.2, Vector3d(1, 1, 0).normalized());
}

void BM_Build(benchmark::State& state, int kind, int level) {
  const auto mesh = makeEnvMesh(kind, level);
  const std::vector<std::uint32_t> obstacle(mesh.triangles.size(), 0);
  double bytes = 0.0;
  {
    malloc_trim(0);
    const double before = residentBytes();
    CollisionEnvironment env(mesh, obstacle);
    bytes = residentBytes() - before;
    benchmark::DoNotOptimize(env.triangleCount());
  }
  for (auto _ : state) {
    CollisionEnvironment env(mesh, obstacle);
    benchmark::DoNotOptimize(env.triangleCount());
  }
  const double n = static_cast<double>(mesh.triangles.size());
  state.counters["env_tris"] = n;
  state.counters["rss_MB"] = bytes / 1e6;
  state.counters["MB_per_Mtri"] = bytes / 1e6 / (n / 1e6);
  state.SetLabel(kindName(kind));
}

// ---------------------------------------------------------------- FCL's tree, for comparison
using FclTree = fcl::BVHModel<fcl::OBBRSSd>;

std::shared_ptr<FclTree> fclTree(const mkp::mesh::TriMesh& m) {
  auto tree = std::make_shared<FclTree>();
  std::vector<fcl::Triangle> tris;
  for (const auto& t : m.triangles) tris.emplace_back(t[0], t[1], t[2]);
  tree->beginModel(static_cast<int>(tris.size()), static_cast<int>(m.vertices.size()));
  tree->addSubModel(m.vertices, tris);
  tree->endModel();
  return tree;
}

const FclTree& fclEnvironment(int kind, int level) {
  static std::map<std::pair<int, int>, std::shared_ptr<FclTree>> cache;
  auto& t = cache[{kind, level}];
  if (!t) t = fclTree(makeEnvMesh(kind, level));
  return *t;
}

// The collision line's length over two OBBRSS trees: the descent the agents ran before (split
// the larger box; at a leaf pair, our triangle intersection).
double fclLineLength(const FclTree& env, const FclTree& body, const Isometry3d& X) {
  double length = 0.0;
  std::vector<std::pair<int, int>> stack{{0, 0}};
  const Eigen::Matrix3d R = X.linear();
  while (!stack.empty()) {
    const auto [ie, ib] = stack.back();
    stack.pop_back();
    const auto& ne = env.getBV(ie);
    const auto& nb = body.getBV(ib);
    const Eigen::Matrix3d B = ne.bv.obb.axis.transpose() * (R * nb.bv.obb.axis);
    const Vector3d T = ne.bv.obb.axis.transpose() * (X * nb.bv.obb.To - ne.bv.obb.To);
    if (fcl::obbDisjoint(B, T, ne.bv.obb.extent, nb.bv.obb.extent)) continue;
    if (ne.isLeaf() && nb.isLeaf()) {
      const auto& te = env.tri_indices[ne.primitiveId()];
      const auto& tb = body.tri_indices[nb.primitiveId()];
      const mkp::collision::Triangle3 E{env.vertices[te[0]], env.vertices[te[1]],
                                        env.vertices[te[2]]};
      const mkp::collision::Triangle3 P{X * body.vertices[tb[0]], X * body.vertices[tb[1]],
                                        X * body.vertices[tb[2]]};
      if (const auto seg = mkp::collision::intersectTriangles(P, E)) length += seg->length();
      continue;
    }
    if (nb.isLeaf() || (!ne.isLeaf() && ne.bv.size() > nb.bv.size())) {
      stack.emplace_back(ne.rightChild(), ib);
      stack.emplace_back(ne.leftChild(), ib);
    } else {
      stack.emplace_back(ie, nb.rightChild());
      stack.emplace_back(ie, nb.leftChild());
    }
  }
  return length;
}

void BM_FclBuild(benchmark::State& state, int kind, int level) {
  const auto mesh = makeEnvMesh(kind, level);
  double bytes = 0.0;
  {
    malloc_trim(0);
    const double before = residentBytes();
    const auto tree = fclTree(mesh);
    bytes = residentBytes() - before;
    benchmark::DoNotOptimize(tree->getNumBVs());
  }
  for (auto _ : state) benchmark::DoNotOptimize(fclTree(mesh)->getNumBVs());
  const double n = static_cast<double>(mesh.triangles.size());
  state.counters["env_tris"] = n;
  state.counters["rss_MB"] = bytes / 1e6;
  state.counters["MB_per_Mtri"] = bytes / 1e6 / (n / 1e6);
  state.SetLabel(kindName(kind));
}

void BM_LineLength(benchmark::State& state, int kind, int level, int mode) {
  const CachedEnv& c = environment(kind, level);
  const CollisionBody body(capsuleMesh());
  const Isometry3d X_WM = capsulePose(mode);
  mkp::collision::QueryOptions no_containment;
  no_containment.detect_containment = false;
  double length = 0.0;
  for (auto _ : state) {
    length = mkp::collision::collisionLine(*c.env, body, X_WM, no_containment).length;
    keep(length);
  }
  state.counters["env_tris"] = static_cast<double>(c.triangles);
  state.counters["length_m"] = length;
  state.SetLabel(std::string(kindName(kind)) + " " + modeName(mode));
}

void BM_FclLineLength(benchmark::State& state, int kind, int level, int mode) {
  const FclTree& env = fclEnvironment(kind, level);
  const auto body = fclTree(capsuleMesh());
  const Isometry3d X_WM = capsulePose(mode);
  double length = 0.0;
  for (auto _ : state) {
    length = fclLineLength(env, *body, X_WM);
    keep(length);
  }
  state.counters["env_tris"] = static_cast<double>(env.num_tris);
  state.counters["length_m"] = length;
  state.SetLabel(std::string(kindName(kind)) + " " + modeName(mode));
}

void BM_FclCollides(benchmark::State& state, int kind, int level, int mode) {
  const FclTree& env = fclEnvironment(kind, level);
  const auto body = fclTree(capsuleMesh());
  fcl::Transform3d X;
  X.matrix() = capsulePose(mode).matrix();
  bool hit = false;
  for (auto _ : state) {
    fcl::CollisionRequestd request(1, false);
    fcl::CollisionResultd result;
    fcl::collide(body.get(), X, &env, fcl::Transform3d::Identity(), request, result);
    hit = result.isCollision();
    keep(hit);
  }
  state.counters["env_tris"] = static_cast<double>(env.num_tris);
  state.counters["collides"] = hit ? 1.0 : 0.0;
  state.SetLabel(std::string(kindName(kind)) + " " + modeName(mode));
}

void BM_FclDistance(benchmark::State& state, int kind, int level) {
  const FclTree& env = fclEnvironment(kind, level);
  const auto body = fclTree(capsuleMesh());
  fcl::Transform3d X;
  X.matrix() = capsulePose(kClear).matrix();
  double d = 0.0;
  for (auto _ : state) {
    fcl::DistanceRequestd request(true);
    fcl::DistanceResultd result;
    fcl::distance(body.get(), X, &env, fcl::Transform3d::Identity(), request, result);
    d = result.min_distance;
    keep(d);
  }
  state.counters["env_tris"] = static_cast<double>(env.num_tris);
  state.counters["distance_m"] = d;
  state.SetLabel(kindName(kind));
}

void BM_LineGradient(benchmark::State& state, int kind, int level, int mode) {
  const CachedEnv& c = environment(kind, level);
  const CollisionBody body(capsuleMesh());
  const Isometry3d X_WM = capsulePose(mode);
  const Vector3d p_WC(X_WM.translation().x(), X_WM.translation().y(), 0.0);
  mkp::collision::RigidCollisionLine line;
  for (auto _ : state) {
    line = mkp::collision::collisionLineRigid(*c.env, body, X_WM, p_WC);
    benchmark::DoNotOptimize(line.gradient.v.data());
  }
  state.counters["env_tris"] = static_cast<double>(c.triangles);
  state.counters["body_tris"] = static_cast<double>(body.triangleCount());
  state.counters["pairs"] = static_cast<double>(line.pairs);
  state.counters["length_m"] = line.length;
  state.counters["dl_dx"] = line.inside ? line.fallback_gradient.v.x() : line.gradient.v.x();
  state.counters["inside"] = line.inside ? 1.0 : 0.0;
  state.SetLabel(std::string(kindName(kind)) + " " + modeName(mode));
}

// The vision-cone path: a faceted cone rebuilt every call (shape changes per tick), with a
// one-parameter Jacobian (half angle).
void BM_ConeGeneral(benchmark::State& state, int kind, int level, bool contact) {
  const CachedEnv& c = environment(kind, level);
  // Apex 0.5 m outside the surface looking in through it (contact), or 0.1 m outside looking
  // away from it (clear).
  const Vector3d p_apex(contact ? kSurface + 0.5 : kSurface + 0.1, 0.01, 0.02);
  const Vector3d p_base = p_apex + Vector3d(contact ? -1.5 : 1.5, 0.0, 0.0);
  const double half_angle = 0.1;
  const auto cone = mkp::mesh::makeFacetedCone(p_apex, p_base, half_angle, 6);
  const double h = 1e-6;
  const auto cone_p = mkp::mesh::makeFacetedCone(p_apex, p_base, half_angle + h, 6);
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> J(cone.vertices.size());
  for (std::size_t j = 0; j < J.size(); ++j) J[j] = (cone_p.vertices[j] - cone.vertices[j]) / h;
  mkp::collision::GeneralCollisionLine line;
  int tick = 0;
  for (auto _ : state) {
    const double a = half_angle * (1.0 + 1e-3 * (tick++ % 7));
    const auto body_W = mkp::mesh::makeFacetedCone(p_apex, p_base, a, 6);
    line = mkp::collision::collisionLineGeneral(*c.env, body_W, J);
    benchmark::DoNotOptimize(line.gradient.data());
  }
  state.counters["env_tris"] = static_cast<double>(c.triangles);
  state.counters["body_tris"] = static_cast<double>(cone.triangles.size());
  state.counters["pairs"] = static_cast<double>(line.pairs);
  state.counters["length_m"] = line.length;
  state.SetLabel(std::string(kindName(kind)) + (contact ? " contact" : " clear"));
}

void BM_Collides(benchmark::State& state, int kind, int level, int mode) {
  const CachedEnv& c = environment(kind, level);
  const CollisionBody body(capsuleMesh());
  const Isometry3d X_WM = capsulePose(mode);
  bool hit = false;
  for (auto _ : state) {
    hit = mkp::collision::collides(*c.env, body, X_WM);
    keep(hit);
  }
  state.counters["env_tris"] = static_cast<double>(c.triangles);
  state.counters["collides"] = hit ? 1.0 : 0.0;
  state.SetLabel(std::string(kindName(kind)) + " " + modeName(mode));
}

void BM_Distance(benchmark::State& state, int kind, int level) {
  const CachedEnv& c = environment(kind, level);
  const CollisionBody body(capsuleMesh());
  const Isometry3d X_WM = capsulePose(kClear);
  double d = 0.0;
  for (auto _ : state) {
    d = mkp::collision::minimumDistance(*c.env, body, X_WM).distance;
    keep(d);
  }
  state.counters["env_tris"] = static_cast<double>(c.triangles);
  state.counters["distance_m"] = d;
  state.SetLabel(kindName(kind));
}

void registerAll(bool smoke) {
  // (kind, level): shell 1280, 20480, 81920, 1310720; box 768, 12288, 196608, 786432.
  std::vector<std::pair<int, int>> sizes = {{kShell, 3}, {kBox, 3}};
  if (!smoke) {
    sizes = {{kShell, 3}, {kBox, 3}, {kBox, 5}, {kShell, 5},
             {kShell, 6}, {kBox, 7}, {kBox, 8}, {kShell, 8}};
  }
  std::vector<benchmark::internal::Benchmark*> all;
  auto name = [](const char* what, int kind, int level, const char* extra = "") {
    return std::string(what) + "/" + kindName(kind) + "/L" + std::to_string(level) + extra;
  };
  for (const auto& [kind, level] : sizes) {
    all.push_back(
        benchmark::RegisterBenchmark(name("Build", kind, level).c_str(), BM_Build, kind, level)
            ->Unit(benchmark::kMillisecond));
    all.push_back(benchmark::RegisterBenchmark(name("FclBuild", kind, level).c_str(), BM_FclBuild,
                                               kind, level)
                      ->Unit(benchmark::kMillisecond));
  }
  for (const auto& [kind, level] : sizes) {
    for (int mode : {kClear, kContact, kInside}) {
      const std::string tag = std::string("/") + modeName(mode);
      all.push_back(
          benchmark::RegisterBenchmark(name("LineGradient", kind, level, tag.c_str()).c_str(),
                                       BM_LineGradient, kind, level, mode)
              ->Unit(benchmark::kMicrosecond));
      if (mode != kInside) {
        all.push_back(
            benchmark::RegisterBenchmark(name("ConeGeneral", kind, level, tag.c_str()).c_str(),
                                         BM_ConeGeneral, kind, level, mode == kContact)
                ->Unit(benchmark::kMicrosecond));
      }
      all.push_back(benchmark::RegisterBenchmark(name("Collides", kind, level, tag.c_str()).c_str(),
                                                 BM_Collides, kind, level, mode)
                        ->Unit(benchmark::kMicrosecond));
      all.push_back(
          benchmark::RegisterBenchmark(name("FclCollides", kind, level, tag.c_str()).c_str(),
                                       BM_FclCollides, kind, level, mode)
              ->Unit(benchmark::kMicrosecond));
      all.push_back(
          benchmark::RegisterBenchmark(name("LineLength", kind, level, tag.c_str()).c_str(),
                                       BM_LineLength, kind, level, mode)
              ->Unit(benchmark::kMicrosecond));
      all.push_back(
          benchmark::RegisterBenchmark(name("FclLineLength", kind, level, tag.c_str()).c_str(),
                                       BM_FclLineLength, kind, level, mode)
              ->Unit(benchmark::kMicrosecond));
    }
    all.push_back(benchmark::RegisterBenchmark(name("Distance", kind, level, "/clear").c_str(),
                                               BM_Distance, kind, level)
                      ->Unit(benchmark::kMicrosecond));
    all.push_back(benchmark::RegisterBenchmark(name("FclDistance", kind, level, "/clear").c_str(),
                                               BM_FclDistance, kind, level)
                      ->Unit(benchmark::kMicrosecond));
  }
  for (auto* b : all) {
    if (smoke) b->Iterations(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      smoke = true;
    } else {
      args.push_back(argv[i]);
    }
  }
  registerAll(smoke);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
