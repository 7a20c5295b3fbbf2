// The page in headless Chromium (Debian's /usr/bin/chromium driven by playwright-core from
// viewer/node_modules) against a real session and a real mkp_viewer: see
// browser_test.mjs for the checks. Screenshots are kept in <build>/viewer-artifacts/.
// Skips, naming the reason, when node, Chromium or playwright-core is not installed.
#include <gtest/gtest.h>

#include <filesystem>

#include "session.hpp"
#include "viewer_support.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string findOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string p = path != nullptr ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= p.size()) {
    const auto end = p.find(':', start);
    const fs::path cand = fs::path(p.substr(start, end - start)) / name;
    if (fs::exists(cand)) return cand.string();
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

TEST(viewer_Browser, PageShowsTheSceneAndDrivesTheAgents) {
  const std::string node = findOnPath("node");
  const fs::path chromium = std::getenv("MKP_CHROMIUM") != nullptr
                                ? fs::path(std::getenv("MKP_CHROMIUM"))
                                : fs::path("/usr/bin/chromium");
  const fs::path modules = sourceDir() / "viewer/node_modules";
  if (node.empty()) GTEST_SKIP() << "node is not installed (apt-get install nodejs)";
  if (!fs::exists(chromium)) GTEST_SKIP() << chromium << " is missing (apt-get install chromium)";
  if (!fs::exists(modules / "playwright-core/package.json")) {
    GTEST_SKIP() << "playwright-core is missing: run npm ci in viewer";
  }
  if (!fs::exists(modules / "three/build/three.module.js"))
    GTEST_SKIP() << "three is missing: run npm ci in viewer";

  becomeSubreaper();
  TempDir dir;
  // Probe agents under the paper's names: the page must not depend on the real agent binaries.
  const std::vector<ProbeSpec> agents = {{"repulsion", 1, {"--contrib", "0.0005,0,0,0,0,0,0,0"}},
                                         {"visibility", 1, {"--contrib", "0,0,0,0,0.0005,0,0,0"}},
                                         {"head_orientation", 1, {"--contrib", "0,0,0,0,0,0,0,0"}},
                                         {"attraction", 3, {"--contrib", "0,0.0005,0,0,0,0,0,0"}}};
  Session session(dir, agents,
                  {"--mode", "realtime", "--hz", "100", "--max-ticks", "0", "--solve", "none"},
                  (sourceDir() / "scenes/aircraft_trap.json").string());
  ASSERT_TRUE(session.waitAttached({"repulsion", "visibility", "head_orientation", "attraction"}))
      << session.serverErr();
  ViewerProcess viewer(dir, session.name());
  ASSERT_NE(viewer.port(), 0U) << viewer.err();

  const fs::path artifacts = MKP_VIEWER_ARTIFACTS;
  fs::create_directories(artifacts);
  const auto r = run({node,           (sourceDir() / "tests/viewer/browser_test.mjs").string(),
                      "--url",        viewer.url(),
                      "--bbctl",      (binDir() / "bbctl").string(),
                      "--session",    session.name(),
                      "--out",        artifacts.string(),
                      "--chromium",   chromium.string(),
                      "--modules",    modules.string(),
                      "--profile",    (dir.path() / "chromium-profile").string(),
                      "--viewer-pid", std::to_string(viewer.pid()),
                      "--viewer-bin", (binDir() / "mkp_viewer").string(),
                      "--port",       std::to_string(viewer.port())},
                     std::chrono::seconds(100));
  std::cout << r.out;
  if (r.code == 77) GTEST_SKIP() << "Chromium could not start here: " << r.err;
  EXPECT_EQ(r.code, 0) << r.out << "\n" << r.err << "\nviewer: " << viewer.err();
  EXPECT_TRUE(fs::exists(artifacts / "viewer-loaded.png"));
}

}  // namespace
}  // namespace mkp::testing
