// STEP loading costs: what the deflections cost in triangles and time, and a load cold (read and
// tessellate) against warm (from the cache), on the hangar mock-up of tests/cad/step_fixtures.
//   bench_step [--racks N] [--smoke]
// Prints a table; each figure is the best of 3 runs (1 with --smoke).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include "mkp/cad/step_file.hpp"
#include "step_fixtures.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  int racks = 10, repeat = 3;  // 10 racks: the largest file of the tests (cad_test)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke") {
      racks = 2;
      repeat = 1;
    } else if (a == "--racks" && i + 1 < argc) {
      racks = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_step [--racks N] [--smoke]\n");
      return 2;
    }
  }
  if (racks < 1) {
    std::fprintf(stderr, "bench_step: --racks must be >= 1\n");
    return 2;
  }
  const fs::path dir = fs::temp_directory_path() / ("mkp_bench_step_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "hangar.step";
  mkp::testing::writeHangar(file, racks);
  std::printf("hangar: %d racks, %d parts, %.1f MB STEP\n", racks, 8 * racks,
              static_cast<double>(fs::file_size(file)) / 1e6);

  auto load = [&](double lin, double ang_deg, bool cache, bool& hit, std::size_t& tris) {
    mkp::cad::StepOptions o;
    o.linear_deflection = lin;
    o.angular_deflection = ang_deg * std::numbers::pi / 180;
    o.use_cache = cache;
    o.fallback_cache_dir = dir / "user_cache";
    const auto m = mkp::cad::loadStep(file, o);
    hit = m.info.cache_hit;
    tris = 0;
    for (const auto& p : m.parts) tris += p.mesh_F.triangles.size();
    return m.info.seconds;
  };

  std::printf("%-10s %-9s %12s %10s\n", "linear mm", "angle deg", "triangles", "cold s");
  for (const double lin : {0.005, 0.002, 0.001, 0.0005}) {
    for (const double ang : {30.0, 20.0, 10.0}) {
      double best = 1e9;
      std::size_t tris = 0;
      bool hit = false;
      for (int r = 0; r < repeat; ++r) best = std::min(best, load(lin, ang, false, hit, tris));
      std::printf("%-10.1f %-9.0f %12zu %10.3f\n", lin * 1000, ang, tris, best);
    }
  }
  // Defaults (2 mm, 20 deg): a cold load writes the cache entry, the next ones read it.
  double cold = 1e9, warm = 1e9;
  std::size_t tris = 0;
  bool hit = false;
  for (int r = 0; r < repeat; ++r) {
    fs::remove_all(dir / ".mkp_cache");
    cold = std::min(cold, load(mkp::cad::kDefaultLinearDeflection, 20, true, hit, tris));
    if (hit) std::fprintf(stderr, "bench_step: a cold load hit the cache\n");
    warm = std::min(warm, load(mkp::cad::kDefaultLinearDeflection, 20, true, hit, tris));
    if (!hit) std::fprintf(stderr, "bench_step: a warm load missed the cache\n");
  }
  std::printf("defaults (2 mm, 20 deg): %zu triangles, cold %.3f s, warm %.3f s (%.0fx)\n", tris,
              cold, warm, cold / warm);
  fs::remove_all(dir);
  return 0;
}
