// mkp::cad::loadStep on files written by OCCT itself: names from the assembly tree, placements,
// units, bounds to the deflection, triangle counts, the cache and every bad file.

#include "mkp/cad/step_file.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <thread>

#include "mkp/mesh/shells.hpp"
#include "process.hpp"
#include "step_fixtures.hpp"

namespace mkp::cad {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

class cad_Step : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("mkp_cad_" + std::string(info->name()) + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
    options_.fallback_cache_dir = dir_ / "user_cache";
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_ / "ro", fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  static std::map<std::string, const StepPart*> byName(const StepModel& m) {
    std::map<std::string, const StepPart*> out;
    for (const auto& p : m.parts) out[p.name] = &p;
    return out;
  }
  /// Expects StepError with one line "<file>: ...<problem>...".
  void expectError(const fs::path& file, const std::string& problem) {
    try {
      loadStep(file, options_);
      ADD_FAILURE() << "no StepError for " << file;
    } catch (const StepError& e) {
      const std::string msg = e.what();
      EXPECT_THAT(msg, StartsWith(file.string() + ": ")) << msg;
      EXPECT_THAT(msg, HasSubstr(problem)) << msg;
      EXPECT_THAT(msg, Not(HasSubstr("\n"))) << msg;
    }
  }
  fs::path dir_;
  StepOptions options_;
};

void expectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol, const char* what) {
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol)
      << what << ": " << a.transpose() << " vs " << b.transpose();
}

TEST_F(cad_Step, AssemblyNamesPathsAndPlacements) {
  const fs::path f = dir_ / "bay.step";
  testing::writeBay(f);
  const StepModel m = loadStep(f, options_);
  std::vector<std::string> names;
  for (const auto& p : m.parts) names.push_back(p.name);
  // panel and pipe occur twice (two instances of rack): paths; floor_plate once: its name.
  EXPECT_THAT(names, ElementsAre("bay/rack_1/panel", "bay/rack_1/pipe", "bay/rack_2/panel",
                                 "bay/rack_2/pipe", "floor_plate"));
  auto parts = byName(m);
  EXPECT_EQ(parts["floor_plate"]->path, "bay/floor_plate");
  EXPECT_NEAR(m.info.unit_m, 0.001, 1e-15);
  for (const auto& p : m.parts) {
    EXPECT_EQ(p.kind, "solid") << p.name;
    EXPECT_TRUE(mesh::isClosedAndOriented(p.mesh_F)) << p.name;
    EXPECT_GT(mesh::signedVolume(p.mesh_F), 0.0) << p.name;
  }
  // Boxes are exact; the pipe's facets lie within the linear deflection inside the true cylinder.
  const double d = options_.linear_deflection;
  auto [lo, hi] = mesh::bounds(parts["bay/rack_2/panel"]->mesh_F);
  expectNear(lo, {-0.05, 1.9, 0.0}, 1e-9, "panel min");
  expectNear(hi, {0.05, 2.1, 0.3}, 1e-9, "panel max");
  std::tie(lo, hi) = mesh::bounds(parts["bay/rack_1/pipe"]->mesh_F);
  expectNear(lo, {0.45, 0.95, 0.0}, d, "pipe min");
  expectNear(hi, {0.55, 1.05, 0.4}, d, "pipe max");
  EXPECT_NEAR(lo.z(), 0.0, 1e-9);  // the axis direction is exact
  std::tie(lo, hi) = mesh::bounds(parts["floor_plate"]->mesh_F);
  expectNear(lo, {-1.0, 0.0, -0.02}, 1e-9, "plate min");
  expectNear(hi, {1.0, 3.0, 0.0}, 1e-9, "plate max");
  // The cylinder's volume is within the deflection band of pi r^2 h.
  const double r = 0.05, h = 0.4;
  const double v = mesh::signedVolume(parts["bay/rack_1/pipe"]->mesh_F);
  EXPECT_LE(v, std::numbers::pi * r * r * h + 1e-12);
  EXPECT_GE(v, std::numbers::pi * (r - d) * (r - d) * h);
}

