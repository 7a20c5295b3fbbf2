#pragma once
// The pluggable "solved" predicate the master process evaluates after each tick's update.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::server {

class SolveCheck {
 public:
  virtual ~SolveCheck() = default;
  /// What the predicate is, published in the state header for every reader.
  [[nodiscard]] virtual bb::SolveKind kind() const { return bb::SolveKind::kNone; }
  [[nodiscard]] virtual std::uint32_t stillTicks() const { return 0; }
  /// Called once with the server's scene (the one it wrote to the blackboard; it outlives the
  /// check) before the first tick. `environment`: the session's collision model of the scene's
  /// environment (shared).
  virtual void prepare(const scene::Scene& scene,
                       std::shared_ptr<const collision::CollisionEnvironment> environment) {
    (void)scene;
    (void)environment;
  }
  /// True when the task is solved in this state.
  virtual bool solved(const bb::DynamicState& state) = 0;
  /// The task model it built in prepare(), if any (the server's clearance shares it).
  [[nodiscard]] virtual std::shared_ptr<const task::TaskModel> taskModel() const { return {}; }
  /// Extra report fields for the final state (merged into the run report).
  virtual nlohmann::json report(const bb::DynamicState& state) {
    (void)state;
    return nlohmann::json::object();
  }
  /// A few human-readable lines for the final state.
  virtual std::string summary(const bb::DynamicState& state) {
    (void)state;
    return {};
  }
};

/// Never solved: the run ends at --max-ticks or on command.
class NeverSolved final : public SolveCheck {
 public:
  bool solved(const bb::DynamicState&) override { return false; }
};

/// Solved once the state has been still for `ticks` ticks (the runtime's own stillness counter).
class StillFor final : public SolveCheck {
 public:
  explicit StillFor(std::uint32_t ticks) : ticks_(ticks) {}
  [[nodiscard]] bb::SolveKind kind() const override { return bb::SolveKind::kStill; }
  [[nodiscard]] std::uint32_t stillTicks() const override { return ticks_; }
  bool solved(const bb::DynamicState& s) override { return s.still_ticks >= ticks_; }

 private:
  std::uint32_t ticks_;
};

}  // namespace mkp::server
