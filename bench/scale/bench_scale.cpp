// bench_scale: the whole session at the size of a digital mock-up (issue 24, item 6). For each
// size (default 0.1, 1, 3 and 10 M triangles) it generates a room with one closed tank refined
// to that many triangles (scale_scene.hpp; the mesh file is written here, never committed) and
// runs the real blackboard_server with the default agent set three times on it:
//   cold     empty model cache: the server builds the collision model; the whole solve (the
//            manikin starts in front of the tank, the target is behind it)
//   warm     the same scene and cache folder again: the model is mapped from the cache
//   contact  the same geometry (same cache entry), the pose held pressed into the tank's wall
//            for --contact-ticks ticks: the process ticks per second in contact
// and measures, from outside (session_probe.hpp): the server's start to its collision-model log
// line and to the last agent attached; each agent's start and attach after the model line; the
// peak resident memory of every process (VmHWM, with its private part RssAnon and its mapped
// segments RssShmem) and of the whole session (peak of the summed PSS), per triangle; the
// report's ticks, ticks/s and outcome.
// --json FILE reads FILE when it exists, sets the key "scale" and writes it back.
// --compare-formats times the mesh loader on the tank written as glb, OBJ and binary STL at the
// sizes given, instead of the sessions: how the default format (glb) was chosen.
// Exit: 0 every run went through; 1 a run failed (timeout, crash, an agent missing, no cache
// hit on the warm runs, no contact in the contact run); 2 bad input or no build.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench_process.hpp"
#include "mkp/mesh/mesh_file.hpp"
#include "scale_scene.hpp"
#include "session_probe.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mkp::bench::scale;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void onSignal(int) { g_interrupted = 1; }

struct Options {
  std::string sizes = "0.1,1,3,10";
  bool smoke = false;
  std::string json_file;
  std::string format = "glb";
  std::uint64_t max_ticks = 20000;
  // In contact a tick costs more the finer the mesh (more triangles under the members): 300
  // ticks keep the 10 M run within minutes.
  std::uint64_t contact_ticks = 300;
  double timeout_s = 900;
  std::string tmp;
  bool compare_formats = false;
  bool keep = false;
};

std::vector<std::size_t> parseSizes(const std::string& list) {
  std::vector<std::size_t> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double m = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(m >= 0.0001 && m <= 100)) {
      throw std::invalid_argument(
          "--sizes takes millions of triangles in [0.0001, 100] separated "
          "by commas, got '" +
          item + "'");
    }
    out.push_back(static_cast<std::size_t>(m * 1e6 + 0.5));
  }
  if (out.empty()) throw std::invalid_argument("--sizes is empty");
  return out;
}

std::string label(std::size_t n) { return fmt::format("{:g} M", static_cast<double>(n) / 1e6); }