TEST_F(cad_Step, MillimetreAndMetreFilesGiveTheSameMetres) {
  testing::StepBuilder mm;
  mm.box("block", 1000, 2000, 3000);
  mm.write(dir_ / "mm.step", "MM");
  testing::StepBuilder m;
  m.box("block", 1, 2, 3);
  m.write(dir_ / "m.step", "M");
  const StepModel a = loadStep(dir_ / "mm.step", options_);
  const StepModel b = loadStep(dir_ / "m.step", options_);
  ASSERT_EQ(a.parts.size(), 1u);
  ASSERT_EQ(b.parts.size(), 1u);
  for (const auto* model : {&a, &b}) {
    const auto [lo, hi] = mesh::bounds(model->parts[0].mesh_F);
    expectNear(lo, {-0.5, -1.0, -1.5}, 1e-9, "min");
    expectNear(hi, {0.5, 1.0, 1.5}, 1e-9, "max");
    EXPECT_NEAR(mesh::signedVolume(model->parts[0].mesh_F), 6.0, 1e-9);
  }
}

// The documented bound (README "Scenes"): a box is 12 triangles; a closed cylinder of radius r
// with N sides, N = max(ceil(2 pi / angular), ceil(pi / acos(1 - linear / r))), has at least
// 2 N + 2 (N - 2) = 4 N - 4 triangles and at most 8 N.
TEST_F(cad_Step, TriangleCountsWithinTheDocumentedBound) {
  testing::StepBuilder b;
  const auto asmb = b.assembly("set");
  const auto box = b.box("box", 500, 500, 500);
  const auto thin = b.cylinder("thin", 50, 400);
  const auto drum = b.cylinder("drum", 500, 1000);
  b.place(asmb, box, {0, 0, 0});
  b.place(asmb, thin, {2000, 0, 0});
  b.place(asmb, drum, {4000, 0, 0});
  b.write(dir_ / "set.step");
  struct Case {
    double linear, angular_deg;
  };
  for (const Case c : {Case{0.002, 20}, Case{0.0005, 20}, Case{0.002, 5}, Case{0.01, 45}}) {
    options_.linear_deflection = c.linear;
    options_.angular_deflection = c.angular_deg * std::numbers::pi / 180;
    const StepModel m = loadStep(dir_ / "set.step", options_);
    auto parts = byName(m);
    EXPECT_EQ(parts["box"]->mesh_F.triangles.size(), 12u);
    for (const auto& [name, r] : {std::pair{"thin", 0.05}, std::pair{"drum", 0.5}}) {
      const double n_ang = std::ceil(2 * std::numbers::pi / options_.angular_deflection);
      const double n_lin = std::ceil(std::numbers::pi / std::acos(1 - c.linear / r));
      const auto n = static_cast<std::size_t>(std::max(n_ang, n_lin));
      const std::size_t t = parts[name]->mesh_F.triangles.size();
      EXPECT_GE(t, 4 * n - 4) << name << " lin " << c.linear << " ang " << c.angular_deg;
      EXPECT_LE(t, 8 * n) << name << " lin " << c.linear << " ang " << c.angular_deg;
      EXPECT_TRUE(mesh::isClosedAndOriented(parts[name]->mesh_F)) << name;
    }
  }
}

TEST_F(cad_Step, ShellsAndSeveralSolidsPerPart) {
  testing::StepBuilder b;
  const auto asmb = b.assembly("kit");
  b.place(asmb, b.sheet("cover", 200), {0, 0, 1000});
  b.place(asmb, b.cubes("spacers", 2, 100), {0, 0, 0});
  b.write(dir_ / "kit.step");
  const StepModel m = loadStep(dir_ / "kit.step", options_);
  auto parts = byName(m);
  ASSERT_EQ(m.parts.size(), 3u);
  ASSERT_TRUE(parts.count("cover"));
  EXPECT_EQ(parts["cover"]->kind, "shell");
  EXPECT_EQ(parts["cover"]->mesh_F.triangles.size(), 2u);
  ASSERT_TRUE(parts.contains("spacers/solid_1") && parts.contains("spacers/solid_2"));
  EXPECT_EQ(parts["spacers/solid_2"]->path, "kit/spacers/solid_2");
  const auto [lo, hi] = mesh::bounds(parts["spacers/solid_2"]->mesh_F);
  expectNear(lo, {0.2, 0.0, 0.0}, 1e-9, "second spacer min");
  expectNear(hi, {0.3, 0.1, 0.1}, 1e-9, "second spacer max");
}

