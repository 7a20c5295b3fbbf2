// scripts/solve.sh end to end: solved scenes, the U trap with and without its waypoint, bad input,
// report consistency and a clean /dev/shm after every run.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mkp/mesh/tri_mesh.hpp"
#include "process.hpp"
#include "shell_meshes.hpp"

namespace mkp::testing {
namespace {

using namespace std::chrono_literals;

struct Solve {
  RunResult run;
  nlohmann::json report;
};

/// `scene`: a shipped scene's name, or a path under the source tree.
Solve solve(const TempDir& dir, const std::string& scene, std::vector<std::string> extra = {}) {
  const auto file = scene.find('/') == std::string::npos
                        ? sourceDir() / "scenes" / (scene + ".json")
                        : sourceDir() / scene;
  std::vector<std::string> argv = {(sourceDir() / "scripts" / "solve.sh").string(), file.string(),
                                   "--report", (dir.path() / "report.json").string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Solve s;
  s.run = run(argv, 90s);
  std::ifstream in(dir.path() / "report.json");
  if (in) s.report = nlohmann::json::parse(in, nullptr, false);
  if (s.report.contains("session")) {
    EXPECT_TRUE(shmLeftovers(s.report["session"].get<std::string>()).empty())
        << "segments left in /dev/shm";
  }
  return s;
}

void expectSolvedReport(const Solve& s, const TempDir& dir) {
  ASSERT_EQ(s.run.code, 0) << s.run.out << s.run.err;
  const auto& r = s.report;
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r.at("solved").get<bool>());
  EXPECT_TRUE(r.at("collision_free").get<bool>());
  EXPECT_TRUE(r.at("target_visible").get<bool>());
  EXPECT_FALSE(r.contains("failed"));
  const auto& f = r.at("final");
  for (const char* k : {"x", "y", "theta_deg", "z", "alpha_deg", "beta_deg", "theta_b_deg",
                        "cone_deg", "eye_target_m"}) {
    EXPECT_TRUE(f.at(k).is_number()) << k;
  }
  EXPECT_LE(f.at("gaze_error_deg").get<double>(), f.at("cone_deg").get<double>() + 1e-9);
  const auto& g = f.at("gaze_dir");
  EXPECT_NEAR(std::hypot(g[0].get<double>(), g[1].get<double>(), g[2].get<double>()), 1.0, 1e-9);
  EXPECT_EQ(f.at("eye_xyz").size(), 3u);
  EXPECT_TRUE(r.at("conditions").at("head_within_limits").get<bool>());
  // Consistent with the raw state.
  EXPECT_NEAR(f.at("x").get<double>(), r.at("state").at("trunk").at("x").get<double>(), 1e-12);
  EXPECT_NEAR(f.at("alpha_deg").get<double>(),
              r.at("state").at("head").at("alpha").get<double>() * 180 / M_PI, 1e-9);
  const auto& c = r.at("comfort");
  EXPECT_GE(c.at("rula_neck").get<int>(), 1);
  EXPECT_LE(c.at("rula_neck").get<int>(), 6);
  const std::string iso = c.at("iso11226");
  EXPECT_TRUE(iso == "acceptable" || iso == "conditional" || iso == "not_acceptable") << iso;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "trajectory.jsonl"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "topview.svg"));
  EXPECT_NE(readFile(dir.path() / "topview.svg").find("</svg>"), std::string::npos);
  EXPECT_NE(s.run.out.find("task solved"), std::string::npos) << s.run.out;
}

TEST(system_Solve, OpenRoom) {
  TempDir dir;
  const auto s = solve(dir, "open_room", {"--max-ticks", "3000"});
  expectSolvedReport(s, dir);
}

TEST(system_Solve, AircraftTrap) {
  TempDir dir;
  const auto s = solve(dir, "aircraft_trap", {"--max-ticks", "4000"});
  expectSolvedReport(s, dir);
  // Under the trap on the -x side of the hole, facing +x, looking up: a target above the eyes
  // needs neck extension, which ISO 11226 does not accept without head support, and the report
  // says so.
  const auto& f = s.report["final"];
  EXPECT_NEAR(f["x"].get<double>(), -0.55, 0.15);
  EXPECT_NEAR(f["y"].get<double>(), 0.0, 0.3);
  EXPECT_LT(f["alpha_deg"].get<double>(), -30.0);
  EXPECT_EQ(s.report["comfort"]["iso11226"], "not_acceptable");
  EXPECT_EQ(s.report["comfort"]["iso11226_rule"], "head_extension_unsupported");
}

