// STEP mock-ups end to end through scripts/solve.sh (real server and agent processes): the STEP
// version of shelf_blocks solves like the primitive scene, the parts filter reaches the solve,
// report lines name the part involved, every bad STEP file is one line and exit 2, and the
// lower fuselage (the paper's fig. 10 as DMU data) is solved through its trap door.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "process.hpp"
#include "step_fixtures.hpp"

namespace mkp::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct Solve {
  RunResult run;
  nlohmann::json report;
};

Solve solve(const TempDir& dir, const fs::path& scene, const std::string& tag,
            std::vector<std::string> extra = {}) {
  const fs::path out = dir.path() / tag;
  fs::create_directories(out);
  std::vector<std::string> argv = {(sourceDir() / "scripts" / "solve.sh").string(), scene.string(),
                                   "--report", (out / "report.json").string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Solve s;
  s.run = run(argv, 90s);
  std::ifstream in(out / "report.json");
  if (in) s.report = nlohmann::json::parse(in, nullptr, false);
  if (s.report.contains("session")) {
    EXPECT_TRUE(shmLeftovers(s.report["session"].get<std::string>()).empty())
        << "segments left in /dev/shm";
  }
  return s;
}

double num(const nlohmann::json& r, const char* key) { return r.at("final").at(key).get<double>(); }

/// A scene file in `dir` around one obstacle entry; the target and start as given.
fs::path writeScene(const fs::path& dir, const std::string& obstacle, const std::string& target,
                    const std::string& start) {
  const fs::path p = dir / "scene.json";
  std::ofstream(p) << R"({"obstacles": [)" << obstacle << R"(], "target": {"xyz": )" << target
                   << R"(}, "manikin": {"start": )" << start << "}}";
  return p;
}

TEST(system_Step, ShelfBlocksFromStepSolvesLikeThePrimitiveScene) {
  TempDir dir;
  const auto cad = solve(dir, sourceDir() / "scenes" / "shelf_blocks_step.json", "step",
                         {"--max-ticks", "4000"});
  const auto prim =
      solve(dir, sourceDir() / "scenes" / "shelf_blocks.json", "prim", {"--max-ticks", "4000"});
  ASSERT_EQ(cad.run.code, 0) << cad.run.out << cad.run.err;
  ASSERT_EQ(prim.run.code, 0) << prim.run.out << prim.run.err;
  EXPECT_TRUE(cad.report.at("solved").get<bool>());
  EXPECT_TRUE(cad.report.at("collision_free").get<bool>());
  EXPECT_TRUE(cad.report.at("target_visible").get<bool>());
  // Same boxes (to rounding of mm -> m): the same walk round the shelf to the same place.
  EXPECT_NEAR(cad.report.at("ticks").get<double>(), prim.report.at("ticks").get<double>(),
              0.05 * prim.report.at("ticks").get<double>());
  for (const char* k : {"x", "y"}) EXPECT_NEAR(num(cad.report, k), num(prim.report, k), 0.02) << k;
  EXPECT_NEAR(num(cad.report, "theta_deg"), num(prim.report, "theta_deg"), 1.0);
  EXPECT_NEAR(num(cad.report, "alpha_deg"), num(prim.report, "alpha_deg"), 1.0);
  EXPECT_LE(num(cad.report, "eye_target_m"), 2.0 + 1e-6);  // within the viewing distance
  // The server's log says what the STEP load gave.
  EXPECT_NE(readFile(dir.path() / "step" / "server.log")
                .find("shelf_room.step: 5 of 5 parts, 60 triangles"),
            std::string::npos)
      << readFile(dir.path() / "step" / "server.log");
}

TEST(system_Step, DroppedPartIsGoneFromTheSolve) {
  TempDir dir;
  writeShelfRoom(dir.path() / "room.step");
  // Without the shelf the target is in sight from the start: straight ahead, no step aside.
  const auto scene =
      writeScene(dir.path(), R"({"mesh": "room.step", "parts": {"drop": ["shelf_unit"]}})",
                 "[0.0, 3.25, 1.45]", R"({"x": 0, "y": 0})");
  const auto s = solve(dir, scene, "drop", {"--max-ticks", "4000"});
  ASSERT_EQ(s.run.code, 0) << s.run.out << s.run.err;
  EXPECT_NEAR(num(s.report, "x"), 0.0, 0.1);  // the navigator's spots: on its 10 cm grid
  EXPECT_LE(num(s.report, "eye_target_m"), 2.0 + 1e-6);
}

TEST(system_Step, ReportNamesTheBlockingPart) {
  TempDir dir;
  writeBay(dir.path() / "bay.step");
  // The bay at scale 5: rack_2's panel spans x [-0.25, 0.25], y [9.5, 10.5], z [0, 1.5]; the
  // manikin at y = 12 looks (-y) at a target behind it.
  const auto scene = writeScene(
      dir.path(), R"({"mesh": "bay.step", "scale": 5, "parts": {"drop": ["floor_plate"]}})",
      "[0.0, 8.0, 1.0]", R"({"x": 0, "y": 12, "theta_deg": 180})");
  const auto s = solve(dir, scene, "cone", {"--max-ticks", "1"});
  ASSERT_EQ(s.run.code, 1) << s.run.out << s.run.err;
  EXPECT_FALSE(s.report.at("target_visible").get<bool>());
  EXPECT_EQ(s.report.at("cone_blocked_by"), nlohmann::json::array({"bay/rack_2/panel"}));
  EXPECT_NE(s.run.out.find("cone blocked by bay/rack_2/panel"), std::string::npos) << s.run.out;
}

TEST(system_Step, ReportNamesTheCollidingPart) {
  TempDir dir;
  writeBay(dir.path() / "bay.step");
  // rack_1's pipe at scale 5: axis x = 2.5, y = 5, radius 0.25, height 2 m; the manikin in it.
  const auto scene = writeScene(
      dir.path(), R"({"mesh": "bay.step", "scale": 5, "parts": {"drop": ["floor_plate"]}})",
      "[0.0, 8.0, 1.0]", R"({"x": 2.5, "y": 5.0})");
  const auto s = solve(dir, scene, "collide", {"--max-ticks", "1"});
  ASSERT_EQ(s.run.code, 1) << s.run.out << s.run.err;
  EXPECT_FALSE(s.report.at("collision_free").get<bool>());
  const auto& list = s.report.at("collisions");
  ASSERT_FALSE(list.empty());
  for (const auto& c : list) {
    EXPECT_EQ(c.at("obstacles"), nlohmann::json::array({"bay/rack_1/pipe"})) << c.dump();
  }
  EXPECT_NE(s.run.out.find("with bay/rack_1/pipe"), std::string::npos) << s.run.out;
}

TEST(system_Step, BadStepFilesAreOneLineAndExit2) {
  TempDir dir;
  std::vector<std::pair<fs::path, std::string>> cases;
  cases.emplace_back(dir.path() / "missing.step", "STEP file not found");
  for (const auto kind : kAllBadSteps) {
    const fs::path f = dir.path() / ("bad_" + std::to_string(static_cast<int>(kind)) + ".step");
    writeBadStep(kind, f);
    cases.emplace_back(f, expectedProblem(kind));
  }
  for (const auto& [file, problem] : cases) {
    const auto scene = writeScene(dir.path(), R"({"mesh": ")" + file.filename().string() + "\"}",
                                  "[0, 2, 1.5]", "{}");
    const auto s = solve(dir, scene, "bad", {"--max-ticks", "10"});
    EXPECT_EQ(s.run.code, 2) << file << "\n" << s.run.out << s.run.err;
    // Exactly one line names the file and the problem (after solve.sh's own heading).
    std::istringstream err(s.run.err);
    int lines = 0;
    for (std::string line; std::getline(err, line);) {
      if (line.find(file.string() + ": " + problem) != std::string::npos) ++lines;
    }
    EXPECT_EQ(lines, 1) << s.run.err;
    EXPECT_FALSE(s.report.is_object()) << "no report for bad input";
  }
}

