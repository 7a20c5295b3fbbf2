// bench_tasks: task quality of the agents against OMPL planners, on every shipped scene and on
// seeded random rooms in families (random_rooms.hpp). `bench_tasks --help` lists the options.
//
// Methods, per scene or room (all measured in this run):
//  * agents: one InProcessRun of the default set (every registered agent, the server's tick
//    rules) from the scene's start, up to --max-ticks; deterministic, so a solved shipped scene is
//    repeated (3 times, 1 in smoke) and the median wall time is taken. The time includes the
//    walk (every tick), not only a search. Unsolved runs are failures.
//  * rrtconnect: RRT-Connect, stops at its first solution (limit 5 s, 0.5 s in smoke).
//  * rrtstar_first: RRT* under the agents' stopping rule: stopped at its first solution (same
//    limit as RRT-Connect); time and comfort of that first solution's last state.
//  * rrtstar_full: RRT* over its whole budget (5 s, --star-budget; 0.5 s in smoke: by default the
//    first-solution limit, so it solves whatever rrtstar_first solves, with the same seed); time
//    = the budget used, comfort of the final path's last state.
// The planners' times are planning only (ompl_baseline.hpp: same space, same FCL checks, goal =
// the solve predicate minus stillness). Comfort: head deviation from neutral, RULA neck score,
// ISO 11226 class (task::comfortOf), over the successes.
//
// Shipped scenes: --queries seeded queries per planner (10, 1 in smoke). Rooms: --rooms kept
// rooms per family (50, 1 in smoke), seeds from --seed upwards; a room that is discarded (start
// in collision, no free start, no viewing pose: random_rooms.hpp) is counted per reason and the
// next seed taken, at most 20 x N + 20 seeds per family. One run per method per room.
// The output ends with a per-family summary and the targets as PASS/FAIL lines.
//
// Reach families (issue 25 section 7: reach_hole, reach_rail, reach_beam, see_reach, reach_mix;
// --family reach, or by name; "all" stays the visibility families): the planners plan in the
// enlarged space of ompl_baseline.hpp (the arm, trunk, pelvis and posture class), the goal being
// the same predicate with the hand at the point. Their table adds RULA_g, the median of the whole
// body's RULA grand score (task::bodyComfortOf) over the successes, and per family the median
// times over the rooms both the agents and RRT-Connect solved; their targets are their own
// lines (success per family >= RRT-Connect's and >= 95 % overall, median time <= 0.5 x
// RRT-Connect's over the rooms both solved, RULA_g median <= RRT* full's), and the JSON has an
// "overall_reach" entry and each run's last state ("final": hand, class, trunk, pelvis,
// colliding members).
//
// --json FILE: reads FILE when it exists, sets the top-level keys "tasks" (an array: one object
// per shipped scene, one per family with its instances and discards, one "overall") and
// "tasks_targets", writes it back.
// --write-scene FAMILY SEED FILE: writes that room as a scene file and exits (the shipped
// family scenes are made so); a room with mesh obstacles (fuselage) also writes them as one OBJ
// file beside it, <stem of FILE>.obj, which the scene file names.
// --scene FILE...: a user's own scenes instead of the shipped ones, measured the same way (kind
// "user" in the JSON, with the file), and no room family unless --family is given: a user who
// doubts the agents on their mock-up compares them with the planners on it. A bad scene file is
// one line naming the file and field, exit 2.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "in_process_run.hpp"
#include "mkp/master/master.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/task/body_comfort.hpp"
#include "ompl_baseline.hpp"
#include "random_rooms.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kFamilyNames =
    "clutter, wall_gap, pocket, overhead_hatch, floor_panel, mix, fuselage, reach_hole, "
    "reach_rail, reach_beam, see_reach, reach_mix";

bool isReachFamily(mkp::bench::RoomFamily f) {
  const auto& r = mkp::bench::kReachFamilies;
  return std::find(r.begin(), r.end(), f) != r.end();
}
using nlohmann::json;
using namespace mkp;

struct Options {
  bool smoke = false;
  bool shipped = true;
  std::string json_file;
  std::vector<bench::RoomFamily> families;
  int rooms = 50;
  int queries = 10;
  std::uint64_t seed = 20240501;
  std::uint64_t max_ticks = 10000;
  int agent_repeats = 3;
  double rrtc_limit_s = 5.0;   // RRT-Connect and RRT* first
  double star_budget_s = 5.0;  // RRT* full: the same time, all of it used
};

enum Method { kAgents, kRrtc, kStarFirst, kStarFull, kMethods };
constexpr std::array<const char*, kMethods> kKey{"agents", "ompl_rrtconnect", "ompl_rrtstar_first",
                                                 "ompl_rrtstar_full"};
constexpr std::array<const char*, kMethods> kLabel{"agents", "RRT-Connect", "RRT* first",
                                                   "RRT* full"};