TEST(system_Solve, ShelfBlocks) {
  TempDir dir;
  const auto s = solve(dir, "shelf_blocks", {"--max-ticks", "4000"});
  expectSolvedReport(s, dir);
  // Within the task's viewing distance (the scene's default, 0.4-2 m), in an ISO 11226
  // acceptable posture: the comfort agent's work.
  EXPECT_LE(s.report["final"]["eye_target_m"].get<double>(), 2.0 + 1e-6);
  EXPECT_EQ(s.report["comfort"]["iso11226"], "acceptable");
}

/// The build's default agent set with some agents paused, as a file for solve.sh --agents.
std::filesystem::path agentSetWithPaused(const TempDir& dir,
                                         const std::vector<std::string>& names) {
  std::ifstream in(binDir() / "default_set.json");
  auto set = nlohmann::json::parse(in);
  for (auto& a : set["agents"]) {
    for (const auto& n : names) {
      if (a["name"] == n) a["paused"] = true;
    }
  }
  auto path = dir.path() / "agents_paused.json";
  std::ofstream(path) << set.dump(2);
  return path;
}

TEST(system_Solve, UTrapIsSolvedByTheDefaultSet) {
  TempDir dir;
  const auto s = solve(dir, "u_trap", {"--max-ticks", "4000"});
  expectSolvedReport(s, dir);
  EXPECT_NE(s.run.out.find("task solved"), std::string::npos);
}

// The paper's local minimum: with the navigator paused, only the operator gets the manikin out.
TEST(system_Solve, UTrapIsNotSolvedWithTheNavigatorPaused) {
  TempDir dir;
  const auto agents = agentSetWithPaused(dir, {"navigator"});
  const auto s = solve(dir, "u_trap", {"--max-ticks", "2500", "--agents", agents.string()});
  EXPECT_EQ(s.run.code, 1) << s.run.out << s.run.err;
  ASSERT_TRUE(s.report.is_object());
  EXPECT_FALSE(s.report["solved"].get<bool>());
  EXPECT_TRUE(s.report.contains("failed"));
  EXPECT_LT(s.report["final"]["y"].get<double>(), 2.45);  // still in the pocket
  EXPECT_NE(s.run.out.find("NOT solved"), std::string::npos);
  // Why not: the scene has a pose that sees the target; the agents did not get there.
  const auto& changes = s.report.at("why_not").at("changes");
  EXPECT_TRUE(std::any_of(changes.begin(), changes.end(), [](const nlohmann::json& c) {
    return c.at("kind") == "viewing_spot" && c.at("checked").get<bool>();
  })) << s.report["why_not"].dump();
}

// Why not, in report.json and the summary line: the walled pen's target needs a step.
TEST(system_Solve, AnUnsolvedTargetSaysWhyNotAndWhatWouldChangeIt) {
  TempDir dir;
  const auto s = solve(dir, "tests/data/why_not/walled_pen.json", {"--max-ticks", "1500"});
  EXPECT_EQ(s.run.code, 1) << s.run.out << s.run.err;
  ASSERT_TRUE(s.report.is_object());
  const auto& w = s.report.at("why_not");
  ASSERT_FALSE(w.at("blocking_parts").empty());
  EXPECT_TRUE(w.at("blocking_parts")[0].get<std::string>().rfind("pen_", 0) == 0);
  bool step = false;
  for (const auto& c : w.at("changes")) {
    EXPECT_TRUE(c.at("checked").get<bool>()) << c.dump();
    EXPECT_TRUE(c.contains("part") || c.contains("value")) << c.dump();
    step = step || (c.at("kind") == "step" && c.at("value").get<double>() > 0.3);
  }
  EXPECT_TRUE(step) << w.dump();
  EXPECT_NE(s.run.out.find("why not: hidden by pen_"), std::string::npos) << s.run.out;
  EXPECT_NE(s.run.out.find("a step or platform"), std::string::npos) << s.run.out;
}