/// The temporary folder of the run, removed however the program ends (but SIGKILL).
struct TempDir {
  fs::path path;
  bool keep = false;
  explicit TempDir(const std::string& parent) {
    const fs::path base = parent.empty() ? fs::temp_directory_path() : fs::path(parent);
    std::string tmpl = (base / "bench_scale_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) {
      throw std::runtime_error("cannot create a temporary folder in " + base.string());
    }
    path = tmpl;
  }
  ~TempDir() {
    if (keep) return;
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

double fileMb(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0.0 : static_cast<double>(n) / 1e6;
}

// ---- --compare-formats ----

int compareFormats(const std::vector<std::size_t>& sizes, const fs::path& dir) {
  fmt::print("mesh loader (mkp::mesh::loadMeshFile, as the server's scene load) per file format\n");
  fmt::print("{:>12} {:>6} {:>10} {:>10} {:>12}\n", "triangles", "format", "file MB", "load s",
             "loaded tris");
  for (const std::size_t n : sizes) {
    mkp::mesh::TriMesh m = makeTank(n);
    for (const auto f : {MeshFormat::kGlb, MeshFormat::kStl, MeshFormat::kObj}) {
      if (g_interrupted) return 130;
      const fs::path file = dir / fmt::format("tank.{}", formatName(f));
      writeMesh(file, m, f);
      const auto t0 = Clock::now();
      const auto loaded = mkp::mesh::loadMeshFile(file);
      const double s = secondsSince(t0);
      fmt::print("{:>12} {:>6} {:>10.1f} {:>10.2f} {:>12}\n", m.triangles.size(), formatName(f),
                 fileMb(file), s, loaded.triangles.size());
      std::fflush(stdout);
      fs::remove(file);
    }
  }
  return 0;
}

// ---- The sessions ----

struct SizeResult {
  std::size_t triangles = 0;
  double make_s = 0, write_s = 0, file_mb = 0;
  double cache_mb = 0;  // the model's cache file(s) after the cold run
  SessionResult runs[3];
};
constexpr const char* kRunNames[3] = {"cold", "warm", "contact"};

double agentAfterModelMs(const SessionResult& r, const std::string& name) {
  const auto it = r.attached_s.find(name);
  return it == r.attached_s.end() || r.model_s < 0 ? -1 : 1e3 * (it->second - r.model_s);
}

/// Every problem of a run that makes its figures wrong, in one line; empty when none.
std::string problemsOf(const SessionResult& r, int run, std::size_t agents) {
  std::vector<std::string> p;
  if (!r.failure.empty()) p.push_back(r.failure);
  if (r.attached_s.size() < agents) {
    p.push_back(fmt::format("{} of {} agents attached", r.attached_s.size(), agents));
  }
  if (run > 0 && r.model_s >= 0 && !r.model_cached) p.push_back("the model was not in the cache");
  if (run == 2 && r.report.is_object() && r.report.value("collision_free", true)) {
    p.push_back("the held pose is not in contact");
  }
  if (r.shm_left) p.push_back("the server left /dev/shm names (removed)");
  std::string out;
  for (const auto& s : p) out += (out.empty() ? "" : "; ") + s;
  return out;
}

nlohmann::json memJson(const ProcessMemory& m) {
  return {
      {"hwm_mb", m.hwm_mb}, {"anon_mb", m.anon_mb}, {"shmem_mb", m.shmem_mb}, {"pss_mb", m.pss_mb}};
}

/// The figures of the server's report that the tables use: outcome, ticks, tick-loop time.
nlohmann::json reportJson(const nlohmann::json& report) {
  return {{"solved", report.value("solved", false)},
          {"reason", report.value("reason", "")},
          {"ticks", report.value("ticks", 0)},
          {"wall_s", report.value("wall_s", 0.0)},
          {"ticks_per_s", report.value("ticks_per_s", 0.0)},
          {"collision_free", report.value("collision_free", true)}};
}

nlohmann::json runJson(const SessionResult& r, std::size_t triangles) {
  nlohmann::json j = {
      {"exit_code", r.exit_code},
      {"failure", r.failure},
      {"wall_s", r.wall_s},
      {"model_line_s", r.model_s},
      {"model_work_s", r.model_work_s},
      {"model_cached", r.model_cached},
      {"scene_load_s", r.model_s - r.model_work_s},
      {"all_attached_s", r.all_attached_s},
      {"session_pss_mb", r.session_pss_mb},
      {"session_rss_mb", r.session_rss_mb},
      {"session_bytes_per_triangle", r.session_pss_mb * 1e6 / static_cast<double>(triangles)}};
  if (r.model_mb >= 0) j["model_mb"] = r.model_mb;
  for (const auto& [pid, m] : r.processes) {
    if (pid == r.server_pid) {
      j["server"] = memJson(m);
      continue;
    }
    nlohmann::json a = memJson(m);
    if (r.model_s >= 0 && m.start_s >= 0) a["start_after_model_ms"] = 1e3 * (m.start_s - r.model_s);
    const double ready = agentAfterModelMs(r, m.name);
    if (ready >= 0) a["ready_after_model_ms"] = ready;
    j["agents"][m.name] = a;
  }
  if (r.report.is_object()) {
    j["report"] = reportJson(r.report);
    for (const auto& a : r.report.value("agents", nlohmann::json::array())) {
      j["report"]["agent_mean_us"][a.value("name", "?")] = a.value("mean_us", 0.0);
    }
  }
  return j;
}

void printSize(const SizeResult& s, std::size_t agents) {
  fmt::print("\n{:<8} {:>8} {:>14} {:>8} {:>13} {:>8} {:>15} {:>9} {:>6} {:>7} {:>8}  {}\n", "run",
             "model s", "(work s)", "ready s", "agent+ ms", "srv MB", "agent MB max", "sess MB",
             "B/tri", "ticks", "ticks/s", "outcome");
  for (int k = 0; k < 3; ++k) {
    const SessionResult& r = s.runs[k];
    double lo = 1e300, hi = -1, agent_hwm = 0, agent_anon = 0, server_hwm = 0;
    for (const auto& [pid, m] : r.processes) {
      if (pid == r.server_pid) {
        server_hwm = m.hwm_mb;
        continue;
      }
      agent_hwm = std::max(agent_hwm, m.hwm_mb);
      agent_anon = std::max(agent_anon, m.anon_mb);
      const double ms = agentAfterModelMs(r, m.name);
      if (ms >= 0) {
        lo = std::min(lo, ms);
        hi = std::max(hi, ms);
      }
    }
    std::string outcome = "-";
    std::uint64_t ticks = 0;
    double tps = 0;
    if (r.report.is_object()) {
      ticks = r.report.value("ticks", std::uint64_t{0});
      tps = r.report.value("ticks_per_s", 0.0);
      outcome = r.report.value("solved", false) ? "solved" : r.report.value("reason", "?");
      if (k == 2)
        outcome += r.report.value("collision_free", true) ? ", NO contact" : ", in contact";
      outcome += fmt::format(" in {:.2f} s", r.report.value("wall_s", 0.0));
    }
    const std::string problems = problemsOf(r, k, agents);
    if (!problems.empty()) outcome += " [" + problems + "]";
    fmt::print(
        "{:<8} {:>8.2f} {:>14} {:>8.2f} {:>13} {:>8.0f} {:>15} {:>9.0f} {:>6.0f} {:>7} {:>8.0f}  "
        "{}\n",
        kRunNames[k], r.model_s,
        fmt::format("{} {:.2f}", r.model_cached ? "mapped" : "built", r.model_work_s),
        r.all_attached_s, hi >= 0 ? fmt::format("{:.0f}-{:.0f}", lo, hi) : "-", server_hwm,
        fmt::format("{:.0f} ({:.0f} pr.)", agent_hwm, agent_anon), r.session_pss_mb,
        r.session_pss_mb * 1e6 / static_cast<double>(s.triangles), ticks, tps, outcome);
  }
  // Per agent, the three runs side by side: where an agent's time and memory go.
  fmt::print("  {:<17} {:>26} {:>26} {:>20} {:>13}\n", "agent", "start after model ms c/w/k",
             "ready after model ms c/w/k", "peak RSS MB c/w/k", "private/mapped");
  std::map<std::string, std::array<const ProcessMemory*, 3>> by_name;
  for (int k = 0; k < 3; ++k) {
    for (const auto& [pid, m] : s.runs[k].processes) {
      if (pid != s.runs[k].server_pid) by_name[m.name][static_cast<std::size_t>(k)] = &m;
    }
  }
  for (const auto& [name, ms] : by_name) {
    std::string start, ready, rss;
    for (int k = 0; k < 3; ++k) {
      const ProcessMemory* m = ms[static_cast<std::size_t>(k)];
      const SessionResult& r = s.runs[k];
      const char* sep = k == 0 ? "" : "/";
      start += sep + (m != nullptr && m->start_s >= 0 && r.model_s >= 0
                          ? fmt::format("{:.0f}", 1e3 * (m->start_s - r.model_s))
                          : std::string("-"));
      const double rd = agentAfterModelMs(r, name);
      ready += sep + (rd >= 0 ? fmt::format("{:.0f}", rd) : std::string("-"));
      rss += sep + (m != nullptr ? fmt::format("{:.0f}", m->hwm_mb) : std::string("-"));
    }
    const ProcessMemory* w = ms[1] != nullptr ? ms[1] : ms[0];
    fmt::print("  {:<17} {:>26} {:>26} {:>20} {:>13}\n", name, start, ready, rss,
               w != nullptr ? fmt::format("{:.0f}/{:.0f}", w->anon_mb, w->shmem_mb) : "-");
  }
  // What a tick costs in contact, per agent (the report's mean compute time per activation).
  if (s.runs[2].report.is_object()) {
    std::string line;
    for (const auto& a : s.runs[2].report.value("agents", nlohmann::json::array())) {
      line += fmt::format("{}{} {:.0f}", line.empty() ? "" : ", ", a.value("name", "?"),
                          a.value("mean_us", 0.0));
    }
    fmt::print("  contact run, mean us per activation: {}\n", line);
  }
}

nlohmann::json sizeJson(const SizeResult& s, const std::string& format) {
  nlohmann::json j = {{"triangles", s.triangles},
                      {"format", format},
                      {"mesh_file_mb", s.file_mb},
                      {"mesh_write_s", s.write_s},
                      {"model_cache_file_mb", s.cache_mb}};
  double agent_hwm = 0, agent_anon = 0, server_hwm = 0, session = 0, ready_max = -1;
  for (int k = 0; k < 3; ++k) {
    const SessionResult& r = s.runs[k];
    j["runs"][kRunNames[k]] = runJson(r, s.triangles);
    session = std::max(session, r.session_pss_mb);
    for (const auto& [pid, m] : r.processes) {
      if (pid == r.server_pid) {
        server_hwm = std::max(server_hwm, m.hwm_mb);
        continue;
      }
      agent_hwm = std::max(agent_hwm, m.hwm_mb);
      agent_anon = std::max(agent_anon, m.anon_mb);
      ready_max = std::max(ready_max, agentAfterModelMs(r, m.name));
    }
  }
  const SessionResult &cold = s.runs[0], &warm = s.runs[1], &contact = s.runs[2];
  j["server_model_cold_s"] = cold.model_s;
  j["server_model_warm_s"] = warm.model_s;
  j["all_attached_cold_s"] = cold.all_attached_s;
  j["all_attached_warm_s"] = warm.all_attached_s;
  j["agent_ready_after_model_ms_max"] = ready_max;
  j["agent_rss_mb_max"] = agent_hwm;
  j["agent_private_mb_max"] = agent_anon;
  j["server_rss_mb_max"] = server_hwm;
  j["session_pss_mb_max"] = session;
  j["session_bytes_per_triangle"] = session * 1e6 / static_cast<double>(s.triangles);
  if (contact.report.is_object())
    j["contact_ticks_per_s"] = contact.report.value("ticks_per_s", 0.0);
  if (cold.report.is_object()) {
    j["solve"] = reportJson(cold.report);     // wall_s: the tick loop
    j["solve"]["whole_run_s"] = cold.wall_s;  // server start to exit
  }
  return j;
}

std::size_t agentCount(const fs::path& set_file) {
  std::ifstream in(set_file);
  const auto j = nlohmann::json::parse(in);
  return j.at("agents").size();
}

int run(const Options& o) {
  const std::vector<std::size_t> sizes =
      o.smoke ? std::vector<std::size_t>{100000} : parseSizes(o.sizes);
  const MeshFormat format = parseFormat(o.format);
  TempDir tmp(o.tmp);
  tmp.keep = o.keep;
  if (o.compare_formats) return compareFormats(sizes, tmp.path);

  // The binaries as the other benchmarks and scripts find them: $MKP_BIN_DIR, else beside us.
  const char* env_bin = std::getenv("MKP_BIN_DIR");
  const fs::path bin =
      env_bin != nullptr && *env_bin != '\0' ? fs::path(env_bin) : mkp::bench::selfDir();
  if (!fs::exists(bin / "blackboard_server") || !fs::exists(bin / "default_set.json")) {
    fmt::print(stderr,
               "bench_scale: no blackboard_server and default_set.json in {} (build them, or set "
               "MKP_BIN_DIR)\n",
               bin.string());
    return 2;
  }
  const std::size_t agents = agentCount(bin / "default_set.json");
  fmt::print("bench_scale: {} cores, the default agent set ({} agents) from {}, meshes as {}\n",
             sysconf(_SC_NPROCESSORS_ONLN), agents, bin.string(), formatName(format));
  fmt::print(
      "columns: model s = server start to its collision-model line (work s = the line's own "
      "time: hash + build, or hash + map); ready s = to the last agent attached; agent+ ms = "
      "each agent's attach after the model line (min-max); srv/agent MB = peak RSS (VmHWM, "
      "the mapped model and blackboard included; pr. = private RssAnon); sess MB = peak of "
      "the summed PSS of all processes; B/tri = sess MB per triangle\n");
  std::fflush(stdout);

  std::vector<SizeResult> results;
  bool ok = true;
  for (const std::size_t want : sizes) {
    if (g_interrupted) break;
    SizeResult s;
    const fs::path dir = tmp.path / fmt::format("t{}", want);
    fs::create_directories(dir / "cache");
    const std::string mesh_file = fmt::format("tank.{}", formatName(format));
    {
      // Freed before the sessions: bench_scale's own copy is no part of what is measured.
      const auto t0 = Clock::now();
      const mkp::mesh::TriMesh tank = makeTank(want);
      s.make_s = secondsSince(t0);
      s.triangles = tank.triangles.size();
      const auto t1 = Clock::now();
      writeMesh(dir / mesh_file, tank, format);
      s.write_s = secondsSince(t1);
      s.file_mb = fileMb(dir / mesh_file);
    }
    writeScene(dir / "solve.json", fmt::format("scale_{}", want), mesh_file, SceneUse::kSolve);
    writeScene(dir / "contact.json", fmt::format("scale_{}", want), mesh_file, SceneUse::kContact);
    fmt::print(
        "\n== {} triangles asked: a tank of {} triangles, {} {:.1f} MB (made in {:.1f} s, "
        "written in {:.1f} s)\n",
        label(want), s.triangles, formatName(format), s.file_mb, s.make_s, s.write_s);
    std::fflush(stdout);
    for (int k = 0; k < 3 && !g_interrupted; ++k) {
      SessionSpec spec;
      spec.bin = bin;
      spec.scene = dir / (k == 2 ? "contact.json" : "solve.json");
      spec.model_cache = dir / "cache";
      spec.report = dir / fmt::format("{}.report.json", kRunNames[k]);
      // Unique per process, size and run; at most 48 characters.
      spec.session = fmt::format("bscale_{}_{}_{}", getpid(), want, kRunNames[k]);
      spec.max_ticks = k == 2 ? o.contact_ticks : o.max_ticks;
      spec.wall_timeout_s = o.timeout_s;
      spec.startup_timeout_s = std::min(600.0, o.timeout_s);
      s.runs[k] = runSession(spec);
      const std::string problems = problemsOf(s.runs[k], k, agents);
      fmt::print("  {} run: {:.1f} s{}\n", kRunNames[k], s.runs[k].wall_s,
                 problems.empty() ? "" : " -- " + problems);
      if (!problems.empty()) {
        ok = false;
        const auto& log = s.runs[k].log;
        for (std::size_t i = log.size() > 5 ? log.size() - 5 : 0; i < log.size(); ++i) {
          fmt::print("    | {}\n", log[i]);
        }
      }
      std::fflush(stdout);
    }
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir / "cache", ec)) s.cache_mb += fileMb(e.path());
    if (s.runs[0].model_mb >= 0) {
      fmt::print(
          "  collision model {:.1f} MB ({:.0f} bytes a triangle), its cache file(s) {:.1f} MB; "
          "server scene load (start to model line minus the model's own time) {:.2f} s cold, "
          "{:.2f} s warm\n",
          s.runs[0].model_mb, s.runs[0].model_mb * 1e6 / static_cast<double>(s.triangles),
          s.cache_mb, s.runs[0].model_s - s.runs[0].model_work_s,
          s.runs[1].model_s - s.runs[1].model_work_s);
    }
    printSize(s, agents);
    std::fflush(stdout);
    results.push_back(std::move(s));
    if (o.keep) {
      fmt::print("  kept: {} (solve.json, contact.json, the mesh, the caches, the reports)\n",
                 dir.string());
    } else {
      fs::remove_all(dir, ec);  // the mesh and its cached model: GBs at 10 M
    }
  }
  if (g_interrupted) {
    fmt::print(stderr, "bench_scale: interrupted; the sessions were stopped\n");
    return 130;
  }

