#pragma once
// An in-process replica of the blackboard server's tick, driving agents without processes: the
// due agents (tick mod rate == 0) compute on the same snapshot, and the one master tick
// (mkp::master::tick, the server's own) validates, normalizes, sums, steps and applies proposals.
// Used by tests and benchmarks; a test checks that it writes the server's trajectory byte for byte.
//
// Move-only (owns the agents).
#include <memory>
#include <string>
#include <vector>

#include "mkp/agent/agent.hpp"
#include "mkp/master/master.hpp"
#include "mkp/task/clearance.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

/// One entry of the generated table of default agents (agents/CMakeLists.txt, mkp_agent()).
struct RegisteredAgent {
  const char* name;
  std::uint32_t rate;
  bool paused;
  std::unique_ptr<const agent::Agent> (*make)(const agent::Context&);
};
/// The default agent set, in registry order.
const std::vector<RegisteredAgent>& defaultAgents();

struct InProcessAgent {
  std::string name;
  std::unique_ptr<const agent::Agent> agent;
  std::uint32_t rate = 1;
  bool paused = false;
  agent::Memory memory{};    // what the shell would hold between the agent's ticks
  master::AgentBook book{};  // what the server holds for it
  double compute_s = 0;      // wall time spent in compute() so far (benchmarks' breakdown)
};

struct InProcessResult {
  bool solved = false;
  std::uint64_t ticks = 0;
  task::Evaluation evaluation;  // full evaluation of the final state
};

class InProcessRun {
 public:
  /// `model` serves the solve predicate (the server's solve check).
  InProcessRun(bb::DynamicState initial, std::shared_ptr<const task::TaskModel> model,
               std::vector<InProcessAgent> agents, master::Limits limits);
  /// The default agent set (the mkp_agent registrations, each built by its factory from
  /// `scene`), starting at master::initialState(scene).
  static InProcessRun defaultSet(const scene::Scene& scene,
                                 std::shared_ptr<const task::TaskModel> model);

  /// One tick: compute the due agents, the master tick; with `trajectory`, appends its line.
  void tick(std::string* trajectory = nullptr);
  /// Ticks until the task predicate holds (checked after every tick, like the server's solve
  /// check) or max_ticks; with `trajectory`, every tick's line (the server's --trajectory file).
  InProcessResult run(std::uint64_t max_ticks, std::uint32_t still_ticks = task::kDefaultStillTicks,
                      std::string* trajectory = nullptr);

  [[nodiscard]] const bb::DynamicState& state() const { return state_; }
  [[nodiscard]] bb::DynamicState& mutableState() { return state_; }
  [[nodiscard]] std::vector<InProcessAgent>& agents() { return agents_; }
  [[nodiscard]] const task::TaskModel& model() const { return *model_; }
  /// Wall time so far in the master tick (with the automatic Δ's clearance query) and in run()'s
  /// solve checks: with the agents' compute_s, where a run's time goes.
  [[nodiscard]] double masterSeconds() const { return master_s_; }
  [[nodiscard]] double solveCheckSeconds() const { return solve_check_s_; }

 private:
  bb::DynamicState state_;
  std::shared_ptr<const task::TaskModel> model_;
  std::vector<InProcessAgent> agents_;
  master::Limits limits_;
  std::unique_ptr<task::Clearance> clearance_;  // the automatic Δ_pos, as the server's
  std::vector<master::Post> posts_;
  std::vector<master::AgentBook> books_;
  std::vector<master::Verdict> verdicts_;
  std::vector<std::size_t> due_;
  double master_s_ = 0, solve_check_s_ = 0;
  bool controls_changed_ = true;  // the first trajectory line carries the control fields too
};

}  // namespace mkp::agents