TEST(system_Solve, UTrapIsSolvedWithTheWaypointAndTheNavigatorPaused) {
  TempDir dir;
  const auto agents = agentSetWithPaused(dir, {"navigator"});
  const auto s = solve(
      dir, "u_trap", {"--max-ticks", "6000", "--waypoint", "2.4,2.9", "--agents", agents.string()});
  expectSolvedReport(s, dir);
}

TEST(system_Solve, UTrapIsSolvedWithTheWaypoint) {
  TempDir dir;
  const auto s = solve(dir, "u_trap", {"--max-ticks", "6000", "--waypoint", "2.4,2.9"});
  expectSolvedReport(s, dir);
}

// One shipped scene per room family of the benchmark (bench/tasks/random_rooms.hpp): the default
// agent set solves each through scripts/solve.sh, within the task's viewing distance.
class system_SolveFamily : public ::testing::TestWithParam<const char*> {};
TEST_P(system_SolveFamily, SolvedWithinTheViewingDistance) {
  TempDir dir;
  const auto s = solve(dir, GetParam(), {"--max-ticks", "6000"});
  expectSolvedReport(s, dir);
  const double d = s.report["final"]["eye_target_m"].get<double>();
  EXPECT_GE(d, 0.4 - 1e-6);
  EXPECT_LE(d, 2.0 + 1e-6);
}
INSTANTIATE_TEST_SUITE_P(Families, system_SolveFamily,
                         ::testing::Values("clutter", "wall_gap", "pocket", "overhead_hatch",
                                           "floor_panel"));

// The trunk headings cross the processes: the navigator posts a route walked sideways and a spot
// turned from the target, the server keeps them on the blackboard and in the trajectory, and
// attraction walks it (tests/agents/data/side_step.json says why this room needs both).
TEST(system_Solve, SideStepsAndStandsTurnedThroughClutter) {
  TempDir dir;
  const auto s = solve(dir, "tests/agents/data/side_step.json", {"--max-ticks", "6000"});
  expectSolvedReport(s, dir);
  const auto& state = s.report.at("state");
  ASSERT_EQ(state.at("spot").size(), 3u) << state.dump();  // [x, y, heading]
  const double heading = state.at("spot")[2].get<double>();
  EXPECT_NEAR(std::remainder(state.at("trunk").at("theta").get<double>() - heading, 2 * M_PI), 0,
              2 * M_PI / 180);
  EXPECT_GT(std::abs(s.report.at("final").at("theta_b_deg").get<double>()), 10.0)
      << "the head makes up for the turned trunk";
  ASSERT_FALSE(state.at("waypoints").empty());
  for (const auto& w : state.at("waypoints")) EXPECT_EQ(w.size(), 3u) << w.dump();
}

// The viewing distance is the agents' aim, not part of the solve predicate: a target the neck can
// only aim at from farther is solved there, and the report says that the distance is not met.
TEST(system_Solve, AHighTargetIsSolvedBeyondTheViewingDistanceAndTheReportSaysSo) {
  TempDir dir;
  const auto s = solve(dir, "tests/agents/data/high_hatch.json", {"--max-ticks", "6000"});
  expectSolvedReport(s, dir);
  EXPECT_GT(s.report["final"]["eye_target_m"].get<double>(), 2.0);
  EXPECT_FALSE(s.report["final"]["within_viewing_distance"].get<bool>());
  EXPECT_NE(s.run.out.find("outside the task's viewing distance, 0.40-2.00 m"), std::string::npos)
      << s.run.out;
  TempDir other;
  const auto open_room = solve(other, "open_room");
  EXPECT_TRUE(open_room.report["final"]["within_viewing_distance"].get<bool>());
}

