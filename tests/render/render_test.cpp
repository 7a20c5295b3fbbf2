// The pictures of a job, drawn by scripts/pictures.sh (three.js in headless Chromium) from real
// sessions: a study of a target the manikin sees and one it cannot (aircraft_trap's
// frame_bracket, behind the forward frame), and scripts/solve.sh --pictures. Checked on their
// pixels (tests/render/picture_stats.mjs): size, not blank, the visible target's red in the
// middle of the eye view, the blocking part's magenta in the hidden one. Without Chromium the
// study and the solve still succeed, with one line saying the pictures are skipped.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "process.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace std::chrono_literals;

constexpr int kWidth = 640, kHeight = 480;  // render_views.mjs's default size

std::string findOnPath(const std::string& name) {
  std::istringstream path(std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
  for (std::string d; std::getline(path, d, ':');) {
    if (fs::exists(fs::path(d) / name)) return (fs::path(d) / name).string();
  }
  return {};
}

/// Why the renderer cannot run here, or "" (the test then runs).
std::string rendererMissing() {
  const fs::path chromium = std::getenv("MKP_CHROMIUM") ? fs::path(std::getenv("MKP_CHROMIUM"))
                                                        : fs::path("/usr/bin/chromium");
  const fs::path modules = sourceDir() / "viewer/node_modules";
  if (findOnPath("node").empty()) return "node is not installed (apt-get install nodejs)";
  if (!fs::exists(chromium)) return chromium.string() + " is missing (apt-get install chromium)";
  if (!fs::exists(modules / "playwright-core/package.json") ||
      !fs::exists(modules / "three/build/three.module.js"))
    return "three or playwright-core is missing: run npm ci in viewer";
  return {};
}

/// The bundled belly bay with one manikin (M50) and two of the bundled study's targets.
fs::path writeStudy(const fs::path& dir) {
  const json study = {
      {"name", "pictures"},
      {"scene", (sourceDir() / "scenes/aircraft_trap.json").string()},
      {"targets",
       {{{"name", "avionics_connector"}, {"xyz", {0.0, 0.0, 2.15}}, {"radius", 0.03}},
        {{"name", "frame_bracket"}, {"xyz", {1.0, 0.0, 2.30}}, {"radius", 0.03}}}},
      {"manikins", {{{"name", "M50"}, {"stature", 1.755}}}},
      {"max_ticks", 600}};
  const fs::path p = dir / "study.json";
  std::ofstream(p) << study.dump(1);
  return p;
}

RunResult runStudy(const fs::path& study, const fs::path& out,
                   const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv = {"/usr/bin/env"};
  argv.insert(argv.end(), env.begin(), env.end());
  argv.insert(argv.end(), {(binDir() / "mkp_study").string(), study.string(), "--out",
                           out.string(), "--jobs", "2", "--quiet", "--session-prefix",
                           "pic" + std::to_string(getpid()) + "_"});
  return run(argv, 240s);
}

RunResult runSolve(const fs::path& report, const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv = {"/usr/bin/env"};
  argv.insert(argv.end(), env.begin(), env.end());
  argv.insert(argv.end(), {"bash", (sourceDir() / "scripts/solve.sh").string(),
                           (sourceDir() / "scenes/aircraft_trap.json").string(), "--report",
                           report.string(), "--pictures"});
  return run(argv, 120s);
}

json stats(const std::vector<fs::path>& files) {
  std::vector<std::string> argv = {findOnPath("node"),
                                   (sourceDir() / "tests/render/picture_stats.mjs").string()};
  for (const auto& f : files) argv.push_back(f.string());
  const auto r = run(argv, 60s);
  EXPECT_EQ(r.code, 0) << r.err;
  return json::parse(r.out);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

void expectPicture(const json& s, const std::string& what) {
  EXPECT_EQ(s.at("width"), kWidth) << what;
  EXPECT_EQ(s.at("height"), kHeight) << what;
  // A blank or single-colour picture has no variance; ours have shading, marks and text.
  EXPECT_GT(s.at("variance").get<double>(), 100.0) << what;
}

TEST(Pictures, StudyDrawsEyeAndSideViewsOfSeenAndHiddenTargets) {
  if (const auto why = rendererMissing(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir;
  const fs::path out = dir.path() / "out";
  const auto r = runStudy(writeStudy(dir.path()), out);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  if (r.out.find("pictures skipped: chromium did not start") != std::string::npos)
    GTEST_SKIP() << "Chromium could not start here: " << r.out;
  EXPECT_EQ(count(r.out, "pictures: 2 of 2 job(s)"), 1U) << r.out;

  const fs::path seen = out / "jobs/avionics_connector/M50", hidden = out / "jobs/frame_bracket/M50";
  const json seen_report = json::parse(readFile(seen / "report.json"));
  const json hidden_report = json::parse(readFile(hidden / "report.json"));
  ASSERT_TRUE(seen_report.at("target_visible").get<bool>()) << seen_report.dump();
  ASSERT_FALSE(hidden_report.at("target_visible").get<bool>());
  ASSERT_FALSE(hidden_report.at("cone_blocked_by").empty()) << hidden_report.dump();

  const json s = stats({seen / "eye_view.png", seen / "side_view.png", hidden / "eye_view.png",
                        hidden / "side_view.png"});
  for (const auto& [file, st] : s.items()) expectPicture(st, file);
  // The camera looks along the line of sight, and the gaze is on the target: its red pixels are
  // in the middle of the picture.
  const json& eye = s.at((seen / "eye_view.png").string());
  EXPECT_GT(eye.at("red").get<int>(), 300) << eye.dump();
  ASSERT_TRUE(eye.at("red_x").is_number()) << eye.dump();
  EXPECT_NEAR(eye.at("red_x").get<double>(), kWidth / 2.0, kWidth * 0.05) << eye.dump();
  EXPECT_NEAR(eye.at("red_y").get<double>(), kHeight / 2.0, kHeight * 0.05) << eye.dump();
  EXPECT_EQ(eye.at("magenta"), 0) << "nothing hides the target, nothing is highlighted";
  // Hidden: the blocking parts are magenta where they cross the vision cone, and the target
  // behind them does not show.
  const json& blocked = s.at((hidden / "eye_view.png").string());
  EXPECT_GT(blocked.at("magenta").get<int>(), 100) << blocked.dump();
  EXPECT_LT(blocked.at("red").get<int>(), 20) << blocked.dump();
  // The side view shows the blockers too (ghosted, whole).
  EXPECT_GT(s.at((hidden / "side_view.png").string()).at("magenta").get<int>(), 100);

  // The report page shows both pictures of both jobs.
  const std::string html = readFile(out / "report.html");
  for (const char* job : {"jobs/avionics_connector/M50", "jobs/frame_bracket/M50"}) {
    for (const char* view : {"eye_view.png", "side_view.png"}) {
      EXPECT_EQ(count(html, std::string("src=\"") + job + "/" + view + "\""), 1U) << job << view;
    }
  }
  EXPECT_TRUE(shmLeftovers("pic" + std::to_string(getpid()) + "_").empty());
}

TEST(Pictures, SolveDrawsThemWithPictures) {
  if (const auto why = rendererMissing(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir;
  const fs::path report = dir.path() / "run/report.json";
  const auto r = runSolve(report);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  if (r.err.find("pictures skipped: chromium did not start") != std::string::npos)
    GTEST_SKIP() << "Chromium could not start here: " << r.err;
  EXPECT_NE(r.out.find("eye view: " + (dir.path() / "run/eye_view.png").string()),
            std::string::npos)
      << r.out << r.err;
  const fs::path eye = dir.path() / "run/eye_view.png", side = dir.path() / "run/side_view.png";
  const json s = stats({eye, side});
  expectPicture(s.at(eye.string()), "solve eye view");
  expectPicture(s.at(side.string()), "solve side view");
  EXPECT_NEAR(s.at(eye.string()).at("red_x").get<double>(), kWidth / 2.0, kWidth * 0.05);
  // The temporary glTF it was drawn from is gone: only --gltf FILE keeps one.
  EXPECT_FALSE(fs::exists(dir.path() / "run/posture.glb"));
}

TEST(Pictures, WithoutChromiumOneLineAndNoFailure) {
  TempDir dir;
  const std::vector<std::string> env = {"MKP_CHROMIUM=" + (dir.path() / "no-chromium").string()};
  const auto solve = runSolve(dir.path() / "run/report.json", env);
  EXPECT_EQ(solve.code, 0) << solve.out << solve.err;
  EXPECT_EQ(count(solve.err, "pictures skipped:"), 1U) << solve.err;
  EXPECT_EQ(count(solve.err, "\n"), 1U) << solve.err;
  EXPECT_FALSE(fs::exists(dir.path() / "run/eye_view.png"));

  json one = json::parse(readFile(writeStudy(dir.path())));
  one["targets"].erase(1);
  const fs::path study = dir.path() / "one.json";
  std::ofstream(study) << one.dump();
  const auto r = runStudy(study, dir.path() / "out", env);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(count(r.out, "pictures skipped:"), 1U) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "out/jobs/avionics_connector/M50/eye_view.png"));
  EXPECT_EQ(count(readFile(dir.path() / "out/report.html"), "eye_view.png"), 0U);
}

}  // namespace
}  // namespace mkp::testing
