// bbctl: live control of a running session (the command-line side of the master agent window).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "bbctl_cli.hpp"
#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/control/control.hpp"
#include "mkp/process_main/process_main.hpp"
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

}  // namespace

static int run(int argc, char** argv) {
  using mkp::bbctl::Invocation;
  try {
    // Every value is checked before the session is touched.
    const Invocation inv = mkp::bbctl::parseCommandLine(argc, argv);
    if (inv.action == Invocation::Action::kExit) return inv.exit_code;
    const std::string& session = inv.session;
    const auto board = bb::ClientBlackboard::open(session);
    if (!board.serverAlive(2'000'000'000ULL)) {
      throw std::runtime_error(
          fmt::format("session '{}': its server (pid {}) is gone; stale segments remain "
                      "(scripts/stop.sh {} removes them)",
                      session, board.state().server_pid, session));
    }
    if (inv.action == Invocation::Action::kStatus) {
      const json j = statusJson(board);
      if (inv.as_json) {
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
    if (inv.action == Invocation::Action::kAgents) {
      const json j = mkp::state_json::agents(board.registry());
      if (inv.as_json) {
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
    const auto res = mkp::control::send(board, inv.cmd, inv.wait_s);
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

int main(int argc, char** argv) { return mkp::process_main::guardedMain("bbctl", argc, argv, run); }
