// The collision model's disk cache: entries come back exactly, anything damaged, truncated, of
// another version or of another scene is refused and removed, concurrent writers never leave half
// a file, and a dead builder's temporary is cleaned up.
#include "mkp/model_cache/model_cache.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "process.hpp"

namespace mkp::model_cache {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

collision::CollisionEnvironment sampleEnvironment(int refine = 2) {
  const mesh::TriMesh m = mesh::refined(mesh::makeBox(Eigen::Vector3d(1, 2, 3)), refine);
  return collision::CollisionEnvironment(m, std::vector<std::uint32_t>(m.triangles.size(), 0));
}

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class ModelCache : public ::testing::Test {
 protected:
  testing::TempDir tmp;
  fs::path dir() const { return tmp.path() / "models"; }
};

TEST_F(ModelCache, AStoredModelComesBackByteForByte) {
  const auto env = sampleEnvironment();
  std::string note;
  EXPECT_FALSE(find(dir(), env.geometryHash(), note));
  EXPECT_EQ(note, "") << "an absent entry is no failure";
  ASSERT_TRUE(store(dir(), env.geometryHash(), env.model(), note)) << note;
  const auto mapped = find(dir(), env.geometryHash(), note);
  ASSERT_TRUE(mapped) << note;
  ASSERT_EQ(mapped->bytes.size(), env.model().size());
  EXPECT_EQ(std::memcmp(mapped->bytes.data(), env.model().data(), env.model().size()), 0);
  EXPECT_EQ(mapped->file, fileFor(dir(), env.geometryHash()));
  const auto view = collision::CollisionEnvironment::view(mapped->bytes, mapped->mapping);
  EXPECT_EQ(view.triangleCount(), env.triangleCount());
}

TEST_F(ModelCache, DamagedTruncatedForeignAndOldFilesAreRefusedAndRemoved) {
  const auto env = sampleEnvironment();
  const auto hash = env.geometryHash();
  std::string note;
  ASSERT_TRUE(store(dir(), hash, env.model(), note)) << note;
  const fs::path file = fileFor(dir(), hash);
  const std::string good = fileBytes(file);
  auto refused = [&](const std::string& bytes, const char* why) {
    writeBytes(file, bytes);
    std::string n;
    EXPECT_FALSE(find(dir(), hash, n)) << why;
    EXPECT_THAT(n, HasSubstr("refused")) << why;
    EXPECT_EQ(std::count(n.begin(), n.end(), '\n'), 0) << "one line";
    EXPECT_FALSE(fs::exists(file)) << why << ": a refused file stays";
  };
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 1);
  refused(flipped, "one byte changed");
  refused(good.substr(0, good.size() - 100), "truncated");
  std::string old_version = good;
  const std::uint32_t v = collision::kModelVersion + 7;
  std::memcpy(old_version.data() + 8, &v, sizeof(v));
  refused(old_version, "another version");
  // A valid model filed under another scene's key.
  const auto other = sampleEnvironment(1);
  ASSERT_TRUE(store(dir(), other.geometryHash(), other.model(), note)) << note;
  fs::rename(fileFor(dir(), other.geometryHash()), file);
  EXPECT_FALSE(find(dir(), hash, note));
  EXPECT_THAT(note, HasSubstr("another scene"));
  writeBytes(file, "");
  EXPECT_FALSE(find(dir(), hash, note));
  EXPECT_THAT(note, HasSubstr("empty"));
}

TEST_F(ModelCache, ConcurrentWritersLeaveOneWholeEntry) {
  const auto env = sampleEnvironment(4);  // ~3 MB: the writes overlap
  std::vector<std::thread> writers;
  std::atomic<int> ok{0};
  for (int i = 0; i < 4; ++i) {
    writers.emplace_back([&] {
      std::string note;
      ok += store(dir(), env.geometryHash(), env.model(), note) ? 1 : 0;
    });
  }
  // Readers meanwhile see either nothing or a whole entry, never half of one.
  for (int i = 0; i < 50; ++i) {
    std::string note;
    const auto m = find(dir(), env.geometryHash(), note);
    EXPECT_EQ(note, "");
    if (m) {
      EXPECT_EQ(m->bytes.size(), env.model().size());
    }
  }
  for (auto& t : writers) t.join();
  EXPECT_EQ(ok.load(), 4);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir())) ++files;
  EXPECT_EQ(files, 1u) << "temporaries left behind";
}

