// loadScene: a full file round-trips, defaults apply, and every bad file gives one line that
// names the file and the field.

#include "mkp/scene/scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include "mkp/scene/scene_file.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kDeg = std::numbers::pi / 180.0;

const fs::path kData = MKP_SCENE_TEST_DATA;

void expectBounds(const Obstacle& ob, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  double tol = 1e-9) {
  const auto [b_lo, b_hi] = mesh::bounds(ob.mesh_W);
  EXPECT_TRUE(b_lo.isApprox(lo, tol) || (b_lo - lo).norm() < tol)
      << ob.name << " min " << b_lo.transpose() << " expected " << lo.transpose();
  EXPECT_TRUE(b_hi.isApprox(hi, tol) || (b_hi - hi).norm() < tol)
      << ob.name << " max " << b_hi.transpose() << " expected " << hi.transpose();
}

TEST(scene_Load, FullFileRoundTripsEveryField) {
  const Scene s = loadScene(kData / "full.json");
  EXPECT_EQ(s.source, kData / "full.json");
  EXPECT_EQ(s.name, "full_roundtrip");
  EXPECT_THAT(s.description, HasSubstr("Every field"));
  ASSERT_EQ(s.obstacles.size(), 5u);
  for (const auto& ob : s.obstacles) {
    EXPECT_TRUE(mesh::isClosedAndOriented(ob.mesh_W)) << ob.name;
    EXPECT_GT(mesh::signedVolume(ob.mesh_W), 0.0) << ob.name;
  }

  const Obstacle& hull = s.obstacles[0];  // unit cube, scale 2, yaw 90, at (1, 2, 3)
  EXPECT_EQ(hull.name, "hull");
  EXPECT_EQ(hull.kind, "mesh");
  expectBounds(hull, {-1, 2, 3}, {1, 4, 5});
  EXPECT_NEAR(mesh::signedVolume(hull.mesh_W), 8.0, 1e-9);

  const Obstacle& rack = s.obstacles[1];
  EXPECT_EQ(rack.kind, "box");
  expectBounds(rack, {0.7, 0.3, 0.0}, {1.3, 0.7, 1.2});

  // rpy (90, 0, 90): Rz(90) Rx(90) maps the (0.6, 0.4, 1.2) box to extents (1.2, 0.6, 0.4);
  // the other order (Rx Rz) would give (0.4, 1.2, 0.6).
  const Obstacle& turned = s.obstacles[2];
  expectBounds(turned, {-0.6, -0.3, 0.8}, {0.6, 0.3, 1.2});

  const Obstacle& pipe = s.obstacles[3];  // axis z turned onto x by pitch 90
  EXPECT_EQ(pipe.kind, "cylinder");
  expectBounds(pipe, {-0.5, 0.95, 1.45}, {1.5, 1.05, 1.55});

  const Obstacle& lamp = s.obstacles[4];
  EXPECT_EQ(lamp.kind, "sphere");
  for (const auto& v : lamp.mesh_W.vertices) {
    EXPECT_NEAR((v - Eigen::Vector3d(0, 0, 2)).norm(), 0.1, 1e-12);
  }

  EXPECT_TRUE(s.target_W.isApprox(Eigen::Vector3d(1.2, 0.8, 1.9)));
  EXPECT_DOUBLE_EQ(s.target_radius, 0.05);

  EXPECT_DOUBLE_EQ(s.manikin.stature, 1.80);
  EXPECT_DOUBLE_EQ(s.manikin.start_x, -1.5);
  EXPECT_DOUBLE_EQ(s.manikin.start_y, 0.25);
  EXPECT_NEAR(s.manikin.start_theta, std::numbers::pi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.manikin.start_z, 0.1);
  const HeadLimits& h = s.manikin.head_limits;
  EXPECT_NEAR(h.alpha_min, -60 * kDeg, 1e-12);
  EXPECT_NEAR(h.alpha_max, 45 * kDeg, 1e-12);
  EXPECT_NEAR(h.beta_min, -40 * kDeg, 1e-12);
  EXPECT_NEAR(h.beta_max, 30 * kDeg, 1e-12);
  EXPECT_NEAR(h.theta_min, -70 * kDeg, 1e-12);
  EXPECT_NEAR(h.theta_max, 80 * kDeg, 1e-12);

  EXPECT_NEAR(s.cone.min_rad, 2 * kDeg, 1e-12);
  EXPECT_NEAR(s.cone.max_rad, 10 * kDeg, 1e-12);
  EXPECT_EQ(s.cone.facets, 12);
  EXPECT_DOUBLE_EQ(s.deltas.pos, 0.02);
  EXPECT_NEAR(s.deltas.or_rad, 1.5 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.deltas.auto_max, 1.0);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_TRUE(s.waypoints[0].isApprox(Eigen::Vector2d(0.0, 1.0)));
  EXPECT_TRUE(s.waypoints[1].isApprox(Eigen::Vector2d(-0.5, 2.5)));
  EXPECT_DOUBLE_EQ(s.standing_distance, 0.4);
}