/// One attempt of one method.
struct Attempt {
  bool solved = false;
  double time_s = 0;        // time to solution (rrtstar_full: the budget it used)
  double first_s = 0;       // OMPL: time to the first solution
  std::uint64_t ticks = 0;  // agents only
  double cost = 0;          // OMPL: final path length
  comfort::ComfortReport comfort;
  int rula_grand = 0;                   // the whole body's RULA grand score (task::bodyComfortOf)
  std::string note;                     // failure reason
  std::map<std::string, double> parts;  // agents: seconds per agent, master tick, solve check
  json final_body;  // reach rooms: the last state's hand and body (why a run failed)
};
using Attempts = std::array<std::vector<Attempt>, kMethods>;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
/// Nearest-rank percentile.
double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(k, 1, v.size()) - 1];
}

struct Summary {
  int runs = 0, successes = 0;
  std::optional<double> median_s, p90_s, median_ticks, median_cost;
  std::optional<double> dev_deg, rula;  // medians over the successes
  std::optional<double> rula_grand;     // median over the successes
  std::array<int, 3> iso{0, 0, 0};      // acceptable, conditional, not_acceptable
};

Summary summarize(const std::vector<Attempt>& a) {
  Summary s;
  s.runs = static_cast<int>(a.size());
  std::vector<double> t, ticks, cost, dev, rula, grand;
  for (const auto& x : a) {
    if (!x.solved) continue;
    ++s.successes;
    t.push_back(x.time_s);
    ticks.push_back(static_cast<double>(x.ticks));
    cost.push_back(x.cost);
    dev.push_back(x.comfort.deviation.total_deg);
    rula.push_back(x.comfort.rula.score);
    grand.push_back(x.rula_grand);
    s.iso.at(static_cast<std::size_t>(x.comfort.iso.verdict)) += 1;
  }
  if (!t.empty()) {
    s.median_s = median(t);
    s.p90_s = percentile(t, 90);
    s.median_ticks = median(ticks);
    s.median_cost = median(cost);
    s.dev_deg = median(dev);
    s.rula = median(rula);
    s.rula_grand = median(grand);
  }
  return s;
}

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json summaryJson(const Summary& s, bool agents) {
  json j;
  j["runs"] = s.runs;
  j["successes"] = s.successes;
  j["success_rate"] = s.runs ? static_cast<double>(s.successes) / s.runs : 0.0;
  j["median_s"] = opt(s.median_s);
  j["p90_s"] = opt(s.p90_s);
  if (agents) {
    j["ticks"] = opt(s.median_ticks);
  } else {
    j["path_length"] = opt(s.median_cost);
  }
  j["comfort"] = {
      {"deviation_deg", opt(s.dev_deg)},
      {"rula_neck", opt(s.rula)},
      {"rula_grand", opt(s.rula_grand)},
      {"iso11226",
       {{"acceptable", s.iso[0]}, {"conditional", s.iso[1]}, {"not_acceptable", s.iso[2]}}}};
  return j;
}

json attemptJson(const Attempt& a, bool agents) {
  json j = {{"solved", a.solved}, {"time_s", a.solved ? json(a.time_s) : json(nullptr)}};
  if (agents) {
    j["ticks"] = a.ticks;
  } else if (a.solved) {
    j["first_solution_s"] = a.first_s;
    j["path_length"] = a.cost;
  }
  if (!a.final_body.is_null()) j["final"] = a.final_body;
  if (a.solved) {
    j["comfort"] = {{"deviation_deg", a.comfort.deviation.total_deg},
                    {"rula_neck", a.comfort.rula.score},
                    {"rula_grand", a.rula_grand},
                    {"iso11226", std::string(comfort::toString(a.comfort.iso.verdict))}};
  } else {
    j["failed"] = a.note;
  }
  return j;
}

/// A reach state's hand and body for the JSON (null without a reach): where a run ended.
json finalBody(const task::TaskModel& model, const bb::DynamicState& s) {
  if (!s.reach_set) return nullptr;
  const auto h = task::handReach(model.manikin(), s);
  const auto e = task::evaluate(model, s, 0, false);
  json colliding = json::array();
  for (const auto& m : model.collidingMembers(s)) colliding.push_back(m);
  return {{"hand", std::string(manikin::toString(h.side))},
          {"hand_distance_m", h.distance},
          {"hand_angle_deg", h.angle * 180 / M_PI},
          {"posture", std::string(manikin::toString(task::bodyPose(s).posture))},
          {"trunk_flexion_deg", s.trunk_flexion * 180 / M_PI},
          {"pelvis_drop_m", s.pelvis_drop},
          {"trunk_xy_theta", {s.x, s.y, s.theta}},
          {"colliding", colliding},
          {"failing_besides_still", e.failed}};
}

/// A run that threw: a failure whose note names the error, so that one bad state does not end a
/// benchmark of hundreds of rooms (the note reaches the JSON and the room's line).
Attempt failedWith(const char* method, const std::exception& e) {
  Attempt a;
  a.note = fmt::format("error in {}: {}", method, e.what());
  fmt::print(stderr, "bench_tasks: {}\n", a.note);
  return a;
}

