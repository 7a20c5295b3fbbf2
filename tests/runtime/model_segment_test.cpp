// The session's collision model: built once by the real server into its own segment (0600,
// removed at the end), mapped by every real agent process (a swapped-in one too), and cached on
// disk so that the next session of the same scene maps it instead of building it.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "mkp/board_scene/board_scene.hpp"
#include "session.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class ModelSegment : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { becomeSubreaper(); }
  TempDir dir;
  [[nodiscard]] std::string path(const std::string& name) const {
    return (dir.path() / name).string();
  }
  [[nodiscard]] std::vector<std::string> lines(const std::string& name) const {
    std::ifstream in(path(name));
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }
  [[nodiscard]] std::vector<std::string> serverArgs() const {
    return {"--max-ticks", "10", "--solve", "none", "--model-cache", path("cache")};
  }
  // A second agent binary to swap in.
  [[nodiscard]] fs::path probeAgentCopy() const {
    const fs::path v2 = dir.path() / "probe_agent_v2";
    fs::copy_file(binDir() / "probe_agent", v2);
    fs::permissions(v2, fs::perms::owner_all);
    return v2;
  }
  // Swaps `slot`'s process for `binary` and waits for the new one to hold the slot.
  static ::testing::AssertionResult swapped(Session& s, const std::string& slot,
                                            const fs::path& binary) {
    const auto r = s.ctl({"swap", slot, binary.string()});
    if (r.code != 0) return ::testing::AssertionFailure() << "swap refused: " << r.err;
    if (!eventually([&] { return s.agent(slot)->generation == 2; }, 10s))
      return ::testing::AssertionFailure() << "the swapped-in agent never held the slot";
    return ::testing::AssertionSuccess();
  }
  [[nodiscard]] std::vector<fs::path> cacheFiles() const {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(path("cache"), ec)) out.push_back(e.path());
    return out;
  }
};

TEST_F(ModelSegment, EveryAgentMapsTheServersModelAndNothingIsLeftBehind) {
  Session s(dir,
            {{"a", 1, {"--log-model", path("models.log")}},
             {"b", 2, {"--log-model", path("models.log")}}},
            // Until stopped: a session of a few ticks could end before both are seen attached.
            {"--max-ticks", "0", "--solve", "none", "--model-cache", path("cache")});
  ASSERT_TRUE(s.waitAttached({"a", "b"})) << s.serverErr();
  const bb::StaticScene params = s.board().sceneView().params();
  ASSERT_GT(params.model_bytes, 0u);
  const std::string segment = "/dev/shm/" + bb::modelSegmentName(s.name());
  struct stat st {};
  ASSERT_EQ(::stat(segment.c_str(), &st), 0) << segment;
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(static_cast<std::uint64_t>(st.st_size), params.model_bytes);
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  // Both processes got the server's model: its triangles (the scene's block), size and hash.
  std::ostringstream expected;
  expected << "model " << params.triangle_count << " " << params.model_bytes << " " << std::hex
           << std::setw(16) << std::setfill('0') << params.model_hash;
  EXPECT_EQ(lines("models.log"), (std::vector<std::string>{expected.str(), expected.str()}));
  EXPECT_FALSE(fs::exists(segment)) << "the model segment outlived its server";
  EXPECT_NE(s.serverErr().find("collision model of 12 triangles built"), std::string::npos)
      << s.serverErr();
}

TEST_F(ModelSegment, AnyClientMapsTheSessionsModelAsAnEnvironment) {
  // What the agents' shell and the viewer's sampler both call: the model segment viewed in
  // place, the server's triangles and hash, and the obstacles' boxes there without any mesh.
  Session s(dir, {{"a", 1, {}}}, {"--max-ticks", "0", "--solve", "none", "--model-cache", "off"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  const bb::StaticScene params = s.board().sceneView().params();
  const auto env = bb::sessionEnvironment(s.board());
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(env->triangleCount(), params.triangle_count);
  EXPECT_EQ(env->geometryHash(), params.model_hash);
  EXPECT_EQ(env->obstacleCount(), params.obstacle_count);
  EXPECT_EQ(env->model().size(), params.model_bytes);
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
}

// A binary STL of a box whose faces are n x n grids of squares (12 n^2 triangles).
void writeGridBox(const fs::path& file, int n) {
  std::ofstream out(file, std::ios::binary);
  const char header[80] = "model_segment_test grid box";
  out.write(header, sizeof(header));
  const auto count = static_cast<std::uint32_t>(12 * n * n);
  out.write(reinterpret_cast<const char*>(&count), 4);
  auto facet = [&](const std::array<std::array<float, 3>, 3>& v) {
    const float zero[3] = {0, 0, 0};
    out.write(reinterpret_cast<const char*>(zero), sizeof(zero));
    for (const auto& p : v) out.write(reinterpret_cast<const char*>(p.data()), 12);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  };
  // Face `axis` at `side` (0 or 1) of the unit cube, wound outward.
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto at = [&](int a, int b) {
            std::array<float, 3> p{};
            p[static_cast<std::size_t>(axis)] = static_cast<float>(side);
            p[static_cast<std::size_t>(u)] = static_cast<float>(a) / static_cast<float>(n);
            p[static_cast<std::size_t>(v)] = static_cast<float>(b) / static_cast<float>(n);
            return p;
          };
          const auto p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
          if (side == 1) {
            facet({p00, p10, p11});
            facet({p00, p11, p01});
          } else {
            facet({p00, p11, p10});
            facet({p00, p01, p11});
          }
        }
      }
    }
  }
}

