// The viewer's pure parts: file table (no path traversal), origin and host policy, the binary
// scene format, the state frame, the page's commands.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "mkp/master/master.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/viewer/commands.hpp"
#include "mkp/viewer/scene_codec.hpp"
#include "mkp/viewer/state_frame.hpp"
#include "mkp/viewer/web_policy.hpp"
#include "process.hpp"

namespace mkp::viewer {
namespace {

using nlohmann::json;

TEST(viewer_StaticFiles, ServesOnlyThePagesFiles) {
  const auto f = StaticFiles::page("/srv/web", "/srv/node_modules");
  ASSERT_TRUE(f.lookup("/"));
  EXPECT_EQ(f.lookup("/")->path, "/srv/web/index.html");
  EXPECT_EQ(f.lookup("/index.html?x=1")->path, "/srv/web/index.html");
  EXPECT_EQ(f.lookup("/main.js")->content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(f.lookup("/vendor/three/three.module.js")->path,
            "/srv/node_modules/three/build/three.module.js");
  for (const char* bad :
       {"/../etc/passwd", "/%2e%2e/etc/passwd", "/vendor/three/../../../etc/passwd", "//etc/passwd",
        "/main.js/..", "/web/index.html", "/package.json", "/node_modules/three/package.json",
        "/vendor/three/", "/./main.js", "/MAIN.JS", "/main.js%00", "/index.html/"}) {
    EXPECT_FALSE(f.lookup(bad)) << bad;
  }
}

TEST(viewer_OriginPolicy, AcceptsOwnOriginsAndNoOriginOnly) {
  const OriginPolicy p("127.0.0.1", 8080);
  EXPECT_TRUE(p.originAllowed(std::nullopt));
  EXPECT_TRUE(p.originAllowed("http://127.0.0.1:8080"));
  EXPECT_TRUE(p.originAllowed("http://localhost:8080"));
  EXPECT_TRUE(p.originAllowed("HTTP://LOCALHOST:8080"));
  EXPECT_FALSE(p.originAllowed("http://localhost:8081"));
  EXPECT_FALSE(p.originAllowed("http://evil.example"));
  EXPECT_FALSE(p.originAllowed("http://127.0.0.1:8080.evil.example"));
  EXPECT_FALSE(p.originAllowed("null"));
  EXPECT_FALSE(p.originAllowed(""));
  const OriginPolicy q("127.0.0.1", 8080, {"http://proxy.example:9000"});
  EXPECT_TRUE(q.originAllowed("http://proxy.example:9000"));
}

TEST(viewer_OriginPolicy, HostCheckedOnLoopbackAgainstDnsRebinding) {
  const OriginPolicy p("127.0.0.1", 8080);
  EXPECT_TRUE(p.hostAllowed("127.0.0.1:8080"));
  EXPECT_TRUE(p.hostAllowed("localhost:8080"));
  EXPECT_FALSE(p.hostAllowed("evil.example:8080"));
  EXPECT_FALSE(p.hostAllowed(""));
  const OriginPolicy any("0.0.0.0", 8080);
  EXPECT_TRUE(any.hostAllowed("workstation.lan:8080"));
}

TEST(viewer_Commands, MapOntoTheControlCommands) {
  auto cmd = [](const json& j) { return std::get<bb::Command>(commandFromJson(j)); };
  auto err = [](const json& j) { return std::get<std::string>(commandFromJson(j)); };
  const auto pause = cmd({{"op", "pause"}, {"agent", "repulsion"}});
  EXPECT_EQ(pause.kind, static_cast<std::uint32_t>(bb::CommandKind::kPause));
  EXPECT_STREQ(pause.agent, "repulsion");
  const auto rate = cmd({{"op", "rate"}, {"agent", "a"}, {"rate", 7}});
  EXPECT_EQ(rate.kind, static_cast<std::uint32_t>(bb::CommandKind::kRate));
  EXPECT_EQ(rate.args[0], 7.0);
  const auto dor = cmd({{"op", "delta_or"}, {"deg", 180}});
  EXPECT_NEAR(dor.args[0], 3.14159265358979, 1e-12);
  // deg * pi overflowed to inf for a finite 1e308 (found by fuzz/fuzz_control.cpp); the server
  // then refused "got inf" for a value the page had sent finite.
  EXPECT_TRUE(std::isfinite(cmd({{"op", "delta_or"}, {"deg", 1e308}}).args[0]));
  const auto wp = cmd({{"op", "waypoint_add"}, {"x", 1.5}, {"y", -2}});
  EXPECT_EQ(wp.kind, static_cast<std::uint32_t>(bb::CommandKind::kWaypointAdd));
  EXPECT_EQ(wp.args[1], -2.0);
  EXPECT_EQ(err({{"op", "rate"}, {"agent", "a"}, {"rate", 1.5}}),
            "rate must be an integer from 1 to 1000000");
  EXPECT_EQ(err({{"op", "pause"}}), "'pause' needs a string 'agent'");
  EXPECT_EQ(err({{"op", "delta_pos"}, {"value", "x"}}),
            "'delta_pos' needs a finite number 'value'");
  EXPECT_EQ(err({{"op", "stop"}}), "unknown op 'stop'");
  EXPECT_EQ(err(json::array()), "request must be a JSON object");
}

class viewer_Scene : public ::testing::Test {
 protected:
  void SetUp() override {
    session_ = testing::uniqueSession("vw");
    scene_ = scene::loadScene(testing::sourceDir() / "scenes/aircraft_trap.json");
    board_.emplace(
        bb::ServerBlackboard::create(session_, bb::sceneImage(scene_), bb::modelImage(scene_)));
    model_ = collision::CollisionEnvironment::view(board_->model(), nullptr);
  }
  void TearDown() override {
    model_.reset();
    board_.reset();
  }
  std::string session_;
  scene::Scene scene_;
  std::optional<bb::ServerBlackboard> board_;
  std::optional<collision::CollisionEnvironment> model_;  // the session's, viewed in place
};

TEST_F(viewer_Scene, BinarySceneRoundTripsWithAlignedBlocks) {
  const auto view = board_->sceneView();
  const manikin::Manikin man(view.params().stature);
  const std::string bin = encodeScene(view, &*model_, man, session_, 3);
  ASSERT_EQ(std::memcmp(bin.data(), "MKPS", 4), 0);
  const auto d = decodeScene(bin);
  ASSERT_EQ(d.meshes.size(), view.obstacles().size() + man.members().size());
  std::size_t triangles = 0;
  for (std::size_t i = 0; i < view.obstacles().size(); ++i) {
    EXPECT_EQ(d.meshes[i].kind, "obstacle");
    EXPECT_EQ(d.meshes[i].triangles, view.obstacles()[i].triangle_count);
    triangles += d.meshes[i].triangles;
  }
  EXPECT_EQ(triangles, view.params().triangle_count);
  for (const auto& m : d.meshes) {
    EXPECT_EQ(m.positions_offset % 4, 0U);
    EXPECT_EQ(m.indices_offset % 4, 0U);
    // Every index names a vertex of its own block.
    for (std::uint32_t t = 0; t < 3 * m.triangles; ++t) {
      std::uint32_t idx = 0;
      std::memcpy(&idx, bin.data() + m.indices_offset + 4 * t, 4);
      ASSERT_LT(idx, m.vertices) << m.name;
    }
  }
  const auto header = json::parse(d.json);
  EXPECT_EQ(header["scene"], "aircraft_trap");
  EXPECT_EQ(header["target_part"], "");  // its target names no part
  EXPECT_EQ(header["generation"], 3);
  EXPECT_EQ(header["members"].size(), 16U);
  // Compact: the header, then exactly 12 bytes per vertex (3 x f32) and per triangle (3 x u32).
  std::size_t blocks = 0;
  for (const auto& m : d.meshes) blocks += 12ULL * (m.vertices + m.triangles);
  EXPECT_EQ(bin.size(), 16 + (d.json.size() + 3) / 4 * 4 + blocks);
  EXPECT_THROW((void)decodeScene(bin.substr(0, bin.size() - 4)), std::invalid_argument);
  EXPECT_THROW((void)decodeScene("XXXX" + bin.substr(4)), std::invalid_argument);
}

TEST_F(viewer_Scene, StateFrameCarriesPoseConeCollisionsComfortAndAgents) {
  const auto view = board_->sceneView();
  const auto model = task::TaskModel::fromScene(bb::sceneOf(view, &*model_));
  bb::DynamicState s = master::initialState(scene_);
  s.alpha = 0.3;
  s.waypoint_count = 1;
  s.waypoints[0][0] = 0.5;
  s.waypoints[0][1] = -1.0;
  bb::Registry r{};
  r.count = 1;
  std::strcpy(r.agents[0].name, "repulsion");
  r.agents[0].state = static_cast<std::uint32_t>(bb::AgentState::kPaused);
  r.agents[0].rate = 4;
  const Derived d = derive(model, s, 30);
  FrameInput in;
  in.state = &s;
  in.registry = &r;
  in.scene = &view.params();
  in.derived = &d;
  in.run_status = static_cast<std::uint32_t>(bb::RunStatus::kRunning);
  const json f = stateFrame(in);
  EXPECT_EQ(f["type"], "state");
  EXPECT_EQ(f["members"].size(), 16U);
  EXPECT_EQ(f["members"][0].size(), 7U);
  EXPECT_EQ(f["cone"]["vertices"].size(), static_cast<std::size_t>(view.params().cone_facets + 2));
  EXPECT_TRUE(f["cone"].contains("free"));
  EXPECT_TRUE(f["colliding"].is_array());
  EXPECT_NEAR(f["comfort"]["alpha_deg"].get<double>(), 0.3 * 180 / M_PI, 0.01);
  EXPECT_EQ(f["comfort"]["limits_deg"]["alpha"].size(), 2U);
  EXPECT_EQ(f["waypoints"][0][1], -1.0);
  EXPECT_EQ(f["agents"][0]["state"], "paused");
  EXPECT_EQ(f["agents"][0]["rate"], 4);
  EXPECT_EQ(f["server"]["run_status"], "running");
  EXPECT_TRUE(f["solve"].contains("target_visible"));
  EXPECT_LT(f.dump().size(), 8000U);  // a frame stays small at 30 Hz

  // A member pushed into an obstacle is reported as colliding; the cone through the skin is not
  // clear.
  bb::DynamicState in_wall = s;
  in_wall.x = 0.9;  // frame_fwd, a 4 cm thick bulkhead at x = 0.9 ... reaching down to z = 1.98
  in_wall.y = 0.0;
  in_wall.z = 0.6;  // lifted so that the head crosses the belly skin at z = 1.96
  const Derived d2 = derive(model, in_wall, 30);
  EXPECT_FALSE(d2.colliding.empty());
}

// Issue 25: the members are posed with the body. A bent right arm moves the right hand (and
// forearm) and nothing else; the frame carries the posture and, with a reach, its point.
TEST_F(viewer_Scene, BentArmMovesTheHandMemberAndTheFrameCarriesTheReach) {
  const auto view = board_->sceneView();
  const auto model = task::TaskModel::fromScene(bb::sceneOf(view, &*model_));
  const manikin::Manikin& man = model.manikin();
  const bb::DynamicState rest = master::initialState(scene_);
  bb::DynamicState bent = rest;
  bent.arm[1][0] = 60 * M_PI / 180;  // right shoulder flexion
  bent.arm[1][3] = 90 * M_PI / 180;  // right elbow flexion
  const auto a = memberPoses(man, rest);
  const auto b = memberPoses(man, bent);
  ASSERT_EQ(a.size(), man.members().size());
  auto moved = [&](const std::string& name) {
    const std::size_t i = man.memberIndex(name);
    double d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[i][k] - b[i][k]));
    return d;
  };
  EXPECT_GT(moved("hand_r"), 0.1);  // the hand swings forward and up by decimetres
  EXPECT_GT(moved("forearm_r"), 0.05);
  // Unmoved: the resting body takes the rigid path, the bent one the segment chain (1e-12 apart).
  EXPECT_LT(moved("hand_l"), 1e-12);
  EXPECT_LT(moved("trunk"), 1e-12);
  // The hand's pose is the body's X_WM, not the resting one.
  const auto X = man.X_WM(man.memberIndex("hand_r"), task::trunkPose(bent), task::headAngles(bent),
                          task::bodyPose(bent));
  EXPECT_NEAR(b[man.memberIndex("hand_r")][2], X.translation().z(), 1e-12);
  // derive() (the cached frames) poses them the same way.
  const Derived d = derive(model, bent, 30);
  EXPECT_EQ(d.members[man.memberIndex("hand_r")], b[man.memberIndex("hand_r")]);

