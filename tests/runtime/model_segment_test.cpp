// The session's collision model: built once by the real server into its own segment (0600,
// removed at the end), mapped by every real agent process (a swapped-in one too), and cached on
// disk so that the next session of the same scene maps it instead of building it.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <iomanip>
#include <sstream>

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
            serverArgs());
  ASSERT_TRUE(s.waitAttached({"a", "b"})) << s.serverErr();
  const bb::StaticScene params = s.board().sceneView().params();
  ASSERT_GT(params.model_bytes, 0u);
  const std::string segment = "/dev/shm/" + bb::modelSegmentName(s.name());
  struct stat st {};
  ASSERT_EQ(::stat(segment.c_str(), &st), 0) << segment;
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(static_cast<std::uint64_t>(st.st_size), params.model_bytes);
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

TEST_F(ModelSegment, AnAgentSwappedInMapsTheSameModel) {
  const fs::path v2 = dir.path() / "probe_agent_v2";
  fs::copy_file(binDir() / "probe_agent", v2);
  fs::permissions(v2, fs::perms::owner_all);
  Session s(dir, {{"a", 1, {"--log-model", path("models.log")}}},
            {"--max-ticks", "0", "--solve", "none", "--model-cache", "off"});
  ASSERT_TRUE(s.waitAttached({"a"})) << s.serverErr();
  const auto r = s.ctl({"swap", "a", v2.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(eventually([&] { return s.agent("a")->generation == 2; }, 10s));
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

}  // namespace
}  // namespace mkp::testing