TEST_F(cad_Step, NonAsciiNamesStayUtf8AndSlashesAreReplaced) {
  testing::StepBuilder b;
  const auto top = b.assembly("Gerüst");
  b.place(top, b.box("Träger/links", 100, 100, 100), {0, 0, 0});
  b.write(dir_ / "utf8.step");
  const StepModel m = loadStep(dir_ / "utf8.step", options_);
  ASSERT_EQ(m.parts.size(), 1u);
  EXPECT_EQ(m.parts[0].name, "Träger_links");
  EXPECT_EQ(m.parts[0].path, "Gerüst/Träger_links");
}

TEST_F(cad_Step, CacheColdWarmAndInvalidated) {
  const fs::path f = dir_ / "bay.step";
  testing::writeBay(f);
  const StepModel cold = loadStep(f, options_);
  EXPECT_FALSE(cold.info.cache_hit);
  EXPECT_TRUE(cold.info.cache_note.empty()) << cold.info.cache_note;
  EXPECT_EQ(cold.info.cache_file.parent_path(), dir_ / ".mkp_cache");
  ASSERT_TRUE(fs::exists(cold.info.cache_file));

  const StepModel warm = loadStep(f, options_);
  EXPECT_TRUE(warm.info.cache_hit);
  EXPECT_EQ(warm.info.cache_file, cold.info.cache_file);
  EXPECT_EQ(warm.info.unit_m, cold.info.unit_m);
  ASSERT_EQ(warm.parts.size(), cold.parts.size());
  for (std::size_t i = 0; i < cold.parts.size(); ++i) {
    EXPECT_EQ(warm.parts[i].name, cold.parts[i].name);
    EXPECT_EQ(warm.parts[i].path, cold.parts[i].path);
    EXPECT_EQ(warm.parts[i].kind, cold.parts[i].kind);
    EXPECT_EQ(warm.parts[i].mesh_F.vertices, cold.parts[i].mesh_F.vertices);  // bit for bit
    EXPECT_EQ(warm.parts[i].mesh_F.triangles, cold.parts[i].mesh_F.triangles);
  }

  // Another deflection is another entry.
  StepOptions finer = options_;
  finer.angular_deflection = 10 * std::numbers::pi / 180;  // the pipe's sides: 18 -> 36
  const StepModel fine = loadStep(f, finer);
  EXPECT_FALSE(fine.info.cache_hit);
  EXPECT_NE(fine.info.cache_file, cold.info.cache_file);
  EXPECT_GT(byName(fine)["bay/rack_1/pipe"]->mesh_F.triangles.size(),
            byName(cold)["bay/rack_1/pipe"]->mesh_F.triangles.size());
  EXPECT_TRUE(loadStep(f, finer).info.cache_hit);

  // A changed file misses, and its stale entries are removed.
  testing::StepBuilder b;
  b.box("panel", 100, 100, 100);
  b.write(f);
  const StepModel changed = loadStep(f, options_);
  EXPECT_FALSE(changed.info.cache_hit);
  ASSERT_EQ(changed.parts.size(), 1u);
  EXPECT_EQ(changed.parts[0].name, "panel");
  EXPECT_FALSE(fs::exists(cold.info.cache_file));
  EXPECT_FALSE(fs::exists(fine.info.cache_file));
  EXPECT_TRUE(loadStep(f, options_).info.cache_hit);

  // A damaged entry is a miss (and is rewritten), never an error.
  {
    std::ofstream(changed.info.cache_file, std::ios::binary | std::ios::trunc)
        << "MKPSTEPC garbage";
  }
  const StepModel repaired = loadStep(f, options_);
  EXPECT_FALSE(repaired.info.cache_hit);
  EXPECT_EQ(repaired.parts.size(), 1u);
  EXPECT_TRUE(loadStep(f, options_).info.cache_hit);
}

