// Study file reader, on the strict JSON reader of every file format (common/json_reader): a key
// given twice, an unknown key, a wrong type or a value out of range is one line
// "<file>: <JSON path>: <problem>"; a syntax error names the line and column. Manikins are checked
// by the scene format's own rules (scene::readManikin).

#include "mkp/study/study_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"

namespace mkp::study {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::uint64_t kDefaultMaxTicks = 20000;  // as scripts/solve.sh
constexpr std::uint64_t kMaxMaxTicks = 100000000;
constexpr double kMinStartupTimeout = 0.1, kMaxStartupTimeout = 600;  // the server's range
constexpr std::size_t kMaxNameLength = 64;

using json_reader::child;
using json_reader::element;

[[noreturn]] void raiseStudyError(const std::string& message) { throw StudyError(message); }

class Reader : public json_reader::Reader {
 public:
  explicit Reader(fs::path file)
      : json_reader::Reader(file.string(), raiseStudyError), file_(std::move(file)) {}

  std::string name(const json& v, const std::string& path) const {
    std::string n = string(v, path);
    if (!validName(n)) {
      fail(path, fmt::format("name '{}' is invalid: use 1 to {} characters among A-Z a-z 0-9 _ . - "
                             "(it names a directory)",
                             n, kMaxNameLength));
    }
    return n;
  }
  fs::path file(const json& v, const std::string& path, const char* what) const {
    const std::string s = string(v, path);
    if (s.empty()) fail(path, fmt::format("{} path is empty", what));
    fs::path p = s;
    if (p.is_relative()) p = file_.parent_path() / p;  // relative to the study file
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) fail(path, fmt::format("{} file '{}' not found", what, s));
    return p;
  }

  /// The target to see of a study target: xyz, part and radius, into t and its overrides.
  void seeTarget(const json& v, const std::string& path, const scene::Scene& sc, Target& t) const {
    std::optional<std::size_t> part;
    if (const json* p = optional(v, "part")) {
      const std::string pp = child(path, "part");
      const std::string want = string(*p, pp);
      if (want.empty()) fail(pp, "part name is empty");
      const auto matched = scene::partsNamed(sc.obstacles, want);
      if (matched.empty()) fail(pp, fmt::format("'{}' names no obstacle of the scene", want));
      if (matched.size() > 1) {
        fail(pp, fmt::format("'{}' matches {} obstacles (first '{}' and '{}'): name one", want,
                             matched.size(), sc.obstacles[matched[0]].name,
                             sc.obstacles[matched[1]].name));
      }
      part = matched[0];
      t.part = sc.obstacles[*part].name;
    }
    if (!part || optional(v, "xyz")) {
      const std::string xp = child(path, "xyz");
      const json& xyz = numbers(required(v, "xyz", path), xp, 3);
      for (std::size_t i = 0; i < 3; ++i) t.xyz[i] = xyz[i].get<double>();
    } else {
      const scene::PartTarget at = scene::targetOnPart(sc.obstacles, *part);
      if (!at.found) {
        fail(child(path, "part"),
             fmt::format("no face of part '{}' is seen from open space: give xyz", t.part));
      }
      for (int i = 0; i < 3; ++i) t.xyz[i] = at.p_W[i];
    }
    t.overrides["target"]["xyz"] = {t.xyz[0], t.xyz[1], t.xyz[2]};
    // The job's scene names the same part (jobScene drops the scene target's own).
    if (part) t.overrides["target"]["part"] = t.part;
    if (const json* r = optional(v, "radius")) {
      t.overrides["target"]["radius"] = positive(*r, child(path, "radius"));
    } else if (part) {
      t.overrides["target"]["radius"] = scene::partTargetRadius(sc.obstacles[*part]);
    }
  }

