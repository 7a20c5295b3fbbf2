#pragma once
// A real session for integration tests: the real blackboard_server with real agent processes.

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mkp/blackboard/blackboard.hpp"
#include "process.hpp"

namespace mkp::testing {

struct ProbeSpec {
  std::string name;
  int rate = 1;
  std::vector<std::string> args;  // probe_agent options (after the shell's own)
  bool paused = false;
  std::string binary =
      {};  // empty: probe_agent; a name without '/' is looked up in the build's bin
};

class Session {
 public:
  /// Writes the agent set, starts blackboard_server with `extra` arguments.
  /// `binaries` names another agent binary of the build for some slots (default: probe_agent).
  Session(const TempDir& dir, const std::vector<ProbeSpec>& agents,
          const std::vector<std::string>& extra, const std::string& scene = {},
          const std::map<std::string, std::string>& binaries = {});
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  [[nodiscard]] const std::string& name() const { return session_; }
  [[nodiscard]] pid_t serverPid() const { return server_.pid; }
  /// Waits until the server runs and every named agent is attached (working or paused).
  bool waitAttached(const std::vector<std::string>& names,
                    std::chrono::milliseconds timeout = std::chrono::seconds(20));
  RunResult ctl(const std::vector<std::string>& args);
  /// Registry entry by name, or nullopt.
  std::optional<bb::AgentEntry> agent(const std::string& name);
  std::uint64_t tick();
  /// Waits for the server to exit; its code, nullopt on timeout.
  std::optional<int> waitEnd(std::chrono::milliseconds timeout = std::chrono::seconds(30));
  nlohmann::json report() const;
  std::vector<nlohmann::json> trajectory() const;
  std::string serverErr() const { return readFile(server_.err); }
  [[nodiscard]] std::filesystem::path reportPath() const { return report_; }
  [[nodiscard]] std::filesystem::path trajectoryPath() const { return trajectory_; }
  [[nodiscard]] std::filesystem::path agentSetPath() const {
    return dir_ / (session_ + ".agents.json");
  }
  const bb::ClientBlackboard& board();

 private:
  std::string session_;
  std::filesystem::path dir_, report_, trajectory_;
  Child server_;
  bool ended_ = false;
  std::optional<bb::ClientBlackboard> board_;
  std::vector<pid_t> seen_pids_;
};

}  // namespace mkp::testing