// A fuselage section as CAD exports it: the skin an open cylindrical surface round the manikin,
// the floor a single face. Both are surfaces (only a crossing collides); before they were, every
// member "collided with skin" from tick 1 (ray parity inside a tube) and the manikin walked out
// through the open end. The report names them.
TEST(system_Solve, InsideAnOpenFuselageSkinTheTargetOnARackIsSeen) {
  TempDir dir;
  test::writeObj(dir.path() / "skin.obj",
                 mesh::transformed(test::openTube(2.2, 8.0, 96, 16),
                                   Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.9))));
  mesh::TriMesh floor;
  floor.vertices = {{0, -1.9, 0}, {8, -1.9, 0}, {8, 1.9, 0}, {0, 1.9, 0}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  test::writeObj(dir.path() / "floor.obj", floor);
  const auto scene = dir.path() / "fuselage.json";
  std::ofstream(scene) << R"({
    "name": "open_skin_section",
    "obstacles": [
      {"name": "skin", "mesh": "skin.obj"},
      {"name": "floor", "mesh": "floor.obj"},
      {"name": "rack", "box": [0.6, 0.5, 1.6], "pose": {"xyz": [5.0, 1.2, 0.8]}},
      {"name": "seat_row", "box": [0.5, 1.2, 0.5], "pose": {"xyz": [2.5, -1.0, 0.25]}}
    ],
    "target": {"xyz": [5.0, 0.92, 1.3]},
    "manikin": {"stature": 1.75, "start": {"x": 1.0, "y": 0.0, "theta_deg": -90}}
  })";
  const auto s = solve(dir, scene.string(), {"--max-ticks", "6000"});
  expectSolvedReport(s, dir);
  const auto& g = s.report.at("geometry");
  EXPECT_EQ(g.at("surfaces"), nlohmann::json::array({"skin", "floor"})) << g.dump();
  EXPECT_EQ(g.at("solids").get<int>(), 2);
  const std::string log = readFile(dir.path() / "server.log");
  EXPECT_NE(log.find("obstacle 'skin': surface"), std::string::npos) << log;
}

// A small target named by its part (a 20 mm nut on a bracket: the target is its open face's
// centre, 5 mm from the nut's size), a guard hiding it from in front: the agents see it obliquely
// from about 2 m, where a cone wider than the target would meet the bracket (task_SmallTarget).
TEST(system_Solve, ASmallTargetOnANutIsSeenObliquelyPastAGuard) {
  TempDir dir;
  const auto scene = dir.path() / "nut.json";
  std::ofstream(scene) << R"({
    "name": "nut_on_bracket",
    "obstacles": [
      {"name": "bench", "box": [1.2, 0.6, 0.8], "pose": {"xyz": [0, 1.3, 0.4]}},
      {"name": "bracket", "box": [0.3, 0.01, 0.3], "pose": {"xyz": [0, 1.0, 1.4]}},
      {"name": "bay/nut", "box": [0.02, 0.008, 0.02], "pose": {"xyz": [0, 0.991, 1.4]}},
      {"name": "guard", "box": [0.6, 0.05, 1.8], "pose": {"xyz": [-0.1, 0.3, 0.9]}}
    ],
    "target": {"part": "*nut"},
    "manikin": {"start": {"x": 1.5, "y": -1.0}}
  })";
  const auto s = solve(dir, scene.string());
  expectSolvedReport(s, dir);
  EXPECT_EQ(s.report.at("target_part"), "bay/nut");
  EXPECT_NEAR(s.report.at("state").at("target_radius").get<double>(), 0.005, 1e-9);
  EXPECT_NE(s.run.out.find("target on part 'bay/nut'"), std::string::npos) << s.run.out;
  // Oblique: the eye well off the nut face's normal (-y through x = 0).
  const auto& eye = s.report.at("final").at("eye_xyz");
  const double off = std::atan2(eye[0].get<double>(), 0.987 - eye[1].get<double>());
  EXPECT_GT(std::abs(off), 20 * M_PI / 180) << s.report.at("final").dump();
}