TEST_F(cad_Step, CacheFallsBackToTheUserCacheAndNeverFailsTheLoad) {
  const fs::path f = dir_ / "bay.step";
  testing::writeBay(f);
  // The folder beside cannot be made: a file stands where it would go (works as root too).
  std::ofstream(dir_ / ".mkp_cache") << "in the way";
  const StepModel cold = loadStep(f, options_);
  EXPECT_FALSE(cold.info.cache_hit);
  EXPECT_EQ(cold.info.cache_file.parent_path(), options_.fallback_cache_dir);
  EXPECT_TRUE(cold.info.cache_note.empty()) << cold.info.cache_note;
  const StepModel warm = loadStep(f, options_);
  EXPECT_TRUE(warm.info.cache_hit);
  EXPECT_EQ(warm.info.cache_file, cold.info.cache_file);

  // Neither place can be written: the load still succeeds and says why.
  StepOptions nowhere = options_;
  nowhere.fallback_cache_dir = dir_ / ".mkp_cache" / "below_a_file";
  StepOptions finer = nowhere;
  finer.linear_deflection = 0.001;
  const StepModel uncached = loadStep(f, finer);
  EXPECT_FALSE(uncached.info.cache_hit);
  EXPECT_EQ(uncached.parts.size(), 5u);
  EXPECT_TRUE(uncached.info.cache_file.empty());
  EXPECT_THAT(uncached.info.cache_note, HasSubstr("not cached"));

  // A read-only scene folder (only meaningful when not root: root writes anyway).
  if (::geteuid() != 0) {
    fs::create_directories(dir_ / "ro");
    testing::writeBay(dir_ / "ro" / "bay.step");
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    const StepModel ro = loadStep(dir_ / "ro" / "bay.step", options_);
    EXPECT_EQ(ro.info.cache_file.parent_path(), options_.fallback_cache_dir);
  }
}

TEST_F(cad_Step, CacheCanBeSwitchedOff) {
  const fs::path f = dir_ / "bay.step";
  testing::writeBay(f);
  options_.use_cache = false;
  EXPECT_FALSE(loadStep(f, options_).info.cache_hit);
  EXPECT_FALSE(loadStep(f, options_).info.cache_hit);
  EXPECT_FALSE(fs::exists(dir_ / ".mkp_cache"));
}

TEST_F(cad_Step, LargerAssemblyRoundTripsThroughTheCache) {
  const fs::path f = dir_ / "hangar.step";
  testing::writeHangar(f, 10);
  const StepModel cold = loadStep(f, options_);
  ASSERT_EQ(cold.parts.size(), 80u);
  auto parts = byName(cold);
  ASSERT_TRUE(parts.count("hangar/rack_7/bolt_3"));
  ASSERT_TRUE(parts.count("hangar/rack_10/drum"));
  // rack_7 stands at (2000 mm * (6 % 5), 2000 mm * (6 / 5)) = (2, 2) m; its drum (r 0.31 m, 0.6 m
  // long) at +(0.1, 0.05, 0.34).
  const auto [lo, hi] = mesh::bounds(byName(cold)["hangar/rack_7/drum"]->mesh_F);
  expectNear(0.5 * (lo + hi), {2.1, 2.05, 0.34}, options_.linear_deflection, "drum centre");
  expectNear(hi - lo, {0.62, 0.62, 0.6}, options_.linear_deflection, "drum size");
  for (const auto& p : cold.parts) EXPECT_TRUE(mesh::isClosedAndOriented(p.mesh_F)) << p.name;
  const StepModel warm = loadStep(f, options_);
  EXPECT_TRUE(warm.info.cache_hit);
  ASSERT_EQ(warm.parts.size(), cold.parts.size());
  for (std::size_t i = 0; i < cold.parts.size(); ++i) {
    EXPECT_EQ(warm.parts[i].mesh_F.vertices, cold.parts[i].mesh_F.vertices) << cold.parts[i].name;
  }
}

TEST_F(cad_Step, BadFilesGiveOneLineNamingFileAndProblem) {
  expectError(dir_ / "missing.step", "STEP file not found");
  std::ofstream(dir_ / "empty.step").close();
  expectError(dir_ / "empty.step", "STEP file is empty");
  fs::create_directories(dir_ / "folder.step");
  expectError(dir_ / "folder.step", "not a regular file");
  for (const auto kind : testing::kAllBadSteps) {
    const fs::path f = dir_ / ("bad_" + std::to_string(static_cast<int>(kind)) + ".step");
    testing::writeBadStep(kind, f);
    expectError(f, testing::expectedProblem(kind));
  }
  // Syntax: OCCT skips a broken entity and reads the rest; a broken section is an error.
  testing::writeBay(dir_ / "garbled.step");
  std::string text;
  {
    std::ifstream in(dir_ / "garbled.step");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto at = text.find("DATA;");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir_ / "garbled.step", std::ios::trunc)
      << text.substr(0, at + 5) << "\n#99999 = PRODUCT('abc,(;\n"
      << text.substr(at + 5);
  EXPECT_EQ(loadStep(dir_ / "garbled.step", options_).parts.size(), 5u);
  std::ofstream(dir_ / "nodata.step", std::ios::trunc)
      << text.substr(0, at) << "DTAA;" << text.substr(at + 5);
  expectError(dir_ / "nodata.step", "cannot parse the STEP file (syntax error)");
}

