// bbctl: live control of a running session (the command-line side of the master agent window).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/control/control.hpp"
#include "mkp/state_json/state_json.hpp"

namespace bb = mkp::bb;
using nlohmann::json;

namespace {

/// The server's solve predicate, as it publishes it.
json solveJson(const bb::StateHeader& h) {
  const auto kind = static_cast<bb::SolveKind>(h.solve_kind);
  const char* name = kind == bb::SolveKind::kTask    ? "task"
                     : kind == bb::SolveKind::kStill ? "still"
                                                     : "none";
  json j = {{"kind", name}};
  if (kind != bb::SolveKind::kNone) j["still_ticks"] = h.solve_still_ticks;
  return j;
}

/// The state in the one JSON form (mkp::state_json), with the session's own fields.
json statusJson(const bb::ClientBlackboard& board) {
  const bb::DynamicState s = board.snapshot();
  const auto& h = board.state();
  json j = mkp::state_json::state(s);
  j.update(
      {{"session", board.session()},
       {"server_pid", h.server_pid},
       {"mode", h.mode == 0 ? "lockstep" : "realtime"},
       {"status", bb::toString(static_cast<bb::RunStatus>(bb::atomicRef(h.run_status).load()))},
       {"scene", std::string(bb::fixedString(h.scene.name))},
       {"solve", solveJson(h)}});
  return j;
}

/// A bad value on the command line: one line naming it and the valid range, exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

double number(const std::string& text, const std::string& what) {
  double v = 0;
  const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw UsageError(fmt::format("{} must be a number, got '{}'", what, text));
  }
  return v;
}

