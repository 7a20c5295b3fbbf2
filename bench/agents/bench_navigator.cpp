// bench_navigator: the navigator agent's time to its first proposal, i.e. one plan (viewing spots
// and route) from the start pose, on every shipped scene and on halls of growing size.
//   bench_navigator [--smoke] [--repeats N] [SCENE...]
// With scene files, only those (to see why the navigator finds no plan in a scene of one's own).
// A hall is L x L metres (walls 2.5 m high) with a grid of 0.4 m pillars every 1.6 m, the start in
// one corner and the target on a carrier in the opposite one, so the route crosses the whole
// hall. Each plan runs on a fresh agent (no memo); the median of N repeats is shown, with the grid
// cells whose collision was evaluated and the viewing spots tested.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "mkp/master/master.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "navigator_core.hpp"

namespace {

using namespace mkp;
using Clock = std::chrono::steady_clock;

scene::Scene hall(double L) {
  scene::Scene sc;
  sc.name = fmt::format("hall_{:.0f}m", L);
  auto add = [&sc](std::string name, const Eigen::Vector3d& size, const Eigen::Vector3d& at) {
    scene::Obstacle o;
    o.name = std::move(name);
    o.kind = "box";
    o.mesh_W = mesh::transformed(mesh::makeBox(size), Eigen::Isometry3d(Eigen::Translation3d(at)));
    sc.obstacles.push_back(std::move(o));
  };
  const double h = 2.5, t = 0.1;
  add("wall_s", {L + 2 * t, t, h}, {L / 2, -t / 2, h / 2});
  add("wall_n", {L + 2 * t, t, h}, {L / 2, L + t / 2, h / 2});
  add("wall_w", {t, L, h}, {-t / 2, L / 2, h / 2});
  add("wall_e", {t, L, h}, {L + t / 2, L / 2, h / 2});
  int k = 0;
  for (double x = 1.6; x < L - 0.8; x += 1.6) {
    for (double y = 1.6; y < L - 0.8; y += 1.6)
      add(fmt::format("pillar_{}", k++), {0.4, 0.4, h}, {x, y, h / 2});
  }
  add("carrier", {0.5, 0.5, 1.5}, {L - 0.5, L - 0.5, 0.75});
  sc.target_W = {L - 0.5, L - 0.5 - 0.28, 1.3};
  sc.manikin.stature = 1.75;
  sc.manikin.start_x = 0.6;
  sc.manikin.start_y = 0.6;
  sc.manikin.head_limits = scene::defaultHeadLimits();
  sc.cone = {1.0 * M_PI / 180, 8.0 * M_PI / 180, 8};
  sc.deltas = {0.01, 0.5 * M_PI / 180};
  sc.standing_distance = 0.5;
  sc.viewing_min = 0.4;
  sc.viewing_max = 2.0;
  return sc;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false;
  int repeats = 5;
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke") {
      smoke = true;
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (!a.empty() && a[0] != '-') {
      files.emplace_back(a);
    } else {
      fmt::print(stderr, "usage: bench_navigator [--smoke] [--repeats N] [SCENE...]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  if (smoke) repeats = 1;
  try {
    std::vector<scene::Scene> scenes;
    const bool own_scenes = !files.empty();
    if (!own_scenes) {
      for (const auto& e :
           std::filesystem::directory_iterator(std::filesystem::path(MKP_SOURCE_DIR) / "scenes")) {
        if (e.path().extension() == ".json") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
    }
    for (const auto& f : files) scenes.push_back(scene::loadScene(f));
    if (!own_scenes) {
      for (const double L : smoke ? std::vector<double>{5} : std::vector<double>{5, 10, 20, 40})
        scenes.push_back(hall(L));
    }
    fmt::print("{:<22}{:>10}{:>10}{:>12}{:>10}{:>7}{:>10}{:>8}{:>8}{:>8}  {}\n", "scene",
               "obstacles", "triangles", "first_ms", "build_ms", "calls", "call_ms", "cells",
               "spots", "route", "result");
    for (const auto& sc : scenes) {
      std::size_t tris = 0;
      for (const auto& o : sc.obstacles) tris += o.mesh_W.triangles.size();
      auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
      const auto s = master::initialState(sc);
      std::vector<double> plan_ms, build_ms, call_ms;
      agents::NavigatorCore::Plan p;
      std::size_t calls = 0;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        const agents::NavigatorCore nav(model);
        const auto t1 = Clock::now();
        calls = 0;
        double longest = 0;
        do {  // a narrow-place search runs over several calls (activations), a budget each
          const auto c0 = Clock::now();
          p = nav.plan(s);
          longest = std::max(longest,
                             std::chrono::duration<double, std::milli>(Clock::now() - c0).count());
          ++calls;
        } while (p.pending);
        const auto t2 = Clock::now();
        build_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        plan_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
        call_ms.push_back(longest);
      }
      fmt::print("{:<22}{:>10}{:>10}{:>12.1f}{:>10.1f}{:>7}{:>10.1f}{:>8}{:>8}{:>8}  {}\n", sc.name,
                 sc.obstacles.size(), tris, median(plan_ms), median(build_ms), calls,
                 median(call_ms), p.cells_checked, p.spots_tested, p.route.size(),
                 p.found ? fmt::format("spot ({:.3f}, {:.3f})", p.spot.x(), p.spot.y()) : p.why);
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_navigator: {}\n", e.what());
    return 1;
  }
}
