// Mesh loading through the project's loaders, the formats a scene's "mesh" accepts: the first
// byte picks OBJ or STL (mkp::mesh::loadMeshFile, assimp) or STEP (mkp::cad::loadStep, OCCT,
// without its cache); the rest is the file. A loaded mesh must be usable (finite vertices,
// indices in range, at least one triangle); anything but MeshError / StepError is a finding. The
// STEP reader runs in a child process (step_file.hpp): a sanitizer report there is turned into
// a finding here, but libFuzzer does not see the child's coverage.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuzz_support.hpp"
#include "mkp/cad/step_file.hpp"
#include "mkp/mesh/mesh_file.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace {

void check(const mkp::mesh::TriMesh& m, const char* what) {
  bool ok = !m.triangles.empty();
  for (const auto& v : m.vertices) ok = ok && v.allFinite();
  for (const auto& t : m.triangles) {
    for (const auto i : t) ok = ok && i < m.vertices.size();
  }
  if (!ok) {
    std::fprintf(stderr, "%s: accepted mesh is not usable (%zu vertices, %zu triangles)\n", what,
                 m.vertices.size(), m.triangles.size());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return -1;
  static const char* const kNames[] = {"in.obj", "in.stl", "in.step"};
  const int which = data[0] % 3;
  const auto path = mkp::fuzz::writeInput(kNames[which], mkp::fuzz::asText(data + 1, size - 1));
  try {
    if (which < 2) {
      check(mkp::mesh::loadMeshFile(path), kNames[which]);
    } else {
      mkp::cad::StepOptions opt;
      opt.use_cache = false;
      // OCCT can loop on a broken file (seen once in SetEntityNumbers after minutes of fuzzing):
      // past 15 s the load is a StepError, before libFuzzer's 25 s timeout calls it a hang.
      opt.time_limit_s = 15.0;
      for (const auto& part : mkp::cad::loadStep(path, opt).parts) check(part.mesh_F, "in.step");
    }
  } catch (const mkp::mesh::MeshError&) {
  } catch (const mkp::cad::StepError& e) {
    // The reader's child exits non-zero without a reply only when a sanitizer stopped it: a
    // finding in our code (OCCT's own crashes end the child by a signal, an accepted error).
    if (std::strstr(e.what(), "the STEP reader's process failed") != nullptr) {
      std::fprintf(stderr, "%s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
