#include "mkp/operator/event_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace mkp::op {

namespace {
using json = nlohmann::json;

/// Parses one line; returns an empty string and fills `e` when valid, else the problem.
std::string parseLine(const std::string& line, DeviceEvent& e, std::string& note) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::parse_error&) {
    return "not a JSON object";
  } catch (const json::out_of_range&) {  // a number beyond a double (1e999): found by fuzzing
    return "a number is out of range (beyond a double)";
  }
  if (!j.is_object()) return "not a JSON object";
  if (!j.contains("t") || !j["t"].is_number()) return "missing or non-numeric \"t\"";
  e.t = j["t"].get<double>();
  if (!std::isfinite(e.t) || e.t < 0)
    return fmt::format("\"t\" must be a finite number >= 0, got {}", j["t"].dump());
  if (!j.contains("type") || !j["type"].is_string())
    return "missing \"type\" (\"motion\" or \"button\")";
  const std::string type = j["type"].get<std::string>();
  for (const auto& item : j.items()) {
    const auto& k = item.key();
    const bool known = k == "t" || k == "type" || (type == "motion" && k == "axes") ||
                       (type == "button" && (k == "button" || k == "pressed"));
    if (!known) return fmt::format("unknown key \"{}\" for a {} event", k, type);
  }
  if (type == "motion") {
    e.type = DeviceEvent::Type::kMotion;
    if (!j.contains("axes") || !j["axes"].is_array() || j["axes"].size() != 6) {
      return "\"axes\" must be an array of 6 numbers [tx, ty, tz, rx, ry, rz]";
    }
    bool clamped = false;
    for (std::size_t i = 0; i < 6; ++i) {
      const auto& v = j["axes"][i];
      if (!v.is_number()) return fmt::format("axes[{}] is not a number: {}", i, v.dump());
      const double x = v.get<double>();
      if (!std::isfinite(x)) return fmt::format("axes[{}] is not finite", i);
      if (x < -1.0 || x > 1.0) clamped = true;
      e.axes[i] = std::clamp(x, -1.0, 1.0);
    }
    if (clamped) note = "axis values beyond [-1, 1] clamped";
    return {};
  }
  if (type == "button") {
    e.type = DeviceEvent::Type::kButton;
    if (!j.contains("button") || !j["button"].is_number_integer())
      return "\"button\" must be an integer";
    const auto b = j["button"].get<long long>();
    if (b < 0 || b > 255) return fmt::format("button {} is out of range [0, 255]", b);
    e.button = static_cast<int>(b);
    if (!j.contains("pressed") || !j["pressed"].is_boolean())
      return "\"pressed\" must be true or false";
    e.pressed = j["pressed"].get<bool>();
    return {};
  }
  return fmt::format("unknown type \"{}\" (expected \"motion\" or \"button\")", type);
}
}  // namespace

EventLog parseEventLog(std::istream& in, const std::string& origin) {
  EventLog log;
  std::string line;
  int number = 0;
  double last_t = 0;
  while (std::getline(in, line)) {
    ++number;
    const bool has_newline = !in.eof();
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    DeviceEvent e;
    std::string note;
    const std::string problem = parseLine(line, e, note);
    if (!problem.empty()) {
      log.warnings.push_back(
          has_newline ? fmt::format("{}:{}: {}; line skipped", origin, number, problem)
                      : fmt::format("{}:{}: truncated last line (no newline, {}); ignored", origin,
                                    number, problem));
      continue;
    }
    if (!note.empty()) log.warnings.push_back(fmt::format("{}:{}: {}", origin, number, note));
    if (e.t < last_t) {
      log.warnings.push_back(fmt::format("{}:{}: t = {} goes back in time; played at t = {}",
                                         origin, number, e.t, last_t));
      e.t = last_t;
    }
    last_t = e.t;
    log.events.push_back(e);
  }
  return log;
}

EventLog loadEventLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the replay file");
  return parseEventLog(in, path);
}

std::string formatEvent(const DeviceEvent& e) {
  if (e.type == DeviceEvent::Type::kButton) {
    return fmt::format("{{\"t\":{:.6f},\"type\":\"button\",\"button\":{},\"pressed\":{}}}", e.t,
                       e.button, e.pressed);
  }
  return fmt::format(
      "{{\"t\":{:.6f},\"type\":\"motion\",\"axes\":[{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}]}}",
      e.t, e.axes[0], e.axes[1], e.axes[2], e.axes[3], e.axes[4], e.axes[5]);
}

EventRecorder::EventRecorder(const std::string& path) : f_(std::fopen(path.c_str(), "w")) {
  if (!f_) throw std::runtime_error(path + ": cannot create the record file");
}

EventRecorder::~EventRecorder() {
  if (f_) std::fclose(f_);
}

void EventRecorder::write(const DeviceEvent& e) {
  std::lock_guard lock(mu_);
  fmt::print(f_, "{}\n", formatEvent(e));
  std::fflush(f_);
}

}  // namespace mkp::op