Attempt runAgentsOnce(const scene::Scene& sc, const std::shared_ptr<const task::TaskModel>& model,
                      const Options& o, int repeats) {
  Attempt a;
  std::vector<double> times;
  for (int k = 0; k < repeats; ++k) {
    auto run = agents::InProcessRun::defaultSet(sc, model);
    const auto t0 = Clock::now();
    const auto r = run.run(o.max_ticks);
    times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    a.solved = r.solved;
    a.ticks = r.ticks;
    a.comfort = task::comfortOf(run.state());
    a.rula_grand = task::bodyComfortOf(model->manikin(), run.state()).rula.grand;
    a.final_body = finalBody(*model, run.state());
    a.note = r.solved ? "" : fmt::format("{} after {} ticks", r.evaluation.failed, r.ticks);
    a.parts.clear();
    for (const auto& ag : run.agents()) a.parts[ag.name] = ag.compute_s;
    a.parts["(master tick)"] = run.masterSeconds();
    a.parts["(solve check)"] = run.solveCheckSeconds();
    if (!r.solved) break;  // deterministic: a failure fails again; do not spend the time
  }
  a.time_s = median(times);
  return a;
}

Attempt runAgents(const scene::Scene& sc, const std::shared_ptr<const task::TaskModel>& model,
                  const Options& o, int repeats) {
  try {
    return runAgentsOnce(sc, model, o, repeats);
  } catch (const std::exception& e) {
    return failedWith("the agents", e);
  }
}

Attempt runOmplOnce(const bench::OmplBaseline& b, const task::TaskModel& model,
                    bench::OmplPlanner p, double limit, std::uint32_t seed) {
  const auto r = b.solve(p, limit, seed);
  Attempt a;
  a.solved = r.solved;
  a.first_s = r.first_solution_s;
  a.time_s = p == bench::OmplPlanner::kRrtStar ? r.total_s : r.first_solution_s;
  a.cost = r.final_cost;
  if (r.solved) {
    a.comfort = task::comfortOf(r.final_state);
    a.rula_grand = task::bodyComfortOf(model.manikin(), r.final_state).rula.grand;
    a.final_body = finalBody(model, r.final_state);
  }
  a.note = r.status;
  return a;
}

Attempt runOmpl(const bench::OmplBaseline& b, const task::TaskModel& model, bench::OmplPlanner p,
                double limit, std::uint32_t seed) {
  try {
    return runOmplOnce(b, model, p, limit, seed);
  } catch (const std::exception& e) {
    return failedWith(p == bench::OmplPlanner::kRrtConnect ? "RRT-Connect" : "RRT*", e);
  }
}

/// The three planner runs of one query.
void runPlanners(const bench::OmplBaseline& b, const task::TaskModel& m, const Options& o,
                 double star_budget, std::uint32_t seed, Attempts& out) {
  out[kRrtc].push_back(runOmpl(b, m, bench::OmplPlanner::kRrtConnect, o.rrtc_limit_s, seed));
  out[kStarFirst].push_back(runOmpl(b, m, bench::OmplPlanner::kRrtStarFirst, o.rrtc_limit_s, seed));
  out[kStarFull].push_back(runOmpl(b, m, bench::OmplPlanner::kRrtStar, star_budget, seed));
}

std::string cell(const std::optional<double>& v, const char* f) {
  return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
}

/// `body`: the reach rooms' table, with the whole body's RULA grand score (median) last.
void printHeader(const char* first, bool body = false) {
  fmt::print("{:<18}{:<13}{:>9}{:>10}{:>10}{:>8}{:>9}{:>6}{:>11}{:>9}{}\n", first, "method",
             "success", "median_s", "p90_s", "ticks", "dev_deg", "RULA", "ISO a/c/n", "length",
             body ? fmt::format("{:>8}", "RULA_g") : "");
}

void printRow(const std::string& name, Method m, const Summary& s, bool body = false) {
  const bool agents = m == kAgents;
  fmt::print("{:<18}{:<13}{:>9}{:>10}{:>10}{:>8}{:>9}{:>6}{:>11}{:>9}{}\n", name, kLabel.at(m),
             fmt::format("{}/{}", s.successes, s.runs), cell(s.median_s, "{:.3f}"),
             cell(s.p90_s, "{:.3f}"), agents ? cell(s.median_ticks, "{:.0f}") : "",
             cell(s.dev_deg, "{:.1f}"), cell(s.rula, "{:.0f}"),
             fmt::format("{}/{}/{}", s.iso[0], s.iso[1], s.iso[2]),
             agents ? "" : cell(s.median_cost, "{:.2f}"),
             body ? fmt::format("{:>8}", cell(s.rula_grand, "{:.1f}")) : "");
}

std::array<Summary, kMethods> summarizeAll(const Attempts& a) {
  std::array<Summary, kMethods> s;
  for (int m = 0; m < kMethods; ++m) s.at(m) = summarize(a.at(m));
  return s;
}

