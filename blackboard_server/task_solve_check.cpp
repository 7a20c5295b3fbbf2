#include "task_solve_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>


namespace mkp::server {

namespace {
double deg(double rad) { return rad * 180.0 / M_PI; }

std::vector<std::string> namesOf(const task::TaskModel& m, const std::vector<std::uint32_t>& ids) {
  std::vector<std::string> out;
  out.reserve(ids.size());
  for (auto id : ids) out.push_back(m.obstacleName(id));
  return out;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// The half-angle evaluate() tests the cone at.
double testedEps(const task::TaskModel& m, const bb::DynamicState& s) {
  return std::max(s.eps, m.params().cone_min);
}
// The task's viewing distance is the navigator's and the comfort agent's aim, not part of the
// solve predicate: a target the neck can only see from farther is still solved, and says so.
bool withinViewingDistance(const task::TaskModel& m, const task::Evaluation& e) {
  return e.eye_target_m >= m.params().viewing_min && e.eye_target_m <= m.params().viewing_max;
}
}  // namespace

void TaskSolveCheck::prepare(const scene::Scene& scene,
                             std::shared_ptr<const collision::CollisionEnvironment> environment) {
  scene_ = &scene;
  model_ = std::make_shared<const task::TaskModel>(
      task::TaskModel::fromScene(scene, std::move(environment)));
  why_not_.reset();
}

const task::WhyNot& TaskSolveCheck::whyNotOf(const bb::DynamicState& s) {
  const bool same = why_not_ && std::memcmp(&why_not_->first, &s, sizeof s) == 0;
  if (!same) {
    task::WhyNotOptions options;
    // Progress in the server's log (its stderr) once the analysis takes long enough to notice.
    options.progress = [](const std::string& phase, double seconds) {
      if (seconds >= 1.0) fmt::print(stderr, "why-not: {} ({:.1f} s so far)\n", phase, seconds);
    };
    why_not_.emplace(s, task::whyNot(*scene_, *model_, s, options));
  }
  return why_not_->second;
}

namespace {
// report.json's why_not object (docs/user-guide.md, "Reading the result").
nlohmann::json whyNotJson(const task::WhyNot& w) {
  nlohmann::json parts = nlohmann::json::array(), counts = nlohmann::json::array(),
                 changes = nlohmann::json::array();
  for (const auto& b : w.blocking_parts) {
    parts.push_back(b.name);
    counts.push_back({{"part", b.name}, {"spots_blocked", b.spots_blocked}});
  }
  for (const auto& c : w.changes) {
    nlohmann::json j = {{"kind", c.kind}, {"checked", c.checked}, {"text", c.text}};
    if (!c.part.empty()) j["part"] = c.part;
    if (c.value) j["value"] = *c.value;
    if (!c.unit.empty()) j["unit"] = c.unit;
    j["pose"] = {{"x", c.pose.x},
                 {"y", c.pose.y},
                 {"z", c.pose.z},
                 {"theta_deg", deg(c.pose.theta)},
                 {"alpha_deg", deg(c.pose.alpha)},
                 {"beta_deg", deg(c.pose.beta)},
                 {"theta_b_deg", deg(c.pose.theta_b)}};
    changes.push_back(j);
  }
  nlohmann::json j = {
      {"blocking_parts", parts}, {"spots_blocked", counts},        {"changes", changes},
      {"spots", w.spots},        {"spots_seeing", w.spots_seeing}, {"truncated", w.truncated},
      {"seconds", w.seconds}};
  if (!w.none.empty()) j["none"] = w.none;
  return j;
}

// The summary's line: the three most blocking parts and every checked change.
std::string whyNotLine(const task::WhyNot& w) {
  std::string hidden;
  for (std::size_t i = 0; i < w.blocking_parts.size() && i < 3; ++i) {
    hidden += fmt::format("{}{} ({} of {} spots)", i ? ", " : "", w.blocking_parts[i].name,
                          w.blocking_parts[i].spots_blocked, w.spots);
  }
  if (w.blocking_parts.size() > 3)
    hidden += fmt::format(" and {} more", w.blocking_parts.size() - 3);
  std::string would;
  for (const auto& c : w.changes) would += (would.empty() ? "" : "; ") + c.text;
  return fmt::format("  why not: {}; {}\n",
                     hidden.empty() ? "no part hides the target" : "hidden by " + hidden,
                     would.empty() ? w.none : "it would be seen with " + would);
}
}  // namespace

bool TaskSolveCheck::solved(const bb::DynamicState& state) {
  if (!model_) throw std::logic_error("TaskSolveCheck::solved before prepare");
  return task::evaluate(*model_, state, still_ticks_, true).solved;
}

nlohmann::json TaskSolveCheck::report(const bb::DynamicState& s) {
  if (!model_) return nlohmann::json::object();
  const task::Evaluation e = task::evaluate(*model_, s, still_ticks_, false);
  const auto comfort = task::comfortOf(s);
  nlohmann::json j;
  j["collision_free"] = e.collision_free;
  j["target_visible"] = e.target_visible;
  j["conditions"] = {{"still", e.still},
                     {"still_ticks", s.still_ticks},
                     {"still_ticks_needed", still_ticks_},
                     {"collision_free", e.collision_free},
                     {"target_visible", e.target_visible},
                     {"gaze_in_cone", e.gaze_in_cone},
                     {"head_within_limits", e.head_within_limits}};
  if (!e.collision_free) {
    j["colliding_members"] = model_->collidingMembers(s);
    nlohmann::json list = nlohmann::json::array();
    for (const auto& c : model_->memberCollisions(s)) {
      list.push_back({{"member", c.member}, {"obstacles", namesOf(*model_, c.obstacles)}});
    }
    j["collisions"] = list;
  }
  if (!e.target_visible) {
    j["cone_blocked_by"] =
        namesOf(*model_, model_->coneObstacles(model_->cone(s, testedEps(*model_, s))));
  }
  if (!e.solved) {
    j["failed"] = e.failed;
    j["why_not"] = whyNotJson(whyNotOf(s));
  }
  j["final"] = {{"x", s.x},
                {"y", s.y},
                {"theta_deg", deg(s.theta)},
                {"z", s.z},
                {"alpha_deg", deg(s.alpha)},
                {"beta_deg", deg(s.beta)},
                {"theta_b_deg", deg(s.theta_b)},
                {"cone_deg", deg(s.eps)},
                {"gaze_error_deg", deg(e.gaze_error_rad)},
                {"eye_target_m", e.eye_target_m},
                {"within_viewing_distance", withinViewingDistance(*model_, e)},
                {"eye_xyz", {e.eye_W.x(), e.eye_W.y(), e.eye_W.z()}},
                {"gaze_dir", {e.gaze_W.x(), e.gaze_W.y(), e.gaze_W.z()}}};
  j["comfort"] = {{"rula_neck", comfort.rula.score},
                  {"iso11226", std::string(comfort::toString(comfort.iso.verdict))},
                  {"iso11226_rule", std::string(comfort::toString(comfort.iso.deciding_rule))},
                  {"flexion_deg", comfort.deviation.flexion_deg},
                  {"lateral_bend_deg", comfort.deviation.lateral_bend_deg},
                  {"axial_rotation_deg", comfort.deviation.axial_rotation_deg},
                  {"total_deviation_deg", comfort.deviation.total_deg}};
  return j;
}

std::string TaskSolveCheck::summary(const bb::DynamicState& s) {
  if (!model_) return {};
  const task::Evaluation e = task::evaluate(*model_, s, still_ticks_, false);
  const auto comfort = task::comfortOf(s);
  std::string out;
  out += e.solved
             ? "  task solved: collision-free, target visible, gaze in the cone, still\n"
             : fmt::format(
                   "  task NOT solved: {} (collision_free {}, target_visible {}, gaze_in_cone {}, "
                   "head_within_limits {}, still {})\n",
                   e.failed, e.collision_free, e.target_visible, e.gaze_in_cone,
                   e.head_within_limits, e.still);
  out += fmt::format(
      "  final pose: x {:.3f} y {:.3f} theta {:.1f} deg | head alpha {:.1f} beta {:.1f} "
      "theta_b {:.1f} deg | cone {:.1f} deg\n",
      s.x, s.y, deg(s.theta), deg(s.alpha), deg(s.beta), deg(s.theta_b), deg(s.eps));
  out += fmt::format("  eye-target {:.3f} m, gaze error {:.2f} deg{}\n", e.eye_target_m,
                     deg(e.gaze_error_rad),
                     withinViewingDistance(*model_, e)
                         ? ""
                         : fmt::format(" (outside the task's viewing distance, {:.2f}-{:.2f} m)",
                                       model_->params().viewing_min, model_->params().viewing_max));
  if (!e.collision_free) {
    // One line per set of obstacles, with the members that meet it (a body inside a part would
    // otherwise give 16 lines naming the same part).
    std::vector<std::pair<std::vector<std::uint32_t>, std::vector<std::string>>> groups;
    for (const auto& c : model_->memberCollisions(s)) {
      auto it = std::find_if(groups.begin(), groups.end(),
                             [&](const auto& g) { return g.first == c.obstacles; });
      if (it == groups.end()) it = groups.insert(groups.end(), {c.obstacles, {}});
      it->second.push_back(c.member);
    }
    for (const auto& [obstacles, members] : groups) {
      out += fmt::format("  collision: {} with {}\n", joined(members),
                         joined(namesOf(*model_, obstacles)));
    }
  }
  if (!e.target_visible) {
    const auto blockers = model_->coneObstacles(model_->cone(s, testedEps(*model_, s)));
    out += fmt::format("  cone blocked by {}\n", joined(namesOf(*model_, blockers)));
  }
  if (!e.solved) out += whyNotLine(whyNotOf(s));
  out += fmt::format("  comfort: {}\n", comfort::describe(comfort));
  return out;
}

}  // namespace mkp::server
