// scripts/solve.sh --gltf end to end: the glTF of a real solve holds every obstacle of the scene
// and every member of the manikin, the manikin at the report's final pose; bad paths are one
// line and exit 2 before the run. Runs time out (never hang) and leave nothing in /dev/shm.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "gltf_reader.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "process.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

fs::path shipped(const char* name) {
  return sourceDir() / "scenes" / (std::string(name) + ".json");
}

RunResult solve(const fs::path& scene, const fs::path& report, const std::string& gltf) {
  return run({(sourceDir() / "scripts" / "solve.sh").string(), scene.string(), "--report",
              report.string(), "--max-ticks", "3000", "--gltf", gltf},
             90s);
}

std::size_t lineCount(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

TEST(system_Gltf, SolveWritesTheSceneAndTheFinalPosture) {
  TempDir dir;
  const fs::path report = dir.path() / "report.json", glb = dir.path() / "3d" / "open_room.glb";
  const auto r = solve(shipped("open_room"), report, glb.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("glTF: " + glb.string()), std::string::npos) << r.out;
  const auto rep = nlohmann::json::parse(readFile(report));
  EXPECT_TRUE(shmLeftovers(rep.at("session").get<std::string>()).empty());
  ASSERT_TRUE(fs::exists(glb));
  // Written after the report, so that a failed export never costs the report.
  EXPECT_LE(fs::last_write_time(report), fs::last_write_time(glb));

  const auto nodes = readGltf(glb);
  const auto sc = scene::loadScene(shipped("open_room"));
  const GltfNode* parts = findGltfNode(nodes, "parts");
  ASSERT_NE(parts, nullptr);
  std::vector<std::string> names;
  for (const auto& o : sc.obstacles) names.push_back(o.name);
  EXPECT_EQ(parts->children, names);
  for (const auto& o : sc.obstacles) {
    const GltfNode* n = findGltfNode(nodes, o.name, "parts");
    ASSERT_NE(n, nullptr) << o.name;
    EXPECT_EQ(n->triangles, o.mesh_W.triangles.size()) << o.name;
  }
  const GltfNode* body = findGltfNode(nodes, "manikin");
  ASSERT_NE(body, nullptr);
  EXPECT_EQ(body->children.size(), 16u);
  for (const char* m : {"pelvis", "trunk", "neck", "head", "hand_l", "foot_r"}) {
    EXPECT_NE(findGltfNode(nodes, m, "manikin"), nullptr) << m;
  }
  // The manikin stands where the report says (glTF y up: our (x, y, z) is (x, z, -y)).
  const Eigen::Vector3d t = body->global.col(3).head(3);
  const auto& f = rep.at("final");
  EXPECT_NEAR(t.x(), f.at("x").get<double>(), 1e-5);
  EXPECT_NEAR(-t.z(), f.at("y").get<double>(), 1e-5);
  EXPECT_NE(findGltfNode(nodes, "target"), nullptr);
  EXPECT_NE(findGltfNode(nodes, "vision_cone"), nullptr);
}

TEST(system_Gltf, BadPathsAreOneLineAndExitTwoBeforeTheRun) {
  TempDir dir;
  const fs::path report = dir.path() / "report.json";
  std::ofstream(dir.path() / "a_file") << "x";
  for (const std::string& bad :
       {(dir.path() / "scene.obj").string(), (dir.path() / "a_file" / "x.glb").string()}) {
    const auto r = solve(shipped("open_room"), report, bad);
    EXPECT_EQ(r.code, 2) << bad << r.out << r.err;
    EXPECT_EQ(lineCount(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, HasSubstr(bad));
    EXPECT_FALSE(fs::exists(report)) << "no run for bad input";
  }
  // The server checks the same before it creates a segment: one line, exit 2.
  const std::string session = uniqueSession("gltfbad");
  const auto r = run({(binDir() / "blackboard_server").string(), "--scene",
                      shipped("open_room").string(), "--session", session, "--max-ticks", "1",
                      "--gltf", (dir.path() / "no_dir" / "x.gltf").string()},
                     30s);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cannot write the glTF file"));
  EXPECT_TRUE(shmLeftovers(session).empty());
}

// An export that fails at the end (its directory went away during the run) keeps the report:
// one line on stderr, even with --quiet, and exit 3.
TEST(system_Gltf, AFailedExportAtTheEndKeepsTheReportAndExitsThree) {
  TempDir dir;
  const fs::path gone = dir.path() / "gone", report = dir.path() / "report.json";
  fs::create_directory(gone);
  const std::string session = uniqueSession("gltfend");
  // Realtime without a solve predicate: it runs until stopped.
  const Child c = spawn(
      {(binDir() / "blackboard_server").string(), "--scene", shipped("open_room").string(),
       "--session", session, "--mode", "realtime", "--hz", "50", "--max-ticks", "0", "--solve",
       "none", "--quiet", "--report", report.string(), "--gltf", (gone / "x.glb").string()},
      dir.path(), "server");
  ASSERT_TRUE(eventually([&] { return !shmLeftovers(session).empty(); }, 10s));
  fs::remove(gone);
  kill(c.pid, SIGTERM);
  const auto code = waitExit(c.pid, 30s);
  if (!code) killAndReap(c.pid);
  ASSERT_TRUE(code.has_value()) << "the server did not stop";
  EXPECT_EQ(*code, 3);
  const std::string err = readFile(c.err);
  EXPECT_EQ(lineCount(err), 1u) << err;
  EXPECT_THAT(err, HasSubstr("cannot write the glTF file " + (gone / "x.glb").string()));
  EXPECT_TRUE(nlohmann::json::parse(readFile(report)).is_object());
  EXPECT_TRUE(shmLeftovers(session).empty());
}

}  // namespace
}  // namespace mkp::testing
