// bench_system: per-tick cost of each agent core and ticks/s of the whole agent set, in-process,
// on the aircraft trap with the environment refined (mesh::refined) to about 100k triangles.
//   bench_system [--smoke] [--iterations N] [--scene FILE] [--triangles N] [--json FILE]
// --json FILE: reads FILE when it exists, sets the top-level key "system" ({"ticks_per_s":
// {"clear", "solved_pose", "crossing" (whole set on a fixed pose), "full_run" (from the start)},
// "core_us", "triangles"}) and writes it back. Poses: "clear" (approaching, no contact, the cone
// hidden by the skin), "solved" (the final pose: clear, cone free), "crossing" (several members
// through the tool cart's walls).
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "attraction_core.hpp"
#include "bench_process.hpp"
#include "head_orientation_core.hpp"
#include "in_process_run.hpp"
#include "mkp/master/master.hpp"
#include "mkp/scene/scene_file.hpp"
#include "repulsion_core.hpp"
#include "visibility_core.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace mkp;

double usSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

void writeObj(const std::filesystem::path& file, const mesh::TriMesh& m) {
  std::ofstream out(file);
  for (const auto& v : m.vertices)
    out << fmt::format("v {:.17g} {:.17g} {:.17g}\n", v.x(), v.y(), v.z());
  for (const auto& t : m.triangles)
    out << fmt::format("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

// Runs the real blackboard_server with the default agent set (one process per agent) in lockstep
// on `scene_file` for `ticks` ticks; returns its JSON report.
nlohmann::json runLockstep(const std::filesystem::path& scene_file,
                           const std::filesystem::path& dir, const std::string& session,
                           std::uint64_t ticks) {
  const auto bin = bench::selfDir();
  const auto report = dir / (session + ".report.json");
  std::vector<std::string> args = {(bin / "blackboard_server").string(),
                                   "--scene",
                                   scene_file.string(),
                                   "--session",
                                   session,
                                   "--agents",
                                   (bin / "default_set.json").string(),
                                   "--max-ticks",
                                   std::to_string(ticks),
                                   "--solve",
                                   "none",
                                   "--report",
                                   report.string(),
                                   "--quiet",
                                   "--startup-timeout",
                                   "120"};
  const int code = bench::waitFor(bench::start(args));
  if (code != 1) {  // 1: max ticks reached, as asked
    throw std::runtime_error(
        fmt::format("blackboard_server exited with {} on {}", code, scene_file.string()));
  }
  std::ifstream in(report);
  return nlohmann::json::parse(in);
}

void aim(const task::TaskModel& m, bb::DynamicState& s) {
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d u_T = manikin::Manikin::X_WT(task::trunkPose(s)).linear().transpose() *
                                (task::targetOf(s) - m.eye(s));
    const auto h = manikin::headAnglesToward(u_T);
    s.alpha =
        std::clamp(h.alpha, m.params().head_limits.alpha_min, m.params().head_limits.alpha_max);
    s.theta_b =
        std::clamp(h.theta_b, m.params().head_limits.theta_min, m.params().head_limits.theta_max);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false;
  int iterations = 2000;
  std::size_t want_triangles = 100000;
  std::string scene_file = std::string(MKP_SOURCE_DIR) + "/scenes/aircraft_trap.json";
  std::string json_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke") {
      smoke = true;
    } else if (a == "--iterations" && i + 1 < argc) {
      iterations = std::stoi(argv[++i]);
    } else if (a == "--triangles" && i + 1 < argc) {
      want_triangles = std::stoul(argv[++i]);
    } else if (a == "--scene" && i + 1 < argc) {
      scene_file = argv[++i];
    } else if (a == "--json" && i + 1 < argc) {
      json_file = argv[++i];
    } else {
      fmt::print(stderr,
                 "usage: bench_system [--smoke] [--iterations N] [--triangles N] [--scene FILE] "
                 "[--json FILE]\n");
      return 2;
    }
  }
  if (smoke) iterations = 20;
  try {
    auto sc = scene::loadScene(scene_file);
    std::size_t n0 = 0;
    for (const auto& o : sc.obstacles) n0 += o.mesh_W.triangles.size();
    int levels = 0;
    while (n0 * (std::size_t{1} << (2 * (levels + 1))) <= want_triangles) ++levels;
    if (smoke) levels = std::min(levels, 1);
    // Obstacles at `levels`, then one more level for the first ones while the total stays within
    // the wanted count: close to it rather than a power of 4 away.
    std::size_t total = n0 * (std::size_t{1} << (2 * levels));
    std::vector<int> level(sc.obstacles.size(), levels);
    for (std::size_t i = 0; i < sc.obstacles.size() && !smoke; ++i) {
      const std::size_t extra =
          sc.obstacles[i].mesh_W.triangles.size() * 3 * (std::size_t{1} << (2 * levels));
      if (total + extra <= want_triangles) {
        total += extra;
        level[i] += 1;
      }
    }
    mesh::TriMesh env;
    std::vector<mesh::TriMesh> refined_obstacles;  // kept for the process rows' OBJ files
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      refined_obstacles.push_back(mesh::refined(sc.obstacles[i].mesh_W, level[i]));
      mesh::append(env, refined_obstacles.back());
      ids.resize(env.triangles.size(), static_cast<std::uint32_t>(i));
    }
    const auto t_build = Clock::now();
    auto model = std::make_shared<const task::TaskModel>(env, ids, task::TaskModel::paramsOf(sc));
    fmt::print(
        "scene {}: {} triangles ({} refined 4^{} or 4^{} per obstacle), model built in {:.0f} ms\n",
        sc.name, env.triangles.size(), n0, levels, levels + 1, usSince(t_build) / 1000);

    struct Pose {
      const char* name;
      bb::DynamicState s;
    };
    std::vector<Pose> poses;
    auto s0 = master::initialState(sc);
    {
      auto s = s0;
      s.x = -1.5;
      s.y = -0.12;
      s.theta = -M_PI / 2;
      aim(*model, s);
      poses.push_back({"clear", s});
    }
    {
      auto s = s0;
      s.x = -0.498;
      s.y = -0.041;
      s.theta = -85.3 * M_PI / 180;
      aim(*model, s);
      s.eps = sc.cone.max_rad;
      poses.push_back({"solved", s});
    }
    {
      auto s = s0;
      s.x = -2.0;  // standing in the middle of the tool cart: legs, arms, hands through its walls
      s.y = 0.55;
      s.theta = -M_PI / 2;
      aim(*model, s);
      poses.push_back({"crossing", s});
    }
    for (auto& p : poses) {
      const auto k = model->contact(p.s);
      p.s.still_ticks = 0;
      fmt::print("pose {:<9} ({:+.2f}, {:+.2f}): {} members in contact, cone free {}\n", p.name,
                 p.s.x, p.s.y, k.members_in_contact,
                 model->coneFree(p.s, std::max(p.s.eps, sc.cone.min_rad)));
    }

    agents::AttractionCore att(model->params());
    agents::RepulsionCore rep(model);
    agents::VisibilityCore vis(model);
    agents::HeadOrientationCore head(model->params());
    struct Core {
      const char* name;
      const agent::Agent* core;
      std::uint32_t rate;
    };
    Core cores[] = {{"attraction", &att, 3},
                    {"repulsion", &rep, 1},
                    {"head_orientation", &head, 1},
                    {"visibility", &vis, 1}};

    fmt::print("\nper-call time of each core (us, mean of {} calls)\n", iterations);
    fmt::print("{:<18}", "core");
    for (const auto& p : poses) fmt::print("{:>12}", p.name);
    fmt::print("\n");
    double checksum = 0;
    nlohmann::json out = {{"scene", sc.name},
                          {"triangles", env.triangles.size()},
                          {"iterations", iterations},
                          {"smoke", smoke}};
    auto poseKey = [](const char* name) {
      return std::strcmp(name, "solved") == 0 ? std::string("solved_pose") : std::string(name);
    };
    for (const auto& c : cores) {
      fmt::print("{:<18}", c.name);
      for (const auto& p : poses) {
        const auto t0 = Clock::now();
        for (int i = 0; i < iterations; ++i) checksum += c.core->compute(p.s, {}).delta.v[bb::kX];
        const double us = usSince(t0) / iterations;
        out["core_us"][c.name][poseKey(p.name)] = us;
        fmt::print("{:>12.1f}", us);
      }
      fmt::print("\n");
    }
    auto checkRow = [&](const char* label, std::uint32_t still) {
      fmt::print("{:<18}", label);
      for (auto p : poses) {
        p.s.still_ticks = still;
        const auto t0 = Clock::now();
        for (int i = 0; i < iterations; ++i)
          checksum += task::evaluate(*model, p.s, task::kDefaultStillTicks, true).solved;
        fmt::print("{:>12.1f}", usSince(t0) / iterations);
      }
      fmt::print("\n");
    };
    checkRow("solve check", 0);
    checkRow("solve check still", task::kDefaultStillTicks);

    fmt::print(
        "\nwhole set in-process on a fixed pose (due cores at their rates + the solve check)\n");
    fmt::print("{:<18}{:>12}{:>16}\n", "pose", "ticks/s", "(check on still)");
    for (const auto& p : poses) {
      double rate[2];
      for (int w = 0; w < 2; ++w) {
        auto s = p.s;
        s.still_ticks = w == 0 ? 0 : task::kDefaultStillTicks;
        const auto t0 = Clock::now();
        for (int i = 0; i < iterations; ++i) {
          s.tick = static_cast<std::uint64_t>(i);
          for (const auto& c : cores) {
            if (master::isDue(s.tick, c.rate)) checksum += c.core->compute(s, {}).delta.v[bb::kY];
          }
          checksum += task::evaluate(*model, s, task::kDefaultStillTicks, true).solved;
        }
        rate[w] = iterations / (usSince(t0) * 1e-6);
      }
      out["ticks_per_s"][poseKey(p.name)] = rate[0];
      out["ticks_per_s_check_on_still"][poseKey(p.name)] = rate[1];
      fmt::print("{:<18}{:>12.0f}{:>16.0f}\n", p.name, rate[0], rate[1]);
    }

    fmt::print("\nwhole run in-process from the start (the server's tick replica)\n");
    scene::Scene refined = sc;  // the agents build their own models from the refined scene
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
      refined.obstacles[i].mesh_W = refined_obstacles[i];
    auto run = agents::InProcessRun::defaultSet(refined, model);
    const auto t0 = Clock::now();
    const auto r = run.run(smoke ? 200 : 6000);
    const double s_el = usSince(t0) * 1e-6;
    fmt::print(
        "{} after {} ticks in {:.3f} s: {:.0f} ticks/s; final ({:.3f}, {:.3f}) theta {:.1f} deg\n",
        r.solved ? "solved" : "not solved (" + r.evaluation.failed + ")", r.ticks, s_el,
        r.ticks / s_el, run.state().x, run.state().y, run.state().theta * 180 / M_PI);
    out["ticks_per_s"]["full_run"] = r.ticks / s_el;
    out["full_run"] = {{"solved", r.solved}, {"ticks", r.ticks}, {"wall_s", s_el}};

    // The product as users run it: server + one process per agent, lockstep, on the same refined
    // environment (written as OBJ files) and poses. Δ_pos = 1e-9 m and Δ_or = 1e-7 deg hold the
    // pose still (it moves < 1e-5 m over the run) while every agent computes its full contribution
    // each tick; the head starts neutral (a scene file has no start angles).
    const std::uint64_t lockstep_ticks = smoke ? 30 : 3000;
    fmt::print(
        "\nwhole set as processes in lockstep (blackboard_server + the default agent set), "
        "{} ticks, head neutral\n",
        lockstep_ticks);
    // Every agent's mean compute time per activation (what it posts), in the report's order.
    bool header_done = false;
    const auto dir =
        std::filesystem::temp_directory_path() / fmt::format("bench_system_{}", getpid());
    std::filesystem::create_directories(dir);
    struct Cleanup {
      std::filesystem::path d;
      ~Cleanup() {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    } cleanup{dir};
    std::ifstream scene_in(scene_file);
    const nlohmann::json scene_json = nlohmann::json::parse(scene_in);
    nlohmann::json refined_scene = nlohmann::json::object();
    for (const char* key : {"name", "target", "cone", "task"}) {
      if (scene_json.contains(key)) refined_scene[key] = scene_json[key];
    }
    refined_scene["obstacles"] = nlohmann::json::array();
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const auto file = fmt::format("obstacle_{}.obj", i);
      writeObj(dir / file, refined_obstacles[i]);
      refined_scene["obstacles"].push_back({{"name", sc.obstacles[i].name}, {"mesh", file}});
    }
    refined_scene["deltas"] = {{"pos", 1e-9}, {"or_deg", 1e-7}};
    nlohmann::json manikin = scene_json.value("manikin", nlohmann::json::object());
    for (const auto& p : poses) {
      manikin["start"] = {
          {"x", p.s.x}, {"y", p.s.y}, {"theta_deg", p.s.theta * 180 / M_PI}, {"z", p.s.z}};
      refined_scene["manikin"] = manikin;
      const auto file = dir / fmt::format("{}.json", p.name);
      std::ofstream(file) << refined_scene.dump(2);
      const auto report = runLockstep(
          file, dir, fmt::format("bench_system_{}_{}", getpid(), p.name), lockstep_ticks);
      std::uint64_t late = 0;
      nlohmann::json means = nlohmann::json::object();
      std::string header = fmt::format("{:<18}{:>10}", "pose", "ticks/s");
      const double rate = report["ticks_per_s"];
      std::string row = fmt::format("{:<18}{:>10.0f}", p.name, rate);
      for (const auto& a : report["agents"]) {
        const std::string name = a["name"];
        means[name] = a["mean_us"];
        late += a["late"].get<std::uint64_t>();
        header += fmt::format("{:>21}", name + " us");
        row += fmt::format("{:>21.1f}", a["mean_us"].get<double>());
      }
      if (!header_done) fmt::print("{}{:>8}\n", header, "late");
      header_done = true;
      out["lockstep_processes"]["ticks_per_s"][poseKey(p.name)] = rate;
      out["lockstep_processes"]["agent_mean_us"][poseKey(p.name)] = means;
      fmt::print("{}{:>8}\n", row, late);
    }
    if (!json_file.empty()) {
      nlohmann::json doc = nlohmann::json::object();
      if (std::filesystem::exists(json_file)) {
        std::ifstream in(json_file);
        doc = nlohmann::json::parse(in, nullptr, true);
        if (!doc.is_object()) doc = nlohmann::json::object();
      }
      doc["system"] = out;
      std::ofstream(json_file) << doc.dump(2) << "\n";
    }
    if (!std::isfinite(checksum)) return 1;
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_system: {}\n", e.what());
    return 1;
  }
}
