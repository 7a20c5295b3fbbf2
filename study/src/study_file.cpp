// Study file reader. Strictness follows common/scene (scene.cpp): a key given twice, an unknown
// key, a wrong type or a value out of range is one line "<file>: <JSON path>: <problem>"; a syntax
// error names the line and column. It is kept in its own unit (not shared with the scene reader
// yet) so the two JSON readers can later be unified in one place.

#include "mkp/study/study_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

#include "mkp/scene/scene.hpp"

namespace mkp::study {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Stature range the scene format accepts (common/scene: kMinStature, kMaxStature).
constexpr double kMinStature = 1.0, kMaxStature = 2.3;
constexpr std::uint64_t kDefaultMaxTicks = 20000;  // as scripts/solve.sh
constexpr std::uint64_t kMaxMaxTicks = 100000000;
constexpr std::size_t kMaxNameLength = 64;

struct DuplicateKey {
  std::string path;
};

std::string oneLine(std::string text) {
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

class Reader {
 public:
  explicit Reader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw StudyError(oneLine(fmt::format("{}: {}: {}", file_.string(), where, problem)));
  }
  static std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string element(const std::string& path, std::size_t i) {
    return fmt::format("{}[{}]", path, i);
  }

  /// Parses the whole file, reporting a repeated key at its JSON path and a syntax error at its
  /// line and column (the scene reader's approach).
  json parse() const {
    std::error_code ec;
    if (!fs::exists(file_, ec)) fail("file", "study file not found");
    if (!fs::is_regular_file(file_, ec)) fail("file", "not a regular file");
    std::ifstream in(file_, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    if (!in.good() && !in.eof()) fail("file", "cannot read study file");
    const std::string text = buffer.str();
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) fail("file", "study file is empty");

    struct Frame {
      bool array = false;
      std::size_t next_index = 0;
      std::string key;
      std::set<std::string> keys;
    };
    std::vector<Frame> frames;
    auto pathOf = [&frames](std::size_t depth) {
      std::string path;
      for (std::size_t i = 0; i < depth; ++i) {
        path =
            frames[i].array ? element(path, frames[i].next_index - 1) : child(path, frames[i].key);
      }
      return path;
    };
    auto enterValue = [&frames]() {
      if (!frames.empty() && frames.back().array) ++frames.back().next_index;
    };
    const json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
      switch (event) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
          enterValue();
          frames.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
          break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
          if (!frames.empty()) frames.pop_back();
          break;
        case json::parse_event_t::key: {
          Frame& top = frames.back();
          top.key = parsed.get_ref<const std::string&>();
          if (!top.keys.insert(top.key).second) throw DuplicateKey{pathOf(frames.size())};
          break;
        }
        case json::parse_event_t::value:
          enterValue();
          break;
      }
      return true;
    };
    try {
      return json::parse(text, callback);
    } catch (const DuplicateKey& d) {
      fail(d.path, "duplicate key");
    } catch (const json::parse_error& e) {
      const std::size_t stop = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
      std::size_t line = 1, column = 1;
      for (std::size_t i = 0; i < stop; ++i) {
        if (text[i] == '\n') {
          ++line;
          column = 1;
        } else {
          ++column;
        }
      }
      std::string why = e.what();
      const auto colon = why.find(": ");
      if (colon != std::string::npos) why = why.substr(colon + 2);
      fail(fmt::format("line {}, column {}", line, column), "JSON syntax error: " + why);
    } catch (const json::out_of_range& e) {
      std::string path = pathOf(frames.empty() ? 0 : frames.size() - 1);
      if (!frames.empty()) {
        const Frame& top = frames.back();
        path = top.array ? element(path, top.next_index) : child(path, top.key);
      }
      fail(path.empty() ? "(top level)" : path, "number is not finite");
    }
  }

  void object(const json& v, const std::string& path) const {
    if (!v.is_object()) {
      fail(path.empty() ? "(top level)" : path,
           fmt::format("expected an object, got {}", v.type_name()));
    }
  }
  void allowKeys(const json& obj, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    for (const auto& item : obj.items()) {
      if (std::none_of(allowed.begin(), allowed.end(),
                       [&](const char* a) { return item.key() == a; })) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(child(path, item.key()), fmt::format("unknown key (allowed here: {})", list));
      }
    }
  }
  const json& required(const json& obj, const char* key, const std::string& path) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(child(path, key), "missing required field");
    return *it;
  }
  static const json* optional(const json& obj, const char* key) {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, fmt::format("expected a number, got {}", v.type_name()));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "number is not finite");
    return x;
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, fmt::format("expected a string, got {}", v.type_name()));
    return v.get<std::string>();
  }
  const json& array(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, fmt::format("expected an array, got {}", v.type_name()));
    return v;
  }
  std::string name(const json& v, const std::string& path) const {
    const std::string n = string(v, path);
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

  Target target(const json& v, const std::string& path) const {
    object(v, path);
    allowKeys(v, path, {"name", "xyz", "radius", "standing_distance"});
    Target t;
    t.name = name(required(v, "name", path), child(path, "name"));
    const std::string xp = child(path, "xyz");
    const json& xyz = array(required(v, "xyz", path), xp);
    if (xyz.size() != 3) {
      fail(xp, fmt::format("expected an array of 3 numbers, got {} elements", xyz.size()));
    }
    for (std::size_t i = 0; i < 3; ++i) t.xyz[i] = number(xyz[i], element(xp, i));
    t.overrides["target"]["xyz"] = {t.xyz[0], t.xyz[1], t.xyz[2]};
    if (const json* r = optional(v, "radius")) {
      const double radius = number(*r, child(path, "radius"));
      if (!(radius > 0)) fail(child(path, "radius"), fmt::format("must be > 0, got {}", radius));
      t.overrides["target"]["radius"] = radius;
    }
    if (const json* s = optional(v, "standing_distance")) {
      const double d = number(*s, child(path, "standing_distance"));
      if (d < 0) fail(child(path, "standing_distance"), fmt::format("must be >= 0, got {}", d));
      t.overrides["task"]["standing_distance"] = d;
    }
    return t;
  }

  void headLimit(const json& v, const std::string& path) const {
    const json& mm = array(v, path);
    if (mm.size() != 2) {
      fail(path, fmt::format("expected an array of 2 numbers, got {} elements", mm.size()));
    }
    double lim[2];
    for (std::size_t i = 0; i < 2; ++i) {
      lim[i] = number(mm[i], element(path, i));
      if (lim[i] < -180 || lim[i] > 180) {
        fail(element(path, i), fmt::format("must be in [-180, 180] deg, got {}", lim[i]));
      }
    }
    if (lim[0] > lim[1]) fail(path, fmt::format("min {} > max {}", lim[0], lim[1]));
  }

  /// The scene format's manikin fields, checked with the scene reader's rules (scenes/README.md).
  Manikin manikin(const json& v, const std::string& path, double scene_stature) const {
    object(v, path);
    allowKeys(v, path, {"name", "stature", "start", "head_limits_deg"});
    Manikin m;
    m.name = name(required(v, "name", path), child(path, "name"));
    m.stature = scene_stature;
    m.fields = json::object();
    if (const json* s = optional(v, "stature")) {
      m.stature = number(*s, child(path, "stature"));
      if (m.stature < kMinStature || m.stature > kMaxStature) {
        fail(child(path, "stature"),
             fmt::format("must be in [{}, {}] m, got {}", kMinStature, kMaxStature, m.stature));
      }
      m.fields["stature"] = m.stature;
    }
    if (const json* s = optional(v, "start")) {
      const std::string sp = child(path, "start");
      object(*s, sp);
      allowKeys(*s, sp, {"x", "y", "theta_deg", "z"});
      for (const auto& item : s->items()) number(item.value(), child(sp, item.key()));
      m.fields["start"] = *s;
    }
    if (const json* h = optional(v, "head_limits_deg")) {
      const std::string hp = child(path, "head_limits_deg");
      object(*h, hp);
      allowKeys(*h, hp, {"alpha", "beta", "theta"});
      for (const auto& item : h->items()) headLimit(item.value(), child(hp, item.key()));
      m.fields["head_limits_deg"] = *h;
    }
    return m;
  }

  Study load() const {
    const json root = parse();
    object(root, "");
    allowKeys(root, "",
              {"name", "description", "scene", "targets", "manikins", "agents", "max_ticks"});
    Study st;
    st.source = file_;
    st.name = optional(root, "name") ? string(root["name"], "name") : file_.stem().string();
    if (st.name.empty()) fail("name", "name is empty");
    if (const json* d = optional(root, "description")) st.description = string(*d, "description");
    st.scene = file(required(root, "scene", ""), "scene", "scene");
    if (const json* a = optional(root, "agents")) st.agents = file(*a, "agents", "agent-set");
    if (const json* m = optional(root, "max_ticks")) {
      const double x = number(*m, "max_ticks");
      if (x != std::floor(x) || x < 1 || x > static_cast<double>(kMaxMaxTicks)) {
        fail("max_ticks", fmt::format("expected an integer from 1 to {}, got {}", kMaxMaxTicks, x));
      }
      st.max_ticks = static_cast<std::uint64_t>(x);
    } else {
      st.max_ticks = kDefaultMaxTicks;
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
      Target t = target(targets[i], p);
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
  scene.merge_patch(study.targets.at(t).overrides);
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