// A file from fuzz/fuzz_mesh.cpp (the bay fixture, mutated): OCCT 7.6's transfer dereferenced a
// null DIRECTION (SIGSEGV in StepToGeom::MakeDirection) and took the process down. Its reader
// records the broken references, so the load now refuses the file first.
TEST_F(cad_Step, BrokenReferencesAreAnErrorNotACrash) {
  const fs::path f = dir_ / "occt_null_reference.step";
  fs::copy_file(mkp::testing::sourceDir() / "tests/cad/data/occt_null_reference.step", f);
  expectError(f, "broken STEP file: ");
}

// A file from fuzz/fuzz_mesh.cpp (the bay fixture, mutated): an ORIENTED_EDGE whose edge element
// is itself. OCCT 7.6 follows such chains by recursion (StepShape_OrientedEdge::EdgeStart) and
// overflowed the stack. A cycle of oriented entities is refused before the transfer.
TEST_F(cad_Step, CyclicOrientedEntitiesAreAnErrorNotAStackOverflow) {
  const fs::path f = dir_ / "occt_cyclic_oriented_edge.step";
  fs::copy_file(mkp::testing::sourceDir() / "tests/cad/data/occt_cyclic_oriented_edge.step", f);
  expectError(f, "broken STEP file: #73 = ORIENTED_EDGE refers to itself through #73");

  // The same through two edges, and a face that is its own element.
  testing::writeBay(dir_ / "bay.step");
  std::string text;
  {
    std::ifstream in(dir_ / "bay.step");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // Ids of the writer's first entities of a type, so the test does not depend on its numbering.
  const auto idsOf = [&](const std::string& type) {
    std::vector<std::string> ids;
    for (std::size_t at = text.find(" = " + type + "("); at != std::string::npos;
         at = text.find(" = " + type + "(", at + 1)) {
      const auto start = text.rfind('\n', at) + 1;
      ids.push_back(text.substr(start, at - start));
    }
    return ids;
  };
  const auto withLine = [](std::string t, const std::string& id, const std::string& line) {
    const auto at = t.find("\n" + id + " = ");
    EXPECT_NE(at, std::string::npos) << id;
    if (at == std::string::npos) return t;
    return t.replace(at + 1, t.find('\n', at + 1) - at - 1, line);
  };
  const auto edges = idsOf("ORIENTED_EDGE");
  const auto faces = idsOf("ADVANCED_FACE");
  ASSERT_GE(edges.size(), 2u);
  ASSERT_GE(faces.size(), 1u);
  const std::string& a = edges[0];
  const std::string& b = edges[1];
  std::ofstream(dir_ / "two_edges.step", std::ios::trunc)
      << withLine(withLine(text, a, a + " = ORIENTED_EDGE('',*,*," + b + ",.F.);"), b,
                  b + " = ORIENTED_EDGE('',*,*," + a + ",.T.);");
  expectError(
      dir_ / "two_edges.step",
      "broken STEP file: " + a + " = ORIENTED_EDGE refers to itself through " + b + ", " + a);
  const std::string& f0 = faces[0];
  std::ofstream(dir_ / "face.step", std::ios::trunc)
      << withLine(text, f0, f0 + " = ORIENTED_FACE('',*," + f0 + ",.T.);");
  expectError(dir_ / "face.step",
              "broken STEP file: " + f0 + " = ORIENTED_FACE refers to itself through " + f0);
}

// A file from fuzz/fuzz_mesh.cpp (the bay fixture, mutated): OCCT 7.6's transfer dereferences a
// null curve (SIGSEGV in StepToGeom::MakeCurve2d, under StepToTopoDS_TranslateEdge::MakePCurve),
// past the checks made before the transfer. The reader's child process dies, the load is an
// error, and the caller goes on.
TEST_F(cad_Step, AReaderCrashIsAnErrorAndTheCallerGoesOn) {
  const fs::path f = dir_ / "occt_null_curve.step";
  fs::copy_file(mkp::testing::sourceDir() / "tests/cad/data/occt_null_curve.step", f);
  expectError(f, "OpenCASCADE's STEP reader crashed on this file (signal 11, ");
  // The same process reads a good file afterwards, and the crash left no cache entry.
  testing::writeBay(dir_ / "bay.step");
  EXPECT_EQ(loadStep(dir_ / "bay.step", options_).parts.size(), 5u);
  EXPECT_FALSE(fs::exists(dir_ / ".mkp_cache") &&
               std::any_of(fs::directory_iterator(dir_ / ".mkp_cache"), fs::directory_iterator(),
                           [](const fs::directory_entry& e) {
                             return e.path().filename().string().starts_with("occt_null_curve");
                           }));
}

TEST_F(cad_Step, AReaderPastItsTimeLimitIsStoppedAndTheLoadIsAnError) {
  testing::writeBay(dir_ / "bay.step");
  options_.use_cache = false;
  options_.linear_deflection = 1e-6;  // a mesh far finer than any study needs: seconds of work
  options_.time_limit_s = 0.005;
  expectError(dir_ / "bay.step", "the STEP reader did not finish within the time limit of 0.005 s");
  options_.linear_deflection = kDefaultLinearDeflection;
  options_.time_limit_s = 60;
  EXPECT_EQ(loadStep(dir_ / "bay.step", options_).parts.size(), 5u);
}

std::size_t openFds() {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) n += e.is_symlink() ? 1 : 0;
  return n;
}