TEST(scene_DefaultHeadLimits, AreOrderedAndPlausible) {
  const HeadLimits h = defaultHeadLimits();
  EXPECT_LT(h.alpha_min, 0.0);
  EXPECT_GT(h.alpha_max, 0.0);
  EXPECT_LT(h.beta_min, 0.0);
  EXPECT_GT(h.beta_max, 0.0);
  EXPECT_LT(h.theta_min, 0.0);
  EXPECT_GT(h.theta_max, 0.0);
  for (double v : {h.alpha_min, h.alpha_max, h.beta_min, h.beta_max, h.theta_min, h.theta_max}) {
    EXPECT_LE(std::abs(v), 90 * kDeg);  // radians, not degrees
    EXPECT_GE(std::abs(v), 30 * kDeg);
  }
}

/// Writes scene files (and meshes) into a fresh temporary directory.
class scene_File : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("mkp_scene_") + info->name() + "_" +
                                        std::to_string(std::random_device{}()));
    fs::create_directories(dir_ / "meshes");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& content) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  /// Loads `content` as a scene; expects SceneError naming the file and `field`; returns what().
  std::string errorOf(const std::string& content, const std::string& field) const {
    const fs::path p = write("scene.json", content);
    try {
      loadScene(p);
    } catch (const SceneError& e) {
      const std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(p.string() + ": ")) << msg;
      EXPECT_THAT(msg, HasSubstr(": " + field + ": ")) << msg;
      EXPECT_THAT(msg, Not(HasSubstr("\n"))) << msg;
      return msg;
    }
    ADD_FAILURE() << "no SceneError for:\n" << content;
    return {};
  }
  /// A valid scene with `obstacle` as its only obstacle and `extra` appended to the top level.
  static std::string withObstacle(const std::string& obstacle, const std::string& extra = "") {
    return R"({"obstacles": [)" + obstacle + R"(], "target": {"xyz": [1, 0, 1.5]})" + extra + "}";
  }
  static std::string withExtra(const std::string& extra) {
    return withObstacle(R"({"box": [1, 1, 1]})", ", " + extra);
  }
  fs::path dir_;
};

TEST_F(scene_File, MinimalFileGetsDefaults) {
  const fs::path p = write("minimal_room.json", withObstacle(R"({"box": [1, 2, 3]})"));
  const Scene s = loadScene(p);
  EXPECT_EQ(s.name, "minimal_room");  // file stem
  EXPECT_TRUE(s.description.empty());
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].name, "obstacle_0");
  expectBounds(s.obstacles[0], {-0.5, -1, -1.5}, {0.5, 1, 1.5});  // identity pose
  EXPECT_DOUBLE_EQ(s.target_radius, 0.03);
  EXPECT_DOUBLE_EQ(s.manikin.stature, 1.75);
  EXPECT_EQ(s.manikin.start_x, 0.0);
  EXPECT_EQ(s.manikin.start_y, 0.0);
  EXPECT_EQ(s.manikin.start_theta, 0.0);
  EXPECT_EQ(s.manikin.start_z, 0.0);
  const HeadLimits d = defaultHeadLimits();
  EXPECT_EQ(s.manikin.head_limits.alpha_min, d.alpha_min);
  EXPECT_EQ(s.manikin.head_limits.theta_max, d.theta_max);
  EXPECT_NEAR(s.cone.min_rad, 1 * kDeg, 1e-12);
  EXPECT_NEAR(s.cone.max_rad, 8 * kDeg, 1e-12);
  EXPECT_EQ(s.cone.facets, 8);
  EXPECT_DOUBLE_EQ(s.deltas.pos, 0.01);
  EXPECT_NEAR(s.deltas.or_rad, 0.5 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.deltas.auto_max, kDefaultDeltaAutoMax);
  EXPECT_TRUE(s.waypoints.empty());
  EXPECT_DOUBLE_EQ(s.standing_distance, 0.5);
}

