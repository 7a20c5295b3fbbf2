#pragma once
// The task's solve predicate (mkp::task::evaluate): still for K ticks, collision-free, target
// visible through the cone at the current ε, gaze inside the cone, head within its limits.
// Per tick it only compares the still counter until the state is still, so it costs nothing
// while the agents move. report() and summary() evaluate every condition and add the final pose,
// the eye-target distance and the head comfort (RULA neck score, ISO 11226); for an unsolved
// state also why not (mkp/task/why_not.hpp: the parts that hide the target from the navigator's
// viewing spots, and the checked changes that would give a view), computed once per final state.
#include <memory>
#include <optional>
#include <utility>

#include "mkp/scene/scene.hpp"
#include "mkp/task/task_model.hpp"
#include "mkp/task/why_not.hpp"
#include "solve_check.hpp"

namespace mkp::server {

class TaskSolveCheck final : public SolveCheck {
 public:
  explicit TaskSolveCheck(std::uint32_t still_ticks = task::kDefaultStillTicks)
      : still_ticks_(still_ticks) {}
  [[nodiscard]] bb::SolveKind kind() const override { return bb::SolveKind::kTask; }
  [[nodiscard]] std::uint32_t stillTicks() const override { return still_ticks_; }
  void prepare(const scene::Scene& scene,
               std::shared_ptr<const collision::CollisionEnvironment> environment) override;
  bool solved(const bb::DynamicState& state) override;
  nlohmann::json report(const bb::DynamicState& state) override;
  std::string summary(const bb::DynamicState& state) override;
  [[nodiscard]] std::shared_ptr<const task::TaskModel> taskModel() const override { return model_; }

 private:
  /// The why-not of `s`, computed at its first request (report() then summary()).
  const task::WhyNot& whyNotOf(const bb::DynamicState& s);
  std::uint32_t still_ticks_;
  std::shared_ptr<const task::TaskModel> model_;
  const scene::Scene* scene_ = nullptr;  // the model's, for the why-not's checks on changed scenes
  std::optional<std::pair<bb::DynamicState, task::WhyNot>> why_not_;
};

}  // namespace mkp::server
