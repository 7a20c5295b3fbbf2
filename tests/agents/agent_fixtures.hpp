#pragma once
// Shared by the agent-core tests: a bare state aimed at a target, and a shipped scene with its
// task model.
#include <cmath>
#include <memory>
#include <string>

#include "mkp/blackboard/layout.hpp"
#include "mkp/master/master.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/task/task_model.hpp"
#include "process.hpp"

namespace mkp::agents::fixtures {

constexpr double kDeg = M_PI / 180.0;

/// Everything zero but the target, the default Δ values (0.01 m, 0.5 deg) and the resting body.
inline bb::DynamicState stateWithTarget(double tx, double ty, double tz) {
  bb::DynamicState s{};
  s.target[0] = tx;
  s.target[1] = ty;
  s.target[2] = tz;
  s.delta_pos = 0.01;
  s.delta_or = 0.5 * kDeg;
  task::setBodyPose(s, manikin::BodyPose{});  // standing, arms hanging at rest
  return s;
}

/// A standing manikin at (x, y) facing +y, asked to reach `p` with `hand` (0 either, 1 left,
/// 2 right) within 2 cm, nothing to see.
inline bb::DynamicState reaching(const Eigen::Vector3d& p, std::uint32_t hand = 0, double x = 0,
                                 double y = 0) {
  bb::DynamicState s = stateWithTarget(p.x(), p.y(), p.z());
  s.x = x;
  s.y = y;
  s.reach_set = 1;
  s.reach_only = 1;
  s.reach[0] = p.x();
  s.reach[1] = p.y();
  s.reach[2] = p.z();
  s.reach_tolerance = 0.02;
  s.reach_hand = hand;
  return s;
}

/// `s` asked to reach along `approach`, a standing spot posted at (x, y).
inline bb::DynamicState withApproachAndSpot(bb::DynamicState s, const Eigen::Vector3d& approach,
                                            double x, double y) {
  s.approach_set = 1;
  for (int i = 0; i < 3; ++i) s.reach_approach[i] = approach[i];
  s.spot_set = 1;
  s.spot[0] = x;
  s.spot[1] = y;
  return s;
}

struct ShippedScene {
  scene::Scene scene;
  std::shared_ptr<const task::TaskModel> model;
};
/// scenes/NAME.json and its task model.
inline ShippedScene loadShipped(const std::string& name) {
  ShippedScene f;
  f.scene = scene::loadScene(testing::sourceDir() / "scenes" / (name + ".json"));
  f.model = std::make_shared<const task::TaskModel>(task::TaskModel::fromScene(f.scene));
  return f;
}

}  // namespace mkp::agents::fixtures
