// The snapshot protocol: a reader in another process never sees a torn state while the writer
// publishes as fast as it can.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/blackboard/sync.hpp"
#include "mkp/board_scene/board_scene.hpp"
#include "process.hpp"
#include "tiny_scene.hpp"

namespace mkp::bb {
namespace {

// Every field derived from one counter: any mix of two writes shows as a mismatch.
DynamicState stateFor(std::uint64_t k) {
  DynamicState s{};
  s.tick = k;
  const double v = static_cast<double>(k);
  s.x = v;
  s.y = -v;
  s.theta = v + 0.5;
  s.z = 2 * v;
  s.alpha = v + 1;
  s.beta = v + 2;
  s.theta_b = v + 3;
  s.eps = v + 4;
  for (auto& t : s.target) t = v * 3;
  s.delta_pos = v + 5;
  s.delta_or = v + 6;
  for (auto& w : s.waypoints) {
    w[0] = v + 7;
    w[1] = v + 8;
  }
  s.waypoint_count = static_cast<std::uint32_t>(k);
  s.waypoint_active = static_cast<std::uint32_t>(k ^ 0xffffffffULL);
  s.still_ticks = static_cast<std::uint32_t>(k * 7);
  return s;
}

bool consistent(const DynamicState& s) {
  return std::memcmp(&s, &static_cast<const DynamicState&>(stateFor(s.tick)), sizeof(s)) == 0;
}

TEST(blackboard_Snapshot, ReaderInAnotherProcessNeverSeesATornState) {
  const std::string session = testing::uniqueSession("torn");
  auto server = createSession(session);
  server.publishState(stateFor(0));
  atomicRef(server.state().ready).store(1);

  const pid_t writer = fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test
    // Full speed, until killed.
    for (std::uint64_t k = 1;; ++k) server.publishState(stateFor(k));
  }
  const auto client = ClientBlackboard::open(session);
  std::uint64_t reads = 0, torn = 0, last = 0, advanced = 0;
  // Until the reader has seen the writer move on 2000 times (a loaded machine may deschedule the
  // writer for a while), at most 10 s.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until && advanced < 2000) {
    DynamicState s{};
    ASSERT_TRUE(readLatest(client.state().state, s)) << "reader starved";
    ++reads;
    if (!consistent(s)) ++torn;
    if (s.tick > last) ++advanced;
    last = s.tick;
  }
  kill(writer, SIGKILL);
  waitpid(writer, nullptr, 0);
  EXPECT_EQ(torn, 0u) << "of " << reads << " reads";
  EXPECT_GT(reads, 1000u);
  EXPECT_GT(advanced, 100u) << "the writer must really be writing meanwhile";
}

TEST(blackboard_Snapshot, TryReadFailsWhileAWriteIsInProgress) {
  std::uint64_t seq = 1;  // odd: a writer is mid-write
  DynamicState src = stateFor(3), out{};
  EXPECT_FALSE(seqlockTryRead(seq, src, out));
  seq = 2;
  EXPECT_TRUE(seqlockTryRead(seq, src, out));
  EXPECT_TRUE(consistent(out));
}

TEST(blackboard_Robust, MutexOfAKilledHolderIsRecovered) {
  const std::string session = testing::uniqueSession("robust");
  auto server = createSession(session);
  auto& m = server.mbox();
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t holder = fork();
  ASSERT_GE(holder, 0);
  if (holder == 0) {
    lockRobust(m.attach_mutex);
    char c = 1;
    (void)!write(pipefd[1], &c, 1);
    pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(pipefd[0], &c, 1), 1);
  EXPECT_EQ(tryLockRobust(m.attach_mutex), TryLock::kBusy);
  kill(holder, SIGKILL);
  waitpid(holder, nullptr, 0);
  EXPECT_EQ(tryLockRobust(m.attach_mutex), TryLock::kOwnerDied);
  unlockRobust(m.attach_mutex);
  EXPECT_EQ(tryLockRobust(m.attach_mutex), TryLock::kAcquired);
  unlockRobust(m.attach_mutex);
  close(pipefd[0]);
  close(pipefd[1]);
}

}  // namespace
}  // namespace mkp::bb