// Every way out of a load (a model, a crash, the time limit) closes the reader's pipe and reaps
// its process.
TEST_F(cad_Step, TheReaderLeavesNoFdNorProcessBehind) {
  testing::writeBay(dir_ / "bay.step");
  fs::copy_file(mkp::testing::sourceDir() / "tests/cad/data/occt_null_curve.step",
                dir_ / "crash.step");
  options_.use_cache = false;
  const std::size_t before = openFds();
  EXPECT_EQ(loadStep(dir_ / "bay.step", options_).parts.size(), 5u);
  expectError(dir_ / "crash.step", "crashed on this file");
  options_.linear_deflection = 1e-6;
  options_.time_limit_s = 0.005;
  expectError(dir_ / "bay.step", "did not finish within the time limit");
  EXPECT_EQ(openFds(), before);
  int status = 0;
  EXPECT_EQ(::waitpid(-1, &status, WNOHANG), -1) << "a child is left to reap";
  EXPECT_EQ(errno, ECHILD);
}

// A caller that ignores SIGCHLD (inherited through exec, as a service manager may leave it) has
// its children reaped by the kernel: a whole reply still counts.
TEST_F(cad_Step, AnIgnoredSigchldStillGivesTheModel) {
  testing::writeBay(dir_ / "bay.step");
  options_.use_cache = false;
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  ASSERT_EQ(::sigaction(SIGCHLD, &ignore, &old), 0);
  std::size_t parts = 0;
  try {
    parts = loadStep(dir_ / "bay.step", options_).parts.size();
  } catch (const StepError& e) {
    ADD_FAILURE() << e.what();
  }
  ::sigaction(SIGCHLD, &old, nullptr);
  EXPECT_EQ(parts, 5u);
}

