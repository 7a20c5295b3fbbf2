// operator.json: the operator input's configuration (documented in operator_input/README.md).
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "mkp/operator/operator_core.hpp"

namespace mkp::op {

namespace {
using json = nlohmann::json;

struct Reader {
  std::string origin;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ConfigError(fmt::format("{}: {}: {}", origin, where, what));
  }
  void allowOnly(const json& j, const std::string& where,
                 std::initializer_list<const char*> keys) const {
    if (!j.is_object()) fail(where.empty() ? "file" : where, "expected an object");
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& item : j.items()) {
      if (!allowed.count(item.key())) {
        std::string list;
        for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
        fail(where.empty() ? item.key() : where + "." + item.key(),
             "unknown key (allowed here: " + list + ")");
      }
    }
  }
  double number(const json& j, const std::string& where, double lo, double hi,
                bool lo_open = false) const {
    if (!j.is_number()) fail(where, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) {
      fail(where, fmt::format("{} is out of range {}{}, {}]", v, lo_open ? "(" : "[", lo, hi));
    }
    return v;
  }
  bool boolean(const json& j, const std::string& where) const {
    if (!j.is_boolean()) fail(where, "expected true or false");
    return j.get<bool>();
  }
  int integer(const json& j, const std::string& where, int lo, int hi) const {
    if (!j.is_number_integer()) fail(where, "expected an integer");
    const auto v = j.get<long long>();
    if (v < lo || v > hi) fail(where, fmt::format("{} is out of range [{}, {}]", v, lo, hi));
    return static_cast<int>(v);
  }
  Remap remap(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 6) fail(where, "expected an array of 6 axis names");
    Remap r{};
    for (std::size_t i = 0; i < 6; ++i) {
      if (!j[i].is_string()) fail(fmt::format("{}[{}]", where, i), "expected an axis name");
      r[i] = parseAxisSource(j[i].get<std::string>(), fmt::format("{}: {}[{}]", origin, where, i));
    }
    return r;
  }
};

const char* kAxisNames[kAxisCount] = {"tx", "ty", "tz", "rx", "ry", "rz"};
}  // namespace

OperatorConfig parseConfig(const std::string& text, const std::string& origin) {
  Reader rd{origin};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e999): found by fuzzing.
    std::string msg = e.what();
    const auto pos = msg.find("] ");  // drop nlohmann's "[json.exception.parse_error.101] "
    rd.fail("syntax", pos == std::string::npos ? msg : msg.substr(pos + 2));
  }
  OperatorConfig cfg;
  rd.allowOnly(j, "",
               {"frame", "translation_gain", "rotation_gain", "axes", "buttons", "gaze", "devices",
                "spnav", "evdev", "keyboard"});
  if (j.contains("frame")) {
    const auto& f = j["frame"];
    if (!f.is_string() || (f != "world" && f != "manikin"))
      rd.fail("frame", "expected \"world\" or \"manikin\"");
    cfg.frame = f == "world" ? Frame::kWorld : Frame::kManikin;
  }
  if (j.contains("translation_gain"))
    cfg.translation_gain = rd.number(j["translation_gain"], "translation_gain", 0, 100);
  if (j.contains("rotation_gain"))
    cfg.rotation_gain = rd.number(j["rotation_gain"], "rotation_gain", 0, 100);
  if (j.contains("axes")) {
    const auto& a = j["axes"];
    rd.allowOnly(a, "axes", {"tx", "ty", "tz", "rx", "ry", "rz"});
    for (int i = 0; i < kAxisCount; ++i) {
      if (!a.contains(kAxisNames[i])) continue;
      const std::string w = std::string("axes.") + kAxisNames[i];
      const auto& ax = a[kAxisNames[i]];
      rd.allowOnly(ax, w, {"dead_zone", "sensitivity", "invert"});
      auto& s = cfg.axes[static_cast<std::size_t>(i)];
      if (ax.contains("dead_zone"))
        s.dead_zone = rd.number(ax["dead_zone"], w + ".dead_zone", 0, 0.95);
      if (ax.contains("sensitivity"))
        s.sensitivity = rd.number(ax["sensitivity"], w + ".sensitivity", 0, 100, true);
      if (ax.contains("invert")) s.invert = rd.boolean(ax["invert"], w + ".invert");
    }
  }
  if (j.contains("buttons")) {
    const auto& b = j["buttons"];
    rd.allowOnly(b, "buttons", {"waypoint", "pause"});
    if (b.contains("waypoint"))
      cfg.waypoint_button = rd.integer(b["waypoint"], "buttons.waypoint", -1, 255);
    if (b.contains("pause")) cfg.pause_button = rd.integer(b["pause"], "buttons.pause", -1, 255);
  }
  if (j.contains("gaze")) {
    const auto& g = j["gaze"];
    rd.allowOnly(g, "gaze", {"max_distance", "fallback_distance"});
    if (g.contains("max_distance"))
      cfg.gaze_max_distance = rd.number(g["max_distance"], "gaze.max_distance", 0, 1000, true);
    if (g.contains("fallback_distance")) {
      cfg.fallback_distance = rd.number(g["fallback_distance"], "gaze.fallback_distance", 0, 100);
    }
  }
  if (j.contains("devices")) {
    const auto& d = j["devices"];
    rd.allowOnly(d, "devices", {"full_scale", "full_scale_by_device", "rel_idle_s", "reconnect_s"});
    if (d.contains("full_scale"))
      cfg.full_scale = rd.number(d["full_scale"], "devices.full_scale", 0, 1e6, true);
    if (d.contains("rel_idle_s"))
      cfg.rel_idle_s = rd.number(d["rel_idle_s"], "devices.rel_idle_s", 0, 60);
    if (d.contains("reconnect_s"))
      cfg.reconnect_s = rd.number(d["reconnect_s"], "devices.reconnect_s", 0.05, 60);
    if (d.contains("full_scale_by_device")) {
      const auto& m = d["full_scale_by_device"];
      if (!m.is_object())
        rd.fail("devices.full_scale_by_device", "expected an object {\"vvvv:pppp\": full_scale}");
      for (const auto& item : m.items()) {
        const std::string w = "devices.full_scale_by_device." + item.key();
        unsigned v = 0, p = 0;
        char tail = 0;
        if (item.key().size() != 9 ||
            std::sscanf(item.key().c_str(), "%4x:%4x%c", &v, &p, &tail) != 2) {
          rd.fail(w, "the key must be a USB id \"vvvv:pppp\" (hex)");
        }
        cfg.full_scale_by_device[fmt::format("{:04x}:{:04x}", v, p)] =
            rd.number(item.value(), w, 0, 1e6, true);
      }
    }
  }
  for (const char* src : {"spnav", "evdev"}) {
    if (!j.contains(src)) continue;
    const auto& s = j[src];
    rd.allowOnly(s, src, {"remap"});
    if (s.contains("remap"))
      (std::string(src) == "spnav" ? cfg.spnav_remap : cfg.evdev_remap) =
          rd.remap(s["remap"], std::string(src) + ".remap");
  }
  if (j.contains("keyboard")) {
    const auto& k = j["keyboard"];
    rd.allowOnly(k, "keyboard", {"hold_s", "level"});
    if (k.contains("hold_s"))
      cfg.keyboard_hold_s = rd.number(k["hold_s"], "keyboard.hold_s", 0.01, 10);
    if (k.contains("level"))
      cfg.keyboard_level = rd.number(k["level"], "keyboard.level", 0, 1, true);
  }
  return cfg;
}

OperatorConfig loadConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": file: cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseConfig(ss.str(), path);
}

}  // namespace mkp::op
