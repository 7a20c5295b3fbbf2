// bbctl: live control of a running session (the command-line side of the master agent window).
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "bbctl_cli.hpp"
#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/control/control.hpp"

namespace bb = mkp::bb;
using nlohmann::json;

namespace {

json agentsJson(const bb::Registry& r) {
  json out = json::array();
  for (std::uint32_t i = 0; i < r.count && i < bb::kMaxAgents; ++i) {
    const auto& e = r.agents[i];
    out.push_back({{"name", std::string(bb::fixedString(e.name))},
                   {"state", bb::toString(static_cast<bb::AgentState>(e.state))},
                   {"pid", e.pid},
                   {"rate", e.rate},
                   {"generation", e.generation},
                   {"binary", std::string(bb::fixedString(e.binary))},
                   {"version", std::string(bb::fixedString(e.version))},
                   {"activations", e.activations},
                   {"late", e.late},
                   {"rejected", e.rejected},
                   {"mean_us", e.mean_us},
                   {"max_us", e.max_us},
                   {"swap_pending", e.successor_channel < bb::kMaxChannels}});
  }
  return out;
}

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

json statusJson(const bb::ClientBlackboard& board) {
  const bb::DynamicState s = board.snapshot();
  json wps = json::array();
  for (std::uint32_t i = 0; i < s.waypoint_count && i < bb::kMaxWaypoints; ++i) {
    wps.push_back({s.waypoints[i][0], s.waypoints[i][1]});
  }
  const auto& h = board.state();
  return {{"session", board.session()},
          {"server_pid", h.server_pid},
          {"mode", h.mode == 0 ? "lockstep" : "realtime"},
          {"status", bb::toString(static_cast<bb::RunStatus>(bb::atomicRef(h.run_status).load()))},
          {"scene", std::string(bb::fixedString(h.scene.name))},
          {"tick", s.tick},
          {"trunk", {{"x", s.x}, {"y", s.y}, {"theta_deg", s.theta * 180 / M_PI}, {"z", s.z}}},
          {"head_deg",
           {{"alpha", s.alpha * 180 / M_PI},
            {"beta", s.beta * 180 / M_PI},
            {"theta_b", s.theta_b * 180 / M_PI}}},
          {"cone_deg", s.eps * 180 / M_PI},
          {"target", {s.target[0], s.target[1], s.target[2]}},
          {"waypoints", wps},
          {"waypoint_active", s.waypoint_active},
          {"delta_pos", s.delta_pos},
          {"delta_or_deg", s.delta_or * 180 / M_PI},
          {"still_ticks", s.still_ticks},
          {"solve", solveJson(h)}};
}

}  // namespace

int main(int argc, char** argv) {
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
        fmt::print(
            "trunk x {:.3f} y {:.3f} theta {:.1f} deg z {:.3f}; head alpha {:.1f} beta {:.1f} "
            "theta_b {:.1f} deg; cone {:.2f} deg\n",
            j["trunk"]["x"].get<double>(), j["trunk"]["y"].get<double>(),
            j["trunk"]["theta_deg"].get<double>(), j["trunk"]["z"].get<double>(),
            j["head_deg"]["alpha"].get<double>(), j["head_deg"]["beta"].get<double>(),
            j["head_deg"]["theta_b"].get<double>(), j["cone_deg"].get<double>());
        fmt::print("target {}; waypoints {} (active {}); delta pos {} m, or {:.3f} deg\n",
                   j["target"].dump(), j["waypoints"].dump(), j["waypoint_active"].get<int>(),
                   j["delta_pos"].get<double>(), j["delta_or_deg"].get<double>());
        fmt::print("solve: {}; still for {} ticks\n", j["solve"].dump(),
                   j["still_ticks"].get<std::uint32_t>());
      }
      return 0;
    }
    if (inv.action == Invocation::Action::kAgents) {
      const json j = agentsJson(board.registry());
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