// Another thread starting processes while a load runs: one started while the reader's pipe is
// open must not inherit its write end and hold the load until it exits (here 30 s, beyond the
// load's time limit of 5 s). The processes are killed at the end.
TEST_F(cad_Step, ProcessesStartedMeanwhileDoNotHoldTheLoad) {
  testing::writeBay(dir_ / "bay.step");
  options_.use_cache = false;
  options_.time_limit_s = 5;
  std::atomic<bool> stop{false};
  std::vector<pid_t> started;
  std::thread spawner([&] {
    while (!stop.load()) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        const int null = ::open("/dev/null", O_RDWR);
        ::dup2(null, 0);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execl("/bin/sleep", "sleep", "30", static_cast<char*>(nullptr));
        ::_exit(127);
      }
      if (pid > 0) started.push_back(pid);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  for (int i = 0; i < 10; ++i) {  // without close-on-exec and the length, most runs fail
    try {
      EXPECT_EQ(loadStep(dir_ / "bay.step", options_).parts.size(), 5u);
    } catch (const StepError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  stop = true;
  spawner.join();
  for (const pid_t pid : started) {
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  EXPECT_GT(started.size(), 0u);
}

TEST_F(cad_Step, BadOptionsAreErrors) {
  testing::writeBay(dir_ / "bay.step");
  options_.linear_deflection = 0;
  expectError(dir_ / "bay.step", "linear deflection must be > 0");
  options_.linear_deflection = 0.002;
  options_.angular_deflection = std::nan("");
  expectError(dir_ / "bay.step", "angular deflection must be > 0");
  options_.angular_deflection = kDefaultAngularDeflection;
  options_.time_limit_s = -1;
  expectError(dir_ / "bay.step", "time limit must be in [0, 1000000] s (0: none), got -1");
  options_.time_limit_s = 3e6;  // 35 days: past what poll's milliseconds and the clock hold
  expectError(dir_ / "bay.step", "time limit must be in [0, 1000000] s (0: none), got 3000000");
}

// The shipped lower fuselage (scenes/cad/lower_fuselage.step) as the loader gives it, at a coarse
// deflection (10 mm, 45 deg: the same parts and names, a few times fewer triangles): DMU names
// from the assembly tree, the skin and the floor panels open surfaces, every other part a solid,
// the trap opening in the skin and the door swung down below it.
TEST_F(cad_Step, LowerFuselagePartsNamesAndKinds) {
  const fs::path f = dir_ / "lower_fuselage.step";
  testing::writeLowerFuselage(f);
  options_.linear_deflection = 0.01;
  options_.angular_deflection = 45 * std::numbers::pi / 180;
  const StepModel m = loadStep(f, options_);
  std::map<std::string, int> count;  // by the leaf's product, e.g. "connector_J12" or "clamp_P"
  std::size_t triangles = 0;
  for (const auto& p : m.parts) {
    std::string leaf = p.path.substr(p.path.rfind('/') + 1);  // "clamp_P_3": instance 3
    const auto us = leaf.rfind('_');
    if (us != std::string::npos && us + 1 < leaf.size() &&
        leaf.find_first_not_of("0123456789", us + 1) == std::string::npos)
      leaf.resize(us);
    if (leaf.rfind("lru_", 0) == 0) leaf = "lru";
    if (leaf.rfind("connector_", 0) == 0) leaf = "connector";
    ++count[leaf];
    triangles += p.mesh_F.triangles.size();
    const auto shells = mesh::classifyShells(p.mesh_F);
    const bool open = p.name == "skin" || p.path.find("/floor_panel") != std::string::npos;
    EXPECT_EQ(p.kind, open ? "shell" : "solid") << p.name;
    EXPECT_EQ(shells.overall(), open ? mesh::ShellKind::kSurface : mesh::ShellKind::kSolid)
        << p.name << ": " << shells.summary();
    EXPECT_EQ(shells.component_kind.size(), 1u) << p.name << ": " << shells.summary();
  }
  EXPECT_EQ(m.parts.size(), 317u);
  EXPECT_GT(triangles, 40000u);
  EXPECT_LT(triangles, 100000u);
  EXPECT_EQ(count["frame"], 12);
  EXPECT_EQ(count["stringer"], 24);
  EXPECT_EQ(count["stringer_cut"], 4);
  EXPECT_EQ(count["floor_beam"], 12);
  EXPECT_EQ(count["floor_panel"], 18);
  EXPECT_EQ(count["lru"], 4 * 8);
  EXPECT_EQ(count["connector"], 4 * 16);
  EXPECT_EQ(count["clamp_P"], 4 * 12 + 5 + 2 * 24);
  auto parts = byName(m);
  for (const char* name :
       {"skin", "door", "hinge_pin", "hyd_pipe", "lower_fuselage/structure/frame_7",
        "lower_fuselage/structure/stringer_cut_2", "lower_fuselage/floor/floor_panel_11",
        "lower_fuselage/bay/rack_1/connector_J12", "lower_fuselage/bay/rack_2/lru_DMC",
        "lower_fuselage/bay/rack_4/shelf_3", "lower_fuselage/bay/hyd_line/clamp_P_3",
        "lower_fuselage/bay/hyd_line/elbow_2", "lower_fuselage/bay/harness_W1/clamp_P_13",
        "lower_fuselage/bay/harness_W2/bundle"}) {
    EXPECT_TRUE(parts.count(name)) << name;
  }
  ASSERT_TRUE(parts.count("skin") && parts.count("door"));
  EXPECT_EQ(parts["skin"]->path, "lower_fuselage/structure/skin");
  // The skin: radius 2 m about z = 3.95, its underside at 1.95, nothing of it in the opening.
  const auto& skin = parts["skin"]->mesh_F;
  auto [lo, hi] = mesh::bounds(skin);
  EXPECT_NEAR(lo.z(), 1.95, 1e-6);
  EXPECT_NEAR(lo.x(), -3.0, 1e-6);
  EXPECT_NEAR(hi.x(), 3.0, 1e-6);
  for (const auto& v : skin.vertices) {
    EXPECT_NEAR(std::hypot(v.y(), v.z() - 3.95), 2.0, 1e-6);
  }
  for (const auto& t : skin.triangles) {
    const Eigen::Vector3d c =
        (skin.vertices[t[0]] + skin.vertices[t[1]] + skin.vertices[t[2]]) / 3.0;
    EXPECT_FALSE(std::abs(c.x()) < 0.3 && std::abs(c.y()) < 0.25) << "skin over the opening";
  }
  // The door hangs from the hinge (the opening's +y edge) down to z = 1.53 on the +y side.
  std::tie(lo, hi) = mesh::bounds(parts["door"]->mesh_F);
  EXPECT_NEAR(lo.z(), 1.534, 0.005);
  EXPECT_NEAR(hi.y(), 0.498, 0.005);
  EXPECT_GT(lo.y(), 0.24);
  // Connector J12 of rack 1 faces the aisle over the trap: its free end at y = 0.285.
  std::tie(lo, hi) = mesh::bounds(parts["lower_fuselage/bay/rack_1/connector_J12"]->mesh_F);
  expectNear(lo, {-0.157, 0.285, 2.362}, 0.001, "J12 min");
  expectNear(hi, {-0.133, 0.310, 2.386}, 0.001, "J12 max");
}

// scenes/cad/lower_fuselage.step is `write_step_fixture lower_fuselage`'s output: the same text
// but for the header's time stamp, the line breaks and the assembly usages' ids (OCCT numbers
// them with a counter of the process: a second file written by one process gets others).
TEST_F(cad_Step, ShippedLowerFuselageIsTheFixturesOutput) {
  const fs::path f = dir_ / "lower_fuselage.step";
  testing::writeLowerFuselage(f);
  auto normalised = [](const std::string& text) {
    std::string out;
    out.reserve(text.size());
    const std::string stamp = "FILE_NAME(", nauo = "NEXT_ASSEMBLY_USAGE_OCCURRENCE('";
    for (std::size_t i = 0; i < text.size();) {
      if (text.compare(i, stamp.size(), stamp) == 0) {
        i = text.find(';', i);  // the header line with the time stamp
        if (i == std::string::npos) break;
      } else if (text.compare(i, nauo.size(), nauo) == 0) {
        out += nauo;
        i += nauo.size();
        while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
      } else {
        if (!std::isspace(static_cast<unsigned char>(text[i]))) out += text[i];
        ++i;
      }
    }
    return out;
  };
  const std::string shipped =
      testing::readFile(testing::sourceDir() / "scenes" / "cad" / "lower_fuselage.step");
  ASSERT_GT(shipped.size(), 100000u);
  EXPECT_TRUE(normalised(testing::readFile(f)) == normalised(shipped))
      << "regenerate it: build/release/bin/write_step_fixture lower_fuselage "
         "scenes/cad/lower_fuselage.step";
}

TEST(cad_StepPath, Extensions) {
  EXPECT_TRUE(isStepPath("a/b.step"));
  EXPECT_TRUE(isStepPath("a/b.STP"));
  EXPECT_TRUE(isStepPath("b.Step"));
  EXPECT_FALSE(isStepPath("b.obj"));
  EXPECT_FALSE(isStepPath("step"));
}

}  // namespace
}  // namespace mkp::cad
