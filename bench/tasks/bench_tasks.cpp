// bench_tasks: task quality of the agents against OMPL planners, on every shipped scene and on a
// seeded generator of random cluttered rooms (random_rooms.hpp).
//   bench_tasks [--smoke] [--json FILE] [--rooms N] [--queries N] [--seed S]
// Per scene and method: success rate, median and 90th-percentile time to solution, ticks (agents),
// final comfort (head deviation from neutral, RULA neck score, ISO 11226 class), and the ratio
// agents/OMPL of the median times, all measured in this run.
//
//  * agents: one InProcessRun of the default set (the server's tick rules) from the scene's
//    start, up to --max-ticks; deterministic, so a solved run is repeated (3 times, 1 in smoke
//    and for the rooms) and the median wall time is taken. Unsolved runs are failures: u_trap is
//    a local minimum without the operator's waypoint (the paper's point), reported as such.
//  * ompl_rrtconnect / ompl_rrtstar: N seeded queries per shipped scene (10, 2 in smoke), one per
//    room, in the same space with the same checks (ompl_baseline.hpp). RRT-Connect stops at its
//    first solution (limit 5 s, 1 s in smoke); RRT* runs its whole budget (3 s on the shipped
//    scenes, 1.5 s on the rooms, 0.5 s in smoke) and reports the first-solution time (median_s,
//    p90_s) and the final path length.
//
// --json FILE: reads FILE when it exists, sets the top-level key "tasks" (an array: one object per
// shipped scene, then the random-room aggregate with its instances), writes it back.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "in_process_run.hpp"
#include "mkp/master/master.hpp"
#include "mkp/scene/scene.hpp"
#include "ompl_baseline.hpp"
#include "random_rooms.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
using namespace mkp;

struct Options {
  bool smoke = false;
  std::string json_file;
  int rooms = 50;
  int queries = 10;
  std::uint64_t seed = 20240501;
  std::uint64_t max_ticks = 10000;
  int agent_repeats = 3;
  double rrtc_limit_s = 5.0;
  double star_budget_s = 3.0;
  double room_star_budget_s = 1.5;
};

/// One attempt of one method.
struct Attempt {
  bool solved = false;
  double time_s = 0;        // time to solution (RRT*: to its first solution)
  std::uint64_t ticks = 0;  // agents only
  double cost = 0;          // OMPL: final path length
  comfort::ComfortReport comfort;
  std::string note;  // failure reason
};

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
  int iso[3] = {0, 0, 0};               // acceptable, conditional, not_acceptable
};

Summary summarize(const std::vector<Attempt>& a) {
  Summary s;
  s.runs = static_cast<int>(a.size());
  std::vector<double> t, ticks, cost, dev, rula;
  for (const auto& x : a) {
    if (!x.solved) continue;
    ++s.successes;
    t.push_back(x.time_s);
    ticks.push_back(static_cast<double>(x.ticks));
    cost.push_back(x.cost);
    dev.push_back(x.comfort.deviation.total_deg);
    rula.push_back(x.comfort.rula.score);
    s.iso[static_cast<int>(x.comfort.iso.verdict)] += 1;
  }
  if (!t.empty()) {
    s.median_s = median(t);
    s.p90_s = percentile(t, 90);
    s.median_ticks = median(ticks);
    s.median_cost = median(cost);
    s.dev_deg = median(dev);
    s.rula = median(rula);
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
      {"iso11226",
       {{"acceptable", s.iso[0]}, {"conditional", s.iso[1]}, {"not_acceptable", s.iso[2]}}}};
  return j;
}

json attemptJson(const Attempt& a, bool agents) {
  json j = {{"solved", a.solved}, {"time_s", a.solved ? json(a.time_s) : json(nullptr)}};
  if (agents) {
    j["ticks"] = a.ticks;
  } else if (a.solved) {
    j["path_length"] = a.cost;
  }
  if (a.solved) {
    j["comfort"] = {{"deviation_deg", a.comfort.deviation.total_deg},
                    {"rula_neck", a.comfort.rula.score},
                    {"iso11226", std::string(comfort::toString(a.comfort.iso.verdict))}};
  } else {
    j["failed"] = a.note;
  }
  return j;
}

Attempt runAgents(const scene::Scene& sc, const std::shared_ptr<const task::TaskModel>& model,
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
    a.note = r.solved ? "" : fmt::format("{} after {} ticks", r.evaluation.failed, r.ticks);
    if (!r.solved) break;  // deterministic: a failure fails again; do not spend the time
  }
  a.time_s = median(times);
  return a;
}