TEST_F(scene_File, PartialSectionsKeepOtherDefaults) {
  const fs::path p = write(
      "partial.json",
      withExtra(R"("manikin": {"head_limits_deg": {"beta": [-10, 20]}}, "cone": {"max_deg": 5})"));
  const Scene s = loadScene(p);
  const HeadLimits d = defaultHeadLimits();
  EXPECT_NEAR(s.manikin.head_limits.beta_min, -10 * kDeg, 1e-12);
  EXPECT_NEAR(s.manikin.head_limits.beta_max, 20 * kDeg, 1e-12);
  EXPECT_EQ(s.manikin.head_limits.alpha_min, d.alpha_min);
  EXPECT_EQ(s.manikin.head_limits.theta_max, d.theta_max);
  EXPECT_DOUBLE_EQ(s.manikin.stature, 1.75);
  EXPECT_NEAR(s.cone.min_rad, 1 * kDeg, 1e-12);
  EXPECT_NEAR(s.cone.max_rad, 5 * kDeg, 1e-12);
}

TEST_F(scene_File, MeshPathIsRelativeToTheSceneFile) {
  fs::create_directories(dir_ / "sub" / "meshes");
  std::ofstream(dir_ / "sub" / "meshes" / "tri.stl")
      << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
         "endloop\nendfacet\nendsolid t\n";
  const fs::path p =
      write("sub/scene.json", withObstacle(R"({"mesh": "meshes/tri.stl", "scale": 0.5,
        "pose": {"xyz": [0, 0, 1]}})"));
  const Scene s = loadScene(p);
  ASSERT_EQ(s.obstacles.size(), 1u);
  expectBounds(s.obstacles[0], {0, 0, 1}, {0.5, 0.5, 1});
}

// ---- Bad files: one test per case ----

TEST_F(scene_File, MissingFile) {
  const fs::path p = dir_ / "absent.json";
  try {
    loadScene(p);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr(p.string()));
    EXPECT_THAT(e.what(), HasSubstr("not found"));
  }
}

TEST_F(scene_File, EmptyFile) { errorOf("  \n", "file"); }

TEST_F(scene_File, JsonSyntaxErrorReportsLineAndColumn) {
  const std::string msg =
      errorOf("{\n  \"obstacles\": [\n    {\"box\": [1, 1 1]}\n  ]\n}\n", "line 3, column 19");
  EXPECT_THAT(msg, HasSubstr("JSON syntax error"));
}

TEST_F(scene_File, TrailingCommaIsASyntaxError) {
  errorOf("{\"obstacles\": [],\n}", "line 2, column 1");
}

TEST_F(scene_File, TopLevelNotAnObject) {
  EXPECT_THAT(errorOf("[1, 2]", "(top level)"), HasSubstr("expected an object"));
}

TEST_F(scene_File, UnknownTopLevelKey) {
  const std::string msg = errorOf(withExtra(R"("waypionts": [])"), "waypionts");
  EXPECT_THAT(msg, HasSubstr("unknown key"));
}

TEST_F(scene_File, UnknownNestedKey) {
  errorOf(withObstacle(R"({"box": [1, 1, 1], "pose": {"xzy": [0, 0, 0]}})"),
          "obstacles[0].pose.xzy");
  errorOf(withExtra(R"("cone": {"min": 1})"), "cone.min");
}

TEST_F(scene_File, DuplicateKey) {
  const std::string msg =
      errorOf(withObstacle(R"({"box": [1, 1, 1]}, {"box": [1, 1, 1], "box": [2, 2, 2]})"),
              "obstacles[1].box");
  EXPECT_THAT(msg, HasSubstr("duplicate key"));
}

TEST_F(scene_File, MissingTarget) {
  const std::string msg = errorOf(R"({"obstacles": [{"box": [1, 1, 1]}]})", "target");
  EXPECT_THAT(msg, HasSubstr("missing"));
}