json methodsJson(const std::array<Summary, kMethods>& s) {
  json j;
  for (int m = 0; m < kMethods; ++m) j[kKey.at(m)] = summaryJson(s.at(m), m == kAgents);
  return j;
}

void printBlock(const std::string& name, const std::array<Summary, kMethods>& s,
                bool body = false) {
  for (int m = 0; m < kMethods; ++m) {
    printRow(m == 0 ? name : "", static_cast<Method>(m), s.at(m), body);
  }
}

/// Median times of the agents and RRT-Connect over the rooms both solved (the same tasks).
struct Paired {
  int both = 0, agents_faster = 0;
  std::optional<double> agents_s, rrtc_s;
};
Paired paired(const Attempts& a) {
  Paired p;
  std::vector<double> ta, tc;
  for (std::size_t i = 0; i < a[kAgents].size(); ++i) {
    if (a[kAgents][i].solved && a[kRrtc][i].solved) {
      ++p.both;
      p.agents_faster += a[kAgents][i].time_s < a[kRrtc][i].time_s;
      ta.push_back(a[kAgents][i].time_s);
      tc.push_back(a[kRrtc][i].time_s);
    }
  }
  if (p.both > 0) {
    p.agents_s = median(ta);
    p.rrtc_s = median(tc);
  }
  return p;
}

struct FamilyResult {
  bench::RoomFamily family;
  Attempts attempts;
  json instances = json::array();
  std::map<std::string, std::vector<std::uint64_t>> discarded;  // reason -> seeds
  std::vector<std::uint64_t> floorless;  // discarded, but solvable with the floor left out
  int seeds_tried = 0;
};