Attempt runOmpl(const bench::OmplBaseline& b, bench::OmplPlanner p, double limit,
                std::uint32_t seed) {
  const auto r = b.solve(p, limit, seed);
  Attempt a;
  a.solved = r.solved;
  a.time_s = r.first_solution_s;
  a.cost = r.final_cost;
  if (r.solved) a.comfort = task::comfortOf(r.final_state);
  a.note = r.status;
  return a;
}

struct SceneResult {
  std::string name;
  std::vector<Attempt> agents, rrtc, star;
};

std::optional<double> ratio(const Summary& a, const Summary& b) {
  if (a.median_s && b.median_s && *b.median_s > 0) return *a.median_s / *b.median_s;
  return std::nullopt;
}

std::string cell(const std::optional<double>& v, const char* f) {
  return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
}

void printHeader() {
  fmt::print("{:<16}{:<12}{:>9}{:>10}{:>10}{:>8}{:>9}{:>6}{:>10}{:>9}\n", "scene", "method",
             "success", "median_s", "p90_s", "ticks", "dev_deg", "RULA", "ISO a/c/n", "length");
}

void printRow(const std::string& scene, const char* method, const Summary& s, bool agents) {
  fmt::print("{:<16}{:<12}{:>9}{:>10}{:>10}{:>8}{:>9}{:>6}{:>10}{:>9}\n", scene, method,
             fmt::format("{}/{}", s.successes, s.runs), cell(s.median_s, "{:.3f}"),
             cell(s.p90_s, "{:.3f}"), agents ? cell(s.median_ticks, "{:.0f}") : "",
             cell(s.dev_deg, "{:.1f}"), cell(s.rula, "{:.0f}"),
             fmt::format("{}/{}/{}", s.iso[0], s.iso[1], s.iso[2]),
             agents ? "" : cell(s.median_cost, "{:.2f}"));
}

