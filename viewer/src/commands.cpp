#include "mkp/viewer/commands.hpp"

#include <cmath>

#include "mkp/control/control.hpp"

namespace mkp::viewer {

using nlohmann::json;
using K = bb::CommandKind;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::optional<double> number(const json& r, const char* key) {
  const auto it = r.find(key);
  if (it == r.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::string> text(const json& r, const char* key) {
  const auto it = r.find(key);
  if (it == r.end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

}  // namespace

std::variant<bb::Command, std::string> commandFromJson(const json& r) {
  if (!r.is_object()) return std::string("request must be a JSON object");
  const auto op = text(r, "op");
  if (!op) return std::string("request has no string 'op'");
  const auto name = text(r, "agent");
  auto needAgent = [&]() -> std::optional<std::string> {
    if (!name || name->empty()) return "'" + *op + "' needs a string 'agent'";
    if (name->size() >= bb::kNameLen) return "agent name '" + *name + "' is too long";
    return std::nullopt;
  };
  auto needNumber = [&](const char* key) -> std::variant<double, std::string> {
    const auto v = number(r, key);
    if (!v) return "'" + *op + "' needs a finite number '" + key + "'";
    return *v;
  };
  if (*op == "pause" || *op == "resume") {
    if (auto e = needAgent()) return *e;
    return control::makeCommand(*op == "pause" ? K::kPause : K::kResume, *name);
  }
  if (*op == "pause_all" || *op == "resume_all") {
    const auto except = text(r, "except").value_or("");
    if (except.size() >= bb::kNameLen)
      return std::string("agent name '" + except + "' is too long");
    return control::makeCommand(*op == "pause_all" ? K::kPauseAll : K::kResumeAll, except);
  }
  if (*op == "rate") {
    if (auto e = needAgent()) return *e;
    auto v = needNumber("rate");
    if (auto* e = std::get_if<std::string>(&v)) return *e;
    const double rate = std::get<double>(v);
    if (rate != std::floor(rate)) return std::string("rate must be an integer from 1 to 1000000");
    return control::makeCommand(K::kRate, *name, {rate});
  }
  if (*op == "delta_pos") {
    auto v = needNumber("value");
    if (auto* e = std::get_if<std::string>(&v)) return *e;
    return control::makeCommand(K::kDeltaPos, {}, {std::get<double>(v)});
  }
  if (*op == "delta_or") {
    auto v = needNumber("deg");
    if (auto* e = std::get_if<std::string>(&v)) return *e;
    // Divide first: deg * pi overflows to inf for a finite 1e308 (found by fuzz/fuzz_control.cpp).
    return control::makeCommand(K::kDeltaOr, {}, {std::get<double>(v) / 180.0 * kPi});
  }
  if (*op == "waypoint_add") {
    auto x = needNumber("x");
    if (auto* e = std::get_if<std::string>(&x)) return *e;
    auto y = needNumber("y");
    if (auto* e = std::get_if<std::string>(&y)) return *e;
    return control::makeCommand(K::kWaypointAdd, {}, {std::get<double>(x), std::get<double>(y)});
  }
  if (*op == "waypoint_clear") return control::makeCommand(K::kWaypointClear);
  if (*op == "target") {
    double xyz[3];
    const char* keys[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      auto v = needNumber(keys[k]);
      if (auto* e = std::get_if<std::string>(&v)) return *e;
      xyz[k] = std::get<double>(v);
    }
    return control::makeCommand(K::kTarget, {}, {xyz[0], xyz[1], xyz[2]});
  }
  return "unknown op '" + *op + "'";
}

CommandExecutor::CommandExecutor(std::string session, double timeout_s)
    : session_(std::move(session)), timeout_s_(timeout_s) {}

json CommandExecutor::execute(const json& request) {
  json reply = {{"type", "result"}, {"ok", false}};
  if (request.is_object()) {
    if (const auto it = request.find("id"); it != request.end()) reply["id"] = *it;
    if (const auto it = request.find("op"); it != request.end()) reply["op"] = *it;
  }
  const auto cmd = commandFromJson(request);
  if (const auto* e = std::get_if<std::string>(&cmd)) {
    reply["message"] = *e;
    return reply;
  }
  try {
    // Reopen when there is no board yet or its server is gone (a new one may run the session).
    if (!board_ || !board_->serverAlive(2'000'000'000ULL)) {
      board_.reset();
      board_.emplace(bb::ClientBlackboard::open(session_));
      if (!board_->serverAlive(2'000'000'000ULL)) {
        board_.reset();
        reply["message"] = "session '" + session_ + "': its server is gone";
        return reply;
      }
    }
    const auto res = control::send(*board_, std::get<bb::Command>(cmd), timeout_s_);
    reply["ok"] = res.ok;
    reply["message"] = res.message;
  } catch (const std::exception& e) {
    board_.reset();
    reply["message"] = e.what();
  }
  return reply;
}

}  // namespace mkp::viewer
