// The mesh files' cache: a second load gives the same bodies and classification from the entry,
// an edited file or another scale misses, a damaged, truncated, foreign or old entry is refused
// (one note), removed and the file loaded again, and small files are not stored.
#include "mkp/mesh_cache/mesh_cache.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "mkp/mesh/tri_mesh.hpp"
#include "process.hpp"
#include "shell_meshes.hpp"

namespace mkp::mesh_cache {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Two named bodies: a closed box (solid) and a tube open at both ends (surface).
void writeTwoBodies(const fs::path& file, double box_size) {
  std::ostringstream out;
  out.precision(17);
  std::size_t base = 1;
  auto body = [&](const std::string& name, const mesh::TriMesh& m) {
    out << "o " << name << '\n';
    for (const auto& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    for (const auto& t : m.triangles)
      out << "f " << t[0] + base << ' ' << t[1] + base << ' ' << t[2] + base << '\n';
    base += m.vertices.size();
  };
  body("box", mesh::makeBox(Eigen::Vector3d(box_size, 1, 1)));
  body("tube", test::openTube(0.5, 2.0, 16, 3));
  std::ofstream(file) << out.str();
}

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void expectSame(const std::vector<LoadedPart>& a, const std::vector<LoadedPart>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].part.name, b[i].part.name);
    EXPECT_EQ(a[i].part.path, b[i].part.path);
    EXPECT_EQ(a[i].part.mesh.vertices, b[i].part.mesh.vertices);
    EXPECT_EQ(a[i].part.mesh.triangles, b[i].part.mesh.triangles);
    EXPECT_EQ(a[i].shell_kind, b[i].shell_kind);
    EXPECT_EQ(a[i].shells, b[i].shells);
    EXPECT_EQ(a[i].bounds_solid, b[i].bounds_solid);
  }
}

class MeshCache : public ::testing::Test {
 protected:
  void SetUp() override { writeTwoBodies(file(), 1.0); }
  testing::TempDir tmp;
  fs::path dir() const { return tmp.path() / "cache"; }
  fs::path file() const { return tmp.path() / "bay.obj"; }
};

TEST_F(MeshCache, TheSecondLoadComesFromTheEntryUnchanged) {
  LoadInfo first, second;
  const auto loaded = loadParts(file(), 2.0, dir(), &first, 0);
  EXPECT_FALSE(first.cache_hit);
  EXPECT_EQ(first.note, "");
  ASSERT_TRUE(fs::exists(entryFor(file(), 2.0, dir())));
  const auto cached = loadParts(file(), 2.0, dir(), &second, 0);
  EXPECT_TRUE(second.cache_hit);
  EXPECT_EQ(second.note, "");
  expectSame(loaded, cached);
  ASSERT_EQ(cached.size(), 2u);
  EXPECT_EQ(cached[0].part.name, "box");
  EXPECT_EQ(cached[0].shell_kind, mesh::ShellKind::kSolid);
  EXPECT_EQ(cached[1].shell_kind, mesh::ShellKind::kSurface);
  // The same as the importer's, scaled.
  expectSame(cached, loadParts(file(), 2.0, fs::path(), nullptr, 0));
  EXPECT_DOUBLE_EQ(mesh::bounds(cached[0].part.mesh).second.x(), 1.0);
}

TEST_F(MeshCache, AnEditedFileOrAnotherScaleMissesTheEntry) {
  LoadInfo info;
  (void)loadParts(file(), 1.0, dir(), &info, 0);
  (void)loadParts(file(), 1.5, dir(), &info, 0);
  EXPECT_FALSE(info.cache_hit);
  writeTwoBodies(file(), 3.0);
  const auto edited = loadParts(file(), 1.0, dir(), &info, 0);
  EXPECT_FALSE(info.cache_hit);
  EXPECT_DOUBLE_EQ(mesh::bounds(edited[0].part.mesh).second.x(), 1.5);
  (void)loadParts(file(), 1.0, dir(), &info, 0);
  EXPECT_TRUE(info.cache_hit);
}

TEST_F(MeshCache, ADamagedTruncatedOrOldEntryIsRefusedAndReplaced) {
  const auto good = loadParts(file(), 1.0, dir(), nullptr, 0);
  const fs::path entry = entryFor(file(), 1.0, dir());
  const std::string bytes = bytesOf(entry);
  ASSERT_GT(bytes.size(), 200u);
  struct Damage {
    const char* what;
    std::string bytes;
  };
  std::string flipped = bytes;
  // A low bit of the last body's last vertex (before its triangles and flags): only the payload
  // hash sees it.
  const std::size_t tube_triangles = good[1].part.mesh.triangles.size();
  flipped[bytes.size() - tube_triangles * 13 - 20] ^= 0x01;
  std::string old = bytes;
  old[8] = static_cast<char>(kVersion + 1);
  std::string foreign = bytes;
  foreign[24] ^= 0x01;  // the key
  const Damage damages[] = {{"payload hash", flipped},
                            {"truncated", bytes.substr(0, bytes.size() - 7)},
                            {"version", old},
                            {"another file", foreign},
                            {"header", bytes.substr(0, 10)}};
  for (const Damage& d : damages) {
    std::ofstream(entry, std::ios::binary | std::ios::trunc) << d.bytes;
    LoadInfo info;
    const auto again = loadParts(file(), 1.0, dir(), &info, 0);
    EXPECT_FALSE(info.cache_hit) << d.what;
    EXPECT_THAT(info.note, HasSubstr("refused")) << d.what;
    EXPECT_THAT(info.note, HasSubstr(d.what));
    EXPECT_EQ(info.note.find('\n'), std::string::npos);
    expectSame(good, again);
    EXPECT_EQ(bytesOf(entry), bytes) << d.what << ": the entry is written again";
  }
}

TEST_F(MeshCache, SmallFilesAreNotStoredAndNoFolderMeansNoCache) {
  LoadInfo info;
  (void)loadParts(file(), 1.0, dir(), &info);  // a few hundred triangles: below the default
  EXPECT_FALSE(fs::exists(entryFor(file(), 1.0, dir())));
  (void)loadParts(file(), 1.0, fs::path(), &info, 0);
  EXPECT_FALSE(fs::exists(dir()));
  EXPECT_THROW((void)loadParts(tmp.path() / "missing.obj", 1.0, dir(), &info, 0), mesh::MeshError);
}

}  // namespace
}  // namespace mkp::mesh_cache
