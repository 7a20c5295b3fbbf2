#pragma once
// The session's slots as the server keeps them: the registry it publishes, the per-channel and
// per-agent records only the server sees, and the segment's answer words and reply ring. Its own
// unit because the attach protocol, the supervision and the collector all read and change these
// same records; each of those pieces depends on this one and on none of the others.

#include <array>
#include <bitset>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/master/master.hpp"

namespace mkp::server {

inline constexpr std::uint64_t kMs = 1000000ULL;
inline constexpr std::uint32_t kNoChannel = bb::kMaxChannels;

/// The server's log: one line per event on stderr, none when quiet.
struct Log {
  std::string session;
  bool quiet = false;
  void operator()(const std::string& line) const;
};

struct ChannelRt {
  bb::ChannelStatus status = bb::ChannelStatus::kFree;
  std::uint64_t request_seen = 0;
  std::uint64_t post_seen = 0;
  std::int32_t pid = 0;
  std::uint32_t agent = 0;
  std::uint64_t retire_deadline = 0;  // retired: SIGTERM then SIGKILL after this
  int retire_stage = 0;
};

struct AgentRt {
  // For respawn and swaps: the binary and args the slot was declared with.
  std::filesystem::path binary;
  std::vector<std::string> args;
  double total_us = 0;
  master::AgentBook book;  // the master's per-agent memory (proposal rate limit)
  pid_t spawned_pid = 0;   // the process the server last started for this slot at startup
};

class Slots {
 public:
  Slots(bb::ServerBlackboard& board, const Log& log) : board_(board), log_(log) {}

  bb::Registry reg{};
  std::array<ChannelRt, bb::kMaxChannels> ch{};
  std::array<AgentRt, bb::kMaxAgents> art{};
  std::bitset<bb::kMaxAgents> paused_intent;  // paused before its process attached (or died)
  bool registry_dirty = true;

  bb::AgentEntry& entry(std::uint32_t i) { return reg.agents[i]; }
  bb::StateHeader& header() { return board_.state(); }
  bb::MboxHeader& mbox() { return board_.mbox(); }
  bb::ServerBlackboard& board() { return board_; }
  const Log& log() const { return log_; }

  /// Answers an attach request on channel `c` (seq 0: a later answer, e.g. a swap's hand-over).
  void answer(std::uint32_t c, bb::ChannelStatus status, std::uint32_t agent,
              std::uint64_t generation, const std::string& message, std::uint64_t seq);
  void setChannelStatus(std::uint32_t c, bb::ChannelStatus s);
  void wakeChannels(std::uint32_t bits);
  void wakeChannel(std::uint32_t c) { wakeChannels(1U << c); }

  /// Publishes the registry when changed, or every 10 ms (heartbeats), or when forced.
  void publishRegistry(bool force);
  /// Answers command `id` in the reply ring; registry effects are published first.
  void reply(std::uint64_t id, bool ok, const std::string& message);

  /// The slot named `name`, added (waiting, rate 1) when new; kMaxAgents and `error` when full.
  std::uint32_t findOrAdd(std::string_view name, std::string& error, bool* created = nullptr);
  /// A dead process may have left its post half-written (post_seq odd): start the channel's post
  /// protocol afresh, so the next process on it posts from an even count. Only while nobody
  /// writes the channel: its holder is dead, or attached but not yet answered.
  void resetPostProtocol(std::uint32_t c);
  void markDead(std::uint32_t agent, const char* why);
  /// A working agent holds a channel (lockstep holds the clock still without one).
  bool anyWorking() const;

 private:
  bb::ServerBlackboard& board_;
  const Log& log_;
  std::uint64_t registry_published_ns_ = 0;
};

}  // namespace mkp::server
