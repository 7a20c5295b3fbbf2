#pragma once
// The master process: owns the blackboard, runs the tick loop, spawns and supervises agents,
// applies control commands, writes the report and the trajectory.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent_set.hpp"
#include "mkp/scene/scene.hpp"
#include "solve_check.hpp"
#include "supervision.hpp"

namespace mkp::server {

enum class Mode { kLockstep, kRealtime };

struct ServerConfig {
  std::string session;
  Mode mode = Mode::kLockstep;
  double hz = 100.0;                 // realtime tick rate
  std::uint64_t max_ticks = 100000;  // 0: unbounded
  double deadline_s = 2.0;           // lockstep: longest wait for a due agent per tick
  double startup_timeout_s = 15.0;   // wait for the declared agents to attach
  std::filesystem::path report;      // empty: none
  std::filesystem::path trajectory;  // empty: none
  std::filesystem::path gltf;        // scene and final posture as glTF 2.0; empty: none
  std::vector<AgentSpec> agents;     // declared slots; spawned unless no_spawn
  double spin_us = 100;              // waiters yield-spin this long before sleeping; longer than a
                                     // lockstep round keeps agents off the futex (5 agents: ~35 us)
  bool no_spawn = false;
  bool quiet = false;
  bool resume = false;  // continue from the trajectory's last complete line (see resume.hpp)
  std::filesystem::path model_cache;  // the collision model's disk cache; empty: none
};

class Server {
 public:
  Server(ServerConfig config, scene::Scene scene, std::unique_ptr<SolveCheck> check);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Agents already started for this server's slots (EarlyAgents): run() supervises them
  /// instead of starting their slots' processes.
  void adopt(std::vector<EarlyAgents::Started> started);
  /// Runs to the end. Returns 0 solved, 1 ended unsolved, 3 runtime failure (also when the
  /// glTF export failed: the report is written before it).
  int run();
  /// Async-signal-safe stop request.
  static void requestStop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mkp::server