  // A stoop tilts the trunk member.
  bb::DynamicState stoop = rest;
  stoop.trunk_flexion = 40 * M_PI / 180;
  stoop.posture = static_cast<std::uint32_t>(manikin::Posture::kStoop);
  EXPECT_NE(memberPoses(man, stoop)[man.memberIndex("trunk")], a[man.memberIndex("trunk")]);

  FrameInput in;
  in.state = &stoop;
  in.member_poses = memberPoses(man, stoop);
  json f = stateFrame(in);
  EXPECT_EQ(f["body"]["posture"], "stoop");
  EXPECT_NEAR(f["body"]["trunk_flexion_deg"].get<double>(), 40.0, 0.01);
  EXPECT_TRUE(f["reach"].is_null());  // aircraft_trap asks no reach
  stoop.reach_set = 1;
  stoop.reach[0] = 0.4;
  stoop.reach[1] = 0.5;
  stoop.reach[2] = 1.1;
  stoop.reach_tolerance = 0.03;
  stoop.reach_hand = static_cast<std::uint32_t>(scene::Hand::kRight);
  const Derived dr = derive(model, stoop, 30);
  in.derived = &dr;
  f = stateFrame(in);
  EXPECT_EQ(f["reach"]["xyz"], json::array({0.4, 0.5, 1.1}));
  EXPECT_EQ(f["reach"]["tolerance"], 0.03);
  EXPECT_EQ(f["reach"]["hand"], "right");
  EXPECT_EQ(f["solve"]["reach_asked"], true);
  EXPECT_EQ(f["solve"]["hand"], "right");
  EXPECT_GT(f["solve"]["hand_distance_m"].get<double>(), 0.05);
  EXPECT_EQ(f["solve"]["hand_at_target"], false);
}

}  // namespace
}  // namespace mkp::viewer