  /// A study target; `part` names an obstacle of `sc` as the scene's target.part does (one
  /// rule: scene::partsNamed, targetOnPart, partTargetRadius), resolved here so that every job
  /// gets the same point and radius. `reach` is the scene format's (scene::readReach), resolved
  /// here too; with a reach, xyz and part are needed only for a target to see as well.
  Target target(const json& v, const std::string& path, const scene::Scene& sc) const {
    object(v, path, {"name", "xyz", "radius", "standing_distance", "part", "reach"});
    Target t;
    t.name = name(required(v, "name", path), child(path, "name"));
    const json* reach = optional(v, "reach");
    t.see_target = !reach || optional(v, "xyz") || optional(v, "part");
    if (reach) {
      const scene::ReachTask task =
          scene::readReach(*this, *reach, child(path, "reach"), sc.obstacles);
      t.has_reach = true;
      t.overrides["reach"] = scene::reachJson(task);
      if (!t.see_target) {
        // As the scene loader: the reach point is the point of interest of a reach alone.
        for (int i = 0; i < 3; ++i) t.xyz[i] = task.xyz_W[i];
        if (optional(v, "radius")) {
          fail(child(path, "radius"),
               "a radius is for a target to see: give xyz or part too, or leave it out");
        }
      }
    }
    if (t.see_target) seeTarget(v, path, sc, t);
    if (const json* s = optional(v, "standing_distance")) {
      const double d = number(*s, child(path, "standing_distance"));
      if (d < 0) fail(child(path, "standing_distance"), fmt::format("must be >= 0, got {}", d));
      t.overrides["task"]["standing_distance"] = d;
    }
    return t;
  }

  /// The scene format's manikin fields, checked with the scene reader's rules (scenes/README.md).
  Manikin manikin(const json& v, const std::string& path, double scene_stature) const {
    object(v, path, {"name", "stature", "start", "head_limits_deg"});
    Manikin m;
    m.name = name(required(v, "name", path), child(path, "name"));
    scene::ManikinParams base;
    base.stature = scene_stature;
    const scene::ManikinParams checked = scene::readManikin(*this, v, path, base, /*named=*/true);
    m.stature = checked.stature;
    m.fields = json::object();
    for (const char* key : {"stature", "start", "head_limits_deg"}) {
      if (const json* f = optional(v, key)) m.fields[key] = *f;
    }
    return m;
  }

  Study load() const {
    const json root = parseFile(file_, "study");
    object(root, "",
           {"name", "description", "scene", "targets", "manikins", "agents", "max_ticks",
            "startup_timeout_s"});
    Study st;
    st.source = file_;
    st.name = optional(root, "name") ? string(root["name"], "name") : file_.stem().string();
    if (st.name.empty()) fail("name", "name is empty");
    if (const json* d = optional(root, "description")) st.description = string(*d, "description");
    st.scene = file(required(root, "scene", ""), "scene", "scene");
    if (const json* a = optional(root, "agents")) st.agents = file(*a, "agents", "agent-set");
    if (const json* m = optional(root, "max_ticks")) {
      st.max_ticks = static_cast<std::uint64_t>(integer(*m, "max_ticks", 1, kMaxMaxTicks));
    } else {
      st.max_ticks = kDefaultMaxTicks;
    }
    if (const json* t = optional(root, "startup_timeout_s")) {
      st.startup_timeout_s = number(*t, "startup_timeout_s");
      if (!(st.startup_timeout_s >= kMinStartupTimeout &&
            st.startup_timeout_s <= kMaxStartupTimeout)) {
        fail("startup_timeout_s", fmt::format("must be in [{}, {}] s, got {}", kMinStartupTimeout,
                                              kMaxStartupTimeout, st.startup_timeout_s));
      }
    }

    // The scene must be good on its own; its error line (file, path, problem) is passed on.
    scene::Scene scene;
    try {
      scene = scene::loadScene(st.scene);
    } catch (const scene::SceneError& e) {
      fail("scene", e.what());
    }
    {
      std::ifstream in(st.scene);
      st.scene_json = json::parse(in);  // already known to be valid
    }
    for (auto& ob : st.scene_json["obstacles"]) {
      if (ob.contains("mesh")) {
        fs::path p = ob["mesh"].get<std::string>();
        if (p.is_relative()) ob["mesh"] = (st.scene.parent_path() / p).lexically_normal().string();
      }
    }

    const json& targets = array(required(root, "targets", ""), "targets");
    if (targets.empty()) fail("targets", "at least one target is required");
    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const std::string p = element("targets", i);
      Target t = target(targets[i], p, scene);
      const auto [it, fresh] = seen.emplace(t.name, i);
      if (!fresh) {
        fail(child(p, "name"),
             fmt::format("duplicate target name '{}' (also targets[{}])", t.name, it->second));
      }
      st.targets.push_back(std::move(t));
    }

