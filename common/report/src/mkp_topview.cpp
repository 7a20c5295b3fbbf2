// mkp_topview: SVG top view of a run from its scene and the server's trajectory.
//   mkp_topview --scene F --trajectory T.jsonl --out F.svg
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>

#include "mkp/process_main/process_main.hpp"
#include "mkp/report/topview.hpp"
#include "mkp/scene/scene_file.hpp"

namespace {
int run(int argc, char** argv) {
  CLI::App app{
      "mkp_topview: draws a run seen from above (obstacle footprints, target, path, final manikin, "
      "cone)"};
  std::string scene_file, trajectory, out_file;
  app.add_option("--scene", scene_file, "Scene file (JSON)")->required();
  app.add_option("--trajectory", trajectory,
                 "The server's JSON-lines trajectory (optional: start pose)");
  app.add_option("--out", out_file, "SVG file to write")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const auto scene = mkp::scene::loadScene(scene_file);
    std::vector<mkp::report::PoseSample> traj;
    if (!trajectory.empty()) traj = mkp::report::readTrajectory(trajectory);
    std::ofstream out(out_file);
    if (!out) throw std::runtime_error("cannot write " + out_file);
    mkp::report::writeTopView(out, scene, traj);
    if (!out) throw std::runtime_error("cannot write " + out_file);
    fmt::print("{}\n", out_file);
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "mkp_topview: {}\n", e.what());
    return 2;
  }
}
}  // namespace

int main(int argc, char** argv) {
  return mkp::process_main::guardedMain("mkp_topview", argc, argv, run);
}