// scenes/lower_fuselage.json on the same assembly, written here by the fixture and tessellated at
// 10 mm and 45 deg (about 59k triangles instead of the shipped scene's 1.14 million, so that the
// six agents build their models in seconds under ASan): the manikin walks under the belly and
// looks up through the trap at connector J12 of rack 1; the skin and the floor panels are
// surfaces, every other part a solid.
TEST(system_Step, LowerFuselageIsSolvedThroughTheTrapDoor) {
  TempDir dir;
  writeLowerFuselage(dir.path() / "lower_fuselage.step");
  std::ifstream in(sourceDir() / "scenes" / "lower_fuselage.json");
  nlohmann::json scene = nlohmann::json::parse(in);
  ASSERT_EQ(scene["obstacles"][0]["mesh"], "cad/lower_fuselage.step");
  scene["obstacles"][0]["mesh"] = "lower_fuselage.step";
  scene["obstacles"][0]["linear_deflection"] = 0.01;
  scene["obstacles"][0]["angular_deflection_deg"] = 45;
  const fs::path file = dir.path() / "lower_fuselage.json";
  std::ofstream(file) << scene.dump(1);
  const auto s = solve(dir, file, "lf", {"--max-ticks", "2000", "--startup-timeout", "120"});
  ASSERT_EQ(s.run.code, 0) << s.run.out << s.run.err;
  EXPECT_TRUE(s.report.at("solved").get<bool>());
  EXPECT_EQ(s.report.at("target_part"), "lower_fuselage/bay/rack_1/connector_J12");
  // Under the belly beside the trap (the opening spans x, y in +-0.3 x +-0.25), on the -y side
  // (the door hangs on the +y side), looking up.
  EXPECT_NEAR(num(s.report, "x"), -0.3, 0.25);
  EXPECT_NEAR(num(s.report, "y"), -0.6, 0.25);
  EXPECT_LT(num(s.report, "alpha_deg"), -20.0);
  EXPECT_LE(num(s.report, "eye_target_m"), 2.0 + 1e-6);
  const auto& g = s.report.at("geometry");
  EXPECT_EQ(g.at("obstacles"), 318);  // 317 parts and the tool cart
  EXPECT_EQ(g.at("solids"), 318 - 19);
  ASSERT_EQ(g.at("surfaces").size(), 19u) << g.dump();
  EXPECT_EQ(g.at("surfaces")[0], "skin");
  for (int i = 1; i <= 18; ++i) {
    EXPECT_EQ(g.at("surfaces")[static_cast<std::size_t>(i)],
              "lower_fuselage/floor/floor_panel_" + std::to_string(i));
  }
  const std::string log = readFile(dir.path() / "lf" / "server.log");
  const auto at = log.find("lower_fuselage.step: 317 of 317 parts, ");
  ASSERT_NE(at, std::string::npos) << log;
  const long triangles =
      std::stol(log.substr(at + std::string("lower_fuselage.step: 317 of 317 parts, ").size()));
  EXPECT_GT(triangles, 40000);
  EXPECT_LT(triangles, 100000);
}

}  // namespace
}  // namespace mkp::testing
