#include "session.hpp"

#include <signal.h>

#include <fstream>
#include <thread>

#include "mkp/report/jsonl.hpp"

namespace mkp::testing {

namespace fs = std::filesystem;

Session::Session(const TempDir& dir, const std::vector<ProbeSpec>& agents,
                 const std::vector<std::string>& extra, const std::string& scene,
                 const std::map<std::string, std::string>& binaries)
    : session_(uniqueSession("rt")), dir_(dir.path()) {
  nlohmann::json set = {{"agents", nlohmann::json::array()}};
  for (const auto& a : agents) {
    set["agents"].push_back({{"name", a.name},
                             {"binary", (binDir() / (!a.binary.empty()        ? a.binary
                                                     : binaries.count(a.name) ? binaries.at(a.name)
                                                                              : "probe_agent"))
                                            .string()},
                             {"rate", a.rate},
                             {"paused", a.paused},
                             {"args", a.args}});
  }
  const fs::path set_file = dir_ / (session_ + ".agents.json");
  std::ofstream(set_file) << set.dump(2);
  report_ = dir_ / (session_ + ".report.json");
  trajectory_ = dir_ / (session_ + ".trajectory.jsonl");
  std::vector<std::string> argv = {
      (binDir() / "blackboard_server").string(),
      "--scene",
      scene.empty() ? (sourceDir() / "tests/data/runtime_scene.json").string() : scene,
      "--session",
      session_,
      "--agents",
      set_file.string(),
      "--report",
      report_.string(),
      "--trajectory",
      trajectory_.string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  server_ = spawn(argv, dir_, session_ + ".server");
}

Session::~Session() {
  // Remember the agents so that none survives a failed test.
  if (board_) {
    try {
      const bb::Registry r = board_->registry();
      for (std::uint32_t i = 0; i < r.count; ++i) seen_pids_.push_back(r.agents[i].pid);
    } catch (...) {
    }
  }
  board_.reset();
  if (!ended_) {
    kill(server_.pid, SIGTERM);
    if (!waitExit(server_.pid, std::chrono::seconds(8))) killAndReap(server_.pid);
  }
  for (pid_t p : seen_pids_) {
    if (p > 0 && processState(p) != 0 && processState(p) != 'Z') kill(p, SIGKILL);
  }
  // Never leave segments for the next test, whatever happened (tests assert cleanliness before).
  for (const auto& name : shmLeftovers(session_)) fs::remove("/dev/shm/" + name);
}

const bb::ClientBlackboard& Session::board() {
  if (!board_) board_.emplace(bb::ClientBlackboard::open(session_));
  return *board_;
}

bool Session::waitAttached(const std::vector<std::string>& names,
                           std::chrono::milliseconds timeout) {
  return eventually(
      [&] {
        try {
          const bb::Registry r = board().registry();
          for (const auto& n : names) {
            const std::size_t i = bb::findAgent(r, n);
            if (i >= bb::kMaxAgents || r.agents[i].channel >= bb::kMaxChannels) return false;
          }
          return true;
        } catch (const bb::BlackboardError&) {
          board_.reset();
          return false;
        }
      },
      timeout);
}

RunResult Session::ctl(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {(binDir() / "bbctl").string(), "--session", session_};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv);
}

std::optional<bb::AgentEntry> Session::agent(const std::string& name) {
  const bb::Registry r = board().registry();
  const std::size_t i = bb::findAgent(r, name);
  if (i >= bb::kMaxAgents) return std::nullopt;
  return r.agents[i];
}

std::uint64_t Session::tick() { return board().snapshot().tick; }

std::optional<int> Session::waitEnd(std::chrono::milliseconds timeout) {
  if (board_) {
    try {
      const bb::Registry r = board_->registry();
      for (std::uint32_t i = 0; i < r.count; ++i) seen_pids_.push_back(r.agents[i].pid);
    } catch (...) {
    }
  }
  board_.reset();
  auto code = waitExit(server_.pid, timeout);
  if (code) ended_ = true;
  return code;
}

nlohmann::json Session::report() const {
  std::ifstream in(report_);
  return nlohmann::json::parse(in);
}

std::vector<nlohmann::json> Session::trajectory() const {
  std::vector<nlohmann::json> out;
  for (const auto& line : report::readCompleteLines(trajectory_))
    out.push_back(nlohmann::json::parse(line));
  return out;
}

}  // namespace mkp::testing