    if (const json* ms = optional(root, "manikins")) {
      array(*ms, "manikins");
      if (ms->empty()) fail("manikins", "at least one manikin is required (or leave the key out)");
      seen.clear();
      for (std::size_t i = 0; i < ms->size(); ++i) {
        const std::string p = element("manikins", i);
        Manikin m = manikin((*ms)[i], p, scene.manikin.stature);
        const auto [it, fresh] = seen.emplace(m.name, i);
        if (!fresh) {
          fail(child(p, "name"),
               fmt::format("duplicate manikin name '{}' (also manikins[{}])", m.name, it->second));
        }
        st.manikins.push_back(std::move(m));
      }
    } else {
      st.manikins = defaultFamily();
    }
    return st;
  }

 private:
  fs::path file_;
};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

bool validName(const std::string& name) {
  return !name.empty() && name.size() <= kMaxNameLength && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                  c == '_' || c == '.' || c == '-';
         });
}

std::vector<Manikin> defaultFamily() {
  // Statures of the U.S. Army's ANSUR II survey (2012), computed from its public data set:
  // C. C. Gordon et al., "2012 Anthropometric Survey of U.S. Army Personnel: Methods and Summary
  // Statistics", Technical Report NATICK/TR-15/007, U.S. Army Natick Soldier RD&E Center, 2014
  // (measurement "stature"; 1,986 women, 4,082 men). Women P5 1525 mm, P50 1626 mm; men P50
  // 1755 mm, P95 1870 mm: from a small woman to a tall man, as a posturing engine poses them.
  // Only the stature changes; start pose and head limits are the scene's.
  std::vector<Manikin> family;
  for (const auto& [name, stature] : {std::pair{"F5", 1.525}, std::pair{"F50", 1.626},
                                      std::pair{"M50", 1.755}, std::pair{"M95", 1.870}}) {
    family.push_back({name, stature, json{{"stature", stature}}});
  }
  return family;
}

Study loadStudy(const std::filesystem::path& path) {
  return Reader(std::filesystem::absolute(path).lexically_normal()).load();
}

json jobScene(const Study& study, std::size_t t, std::size_t m) {
  json scene = study.scene_json;
  // The part the scene's target lies on is not where a study target lies: the job's scene names
  // the study target's own part, or none, and so does its report.
  if (scene.contains("target") && scene["target"].is_object()) scene["target"].erase("part");
  // The study target is the job's whole task: a reach only when it asks for one, a target to see
  // only when it gives one.
  const Target& target = study.targets.at(t);
  scene.erase("reach");
  if (!target.see_target) scene.erase("target");
  scene.merge_patch(target.overrides);
  // Per manikin key: a study's "start" or "head_limits_deg" replaces the keys it gives and keeps
  // the scene's others (JSON merge patch), so a family can share the scene's start pose.
  json patch;
  patch["manikin"] = study.manikins.at(m).fields;
  scene.merge_patch(patch);
  return scene;
}

std::string fingerprint(const Study& study) {
  json j;
  j["scene"] = study.scene_json;
  j["agents"] = study.agents.string();
  j["max_ticks"] = study.max_ticks;
  for (const auto& t : study.targets) j["targets"].push_back({t.name, t.overrides});
  for (const auto& m : study.manikins) j["manikins"].push_back({m.name, m.fields});
  return fmt::format("{:016x}", fnv1a(j.dump()));
}

}  // namespace mkp::study