/// A solved reach: the report's reach, body and comfort fields, consistent with each other.
void expectReached(const Solve& s, const std::string& posture, double stature = 1.75) {
  ASSERT_EQ(s.run.code, 0) << s.run.out << s.run.err;
  const auto& r = s.report;
  EXPECT_TRUE(r.at("solved").get<bool>());
  EXPECT_TRUE(r.at("collision_free").get<bool>());
  const auto& reach = r.at("reach");
  EXPECT_TRUE(reach.at("reached").get<bool>());
  EXPECT_LE(reach.at("distance").get<double>(), reach.at("tolerance").get<double>());
  const std::string hand = reach.at("hand");
  EXPECT_TRUE(hand == "left" || hand == "right") << hand;
  EXPECT_TRUE(r.at("conditions").at("hand_at_target").get<bool>());
  const auto& f = r.at("final");
  EXPECT_EQ(f.at("posture"), posture) << f.dump();
  const auto& arm = f.at("arm_xyz");
  EXPECT_EQ(arm.at("side"), hand);
  // The hand point of the report is the reach point within the tolerance, and the arm's points
  // are a chain of the manikin's segment lengths (upper arm 0.186 H, forearm 0.146 H).
  double d = 0, upper = 0, fore = 0;
  for (int i = 0; i < 3; ++i) {
    d += std::pow(arm.at("hand")[i].get<double>() - reach.at("xyz")[i].get<double>(), 2);
    upper += std::pow(arm.at("elbow")[i].get<double>() - arm.at("shoulder")[i].get<double>(), 2);
    fore += std::pow(arm.at("wrist")[i].get<double>() - arm.at("elbow")[i].get<double>(), 2);
  }
  EXPECT_LE(std::sqrt(d), reach.at("tolerance").get<double>() + 1e-9);
  EXPECT_NEAR(std::sqrt(upper), 0.186 * stature, 1e-6);
  EXPECT_NEAR(std::sqrt(fore), 0.146 * stature, 1e-6);
  for (const char* side : {"arm_left", "arm_right"}) EXPECT_EQ(f.at(side).size(), 7u) << side;
  const auto& c = r.at("comfort");
  EXPECT_GE(c.at("rula_grand").get<int>(), 1);
  EXPECT_LE(c.at("rula_grand").get<int>(), 7);
  EXPECT_GE(c.at("reba").get<int>(), 1);
  EXPECT_LE(c.at("reba").get<int>(), 15);
  EXPECT_NE(s.run.out.find("hand at the point"), std::string::npos) << s.run.out;
}

// One shipped scene per reach family, through scripts/solve.sh with the default agent set.
TEST(system_SolveReach, AConnectorBehindAPanelThroughItsAccessHole) {
  TempDir dir;
  const auto s = solve(dir, "reach_panel", {"--max-ticks", "4000"});
  expectReached(s, "stand");
  EXPECT_FALSE(s.report.at("conditions").at("view_asked").get<bool>());
  // The forearm goes in along the approach (+y), through the hole at y = 1.0.
  const auto& arm = s.report.at("final").at("arm_xyz");
  EXPECT_LT(arm.at("elbow")[1].get<double>(), 1.0);
  EXPECT_GT(arm.at("wrist")[1].get<double>(), 1.01);
  EXPECT_LE(s.report.at("reach").at("approach_error_deg").get<double>(), 15.0);
}