TEST_F(scene_File, MissingTargetXyz) {
  errorOf(R"({"obstacles": [{"box": [1, 1, 1]}], "target": {"radius": 0.1}})", "target.xyz");
}

TEST_F(scene_File, MissingObstacles) {
  EXPECT_THAT(errorOf(R"({"target": {"xyz": [0, 0, 1]}})", "obstacles"), HasSubstr("missing"));
}

TEST_F(scene_File, EmptyObstacles) {
  EXPECT_THAT(errorOf(R"({"obstacles": [], "target": {"xyz": [0, 0, 1]}})", "obstacles"),
              HasSubstr("at least one"));
}

TEST_F(scene_File, WrongTypes) {
  EXPECT_THAT(errorOf(withObstacle(R"({"box": "big"})"), "obstacles[0].box"),
              HasSubstr("expected an array"));
  EXPECT_THAT(errorOf(withExtra(R"("manikin": {"stature": "tall"})"), "manikin.stature"),
              HasSubstr("expected a number, got string"));
  EXPECT_THAT(
      errorOf(withObstacle(R"({"sphere": {"radius": true}})"), "obstacles[0].sphere.radius"),
      HasSubstr("got boolean"));
  errorOf(withObstacle(R"({"name": 7, "box": [1, 1, 1]})"), "obstacles[0].name");
  EXPECT_THAT(errorOf(R"({"obstacles": [{"box": [1, 1, 1]}], "target": [1, 2, 3]})", "target"),
              HasSubstr("expected an object, got array"));
  errorOf(withObstacle(R"({"box": [1, 1]})"), "obstacles[0].box");
  errorOf(withExtra(R"("waypoints": [[1, 2, 3]])"), "waypoints[0]");
  errorOf(withExtra(R"("waypoints": {"a": 1})"), "waypoints");
  errorOf(withExtra(R"("cone": {"facets": 3.5})"), "cone.facets");
  errorOf(withExtra(R"("task": {"standing_distance": "far"})"), "task.standing_distance");
  errorOf(withObstacle(R"({"box": [1, 1, 1], "pose": [0, 0, 0]})"), "obstacles[0].pose");
}

TEST_F(scene_File, NoGeometryKind) {
  EXPECT_THAT(errorOf(withObstacle(R"({"name": "ghost", "pose": {}})"), "obstacles[0]"),
              HasSubstr("no geometry"));
}

TEST_F(scene_File, TwoGeometryKinds) {
  EXPECT_THAT(
      errorOf(withObstacle(R"({"box": [1, 1, 1]}, {"box": [1, 1, 1], "sphere": {"radius": 1}})"),
              "obstacles[1]"),
      HasSubstr("both 'box' and 'sphere'"));
}

TEST_F(scene_File, NonFiniteNumber) {
  EXPECT_THAT(errorOf(withObstacle(R"({"box": [1, 1e999, 1]})"), "obstacles[0].box[1]"),
              HasSubstr("not finite"));
  errorOf(R"({"obstacles": [{"box": [1, 1, 1]}], "target": {"xyz": [0, -1e400, 1]}})",
          "target.xyz[1]");
}

TEST_F(scene_File, NegativeSizes) {
  errorOf(withObstacle(R"({"box": [1, -0.2, 1]})"), "obstacles[0].box[1]");
  errorOf(withObstacle(R"({"box": [0, 1, 1]})"), "obstacles[0].box[0]");
  errorOf(withObstacle(R"({"cylinder": {"radius": -0.1, "length": 1}})"),
          "obstacles[0].cylinder.radius");
  errorOf(withObstacle(R"({"cylinder": {"radius": 0.1}})"), "obstacles[0].cylinder.length");
  errorOf(withObstacle(R"({"sphere": {"radius": 0}})"), "obstacles[0].sphere.radius");
  errorOf(withObstacle(R"({"mesh": "m.obj", "scale": -1})"), "obstacles[0].scale");
  errorOf(R"({"obstacles": [{"box": [1, 1, 1]}], "target": {"xyz": [0, 0, 1], "radius": 0}})",
          "target.radius");
  errorOf(withExtra(R"("task": {"standing_distance": -0.1})"), "task.standing_distance");
}