TEST_F(ModelSegment, ASignalWhileTheSegmentsAreMadeLeavesNothingBehind) {
  // A mesh large enough that the segments take a while to make and fill; SIGTERM as soon as the
  // first of them (the model's) is there. The server must end through its cleanup.
  writeGridBox(dir.path() / "box.stl", 160);  // 307,200 triangles
  std::ofstream(dir.path() / "scene.json") << R"({"name": "signal_during_setup",
    "obstacles": [{"name": "box", "mesh": "box.stl", "pose": {"xyz": [2.0, 0.0, 0.0]}}],
    "target": {"xyz": [4.0, 0.0, 1.0]}})";
  const std::string session = uniqueSession("sigsetup");
  const Child c =
      spawn({(binDir() / "blackboard_server").string(), "--scene", path("scene.json"), "--session",
             session, "--max-ticks", "0", "--solve", "none", "--quiet", "--model-cache", "off"},
            dir.path(), "server");
  const fs::path model = "/dev/shm/" + bb::modelSegmentName(session);
  const bool seen = eventually([&] { return fs::exists(model); }, 60s);
  kill(c.pid, SIGTERM);
  const auto code = waitExit(c.pid, 60s);
  if (!code) killAndReap(c.pid);
  ASSERT_TRUE(seen) << readFile(c.err);
  ASSERT_TRUE(code.has_value()) << "the server did not stop";
  EXPECT_LT(*code, 128) << "killed by the signal, not ended by it: " << readFile(c.err);
  EXPECT_TRUE(shmLeftovers(session).empty());
}

TEST_F(ModelSegment, AnAgentSwappedInMapsTheSameModel) {
  const fs::path v2 = probeAgentCopy();
  Session s(dir, {{"a", 1, {"--log-model", path("models.log")}}},
            {"--max-ticks", "0", "--solve", "none", "--model-cache", "off"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  ASSERT_TRUE(swapped(s, "a", v2));
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  const auto got = lines("models.log");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], got[1]);
  EXPECT_NE(got[0], "model none");
  EXPECT_FALSE(fs::exists(path("cache"))) << "--model-cache off wrote a cache";
}

TEST_F(ModelSegment, TheNextSessionMapsTheCachedModelAndADamagedOneIsRebuilt) {
  auto run = [&](const std::string& log) {
    Session s(dir, {{"a", 1, {"--log-model", path(log)}}}, serverArgs());
    EXPECT_EQ(s.waitEnd(), 1) << s.serverErr();
    return s.serverErr();
  };
  const std::string first = run("one.log");
  EXPECT_NE(first.find("built"), std::string::npos) << first;
  ASSERT_EQ(cacheFiles().size(), 1u);
  const fs::path entry = cacheFiles().front();
  const std::string second = run("two.log");
  EXPECT_NE(second.find("mapped from the cache " + entry.string()), std::string::npos) << second;
  EXPECT_EQ(lines("one.log"), lines("two.log"));
  // One flipped byte in the middle of the file: refused, rebuilt, stored again.
  {
    std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(fs::file_size(entry) / 2));
    char c = 0;
    f.get(c);
    f.seekp(static_cast<std::streamoff>(fs::file_size(entry) / 2));
    f.put(static_cast<char>(c ^ 0x5a));
  }
  const std::string third = run("three.log");
  EXPECT_NE(third.find("refused"), std::string::npos) << third;
  EXPECT_NE(third.find("built"), std::string::npos) << third;
  EXPECT_EQ(lines("one.log"), lines("three.log"));
  const std::string fourth = run("four.log");
  EXPECT_NE(fourth.find("mapped from the cache"), std::string::npos) << fourth;
}

TEST_F(ModelSegment, AWarmSessionMapsTheCachedFileEvenOnceItsEntryIsGone) {
  {  // the cold session builds and stores the model
    Session s(dir, {{"a", 1, {"--log-model", path("cold.log")}}}, serverArgs());
    ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  }
  ASSERT_EQ(cacheFiles().size(), 1u);
  const fs::path v2 = probeAgentCopy();
  Session s(dir, {{"a", 1, {"--log-model", path("warm.log")}}},
            {"--max-ticks", "0", "--solve", "none", "--model-cache", path("cache")});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  EXPECT_NE(s.serverErr().find("mapped from the cache"), std::string::npos) << s.serverErr();
  // No copy in shared memory: the session's model is the cache's file.
  EXPECT_FALSE(fs::exists("/dev/shm/" + bb::modelSegmentName(s.name())));
  EXPECT_GE(s.board().sceneView().params().model_file_fd, 0);
  // The entry removed (a size limit, a user clearing the cache): a swapped-in agent still maps
  // the file the server checked, through the server's descriptor.
  fs::remove(cacheFiles().front());
  ASSERT_TRUE(swapped(s, "a", v2));
  ASSERT_EQ(s.ctl({"stop"}).code, 0);
  ASSERT_EQ(s.waitEnd(), 1) << s.serverErr();
  const auto cold = lines("cold.log");
  ASSERT_EQ(cold.size(), 1u);
  EXPECT_EQ(lines("warm.log"), (std::vector<std::string>{cold[0], cold[0]}));
  EXPECT_TRUE(shmLeftovers(s.name()).empty());
}

}  // namespace
}  // namespace mkp::testing