TEST_F(ModelCache, AKilledBuildersTemporaryIsNeverReadAndIsRemovedLater) {
  const auto env = sampleEnvironment();
  fs::create_directories(dir());
  // A process that dies while writing: its half-written temporary, under its (dead) pid.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);
  const std::string name = fileFor(dir(), env.geometryHash()).filename().string();
  const fs::path dead_tmp = dir() / ("." + name + "." + std::to_string(child) + ".77.tmp");
  const fs::path live_tmp = dir() / ("." + name + "." + std::to_string(getpid()) + ".78.tmp");
  const std::string half(env.model().size() / 2, 'x');
  writeBytes(dead_tmp, half);
  writeBytes(live_tmp, half);
  std::string note;
  EXPECT_FALSE(find(dir(), env.geometryHash(), note));
  EXPECT_EQ(note, "");
  ASSERT_TRUE(store(dir(), env.geometryHash(), env.model(), note)) << note;
  EXPECT_FALSE(fs::exists(dead_tmp)) << "a dead builder's temporary stays";
  EXPECT_TRUE(fs::exists(live_tmp)) << "a live builder's temporary was removed under it";
  EXPECT_TRUE(find(dir(), env.geometryHash(), note)) << note;
}

TEST_F(ModelCache, BeyondItsSizeTheLeastRecentlyUsedEntriesGo) {
  const auto a = sampleEnvironment(0), b = sampleEnvironment(1), c = sampleEnvironment(2);
  const std::uint64_t limit = a.model().size() + c.model().size() + 16;
  std::string note;
  ASSERT_TRUE(store(dir(), a.geometryHash(), a.model(), note, limit)) << note;
  ASSERT_TRUE(store(dir(), b.geometryHash(), b.model(), note, limit)) << note;
  // a is used after b was written: b is now the least recently used.
  const auto old = fs::file_time_type::clock::now() - std::chrono::hours(1);
  fs::last_write_time(fileFor(dir(), a.geometryHash()), old - std::chrono::minutes(1));
  fs::last_write_time(fileFor(dir(), b.geometryHash()), old);
  ASSERT_TRUE(find(dir(), a.geometryHash(), note)) << note;
  ASSERT_TRUE(store(dir(), c.geometryHash(), c.model(), note, limit)) << note;
  EXPECT_TRUE(fs::exists(fileFor(dir(), a.geometryHash())));
  EXPECT_FALSE(fs::exists(fileFor(dir(), b.geometryHash()))) << "the least recently used stays";
  EXPECT_TRUE(fs::exists(fileFor(dir(), c.geometryHash())));
  // The entry just written stays even when it alone is over the limit.
  ASSERT_TRUE(store(dir(), b.geometryHash(), b.model(), note, 1)) << note;
  EXPECT_TRUE(fs::exists(fileFor(dir(), b.geometryHash())));
  EXPECT_FALSE(fs::exists(fileFor(dir(), a.geometryHash())));
  EXPECT_FALSE(fs::exists(fileFor(dir(), c.geometryHash())));
}

TEST_F(ModelCache, AnUnwritableFolderFailsInOneLineAndTheDefaultFollowsTheEnvironment) {
  const auto env = sampleEnvironment(0);
  writeBytes(tmp.path() / "file", "x");
  std::string note;
  EXPECT_FALSE(store(tmp.path() / "file" / "models", env.geometryHash(), env.model(), note));
  EXPECT_THAT(note, HasSubstr("cannot create"));
  EXPECT_FALSE(store({}, env.geometryHash(), env.model(), note)) << "no folder: no cache";
  const char* old = std::getenv("MKP_MODEL_CACHE");
  const std::string saved = old ? old : "";
  setenv("MKP_MODEL_CACHE", "off", 1);
  EXPECT_TRUE(defaultDir().empty());
  setenv("MKP_MODEL_CACHE", "/somewhere/models", 1);
  EXPECT_EQ(defaultDir(), fs::path("/somewhere/models"));
  setenv("MKP_MODEL_CACHE_MAX_GB", "0.5", 1);
  EXPECT_EQ(defaultMaxBytes(), 500000000u);
  setenv("MKP_MODEL_CACHE_MAX_GB", "lots", 1);
  EXPECT_EQ(defaultMaxBytes(), 8000000000u) << "an unreadable value keeps the default";
  unsetenv("MKP_MODEL_CACHE_MAX_GB");
  if (old) {
    setenv("MKP_MODEL_CACHE", saved.c_str(), 1);
  } else {
    unsetenv("MKP_MODEL_CACHE");
  }
}

}  // namespace
}  // namespace mkp::model_cache