int rateOf(const std::string& text) {
  long long v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end || v < 1 || v > 1000000) {
    throw UsageError(fmt::format("rate must be an integer from 1 to 1000000, got '{}'", text));
  }
  return static_cast<int>(v);
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{
      "bbctl: inspect and steer a running blackboard session. Changes take effect at the next "
      "tick."};
  app.require_subcommand(1);
  std::string session;
  bool as_json = false;
  double timeout = 3.0;
  app.add_option("--session", session, "Session name")->required();
  auto* timeout_opt =
      app.add_option("--timeout", timeout,
                     "Seconds to wait for the server's answer (default 3; swap: until the server "
                     "answers)")
          ->check(CLI::PositiveNumber);

  // Values are read as text and converted here, so that a bad one gets one line with its range.
  std::string agent, which, binary, value, x, y, z, rate;
  auto* status = app.add_subcommand("status", "Tick, pose, head, cone, target, run status");
  auto* agents = app.add_subcommand("agents", "The registry: one row per agent");
  for (auto* sc : {status, agents}) sc->add_flag("--json", as_json, "Print as JSON");
  auto* pause =
      app.add_subcommand("pause", "Pause an agent (SIGSTOP; the server stops waiting for it)");
  pause->add_option("agent", agent)->required();
  auto* resume = app.add_subcommand("resume", "Resume a paused agent (SIGCONT)");
  resume->add_option("agent", agent)->required();
  auto* pause_all = app.add_subcommand("pause-all", "Pause every agent except --except");
  auto* resume_all = app.add_subcommand("resume-all", "Resume every agent except --except");
  for (auto* sc : {pause_all, resume_all}) sc->add_option("--except", agent, "Agent left as it is");
  auto* rate_cmd =
      app.add_subcommand("rate", "Set an agent's rate of activity λ (acts when tick mod λ = 0)");
  rate_cmd->add_option("agent", agent)->required();
  rate_cmd->add_option("rate", rate)->required();
  auto* delta = app.add_subcommand("delta", "Set Δ_pos (metres) or Δ_or (degrees)");
  delta->add_option("which", which, "pos or or")->required();
  delta->add_option("value", value)->required();
  auto* target = app.add_subcommand("target", "Move the target to X Y Z (metres)");
  target->add_option("x", x)->required();
  target->add_option("y", y)->required();
  target->add_option("z", z)->required();
  auto* waypoint = app.add_subcommand("waypoint", "Intermediate targets on the floor");
  waypoint->require_subcommand(1);
  auto* wp_add = waypoint->add_subcommand("add", "Append an intermediate target X Y");
  wp_add->add_option("x", x)->required();
  wp_add->add_option("y", y)->required();
  auto* wp_clear = waypoint->add_subcommand("clear", "Remove every intermediate target");
  auto* swap =
      app.add_subcommand("swap", "Start BINARY for AGENT's slot and hand over at a tick boundary");
  swap->add_option("agent", agent)->required();
  swap->add_option("binary", binary)->required();
  auto* stop = app.add_subcommand("stop", "End the run: report, agents stopped, segments removed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    fmt::print(stderr, "bbctl: {} (see bbctl --help)\n", e.what());
    return 2;
  }

  const bool timeout_given = timeout_opt->count() > 0;
  try {
    if (delta->parsed() && which != "pos" && which != "or")
      throw UsageError(fmt::format("delta takes pos or or, got '{}'", which));
    // Every value is checked before the session is touched.
    using K = bb::CommandKind;
    bb::Command cmd{};
    double wait_s = timeout;
    if (pause->parsed()) cmd = mkp::control::makeCommand(K::kPause, agent);
    if (resume->parsed()) cmd = mkp::control::makeCommand(K::kResume, agent);
    if (pause_all->parsed()) cmd = mkp::control::makeCommand(K::kPauseAll, agent);
    if (resume_all->parsed()) cmd = mkp::control::makeCommand(K::kResumeAll, agent);
    if (rate_cmd->parsed())
      cmd = mkp::control::makeCommand(K::kRate, agent, {static_cast<double>(rateOf(rate))});
    if (delta->parsed()) {
      const double v = number(value, "delta " + which);
      if (!std::isfinite(v)) throw UsageError("delta value must be finite");
      cmd = which == "pos" ? mkp::control::makeCommand(K::kDeltaPos, {}, {v})
                           : mkp::control::makeCommand(K::kDeltaOr, {}, {v * M_PI / 180});
    }
    if (target->parsed()) {
      cmd = mkp::control::makeCommand(
          K::kTarget, {}, {number(x, "target x"), number(y, "target y"), number(z, "target z")});
    }
    if (wp_add->parsed()) {
      cmd = mkp::control::makeCommand(K::kWaypointAdd, {},
                                      {number(x, "waypoint x"), number(y, "waypoint y")});
    }
    if (wp_clear->parsed()) cmd = mkp::control::makeCommand(K::kWaypointClear);
    if (swap->parsed()) {
      const auto path = std::filesystem::absolute(binary).lexically_normal();
      cmd = mkp::control::makeCommand(K::kSwap, agent, {}, path.string());
      // The server answers a swap once the new process holds the slot, or fails it after its
      // --startup-timeout (at most 600 s); bbctl still stops waiting if the server dies.
      if (!timeout_given) wait_s = 660;
    }
    if (stop->parsed()) cmd = mkp::control::makeCommand(K::kStop);
    const auto board = bb::ClientBlackboard::open(session);
    if (!board.serverAlive(2'000'000'000ULL)) {
      throw std::runtime_error(
          fmt::format("session '{}': its server (pid {}) is gone; stale segments remain "
                      "(scripts/stop.sh {} removes them)",
                      session, board.state().server_pid, session));
    }
    if (status->parsed()) {
      const json j = statusJson(board);
      if (as_json) {
        fmt::print("{}\n", j.dump(2));
      } else {
        fmt::print("session {} ({}, {}), scene {}, tick {}\n", session,
                   j["mode"].get<std::string>(), j["status"].get<std::string>(),
                   j["scene"].get<std::string>(), j["tick"].get<std::uint64_t>());
        const auto deg = [](const json& rad) { return rad.get<double>() * 180 / M_PI; };
        fmt::print(
            "trunk x {:.3f} y {:.3f} theta {:.1f} deg z {:.3f}; head alpha {:.1f} beta {:.1f} "
            "theta_b {:.1f} deg; cone {:.2f} deg\n",
            j["trunk"]["x"].get<double>(), j["trunk"]["y"].get<double>(), deg(j["trunk"]["theta"]),
            j["trunk"]["z"].get<double>(), deg(j["head"]["alpha"]), deg(j["head"]["beta"]),
            deg(j["head"]["theta_b"]), deg(j["eps"]));
        fmt::print(
            "target {}; waypoints {} (active {}); standing spot {}; delta pos {} m, or {:.3f} "
            "deg\n",
            j["target"].dump(), j["waypoints"].dump(), j["waypoint_active"].get<int>(),
            j["spot"].is_null() ? std::string("none") : j["spot"].dump(),
            j["delta_pos"].get<double>(), deg(j["delta_or"]));
        fmt::print("solve: {}; still for {} ticks\n", j["solve"].dump(),
                   j["still_ticks"].get<std::uint32_t>());
      }
      return 0;
    }
    if (agents->parsed()) {
      const json j = mkp::state_json::agents(board.registry());
      if (as_json) {
        fmt::print("{}\n", j.dump(2));
        return 0;
      }
      fmt::print("{:<18} {:<8} {:>7} {:>6} {:>4} {:>10} {:>6} {:>8} {:>10} {:>10}  {}\n", "AGENT",
                 "STATE", "PID", "RATE", "GEN", "ACTIV", "LATE", "REJECTED", "MEAN_US", "MAX_US",
                 "BINARY");
      for (const auto& a : j) {
        fmt::print("{:<18} {:<8} {:>7} {:>6} {:>4} {:>10} {:>6} {:>8} {:>10.1f} {:>10.1f}  {}{}\n",
                   a["name"].get<std::string>(), a["state"].get<std::string>(), a["pid"].get<int>(),
                   a["rate"].get<int>(), a["generation"].get<std::uint64_t>(),
                   a["activations"].get<std::uint64_t>(), a["late"].get<std::uint64_t>(),
                   a["rejected"].get<std::uint64_t>(), a["mean_us"].get<double>(),
                   a["max_us"].get<double>(), a["binary"].get<std::string>(),
                   a["swap_pending"].get<bool>() ? " (swap pending)" : "");
      }
      return 0;
    }
    const auto res = mkp::control::send(board, cmd, wait_s);
    if (!res.ok) {
      fmt::print(stderr, "bbctl: session '{}': {}\n", session, res.message);
      return 1;
    }
    fmt::print("{}\n", res.message);
    return 0;
  } catch (const std::exception& e) {  // UsageError included: exit 2 as for bad input
    fmt::print(stderr, "bbctl: {}\n", e.what());
    return 2;
  }
}

// Nothing escapes main (CLI11's set-up can throw too): one line and exit 2, as for bad input.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bbctl: %s\n", e.what());
  } catch (...) {
    std::fputs("bbctl: unknown error\n", stderr);
  }
  return 2;
}