  fmt::print(
      "\nsummary\n{:>12} {:>10} {:>10} {:>10} {:>10} {:>11} {:>9} {:>9} {:>8} {:>11} {:>7} {:>9}  "
      "{}\n",
      "triangles", "cold s", "warm s", "ready c s", "ready w s", "agent+ ms", "agent MB", "srv MB",
      "sess MB", "B/tri", "contact", "solve s", "solve");
  for (const auto& s : results) {
    const auto j = sizeJson(s, formatName(format));
    const auto& sv = j.contains("solve") ? j["solve"] : nlohmann::json::object();
    fmt::print(
        "{:>12} {:>10.2f} {:>10.2f} {:>10.2f} {:>10.2f} {:>11.0f} {:>9.0f} {:>9.0f} {:>8.0f} "
        "{:>11.0f} {:>7.0f} {:>9.1f}  {}\n",
        s.triangles, s.runs[0].model_s, s.runs[1].model_s, s.runs[0].all_attached_s,
        s.runs[1].all_attached_s, j["agent_ready_after_model_ms_max"].get<double>(),
        j["agent_rss_mb_max"].get<double>(), j["server_rss_mb_max"].get<double>(),
        j["session_pss_mb_max"].get<double>(), j["session_bytes_per_triangle"].get<double>(),
        j.value("contact_ticks_per_s", 0.0), s.runs[0].wall_s,
        sv.empty() ? std::string("-")
                   : fmt::format("{} after {} ticks",
                                 sv.value("solved", false) ? "solved" : sv.value("reason", "?"),
                                 sv.value("ticks", 0)));
  }
  if (!o.json_file.empty()) {
    nlohmann::json doc = nlohmann::json::object();
    if (fs::exists(o.json_file)) {
      std::ifstream in(o.json_file);
      doc = nlohmann::json::parse(in, nullptr, false);
      if (!doc.is_object()) doc = nlohmann::json::object();
    }
    nlohmann::json scale = {
        {"format", formatName(format)},
        {"agents", agents},
        {"cores", sysconf(_SC_NPROCESSORS_ONLN)},
        {"smoke", o.smoke},
        {"note",
         "per size: server start to its collision-model line cold (built) and "
         "warm (mapped from the cache), to all agents attached; agents' attach "
         "after the model line; peak RSS (VmHWM) per process, private = RssAnon; "
         "session = peak summed PSS; contact = ticks/s with the pose held in "
         "the tank's wall; solve = the cold run's whole solve"}};
    for (const auto& s : results)
      scale["sizes"][std::to_string(s.triangles)] = sizeJson(s, formatName(format));
    doc["scale"] = scale;
    std::ofstream(o.json_file) << doc.dump(2) << "\n";
  }
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "bench_scale: server ready (cold and warm model cache), agents ready, resident memory of "
      "every process and of the session, ticks/s in contact and a whole solve, on generated "
      "rooms with one tank of 0.1 to 10 M triangles"};
  app.add_option("--sizes", o.sizes, "Millions of triangles, comma-separated")
      ->capture_default_str();
  app.add_flag("--smoke", o.smoke, "0.1 M only and 100 contact ticks (for ctest)");
  app.add_option("--json", o.json_file, "Merge the figures into this JSON file under \"scale\"");
  app.add_option("--format", o.format, "Mesh file format of the tank: glb, obj or stl")
      ->capture_default_str();
  app.add_option("--max-ticks", o.max_ticks, "Tick budget of the whole solve")
      ->capture_default_str();
  app.add_option("--contact-ticks", o.contact_ticks, "Ticks of the held contact run")
      ->capture_default_str();
  app.add_option("--timeout", o.timeout_s, "Seconds one session may take before it is killed")
      ->check(CLI::Range(1.0, 7200.0))
      ->capture_default_str();
  app.add_option("--tmp", o.tmp,
                 "Folder for the temporary meshes and caches (default $TMPDIR or /tmp)");
  app.add_flag("--keep", o.keep,
               "Keep each size's folder (scenes, mesh, caches, reports) to rerun a session by hand");
  app.add_flag("--compare-formats", o.compare_formats,
               "Time the mesh loader on glb, STL and OBJ at --sizes instead of the sessions");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (o.smoke) o.contact_ticks = std::min<std::uint64_t>(o.contact_ticks, 100);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGHUP, onSignal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return run(o);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "bench_scale: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_scale: {}\n", e.what());
    return 1;
  }
}