FamilyResult runFamily(bench::RoomFamily fam, const Options& o) {
  FamilyResult fr;
  fr.family = fam;
  const int cap = 20 * o.rooms + 20;
  int kept = 0;
  for (std::uint64_t seed = o.seed; kept < o.rooms && fr.seeds_tried < cap; ++seed) {
    ++fr.seeds_tried;
    const auto room = bench::generateRoom(fam, seed);
    if (room.discard != bench::Discard::kKept) {
      fr.discarded[bench::toString(room.discard)].push_back(seed);
      if (room.solvable_without_floor) fr.floorless.push_back(seed);
      continue;
    }
    ++kept;
    const auto t0 = Clock::now();
    const auto a = runAgents(room.scene, room.model, o, 1);
    fr.attempts[kAgents].push_back(a);
    const bench::OmplBaseline b(master::initialState(room.scene), room.model);
    Attempts one;
    runPlanners(b, *room.model, o, o.star_budget_s, static_cast<std::uint32_t>(seed), one);
    json inst = {{"scene", room.scene.name},
                 {"seed", seed},
                 {"built_as", bench::toString(room.built)},
                 {"floor_z", room.floor_z},
                 {"has_floor", room.has_floor},
                 {"stature", room.scene.manikin.stature},
                 {"obstacles", room.scene.obstacles.size()},
                 {"agents", attemptJson(a, true)}};
    for (int m = kRrtc; m < kMethods; ++m) {
      fr.attempts.at(m).push_back(one.at(m).front());
      inst[kKey.at(m)] = attemptJson(one.at(m).front(), false);
    }
    fr.instances.push_back(inst);
    auto yes = [](const Attempt& x) { return x.solved ? "yes" : "no"; };
    fmt::print(stderr,
               "[{}] room {}/{} (seed {}{}): agents {}{}, RRT-Connect {}, RRT* first {}, "
               "RRT* full {} ({:.1f} s)\n",
               bench::toString(fam), kept, o.rooms, seed,
               room.built != fam ? fmt::format(", as {}", bench::toString(room.built)) : "", yes(a),
               a.solved ? "" : fmt::format(" ({})", a.note), yes(one[kRrtc].front()),
               yes(one[kStarFirst].front()), yes(one[kStarFull].front()),
               std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return fr;
}

std::string discardText(const FamilyResult& fr) {
  std::string s;
  int n = 0;
  for (const auto& [reason, seeds] : fr.discarded) {
    s += fmt::format("{}{} {}", s.empty() ? "" : ", ", seeds.size(), reason);
    n += static_cast<int>(seeds.size());
  }
  if (!fr.floorless.empty()) {
    s += fmt::format(" ({} of them solvable without the floor panels)", fr.floorless.size());
  }
  return n == 0 ? "none discarded" : fmt::format("{} discarded: {}", n, s);
}

int writeScene(const std::vector<std::string>& args) {
  const auto fam = bench::familyFromString(args.at(0));
  if (!fam) {
    fmt::print(stderr, "bench_tasks: --write-scene: unknown family '{}' (families: {})\n", args[0],
               kFamilyNames);
    return 2;
  }
  std::uint64_t seed = 0;
  try {
    std::size_t used = 0;
    seed = std::stoull(args.at(1), &used);
    if (used != args[1].size() || args[1].front() == '-') throw std::invalid_argument("");
  } catch (const std::exception&) {
    fmt::print(stderr, "bench_tasks: --write-scene: seed '{}' is not a non-negative integer\n",
               args[1]);
    return 2;
  }
  const std::filesystem::path file = args.at(2);
  const auto room = bench::generateRoom(*fam, seed);
  const std::string stem = file.stem().string();
  // The mesh obstacles (the fuselage's skin, floor panels and frames) go to an OBJ file beside
  // the scene file, which refers to it by that relative name.
  std::string also;
  if (const auto obj = bench::sceneMeshFile(room, stem); !obj.empty()) {
    const auto obj_file = file.parent_path() / obj;
    std::ofstream mesh_out(obj_file);
    mesh_out << bench::sceneObj(room);
    mesh_out.close();
    if (!mesh_out) {
      fmt::print(stderr, "bench_tasks: --write-scene: cannot write '{}'\n", obj_file.string());
      return 2;
    }
    also = fmt::format(" and {}", obj_file.string());
  }
  std::ofstream out(file);
  out << bench::sceneJson(room, stem);
  out.close();
  if (!out) {
    fmt::print(stderr, "bench_tasks: --write-scene: cannot write '{}'\n", file.string());
    return 2;
  }
  fmt::print("wrote {}{} ({} {}, {} obstacles): {}{}\n", file.string(), also, args[0], seed,
             room.scene.obstacles.size(), bench::toString(room.discard),
             room.solvable_without_floor ? " (solvable without the floor panels)" : "");
  if (room.viewing_pose) {
    const auto& v = *room.viewing_pose;
    fmt::print(
        "a viewing pose (the discard check's): x {:.3f} y {:.3f} theta {:.1f} deg, head "
        "alpha {:.1f} theta_b {:.1f} deg\n",
        v.x, v.y, v.theta * 180 / M_PI, v.alpha * 180 / M_PI, v.theta_b * 180 / M_PI);
  }
  if (room.discard != bench::Discard::kKept) {
    fmt::print(stderr, "bench_tasks: note: the benchmark discards this room ({})\n",
               bench::toString(room.discard));
  }
  return 0;
}

/// Where the agents' time goes over the rooms they solved: per agent (its compute calls), the
/// master tick and the solve check; the rest of a run's wall time is the loop itself.
json printTimeParts(const std::vector<Attempt>& agents) {
  std::map<std::string, std::vector<double>> per_room;
  double total = 0;
  for (const auto& a : agents) {
    if (!a.solved) continue;
    total += a.time_s;
    for (const auto& [part, sec] : a.parts) per_room[part].push_back(sec);
  }
  json j = json::object();
  if (per_room.empty() || total <= 0) return j;
  fmt::print("\nWhere the agents' time goes ({} solved rooms, {:.2f} s in all):\n",
             per_room.begin()->second.size(), total);
  fmt::print("{:<18}{:>10}{:>8}{:>14}{:>12}\n", "part", "total_s", "share", "median_ms", "p90_ms");
  for (const auto& [part, secs] : per_room) {
    double sum = 0;
    for (const double x : secs) sum += x;
    fmt::print("{:<18}{:>10.3f}{:>7.1f}%{:>14.2f}{:>12.2f}\n", part, sum, 100 * sum / total,
               1e3 * median(secs), 1e3 * percentile(secs, 90));
    j[part] = {{"total_s", sum}, {"median_s", median(secs)}, {"p90_s", percentile(secs, 90)}};
  }
  return j;
}

/// One PASS/FAIL line, also kept for the JSON.
void target(json& out, const std::string& name, bool pass, const std::string& detail) {
  fmt::print("{}  {}: {}\n", pass ? "PASS" : "FAIL", name, detail);
  out.push_back({{"target", name}, {"pass", pass}, {"detail", detail}});
}

}  // namespace

// Shipped scenes larger than this are skipped by --smoke (see where it is used).
constexpr std::size_t kSmokeMaxTriangles = 250000;

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "bench_tasks: the agents against OMPL (RRT-Connect, RRT* at its first solution and over "
      "its full budget) on the shipped scenes and on seeded random rooms in families; ends with "
      "the issue's targets as PASS/FAIL lines."};
  std::string family = "all";
  std::vector<std::string> write_scene;
  bool no_shipped = false;
  std::vector<std::string> user_scenes;
  app.option_defaults()->always_capture_default();
  app.add_flag(
      "--smoke", o.smoke,
      "Small and quick (not figures): 1 room per family, 1 query, 1500 ticks, 0.5 s planners");
  app.add_option("--family", family,
                 fmt::format("Room families, comma-separated: {}; all (the visibility families: "
                             "every one up to fuselage) or reach (reach_hole to reach_mix)",
                             kFamilyNames));
  app.add_option("--rooms", o.rooms, "Kept rooms per family (default 50; 1 with --smoke)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--queries", o.queries,
                 "Seeded queries per planner per shipped scene (10; 1 with --smoke)")
      ->check(CLI::Range(1, 10000));
  app.add_option("--seed", o.seed, "First room seed of every family, and the first query seed");
  app.add_option("--max-ticks", o.max_ticks,
                 "Agents' tick limit per run (1500 at most with --smoke)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{100000000}));
  app.add_option("--limit", o.rrtc_limit_s,
                 "Time limit (s) of RRT-Connect and RRT* first (0.5 with --smoke)")
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--star-budget", o.star_budget_s, "RRT* full budget (s) (0.5 with --smoke)")
      ->check(CLI::Range(0.01, 3600.0));
  app.add_flag("--no-shipped", no_shipped, "Skip the shipped scenes (rooms only)");
  app.add_option("--scene", user_scenes,
                 "Scene files of your own, run instead of the shipped scenes like them (agents, "
                 "RRT-Connect, RRT* with --queries queries each); no room families unless "
                 "--family is given")
      ->check(CLI::ExistingFile);
  app.add_option("--json", o.json_file,
                 "Merge the figures into this JSON file (keys tasks, tasks_targets)");
  app.add_option("--write-scene", write_scene,
                 "FAMILY SEED FILE: write that room as a scene file (and its meshes as FILE's stem "
                 "+ .obj beside it) and exit")
      ->expected(3);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "bench_tasks: {} (see --help)\n", e.what());
    return 2;
  }
  const bool rooms_given = app.count("--rooms") > 0;
  if (!write_scene.empty()) return writeScene(write_scene);
  if (!user_scenes.empty() && app.count("--family") == 0) {
    o.families.clear();
  } else {
    // A comma-separated list of families and groups ("all": the visibility families, "reach":
    // the reach families), each family once, in the order given.
    std::size_t from = 0;
    while (from <= family.size()) {
      const std::size_t comma = std::min(family.find(',', from), family.size());
      const std::string name = family.substr(from, comma - from);
      from = comma + 1;
      std::vector<bench::RoomFamily> add;
      if (name == "all") {
        add.assign(bench::kAllFamilies.begin(), bench::kAllFamilies.end());
      } else if (name == "reach") {
        add.assign(bench::kReachFamilies.begin(), bench::kReachFamilies.end());
      } else if (const auto f = bench::familyFromString(name)) {
        add = {*f};
      } else {
        fmt::print(stderr, "bench_tasks: --family: unknown family '{}' ({}, all, reach)\n", name,
                   kFamilyNames);
        return 2;
      }
      for (const auto f : add) {
        if (std::find(o.families.begin(), o.families.end(), f) == o.families.end()) {
          o.families.push_back(f);
        }
      }
    }
  }
  o.shipped = !no_shipped;
  if (o.smoke) {
    // Keeps the program building and working (it also runs under ASan in CI): not figures.
    if (!rooms_given) o.rooms = 1;
    if (app.count("--queries") == 0) o.queries = 1;
    o.agent_repeats = 1;
    if (app.count("--limit") == 0) o.rrtc_limit_s = 0.5;
    if (app.count("--star-budget") == 0) o.star_budget_s = 0.5;
    o.max_ticks = std::min<std::uint64_t>(o.max_ticks, 1500);
  }
  try {
    json tasks = json::array();
    fmt::print(
        "agents: in-process default set, up to {} ticks, wall time of the whole run (it includes "
        "the walk: every tick); planners: planning time only. RRT-Connect and RRT* first stop at "
        "their first solution (limit {} s); RRT* full runs its whole budget ({} s; its time is "
        "the budget, its comfort that of the final path). Shipped scenes: {} queries per "
        "planner; rooms: one run per method.\n\n",
        o.max_ticks, o.rrtc_limit_s, o.star_budget_s, o.queries);
    const json setup = {{"agents_max_ticks", o.max_ticks},
                        {"agents_repeats", o.agent_repeats},
                        {"ompl_queries", o.queries},
                        {"rrtconnect_limit_s", o.rrtc_limit_s},
                        {"rrtstar_first_limit_s", o.rrtc_limit_s},
                        {"rrtstar_budget_s", o.star_budget_s},
                        {"agents_time", "wall time of the in-process run, walk included"},
                        {"planner_time", "planning time only"},
                        {"smoke", o.smoke}};
    if (o.shipped || !user_scenes.empty()) {
      printHeader("scene");
      std::vector<std::filesystem::path> files(user_scenes.begin(), user_scenes.end());
      if (files.empty()) {
        for (const auto& e : std::filesystem::directory_iterator(
                 std::filesystem::path(MKP_SOURCE_DIR) / "scenes")) {
          if (e.path().extension() == ".json") files.push_back(e.path());
        }
        std::sort(files.begin(), files.end());
      }
      const char* kind = user_scenes.empty() ? "shipped" : "user";
      for (const auto& f : files) {
        fmt::print(stderr, "[{}] {}\n", kind, f.filename().string());
        scene::Scene sc;
        try {
          sc = scene::loadScene(f);
        } catch (const scene::SceneError& e) {
          fmt::print(stderr, "bench_tasks: {}\n", e.what());
          return 2;
        }
        // The smoke run keeps the program working, it gives no figures: a shipped mock-up of a
        // million triangles (every in-process agent builds its own model of it, several GB under
        // the sanitizers) is left to the real runs.
        std::size_t triangles = 0;
        for (const auto& ob : sc.obstacles) triangles += ob.mesh_W.triangles.size();
        if (o.smoke && user_scenes.empty() && triangles > kSmokeMaxTriangles) {
          fmt::print("{:<18}skipped in --smoke: {} triangles (more than {})\n", sc.name, triangles,
                     kSmokeMaxTriangles);
          continue;
        }
        auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
        Attempts a;
        a[kAgents].push_back(runAgents(sc, model, o, o.agent_repeats));
        const bench::OmplBaseline b(master::initialState(sc), model);
        for (int q = 0; q < o.queries; ++q) {
          runPlanners(b, *model, o, o.star_budget_s,
                      static_cast<std::uint32_t>(o.seed + static_cast<std::uint64_t>(q)), a);
        }
        const auto s = summarizeAll(a);
        printBlock(sc.name, s);
        if (!a[kAgents].front().solved) {
          fmt::print("{:<18}agents failed: {}\n", "", a[kAgents].front().note);
        }
        json j = methodsJson(s);
        j["scene"] = sc.name;
        j["kind"] = kind;
        j["file"] = f.string();
        j["waypoints"] = sc.waypoints.size();
        j["setup"] = setup;
        tasks.push_back(j);
        std::fflush(stdout);
      }
      fmt::print("\n");
    }

    std::vector<FamilyResult> results;
    for (const auto fam : o.families) {
      results.push_back(runFamily(fam, o));
      const auto& fr = results.back();
      json j = methodsJson(summarizeAll(fr.attempts));
      j["scene"] = std::string("family_") + bench::toString(fam);
      j["kind"] = "family";
      j["family"] = bench::toString(fam);
      j["seed_first"] = o.seed;
      j["seeds_tried"] = fr.seeds_tried;
      j["instances_count"] = fr.instances.size();
      j["discarded"] = fr.discarded;
      j["discarded_solvable_without_floor"] = fr.floorless;
      j["setup"] = setup;
      j["instances"] = fr.instances;
      const auto p = paired(fr.attempts);
      j["agents_faster_than_rrtconnect"] = {{"both_solved", p.both},
                                            {"agents_faster", p.agents_faster}};
      if (isReachFamily(fam)) {
        j["both_solved_median_s"] = {
            {"rooms", p.both},
            {"agents", opt(p.agents_s)},
            {"ompl_rrtconnect", opt(p.rrtc_s)},
            {"ratio", p.agents_s ? json(*p.agents_s / *p.rrtc_s) : json(nullptr)}};
      }
      tasks.push_back(j);
    }

    // The per-family summary and the overall figures: the visibility families as before, the
    // reach families (issue 25) apart, with the whole body's RULA and their own targets.
    std::vector<const FamilyResult*> vis, rch;
    for (const auto& fr : results) (isReachFamily(fr.family) ? rch : vis).push_back(&fr);
    auto pairedText = [](const Paired& p) {
      return p.agents_s
                 ? fmt::format(
                       "{:.3f} s vs {:.3f} s on {} rooms (ratio {:.2f}; agents "
                       "faster on {})",
                       *p.agents_s, *p.rrtc_s, p.both, *p.agents_s / *p.rrtc_s, p.agents_faster)
                 : std::string("no room solved by both");
    };
    auto group = [&](const std::vector<const FamilyResult*>& frs, bool body, const char* key) {
      Attempts all;
      if (frs.empty()) return all;
      fmt::print("{} (seeds from {}; agents: wall time walk included, planners: planning time):\n",
                 body ? "Reach rooms per family" : "Rooms per family", o.seed);
      printHeader("family", body);
      for (const auto* fr : frs) {
        printBlock(bench::toString(fr->family), summarizeAll(fr->attempts), body);
        fmt::print("{:<18}{} rooms, {}\n", "", fr->instances.size(), discardText(*fr));
        if (body) {
          fmt::print("{:<18}median time, rooms both solved: {}\n", "",
                     pairedText(paired(fr->attempts)));
        }
        for (int m = 0; m < kMethods; ++m) {
          all.at(m).insert(all.at(m).end(), fr->attempts.at(m).begin(), fr->attempts.at(m).end());
        }
      }
      const auto so = summarizeAll(all);
      printBlock(body ? "overall (reach)" : "overall", so, body);
      json j = methodsJson(so);
      j["scene"] = key;
      j["kind"] = key;
      j["agents_time_parts"] = printTimeParts(all[kAgents]);
      if (body) {
        const auto p = paired(all);
        j["both_solved_median_s"] = {
            {"rooms", p.both},
            {"agents", opt(p.agents_s)},
            {"ompl_rrtconnect", opt(p.rrtc_s)},
            {"ratio", p.agents_s ? json(*p.agents_s / *p.rrtc_s) : json(nullptr)}};
      }
      tasks.push_back(j);
      fmt::print("\n");
      return all;
    };
    const Attempts all = group(vis, false, "overall");
    const Attempts all_reach = group(rch, true, "overall_reach");

    // The targets, computed from this run's rooms.
    json targets = json::array();
    // Per family the agents' success against RRT-Connect's, then over `all` the success rate
    // (at least `min_rate`) and the paired median time (at most half RRT-Connect's); `tag` names
    // the group in the lines (" (reach)"). Returns the group's summaries for its own targets.
    auto successAndTimeTargets = [&](const std::vector<const FamilyResult*>& families,
                                     const Attempts& all_rooms, std::string_view tag,
                                     double min_rate) {
      for (const auto* fr : families) {
        const auto a = summarize(fr->attempts[kAgents]), c = summarize(fr->attempts[kRrtc]);
        target(targets,
               fmt::format("success[{}] agents >= RRT-Connect", bench::toString(fr->family)),
               a.successes >= c.successes,
               fmt::format("{}/{} vs {}/{}", a.successes, a.runs, c.successes, c.runs));
      }
      const auto so = summarizeAll(all_rooms);
      const auto& sa = so[kAgents];
      const double rate = sa.runs ? static_cast<double>(sa.successes) / sa.runs : 0.0;
      target(targets, fmt::format("success overall{} >= {:.0f} %", tag, 100 * min_rate),
             sa.runs > 0 && rate >= min_rate,
             fmt::format("{}/{} = {:.1f} %", sa.successes, sa.runs, 100 * rate));
      const auto p = paired(all_rooms);
      target(targets,
             fmt::format("median time{} agents <= 0.5 x RRT-Connect (rooms both solved)", tag),
             p.agents_s && *p.agents_s <= 0.5 * *p.rrtc_s, pairedText(p));
      return so;
    };
    if (!vis.empty()) {
      const auto so = successAndTimeTargets(vis, all, "", 0.98);
      const auto& sa = so[kAgents];
      const auto& sf = so[kStarFull];
      target(targets, "ISO 11226 acceptable agents >= RRT* full", sa.iso[0] >= sf.iso[0],
             fmt::format("{} vs {} (of {} and {} successes)", sa.iso[0], sf.iso[0], sa.successes,
                         sf.successes));
      target(targets, "median head deviation agents <= RRT* full",
             sa.dev_deg && sf.dev_deg && *sa.dev_deg <= *sf.dev_deg,
             fmt::format("{} vs {} deg", cell(sa.dev_deg, "{:.1f}"), cell(sf.dev_deg, "{:.1f}")));
      // Issue 23's targets for the fuselage family of its own (the overall ones above hold for
      // it too): success >= 98 % and half RRT-Connect's median time, on its rooms alone.
      for (const auto* fr : vis) {
        if (fr->family != bench::RoomFamily::kFuselage) continue;
        const std::string f = bench::toString(fr->family);
        const auto a = summarize(fr->attempts[kAgents]);
        const double r = a.runs ? static_cast<double>(a.successes) / a.runs : 0.0;
        target(targets, fmt::format("success[{}] >= 98 %", f), a.runs > 0 && r >= 0.98,
               fmt::format("{}/{} = {:.1f} %", a.successes, a.runs, 100 * r));
        const auto pf = paired(fr->attempts);
        target(targets,
               fmt::format("median time[{}] agents <= 0.5 x RRT-Connect (rooms both solved)", f),
               pf.agents_s && *pf.agents_s <= 0.5 * *pf.rrtc_s, pairedText(pf));
      }
    }
    // Issue 25 section 7: the reach families' targets, over their rooms alone.
    if (!rch.empty()) {
      const auto so = successAndTimeTargets(rch, all_reach, " (reach)", 0.95);
      const auto& sa = so[kAgents];
      const auto& sf = so[kStarFull];
      target(targets, "median RULA grand score (reach) agents <= RRT* full",
             sa.rula_grand && sf.rula_grand && *sa.rula_grand <= *sf.rula_grand,
             fmt::format("{} vs {} (of {} and {} successes)", cell(sa.rula_grand, "{:.1f}"),
                         cell(sf.rula_grand, "{:.1f}"), sa.successes, sf.successes));
    }

    if (!o.json_file.empty()) {
      json doc = json::object();
      if (std::filesystem::exists(o.json_file)) {
        std::ifstream in(o.json_file);
        doc = json::parse(in, nullptr, true);
        if (!doc.is_object()) doc = json::object();
      }
      doc["tasks"] = tasks;
      doc["tasks_targets"] = targets;
      std::ofstream(o.json_file) << doc.dump(2) << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_tasks: {}\n", e.what());
    return 1;
  }
}
