#pragma once
// One whole session of the real blackboard_server and its agent processes, watched from outside:
// the server's log lines time-stamped as they arrive, the resident memory of the server and of
// every agent sampled from /proc, the run's report. Nothing is left behind: the server runs in a
// process group of its own that is killed on timeout or interruption, and the session's
// /dev/shm names are removed afterwards.
#include <sys/types.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mkp::bench::scale {

struct SessionSpec {
  std::filesystem::path bin;  // blackboard_server and the agents
  std::filesystem::path scene;
  std::filesystem::path model_cache;
  std::filesystem::path report;
  std::string session;
  std::uint64_t max_ticks = 20000;
  double startup_timeout_s = 600;  // the server's, for the agents to attach
  double wall_timeout_s = 900;     // ours, for the whole run: then the process group is killed
  double sample_period_s = 0.2;
};

/// Peak figures of one process over the run (MB = 1e6 bytes).
struct ProcessMemory {
  std::string name;     // the agent's name once attached, else the process name
  double start_s = -1;  // process start, seconds after the server's start (10 ms resolution)
  double hwm_mb = 0;    // VmHWM: peak resident set, shared pages included
  double anon_mb = 0;   // peak RssAnon: its private memory (heap, stacks)
  double shmem_mb = 0;  // peak RssShmem: the mapped segments (blackboard, collision model)
  double pss_mb = 0;    // peak proportional set (shared pages divided among their users)
};

struct SessionResult {
  int exit_code = -1;          // the server's; -1 when killed by us
  std::string failure;         // empty when the run went through
  double wall_s = 0;           // server start to exit
  double model_s = -1;         // server start to its collision-model line
  double model_work_s = -1;    // the "in X s" of that line (hash + build, or hash + map)
  bool model_cached = false;   // "mapped from the cache"
  double model_mb = -1;        // the built model's size (built runs only)
  double all_attached_s = -1;  // server start to the last agent attached
  std::map<std::string, double> attached_s;  // agent -> server start to its attach line
  std::map<pid_t, ProcessMemory> processes;  // the server first (its pid is the smallest)
  pid_t server_pid = 0;
  double session_pss_mb = 0;     // peak of the sum of the processes' PSS (the whole session)
  double session_rss_mb = 0;     // peak of the sum of their RSS (shared pages counted per user)
  bool shm_left = false;         // the server left a /dev/shm name (removed by us)
  nlohmann::json report;         // the server's --report (null when it wrote none)
  std::vector<std::string> log;  // the server's log lines
};

/// Set by the caller's signal handler: the running session is killed and run() returns.
extern volatile std::sig_atomic_t g_interrupted;

/// Runs one session to its end (or the wall timeout) and measures it. Throws std::runtime_error
/// only when the server cannot be started.
SessionResult runSession(const SessionSpec& spec);

}  // namespace mkp::bench::scale