json reportScene(const SceneResult& r, json extra, bool print) {
  const auto sa = summarize(r.agents), sc = summarize(r.rrtc), ss = summarize(r.star);
  const auto rc = ratio(sa, sc), rs = ratio(sa, ss);
  if (print) {
    printRow(r.name, "agents", sa, true);
    printRow("", "rrtconnect", sc, false);
    printRow("", "rrtstar", ss, false);
    fmt::print("{:<16}ratio agents/OMPL (median time): rrtconnect {}  rrtstar {}", "",
               cell(rc, "{:.3g}"), cell(rs, "{:.3g}"));
    if (sa.successes < sa.runs && !r.agents.empty() && r.agents.size() == 1) {
      fmt::print("   agents failed: {}", r.agents.front().note);
    }
    fmt::print("\n");
  }
  json j = {{"scene", r.name},
            {"agents", summaryJson(sa, true)},
            {"ompl_rrtconnect", summaryJson(sc, false)},
            {"ompl_rrtstar", summaryJson(ss, false)},
            {"ratio_median", {{"ompl_rrtconnect", opt(rc)}, {"ompl_rrtstar", opt(rs)}}}};
  for (auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool rooms_set = false, queries_set = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke") {
      o.smoke = true;
    } else if (a == "--json" && i + 1 < argc) {
      o.json_file = argv[++i];
    } else if (a == "--rooms" && i + 1 < argc) {
      o.rooms = std::stoi(argv[++i]);
      rooms_set = true;
    } else if (a == "--queries" && i + 1 < argc) {
      o.queries = std::stoi(argv[++i]);
      queries_set = true;
    } else if (a == "--seed" && i + 1 < argc) {
      o.seed = std::stoull(argv[++i]);
    } else if (a == "--max-ticks" && i + 1 < argc) {
      o.max_ticks = std::stoull(argv[++i]);
    } else {
      fmt::print(stderr,
                 "usage: bench_tasks [--smoke] [--json FILE] [--rooms N] [--queries N] [--seed S] "
                 "[--max-ticks N]\n");
      return 2;
    }
  }
  if (o.smoke) {
    if (!rooms_set) o.rooms = 3;
    if (!queries_set) o.queries = 2;
    o.agent_repeats = 1;
    o.rrtc_limit_s = 1.0;
    o.star_budget_s = 0.5;
    o.room_star_budget_s = 0.5;
    o.max_ticks = std::min<std::uint64_t>(o.max_ticks, 4000);
  }
  try {
    json tasks = json::array();
    fmt::print(
        "agents: in-process default set, up to {} ticks; OMPL: {} queries per scene, "
        "RRT-Connect limit {} s, RRT* budget {} s ({} s on rooms)\n\n",
        o.max_ticks, o.queries, o.rrtc_limit_s, o.star_budget_s, o.room_star_budget_s);
    printHeader();
    const json setup = {
        {"agents_max_ticks", o.max_ticks},     {"agents_repeats", o.agent_repeats},
        {"ompl_queries", o.queries},           {"rrtconnect_limit_s", o.rrtc_limit_s},
        {"rrtstar_budget_s", o.star_budget_s}, {"smoke", o.smoke}};
    // Shipped scenes, sorted by name.
    std::vector<std::filesystem::path> files;
    for (const auto& e :
         std::filesystem::directory_iterator(std::filesystem::path(MKP_SOURCE_DIR) / "scenes")) {
      if (e.path().extension() == ".json") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const auto sc = scene::loadScene(f);
      auto model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(sc));
      SceneResult r;
      r.name = sc.name;
      r.agents.push_back(runAgents(sc, model, o, o.agent_repeats));
      const bench::OmplBaseline b(master::initialState(sc), model);
      for (int q = 0; q < o.queries; ++q) {
        const auto seed = static_cast<std::uint32_t>(o.seed + static_cast<std::uint64_t>(q));
        r.rrtc.push_back(runOmpl(b, bench::OmplPlanner::kRrtConnect, o.rrtc_limit_s, seed));
        r.star.push_back(runOmpl(b, bench::OmplPlanner::kRrtStar, o.star_budget_s, seed));
      }
      json extra = {{"kind", "shipped"}, {"waypoints", sc.waypoints.size()}, {"setup", setup}};
      tasks.push_back(reportScene(r, extra, true));
      std::fflush(stdout);
    }

    // Random rooms: one agents run and one query per planner per instance.
    SceneResult agg;
    agg.name = "random_rooms";
    json instances = json::array();
    std::vector<std::uint64_t> discarded;
    for (std::uint64_t seed = o.seed; static_cast<int>(instances.size()) < o.rooms; ++seed) {
      auto room = bench::makeRandomRoom(seed);
      if (!room) {
        discarded.push_back(seed);
        continue;
      }
      const auto a = runAgents(room->scene, room->model, o, 1);
      const bench::OmplBaseline b(master::initialState(room->scene), room->model);
      const auto c = runOmpl(b, bench::OmplPlanner::kRrtConnect, o.rrtc_limit_s,
                             static_cast<std::uint32_t>(seed));
      const auto s = runOmpl(b, bench::OmplPlanner::kRrtStar, o.room_star_budget_s,
                             static_cast<std::uint32_t>(seed));
      agg.agents.push_back(a);
      agg.rrtc.push_back(c);
      agg.star.push_back(s);
      instances.push_back({{"scene", room->scene.name},
                           {"seed", seed},
                           {"obstacles", room->scene.obstacles.size()},
                           {"agents", attemptJson(a, true)},
                           {"ompl_rrtconnect", attemptJson(c, false)},
                           {"ompl_rrtstar", attemptJson(s, false)}});
    }
    auto room_setup = setup;
    room_setup["ompl_queries"] = 1;
    room_setup["agents_repeats"] = 1;
    room_setup["rrtstar_budget_s"] = o.room_star_budget_s;
    json extra = {{"kind", "random_rooms"},
                  {"seed_first", o.seed},
                  {"instances_count", instances.size()},
                  {"discarded_seeds", discarded},
                  {"setup", room_setup},
                  {"instances", instances}};
    tasks.push_back(reportScene(agg, extra, true));
    // Both solved, per instance: who is faster.
    int both = 0, agents_faster = 0;
    for (std::size_t i = 0; i < agg.agents.size(); ++i) {
      if (agg.agents[i].solved && agg.rrtc[i].solved) {
        ++both;
        agents_faster += agg.agents[i].time_s < agg.rrtc[i].time_s;
      }
    }
    fmt::print(
        "{:<16}rooms: {} instances (seeds from {}, {} discarded: start in collision); "
        "agents faster than RRT-Connect on {}/{} rooms both solved\n",
        "", instances.size(), o.seed, discarded.size(), agents_faster, both);
    tasks.back()["agents_faster_than_rrtconnect"] = {{"both_solved", both},
                                                     {"agents_faster", agents_faster}};

    if (!o.json_file.empty()) {
      json doc = json::object();
      if (std::filesystem::exists(o.json_file)) {
        std::ifstream in(o.json_file);
        doc = json::parse(in, nullptr, true);
        if (!doc.is_object()) doc = json::object();
      }
      doc["tasks"] = tasks;
      std::ofstream(o.json_file) << doc.dump(2) << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_tasks: {}\n", e.what());
    return 1;
  }
}
