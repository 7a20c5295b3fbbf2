#include "mkp/blackboard/segment.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <optional>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "process.hpp"
#include "shell_meshes.hpp"
#include "tiny_scene.hpp"

namespace mkp::bb {
namespace {

TEST(blackboard_Session, NamesAreValidated) {
  EXPECT_NO_THROW(validateSessionName("good_name-1.2"));
  for (const char* bad : {"", "with space", "slash/inside", "../up", "x*"}) {
    EXPECT_THROW(validateSessionName(bad), BlackboardError) << bad;
  }
  try {
    validateSessionName("a b");
    FAIL();
  } catch (const BlackboardError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadSessionName);
    EXPECT_NE(std::string(e.what()).find("'a b'"), std::string::npos);
  }
}

TEST(blackboard_Session, SegmentsAreOwnerOnlyAndRemovedWithTheServer) {
  const std::string session = testing::uniqueSession("seg");
  {
    auto server = createSession(session);
    for (const std::string& name :
         {stateSegmentName(session), mboxSegmentName(session), modelSegmentName(session)}) {
      struct stat st {};
      ASSERT_EQ(stat(("/dev/shm/" + name).c_str(), &st), 0) << name;
      EXPECT_EQ(st.st_mode & 0777, 0600u) << name;
    }
    EXPECT_EQ(testing::shmLeftovers(session).size(), 3u);
  }
  EXPECT_TRUE(testing::shmLeftovers(session).empty());
}

TEST(blackboard_Session, SceneIsCopiedIntoSharedMemory) {
  const std::string session = testing::uniqueSession("scene");
  auto server = createSession(session);
  atomicRef(server.state().ready).store(1);
  const auto client = ClientBlackboard::open(session);
  const SceneView view = client.sceneView();
  ASSERT_EQ(view.obstacles().size(), 1u);
  EXPECT_EQ(fixedString(view.obstacles()[0].name), "box");
  EXPECT_EQ(view.params().triangle_count, 12u);
  EXPECT_EQ(view.params().vertex_count, 8u);
  EXPECT_DOUBLE_EQ(view.params().cone_max, 0.1);
  // The meshes are the model segment's, once: the scene read back with them is the scene.
  const auto model = sessionEnvironment(client);
  ASSERT_NE(model, nullptr);
  const scene::Scene back = sceneOf(view, model.get());
  ASSERT_EQ(back.obstacles.size(), 1u);
  EXPECT_EQ(back.obstacles[0].mesh_W.triangles, tinyScene().obstacles[0].mesh_W.triangles);
  EXPECT_EQ(back.obstacles[0].mesh_W.vertices, tinyScene().obstacles[0].mesh_W.vertices);
  EXPECT_TRUE(sceneOf(view).obstacles[0].mesh_W.empty());
}

// The state segment holds no triangles: a scene that has some needs its model beside it, and a
// model of another scene is refused where a scene is read back with it.
TEST(blackboard_Session, AScenesMeshesComeOnlyWithItsModel) {
  const std::string session = testing::uniqueSession("nomodel");
  try {
    (void)ServerBlackboard::create(session, sceneImage(tinyScene()));
    FAIL();
  } catch (const BlackboardError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kLayoutMismatch);
    EXPECT_NE(std::string(e.what()).find("12 triangles needs its model"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(testing::shmLeftovers(session).empty());
  auto server = createSession(session);
  atomicRef(server.state().ready).store(1);
  const auto client = ClientBlackboard::open(session);
  mesh::TriMesh boxes = mesh::makeBox(Eigen::Vector3d(1, 1, 1));
  mesh::append(boxes, mesh::makeBox(Eigen::Vector3d(2, 2, 2)));
  std::vector<std::uint32_t> owner(12, 0);
  owner.resize(24, 1);
  const collision::CollisionEnvironment two_model(boxes, owner);
  try {
    (void)sceneOf(client.sceneView(), &two_model);
    FAIL();
  } catch (const BlackboardError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kLayoutMismatch);
    EXPECT_NE(std::string(e.what()).find("the model has 24 triangles"), std::string::npos)
        << e.what();
  }
}

// What containment sees of each obstacle reaches the agents as the server found it: per triangle
// whether it bounds a solid, the obstacle's kind and the scene's override.
TEST(blackboard_Session, TheSolidSurfaceHollowClassificationIsCopiedIntoSharedMemory) {
  scene::Scene sc = tinyScene();
  scene::Obstacle skin;
  skin.name = "skin";
  skin.kind = "mesh";
  skin.mesh_W = test::openTube(1.0, 2.0, 12, 2);
  scene::classify(skin);
  scene::Obstacle forced;
  forced.name = "forced";
  forced.kind = "box";
  forced.mesh_W = mesh::makeBox(Eigen::Vector3d(1, 1, 1));
  forced.solid = false;
  scene::classify(forced);
  scene::Obstacle in_code;  // not classified: the image classifies it
  in_code.name = "lining";
  in_code.kind = "mesh";
  in_code.mesh_W = test::flipped(mesh::makeBox(Eigen::Vector3d(3, 3, 3)));
  sc.obstacles.push_back(skin);
  sc.obstacles.push_back(forced);
  sc.obstacles.push_back(in_code);
  scene::classify(sc.obstacles[0]);
  sc.target_part = "skin";

  const std::string session = testing::uniqueSession("shells");
  auto server = createSession(session, sc);
  atomicRef(server.state().ready).store(1);
  const auto client = ClientBlackboard::open(session);
  const auto model = sessionEnvironment(client);
  const scene::Scene back = sceneOf(client.sceneView(), model.get());
  ASSERT_EQ(back.obstacles.size(), 4u);
  EXPECT_EQ(back.target_part, "skin");
  EXPECT_EQ(back.obstacles[0].shell_kind, mesh::ShellKind::kSolid);
  EXPECT_EQ(back.obstacles[0].bounds_solid, std::vector<std::uint8_t>(12, 1));
  EXPECT_EQ(back.obstacles[1].shell_kind, mesh::ShellKind::kSurface);
  EXPECT_EQ(back.obstacles[1].bounds_solid, skin.bounds_solid);
  EXPECT_FALSE(back.obstacles[1].solid.has_value());
  EXPECT_EQ(back.obstacles[2].shell_kind, mesh::ShellKind::kSurface);
  EXPECT_EQ(back.obstacles[2].solid, false);
  EXPECT_EQ(back.obstacles[2].bounds_solid, std::vector<std::uint8_t>(12, 0));
  EXPECT_EQ(back.obstacles[3].shell_kind, mesh::ShellKind::kHollow);
  EXPECT_EQ(back.obstacles[3].bounds_solid, std::vector<std::uint8_t>(12, 0));
}

// A segment larger than /dev/shm's free space is refused with one line before anything is
// written (writing it would end in SIGBUS halfway), and leaves nothing behind.
TEST(blackboard_Session, ASegmentLargerThanDevShmIsRefusedUpFront) {
  const std::string session = testing::uniqueSession("huge");
  const std::string name = modelSegmentName(session);
  try {
    (void)Segment::create(name, std::size_t{1} << 50);  // 1 PB
    FAIL();
  } catch (const BlackboardError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kSystem);
    EXPECT_NE(std::string(e.what()).find("it needs 1125899906.8 MB and /dev/shm has"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(Segment::exists(name));
}

TEST(blackboard_Session, ClientWithoutServerGetsAClearError) {
  try {
    (void)ClientBlackboard::open(testing::uniqueSession("nobody"));
    FAIL();
  } catch (const BlackboardError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNoSession);
    EXPECT_NE(std::string(e.what()).find("no blackboard server runs session"), std::string::npos);
  }
}

// A server makes its state segment, sizes it and writes its header in three steps; an agent that
// opens it in between (started with its server, or waiting for the next one) must wait, not quit
// on a "bad magic". Something else under the name is still refused.
TEST(blackboard_Session, ASegmentBeingMadeIsStartingAndAForeignOneIsRefused) {
  const std::string session = testing::uniqueSession("making");
  const std::string name = stateSegmentName(session);
  auto codeOfOpen = [&] {
    try {
      (void)ClientBlackboard::open(session);
      return std::optional<ErrorCode>{};
    } catch (const BlackboardError& e) {
      return std::optional<ErrorCode>{e.code()};
    }
  };
  const int fd = shm_open(("/" + name).c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  close(fd);
  EXPECT_EQ(codeOfOpen(), ErrorCode::kStarting) << "made, not yet sized";
  Segment::remove(name);
  {
    auto seg = Segment::create(name, sizeof(StateHeader));
    EXPECT_EQ(codeOfOpen(), ErrorCode::kStarting) << "sized, no header yet";
    static_cast<StateHeader*>(seg.data())->magic = 0x0123456789abcdefULL;
    EXPECT_EQ(codeOfOpen(), ErrorCode::kLayoutMismatch) << "not a blackboard";
  }
  {
    auto server = createSession(session);
    EXPECT_EQ(codeOfOpen(), ErrorCode::kStarting) << "made, its first state not published";
    atomicRef(server.state().ready).store(1);
    EXPECT_EQ(codeOfOpen(), std::nullopt);
  }
  EXPECT_TRUE(testing::shmLeftovers(session).empty());
}

TEST(blackboard_Session, SecondServerOnALiveSessionIsRefused) {
  const std::string session = testing::uniqueSession("live");
  auto first = createSession(session);
  try {
    (void)createSession(session);
    FAIL();
  } catch (const BlackboardError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kSessionLive);
    EXPECT_NE(std::string(e.what()).find("is live"), std::string::npos);
  }
  EXPECT_EQ(testing::shmLeftovers(session).size(), 3u);  // the first one's segments are untouched
}

TEST(blackboard_Session, StaleSessionIsCleanedByANewServer) {
  const std::string session = testing::uniqueSession("stale");
  {
    // A dead server's leftovers: segments with a pid that no longer exists.
    auto seg = Segment::create(stateSegmentName(session), sizeof(StateHeader));
    auto* h = static_cast<StateHeader*>(seg.data());
    h->magic = kStateMagic;
    h->server_pid = 999999;  // above pid_max on these machines
    Segment mb = Segment::create(mboxSegmentName(session), 4096);
    seg.setRemoveOnDestroy(false);
    mb.setRemoveOnDestroy(false);
  }
  ASSERT_EQ(testing::shmLeftovers(session).size(), 2u);
  {
    auto server = createSession(session);
    EXPECT_EQ(server.state().server_pid, getpid());
  }
  EXPECT_TRUE(testing::shmLeftovers(session).empty());
}

}  // namespace
}  // namespace mkp::bb
