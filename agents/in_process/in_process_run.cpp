#include "in_process_run.hpp"

#include <chrono>
#include <stdexcept>
#include <string_view>

namespace mkp::agents {

InProcessRun::InProcessRun(bb::DynamicState initial, std::shared_ptr<const task::TaskModel> model,
                           std::vector<InProcessAgent> agents, master::Limits limits)
    : state_(initial), model_(std::move(model)), agents_(std::move(agents)), limits_(limits) {
  if (!model_) throw std::invalid_argument("InProcessRun needs a task model");
  if (limits_.delta_auto_max > 1) clearance_ = std::make_unique<task::Clearance>(model_);
}

InProcessRun InProcessRun::defaultSet(const scene::Scene& scene,
                                      std::shared_ptr<const task::TaskModel> model) {
  std::vector<InProcessAgent> agents;
  const agent::Context context{scene, {}, {}, {}, nullptr};
  for (const auto& r : defaultAgents()) {
    InProcessAgent a;
    a.name = r.name;
    a.agent = r.make(context);
    a.rate = r.rate;
    a.paused = r.paused;
    agents.push_back(std::move(a));
  }
  return InProcessRun(master::initialState(scene), std::move(model), std::move(agents),
                      master::limitsOf(scene));
}

void InProcessRun::tick(std::string* trajectory) {
  const bb::DynamicState snapshot = state_;
  due_.clear();
  posts_.clear();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    auto& a = agents_[i];
    if (a.paused || !master::isDue(snapshot.tick, a.rate)) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const agent::Output out = a.agent->compute(snapshot, a.memory);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    a.compute_s += us * 1e-6;
    a.memory = out.memory;
    master::Post p;
    p.expected_generation = 1;
    p.arrived = true;
    p.post = bb::MailboxPost{snapshot.tick, 1, out.delta, us, out.proposals};
    posts_.push_back(p);
    due_.push_back(i);
  }
  books_.resize(due_.size());
  verdicts_.resize(due_.size());
  for (std::size_t k = 0; k < due_.size(); ++k) books_[k] = agents_[due_[k]].book;
  const auto m0 = std::chrono::steady_clock::now();
  const double clearance =
      clearance_ ? clearance_->at(state_, master::clearanceEnough(state_, posts_.size(), limits_))
                 : 0.0;
  master::tick(state_, posts_, books_, verdicts_, limits_, clearance);
  master_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
  for (std::size_t k = 0; k < due_.size(); ++k) {
    agents_[due_[k]].book = books_[k];
    if (verdicts_[k].proposals_applied) controls_changed_ = true;
  }
  if (trajectory) {
    std::vector<std::string_view> posted;
    for (std::size_t k = 0; k < due_.size(); ++k) {
      if (verdicts_[k].accepted) posted.emplace_back(agents_[due_[k]].name);
    }
    *trajectory += master::trajectoryLine(state_, posted, controls_changed_);
    controls_changed_ = false;
  }
}

InProcessResult InProcessRun::run(std::uint64_t max_ticks, std::uint32_t still_ticks,
                                  std::string* trajectory) {
  InProcessResult r;
  while (state_.tick < max_ticks) {
    tick(trajectory);
    const auto e0 = std::chrono::steady_clock::now();
    const bool solved = task::evaluate(*model_, state_, still_ticks, true).solved;
    solve_check_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
    if (solved) {
      r.solved = true;
      break;
    }
  }
  r.ticks = state_.tick;
  r.evaluation = task::evaluate(*model_, state_, still_ticks, false);
  return r;
}

}  // namespace mkp::agents
