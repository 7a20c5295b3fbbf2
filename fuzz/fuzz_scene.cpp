// The scene reader (mkp::scene::loadScene): JSON text -> Scene, or one SceneError line.
// The scratch directory holds a small OBJ and STL beside the scene, so "mesh" obstacles that
// name them (see the corpus) reach the mesh loader too. Any other exception is a finding.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"

namespace {

constexpr std::string_view kCubeObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n"
    "f 4 1 5\nf 4 5 8\n";
constexpr std::string_view kTriStl =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
    "endloop\nendfacet\nendsolid t\n";

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("MKP_STEP_CACHE", "0", 1);  // a STEP mesh named by an input must not write a cache
  mkp::fuzz::writeInput("cube.obj", kCubeObj);
  mkp::fuzz::writeInput("tri.stl", kTriStl);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = mkp::fuzz::writeInput("scene.json", mkp::fuzz::asText(data, size));
  try {
    const mkp::scene::Scene s = mkp::scene::loadScene(path);
    // An accepted scene is usable: finite target and obstacle geometry.
    if (!finite(s.target_W) || !std::isfinite(s.target_radius)) {
      std::fprintf(stderr, "accepted scene has a non-finite target\n");
      std::abort();
    }
    // An accepted reach is usable: a finite point, a tolerance in range, a unit approach.
    if (s.reach &&
        (!finite(s.reach->xyz_W) || !(s.reach->tolerance > 0.0) ||
         !(s.reach->tolerance <= mkp::scene::kMaxReachTolerance) ||
         (s.reach->has_approach && !(std::abs(s.reach->approach_W.norm() - 1.0) < 1e-9)))) {
      std::fprintf(stderr, "accepted scene has an unusable reach\n");
      std::abort();
    }
    for (const auto& ob : s.obstacles) {
      for (const auto& v : ob.mesh_W.vertices) {
        if (!finite(v)) {
          std::fprintf(stderr, "accepted scene has a non-finite vertex in '%s'\n", ob.name.c_str());
          std::abort();
        }
      }
    }
  } catch (const mkp::scene::SceneError&) {
    // the error path: one line naming file and field
  }
  return 0;
}
