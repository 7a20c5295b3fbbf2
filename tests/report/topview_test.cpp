// The SVG top view with the body (issue 25): the trajectory's "body" is read back, the final
// manikin's members are drawn where that body puts them, and a scene's reach point is marked.
#include "mkp/report/topview.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "mkp/manikin/manikin.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"

namespace mkp::report {
namespace {

namespace fs = std::filesystem;

std::string svgOf(const scene::Scene& sc, const std::vector<PoseSample>& traj) {
  std::ostringstream out;
  writeTopView(out, sc, traj);
  return out.str();
}

/// The marker's title as writeTopView spells the point (2 decimals).
std::string fmt_point(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "reach point (%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
  return buf;
}

/// The points of the final manikin's member polygons, in member order.
std::vector<std::string> memberPolygons(const std::string& svg) {
  static const std::regex re("<polygon points=\"([^\"]*)\" fill=\"#ff7f0e\"");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1]);
  return out;
}

TEST(topview, ReadsTheBodyOfATrajectoryLine) {
  testing::TempDir dir;
  const fs::path f = dir.path() / "t.jsonl";
  std::ofstream(f)
      << R"({"tick":0,"x":0,"y":0,"theta":0,"z":0,"alpha":0,"beta":0,"theta_b":0,"eps":0.01})"
      << "\n"
      << R"({"tick":1,"x":0.1,"y":0,"theta":0,"z":0,"alpha":0,"beta":0,"theta_b":0,"eps":0.01,)"
      << R"("body":{"posture":1,"trunk_flexion":0.4,"pelvis_drop":0.005,)"
      << R"("arm_l":[0,0.087,0,0,0,0,0],"arm_r":[1.1,0.2,0.1,1.3,0,0.05,0]}})"
      << "\n";
  const auto t = readTrajectory(f);
  ASSERT_EQ(t.size(), 2U);
  EXPECT_EQ(t[0].body, manikin::neutralBody());  // no "body": the resting one
  const auto& b = t[1].body;
  EXPECT_EQ(b.posture, manikin::Posture::kStoop);
  EXPECT_EQ(b.trunk_flexion, 0.4);
  EXPECT_EQ(b.pelvis_drop, 0.005);
  EXPECT_EQ(b.armOf(manikin::Side::kRight).shoulder_flexion, 1.1);
  EXPECT_EQ(b.armOf(manikin::Side::kRight).elbow_flexion, 1.3);
  EXPECT_EQ(b.armOf(manikin::Side::kRight).wrist_flexion, 0.05);
  EXPECT_EQ(b.armOf(manikin::Side::kLeft).shoulder_abduction, 0.087);

  // A body with six joints in an arm is an error naming the file and the line.
  std::ofstream(f, std::ios::app)
      << R"({"tick":2,"x":0,"y":0,"theta":0,"body":{"posture":0,"trunk_flexion":0,)"
      << R"("pelvis_drop":0,"arm_l":[0,0,0,0,0,0],"arm_r":[0,0,0,0,0,0,0]}})"
      << "\n";
  try {
    (void)readTrajectory(f);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string() + ": line 3: body: 6 arm joints, not 7"),
              std::string::npos)
        << e.what();
  }
}

TEST(topview, TheFinalManikinIsDrawnWithItsBody) {
  const auto sc = scene::loadScene(testing::sourceDir() / "scenes" / "aircraft_trap.json");
  const manikin::Manikin man(sc.manikin.stature);
  PoseSample rest;
  rest.x = sc.manikin.start_x;
  rest.y = sc.manikin.start_y;
  rest.theta = 0.3;
  PoseSample reach = rest;  // the right arm raised forward, the elbow bent
  reach.body.armOf(manikin::Side::kRight).shoulder_flexion = 1.4;
  reach.body.armOf(manikin::Side::kRight).elbow_flexion = 0.6;
  PoseSample stoop = rest;
  stoop.body.posture = manikin::Posture::kStoop;
  stoop.body.trunk_flexion = 1.0;

  const auto a = memberPolygons(svgOf(sc, {rest}));
  const auto b = memberPolygons(svgOf(sc, {reach}));
  const auto c = memberPolygons(svgOf(sc, {stoop}));
  ASSERT_EQ(a.size(), man.members().size());
  ASSERT_EQ(b.size(), a.size());
  ASSERT_EQ(c.size(), a.size());
  const auto at = [&](const std::vector<std::string>& p, const char* name) {
    return p[man.memberIndex(name)];
  };
  // The raised arm shows in its members only.
  EXPECT_NE(at(b, "hand_r"), at(a, "hand_r"));
  EXPECT_NE(at(b, "forearm_r"), at(a, "forearm_r"));
  EXPECT_EQ(at(b, "hand_l"), at(a, "hand_l"));
  EXPECT_EQ(at(b, "trunk"), at(a, "trunk"));
  // A stoop carries the trunk, head and arms forward; the legs stay.
  EXPECT_NE(at(c, "trunk"), at(a, "trunk"));
  EXPECT_NE(at(c, "head"), at(a, "head"));
  EXPECT_EQ(at(c, "foot_l"), at(a, "foot_l"));
  EXPECT_NE(svgOf(sc, {stoop}).find("deg, stoop)"), std::string::npos);  // in the caption
}

TEST(topview, MarksTheReachPointOfTheScene) {
  const auto panel = scene::loadScene(testing::sourceDir() / "scenes" / "reach_panel.json");
  ASSERT_TRUE(panel.reach.has_value());
  const std::string svg = svgOf(panel, {});
  const auto g = svg.find("<g id=\"reach\"");
  ASSERT_NE(g, std::string::npos) << svg;
  const auto& r = panel.reach->xyz_W;
  EXPECT_NE(svg.find(fmt_point(r), g), std::string::npos) << svg.substr(g, 300);
  // No reach in the scene: no marker.
  const auto trap = scene::loadScene(testing::sourceDir() / "scenes" / "aircraft_trap.json");
  EXPECT_EQ(svgOf(trap, {}).find("id=\"reach\""), std::string::npos);
}

// A reach alone asks no view: the top view draws no target and no vision cone (the reach point
// is marked); a scene with a target to see keeps both.
TEST(topview, AReachAloneHasNoTargetAndNoCone) {
  const auto panel = scene::loadScene(testing::sourceDir() / "scenes" / "reach_panel.json");
  ASSERT_FALSE(panel.see_target);
  const std::string svg = svgOf(panel, {});
  EXPECT_EQ(svg.find("<title>target"), std::string::npos) << svg;
  EXPECT_EQ(svg.find("vision cone"), std::string::npos) << svg;
  EXPECT_NE(svg.find("<g id=\"reach\""), std::string::npos) << svg;
  const auto trap = scene::loadScene(testing::sourceDir() / "scenes" / "aircraft_trap.json");
  const std::string seen = svgOf(trap, {});
  EXPECT_NE(seen.find("<title>target ("), std::string::npos) << seen;
  EXPECT_NE(seen.find("<title>vision cone"), std::string::npos) << seen;
}

}  // namespace
}  // namespace mkp::report