TEST_F(scene_File, StatureOutOfRange) {
  EXPECT_THAT(errorOf(withExtra(R"("manikin": {"stature": 2.5})"), "manikin.stature"),
              HasSubstr("[1, 2.3]"));
  errorOf(withExtra(R"("manikin": {"stature": 0.9})"), "manikin.stature");
}

TEST_F(scene_File, ConeMinAboveMax) {
  EXPECT_THAT(errorOf(withExtra(R"("cone": {"min_deg": 9, "max_deg": 8})"), "cone.min_deg"),
              HasSubstr("> max_deg"));
  errorOf(withExtra(R"("cone": {"min_deg": 12})"), "cone.min_deg");  // above the default max
  errorOf(withExtra(R"("cone": {"max_deg": 95})"), "cone.max_deg");
}

TEST_F(scene_File, TooFewFacets) { errorOf(withExtra(R"("cone": {"facets": 2})"), "cone.facets"); }

TEST_F(scene_File, HeadLimitMinAboveMax) {
  EXPECT_THAT(errorOf(withExtra(R"("manikin": {"head_limits_deg": {"beta": [40, -40]}})"),
                      "manikin.head_limits_deg.beta"),
              HasSubstr("min 40 > max -40"));
  errorOf(withExtra(R"("manikin": {"head_limits_deg": {"theta": [-200, 70]}})"),
          "manikin.head_limits_deg.theta[0]");
}

TEST_F(scene_File, DeltasNotPositive) {
  errorOf(withExtra(R"("deltas": {"pos": 0})"), "deltas.pos");
  errorOf(withExtra(R"("deltas": {"or_deg": -0.5})"), "deltas.or_deg");
  EXPECT_THAT(errorOf(withExtra(R"("deltas": {"auto_max": 0.5})"), "deltas.auto_max"),
              HasSubstr("must be in [1, 100]"));
  errorOf(withExtra(R"("deltas": {"auto_max": 1000})"), "deltas.auto_max");
}

TEST_F(scene_File, ScaleOnAPrimitive) {
  EXPECT_THAT(errorOf(withObstacle(R"({"box": [1, 1, 1], "scale": 2})"), "obstacles[0].scale"),
              HasSubstr("mesh obstacles only"));
}

TEST_F(scene_File, DuplicateObstacleNames) {
  EXPECT_THAT(
      errorOf(withObstacle(R"({"name": "a", "box": [1, 1, 1]}, {"name": "a", "box": [1, 1, 1]})"),
              "obstacles[1].name"),
      HasSubstr("duplicate obstacle name 'a'"));
}

TEST_F(scene_File, MissingMesh) {
  const std::string msg =
      errorOf(withObstacle(R"({"mesh": "meshes/absent.obj"})"), "obstacles[0].mesh");
  EXPECT_THAT(msg, HasSubstr("absent.obj"));
  EXPECT_THAT(msg, HasSubstr("not found"));
}

TEST_F(scene_File, EmptyMeshPath) { errorOf(withObstacle(R"({"mesh": ""})"), "obstacles[0].mesh"); }

TEST_F(scene_File, EmptyMeshFile) {
  write("meshes/empty.obj", "");
  const std::string msg =
      errorOf(withObstacle(R"({"mesh": "meshes/empty.obj"})"), "obstacles[0].mesh");
  EXPECT_THAT(msg, HasSubstr("empty.obj"));
  EXPECT_THAT(msg, HasSubstr("empty"));
}

TEST_F(scene_File, UnreadableMesh) {
  const char garbage[] = "\x01\x02garbage\xff\xfe";
  write("meshes/garbled.stl", std::string(garbage, sizeof(garbage) - 1) + std::string(50, 'z'));
  EXPECT_THAT(errorOf(withObstacle(R"({"mesh": "meshes/garbled.stl"})"), "obstacles[0].mesh"),
              HasSubstr("garbled.stl"));
}

TEST_F(scene_File, MeshOfDegenerateTrianglesOnly) {
  write("meshes/flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  const std::string msg =
      errorOf(withObstacle(R"({"mesh": "meshes/flat.obj"})"), "obstacles[0].mesh");
  EXPECT_THAT(msg, HasSubstr("flat.obj"));
  EXPECT_THAT(msg, HasSubstr("degenerate"));
}

}  // namespace
}  // namespace mkp::scene
