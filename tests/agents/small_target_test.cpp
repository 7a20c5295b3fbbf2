// Small targets on parts (task_model.hpp): a 5 mm target on the face of a nut, in an assembly
// written by OpenCASCADE, is seen obliquely from 2 m, where a cone ending wider than the target
// meets the bracket the nut sits on; a cover a centimetre in front of the nut hides it, which only
// the line of sight (the cone ends 2 cm short) can tell. Solve check and navigator ask the same
// TaskModel::coneFree.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "mkp/master/master.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/task/task_model.hpp"
#include "process.hpp"
#include "step_fixtures.hpp"

namespace mkp::task {
namespace {

using Eigen::Vector3d;

// bay { bracket (300 x 10 x 300 mm, its front face at y = 995 mm), nut (20 x 8 x 20 mm on it,
// front face at y = 987 mm), [cover (100 x 2 x 100 mm, 10 mm in front of the nut)] }, the nut at
// about the eye height of a 1.75 m manikin.
scene::Scene nutOnBracket(const testing::TempDir& dir, bool with_cover) {
  testing::StepBuilder b;
  const auto bay = b.assembly("bay");
  b.place(bay, b.box("bracket", 300, 10, 300), {0, 1000, 1630});
  b.place(bay, b.box("nut", 20, 8, 20), {0, 991, 1630});
  if (with_cover) b.place(bay, b.box("cover", 100, 2, 100), {0, 976, 1630});
  b.write(dir.path() / "bay.step");
  std::ofstream(dir.path() / "scene.json") << R"({"obstacles": [{"mesh": "bay.step"}],
    "target": {"part": "nut"}, "manikin": {"stature": 1.75}})";
  return scene::loadScene(dir.path() / "scene.json");
}

// The head aimed at the target from 2 m, 45 degrees off the nut face's normal (-y).
bb::DynamicState obliqueView(const TaskModel& model, const scene::Scene& sc) {
  const bb::DynamicState s0 = master::initialState(sc);
  const Vector3d G = sc.target_W;
  const double d = 2.0, a = M_PI / 4;
  return facingTarget(model, s0, G.x() + d * std::sin(a), G.y() - d * std::cos(a));
}

TEST(task_SmallTarget, AFiveMillimetreTargetOnANutIsSeenAt45Degrees) {
  testing::TempDir dir;
  const scene::Scene sc = nutOnBracket(dir, false);
  ASSERT_EQ(sc.target_part, "nut");
  ASSERT_NEAR(sc.target_radius, 0.005, 1e-12);  // from the nut's size
  ASSERT_NEAR(sc.target_W.y(), 0.987, 1e-6);    // its open face
  const TaskModel model = TaskModel::fromScene(sc);
  const bb::DynamicState at = obliqueView(model, sc);
  const double cone_min = model.params().cone_min;
  const VisionCone c = model.cone(at, cone_min);
  ASSERT_TRUE(c.valid);
  EXPECT_TRUE(c.has_sight);
  // The cone's end is no wider than the target.
  EXPECT_LE(c.height * std::tan(c.half_angle), sc.target_radius + 1e-9);
  EXPECT_FALSE(model.coneBlocked(c)) << "blocked by " << model.coneObstacles(c).size();
  const Evaluation e = evaluate(model, at, 0, false);
  EXPECT_TRUE(e.target_visible);
  EXPECT_TRUE(e.collision_free);
  // The cone of the rule for targets of 2 cm and more (half-angle cone_min at 2 m, 3.5 cm wide at
  // its end, 2 cm short of the face) meets the bracket there.
  const VisionCone wide =
      makeVisionCone(c.p_WE, sc.target_W, sc.target_radius, cone_min, model.params().cone_facets);
  EXPECT_TRUE(model.coneBlocked(wide));
}

TEST(task_SmallTarget, ACoverInFrontOfTheNutHidesItThroughTheLineOfSight) {
  testing::TempDir dir;
  const scene::Scene sc = nutOnBracket(dir, true);
  // The nut's open face is under the cover: the point is chosen on it all the same (the cover is
  // 1 cm off, beyond the probe's 1 mm start but within its 5 cm: the face is not "open"), so the
  // scene falls back to another face; give the point.
  scene::Scene pinned = sc;
  pinned.target_W = Vector3d(0, 0.987, 1.63);
  const TaskModel same = TaskModel::fromScene(pinned);
  const bb::DynamicState at = obliqueView(same, pinned);
  const VisionCone c = same.cone(at, same.params().cone_min);
  ASSERT_TRUE(c.valid);
  EXPECT_TRUE(same.sightBlocked(c));
  EXPECT_TRUE(same.coneBlocked(c));
  std::vector<std::string> names;
  for (const auto o : same.coneObstacles(c)) names.push_back(same.obstacleName(o));
  EXPECT_THAT(names, ::testing::Contains("cover"));
  EXPECT_FALSE(evaluate(same, at, 0, false).target_visible);
}

TEST(task_SmallTarget, TargetsOfTwoCentimetresAndMoreKeepTheirCone) {
  EXPECT_FALSE(smallTarget(0.02));
  EXPECT_TRUE(smallTarget(0.019));
  EXPECT_EQ(coneAngleScale(2.0, 0.03, 1.0 * M_PI / 180), 1.0);
  EXPECT_EQ(coneAngleScale(0.5, 0.005, 1.0 * M_PI / 180),
            std::min(1.0, std::atan(0.005 / 0.48) / (M_PI / 180)));
  // Close enough, the target is wider than the cone's end at cone_min: no scale.
  EXPECT_EQ(coneAngleScale(0.15, 0.005, 2.0 * M_PI / 180), 1.0);
  // At or within the cone's shortening, no cone and no scale.
  EXPECT_EQ(coneAngleScale(0.01, 0.005, 1.0 * M_PI / 180), 1.0);
}

}  // namespace
}  // namespace mkp::task
