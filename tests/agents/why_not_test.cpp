// mkp::task::whyNot: why a target is not seen and what would change it, on scenes whose answer
// is known (tests/data/why_not/*.json, scenes/aircraft_trap.json). Each reported change is
// applied to the scene (the part removed, a platform put under the feet, the opening cut, the
// head limits widened) and the pose it gives is evaluated on a task model of the WHOLE changed
// scene: the analysis' own check uses a model of the obstacles near the pose only.
#include "mkp/task/why_not.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "agent_fixtures.hpp"
#include "mkp/master/master.hpp"
#include "mkp/scene/scene_file.hpp"

namespace mkp::task {
namespace {

// The analysis' time budget is for users (3 s); a test asks for its answer, whatever the build's
// speed (ASan runs it about ten times slower), so it gets all the time it needs.
WhyNotOptions untimed() {
  WhyNotOptions options;
  options.budget_s = 1e6;
  return options;
}

struct Case {
  scene::Scene scene;
  std::unique_ptr<TaskModel> model;
  bb::DynamicState start;
};

Case load(const std::filesystem::path& path) {
  Case c;
  c.scene = scene::loadScene(path);
  c.model = std::make_unique<TaskModel>(TaskModel::fromScene(c.scene));
  c.start = master::initialState(c.scene);
  return c;
}
Case testScene(const std::string& name) {
  return load(testing::sourceDir() / "tests" / "data" / "why_not" / (name + ".json"));
}

std::size_t obstacleNamed(const scene::Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.obstacles.size(); ++i)
    if (s.obstacles[i].name == name) return i;
  ADD_FAILURE() << "no obstacle " << name;
  return 0;
}

/// The solve predicate (but stillness) for `pose` on a model of the whole of `scene`.
bool solvedInWhole(const scene::Scene& scene, const bb::DynamicState& pose) {
  const TaskModel model = TaskModel::fromScene(scene);
  return evaluate(model, pose, 0, false).solved;
}

/// Applies `change` to the case's scene and evaluates its pose on the whole changed scene.
bool changeGivesAView(const Case& c, const WhyNotChange& change) {
  const auto& s = c.scene;
  if (change.kind == "remove_part")
    return solvedInWhole(withoutPart(s, obstacleNamed(s, change.part)), change.pose);
  if (change.kind == "step")
    return solvedInWhole(withPlatform(s, {change.pose.x, change.pose.y}, c.start.z, *change.value),
                         change.pose);
  if (change.kind == "opening")
    return solvedInWhole(withOpening(s, obstacleNamed(s, change.part), change), change.pose);
  if (change.kind.rfind("neck_", 0) == 0) {
    scene::Scene wider = s;
    auto& l = wider.manikin.head_limits;
    l.alpha_min = std::min(l.alpha_min, change.pose.alpha);
    l.alpha_max = std::max(l.alpha_max, change.pose.alpha);
    l.beta_min = std::min(l.beta_min, change.pose.beta);
    l.beta_max = std::max(l.beta_max, change.pose.beta);
    l.theta_min = std::min(l.theta_min, change.pose.theta_b);
    l.theta_max = std::max(l.theta_max, change.pose.theta_b);
    // ... and the change is needed: the unchanged limits refuse the pose.
    return !solvedInWhole(s, change.pose) && solvedInWhole(wider, change.pose);
  }
  if (change.kind == "viewing_spot") return solvedInWhole(s, change.pose);
  ADD_FAILURE() << "unknown change kind " << change.kind;
  return false;
}

const WhyNotChange* changeOfKind(const WhyNot& w, const std::string& kind) {
  for (const auto& c : w.changes)
    if (c.kind == kind) return &c;
  return nullptr;
}

void expectEveryChangeChecked(const Case& c, const WhyNot& w) {
  for (const auto& change : w.changes) {
    EXPECT_TRUE(change.checked) << change.text;
    EXPECT_TRUE(changeGivesAView(c, change)) << change.kind << ": " << change.text;
  }
}

// A hatch too small: the slab is thicker (5 cm) than the hatch is wide (6 cm) along the line of
// sight at the neck's angles, so no spot sees through it; a longer opening does.
TEST(task_WhyNot, HatchTooSmallNeedsALongerOpening) {
  const Case c = testScene("hatch_too_small");
  const WhyNot w = whyNot(c.scene, *c.model, c.start, untimed());
  EXPECT_EQ(w.spots_seeing, 0U);
  ASSERT_FALSE(w.blocking_parts.empty());
  EXPECT_EQ(w.blocking_parts.front().name, "slab_east");  // the target lies above it
  const WhyNotChange* opening = changeOfKind(w, "opening");
  ASSERT_NE(opening, nullptr);
  EXPECT_EQ(opening->part, "slab_east");
  EXPECT_GT(*opening->value, 0.06);  // longer than the hatch is now
  EXPECT_LT(*opening->value, 0.5);
  expectEveryChangeChecked(c, w);
  // The scene unchanged refuses the opening's pose: the change is what gives the view.
  EXPECT_FALSE(solvedInWhole(c.scene, opening->pose));
}

// A blocking part: the door of a cupboard against a wall; removing the door opens the view,
// removing the back does not (the wall stays). The parts are ranked by the spots they block.
TEST(task_WhyNot, CupboardDoorIsThePartToRemove) {
  const Case c = testScene("cupboard_door");
  WhyNotOptions options = untimed();
  options.parts_to_try = 6;  // every part of the cupboard
  const WhyNot w = whyNot(c.scene, *c.model, c.start, options);
  EXPECT_EQ(w.spots_seeing, 0U);
  const auto& parts = w.blocking_parts;
  EXPECT_TRUE(std::any_of(parts.begin(), parts.end(),
                          [](const BlockingPart& b) { return b.name == "cupboard_door"; }));
  for (std::size_t i = 1; i < parts.size(); ++i)
    EXPECT_GE(parts[i - 1].spots_blocked, parts[i].spots_blocked);  // ranked
  // The door opens a view; so may a side panel (seen from the side), never the back alone.
  const WhyNotChange* door = nullptr;
  for (const auto& change : w.changes) {
    if (change.kind != "remove_part") continue;
    EXPECT_NE(change.part, "cupboard_back");
    EXPECT_NE(change.part, "room_wall");
    if (change.part == "cupboard_door") door = &change;
  }
  ASSERT_NE(door, nullptr);
  expectEveryChangeChecked(c, w);
  EXPECT_FALSE(solvedInWhole(c.scene, door->pose));
}

// A target that needs a step: inside a pen too tight to stand in, below its walls' top.
TEST(task_WhyNot, WalledPenNeedsAStep) {
  const Case c = testScene("walled_pen");
  const WhyNot w = whyNot(c.scene, *c.model, c.start, untimed());
  const WhyNotChange* step = changeOfKind(w, "step");
  ASSERT_NE(step, nullptr);
  EXPECT_GE(*step->value, 0.3);  // the eye (1.63 m) must rise above the walls (1.85 m)
  EXPECT_LE(*step->value, 0.7);
  EXPECT_NEAR(step->pose.z, c.start.z + *step->value, 1e-12);
  expectEveryChangeChecked(c, w);
  // The heights are tried from the lowest up, each at every spot, so the step reported is the
  // lowest that gives a view, unless the time budget cut the search short.
  EXPECT_FALSE(w.truncated);
  // Standing on the floor there, the same pose is not solved.
  bb::DynamicState on_floor = step->pose;
  on_floor.z = c.start.z;
  EXPECT_FALSE(solvedInWhole(c.scene, on_floor));
}

// The neck: a target high in a shaft is seen only looking up far beyond the 45-degree limit.
TEST(task_WhyNot, ShaftNeedsMoreNeckExtension) {
  const Case c = testScene("shaft");
  const WhyNot w = whyNot(c.scene, *c.model, c.start, untimed());
  const WhyNotChange* neck = changeOfKind(w, "neck_extension");
  ASSERT_NE(neck, nullptr);
  EXPECT_EQ(neck->unit, "deg");
  EXPECT_LT(*neck->value, -45.0);  // extension is negative alpha
  EXPECT_GT(*neck->value, -90.0);
  expectEveryChangeChecked(c, w);  // refused within the limits, solved with them widened
}

// The bundled study's hidden target: frame_bracket behind the forward frame of aircraft_trap.
TEST(task_WhyNot, AircraftFrameBracketHasACheckedChange) {
  Case c = load(testing::sourceDir() / "scenes" / "aircraft_trap.json");
  c.start.target[0] = 1.0;
  c.start.target[1] = 0.0;
  c.start.target[2] = 2.30;
  const WhyNot w = whyNot(c.scene, *c.model, c.start, untimed());
  EXPECT_FALSE(w.truncated);
  ASSERT_FALSE(w.blocking_parts.empty());
  EXPECT_EQ(w.blocking_parts.front().name, "belly_skin");
  // Seen through a longer trap opening, or with the skin away; the forward frame stays in the way
  // of every spot under the present opening.
  const WhyNotChange* removal = changeOfKind(w, "remove_part");
  ASSERT_NE(removal, nullptr);
  EXPECT_EQ(removal->part, "belly_skin");
  const WhyNotChange* opening = changeOfKind(w, "opening");
  ASSERT_NE(opening, nullptr);
  EXPECT_GT(*opening->value, 0.6);  // the trap is 0.6 m long now
  expectEveryChangeChecked(c, w);
}

}  // namespace
}  // namespace mkp::task