// A connector as deep behind its hole as the forearm and hand are long (reach_hole seed 20240519,
// which the agents failed before): the arm rises with the trunk back along the hole's axis, then
// the trunk walks in with the arm held (task::WayIn::walk_in).
TEST(system_SolveReach, AConnectorDeepBehindItsHoleByWalkingIn) {
  TempDir dir;
  const auto s = solve(dir, "reach_deep_hole", {"--max-ticks", "4000"});
  std::ifstream scene_file(testing::sourceDir() / "scenes" / "reach_deep_hole.json");
  const nlohmann::json scene = nlohmann::json::parse(scene_file);
  expectReached(s, "stand", scene.at("manikin").at("stature").get<double>());
  EXPECT_LE(s.report.at("reach").at("approach_error_deg").get<double>(), 15.0);
  // The arm rose (a shoulder flexed forward past 1.2 rad) with the trunk on the hole's axis well
  // back from where it ended, and the trunk walked in from there straight along that axis.
  const auto& approach = scene.at("reach").at("approach");
  const Eigen::Vector2d u =
      Eigen::Vector2d(approach[0].get<double>(), approach[1].get<double>()).normalized();
  std::ifstream in(dir.path() / "trajectory.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_FALSE(lines.empty());
  const auto trunkOf = [](const nlohmann::json& l) {
    return Eigen::Vector2d(l.at("x").get<double>(), l.at("y").get<double>());
  };
  const Eigen::Vector2d end = trunkOf(lines.back());
  const auto aside = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - end;
    return std::abs(d.x() * u.y() - d.y() * u.x());
  };
  std::optional<std::size_t> risen;
  for (std::size_t i = 0; i < lines.size() && !risen; ++i) {
    const auto& body = lines[i].at("body");
    if (std::max(body.at("arm_l")[0].get<double>(), body.at("arm_r")[0].get<double>()) > 1.2)
      risen = i;
  }
  ASSERT_TRUE(risen.has_value());
  EXPECT_GT((end - trunkOf(lines[*risen])).dot(u), 0.3) << "back along the axis";
  for (std::size_t i = *risen; i < lines.size(); ++i)
    EXPECT_LE(aside(trunkOf(lines[i])), 0.05) << "off the axis at line " << i;
}

TEST(system_SolveReach, AValveAboveARail) {
  TempDir dir;
  expectReached(solve(dir, "reach_valve", {"--max-ticks", "4000"}), "stand");
}

TEST(system_SolveReach, ABoltUnderAFloorBeamFromAKneel) {
  TempDir dir;
  const auto s = solve(dir, "reach_bolt", {"--max-ticks", "4000"});
  expectReached(s, "kneel");
  EXPECT_GT(s.report.at("final").at("pelvis_drop").get<double>(), 0.3);
}

TEST(system_SolveReach, SeeThroughTheTrapAndHoldTheHandleBesideIt) {
  TempDir dir;
  const auto s = solve(dir, "reach_trap", {"--max-ticks", "4000"});
  expectReached(s, "stand");
  EXPECT_TRUE(s.report.at("target_visible").get<bool>());
  EXPECT_TRUE(s.report.at("conditions").at("gaze_in_cone").get<bool>());
}

TEST(system_SolveReach, APointOutOfReachSaysByHowMuch) {
  TempDir dir;
  // A lamp 3 m up: the manikin walks under it and stretches; the hand stays about 0.9 m short.
  const auto scene = dir.path() / "lamp.json";
  std::ofstream(scene) << R"({
    "name": "high_lamp",
    "obstacles": [{"name": "floor", "box": [6, 6, 0.02], "pose": {"xyz": [0, 0, -0.01]}}],
    "reach": {"xyz": [0.5, 1.5, 3.0]},
    "manikin": {"start": {"x": 0, "y": 0}}
  })";
  const auto s = solve(dir, scene.string(), {"--max-ticks", "1500"});
  EXPECT_EQ(s.run.code, 1) << s.run.out << s.run.err;
  const auto& reach = s.report.at("reach");
  EXPECT_FALSE(reach.at("reached").get<bool>());
  EXPECT_GT(reach.at("why_not").at("beyond_reach_m").get<double>(), 0.5) << reach.dump();
  EXPECT_LT(reach.at("why_not").at("beyond_reach_m").get<double>(), 1.2) << reach.dump();
  EXPECT_EQ(s.report.at("final").at("posture"), "stand");
  EXPECT_NE(s.run.out.find("beyond the arm's reach by"), std::string::npos) << s.run.out;
}

TEST(system_Solve, MissingSceneIsBadInput) {
  TempDir dir;
  const auto r = run(
      {(sourceDir() / "scripts" / "solve.sh").string(), (dir.path() / "nope.json").string()}, 20s);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not found"), std::string::npos) << r.err;
}

TEST(system_Solve, BadWaypointIsBadInput) {
  const auto r = run({(sourceDir() / "scripts" / "solve.sh").string(),
                      (sourceDir() / "scenes" / "u_trap.json").string(), "--waypoint", "2.4"},
                     20s);
  EXPECT_EQ(r.code, 2);
}

}  // namespace
}  // namespace mkp::testing
