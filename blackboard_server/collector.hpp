#pragma once
// The tick collector: which agents are due at a tick, waking them, and gathering their mailbox
// posts until all are in or the deadline passes (yield-spin, then sleep on the doorbell; a quiet
// slice lets the server look for deaths and registry commands meanwhile). Separate from the master
// tick, which only validates and applies what this gathered.

#include <cstdint>
#include <functional>
#include <vector>

#include "slots.hpp"

namespace mkp::server {

class Collector {
 public:
  struct Due {
    std::uint32_t agent;
    std::uint32_t channel;
    bool done = false;
  };

  Collector(Slots& slots, double spin_us);

  /// Picks the agents due at `tick` (registry order), wakes them; the posts start empty.
  void begin(std::uint64_t tick);
  /// Gathers posts until every due agent posted, left or stopped working, or `deadline` (those
  /// still missing are counted late). `quiet_slice` runs when the doorbell stays silent for 5 ms.
  void collect(std::uint64_t deadline, const std::function<void()>& quiet_slice);

  const std::vector<Due>& due() const { return due_; }
  /// Parallel to due(): what the master tick reads.
  std::vector<master::Post>& posts() { return posts_; }

 private:
  bool takePost(std::size_t i);

  Slots& s_;
  double spin_us_;
  std::uint64_t tick_ = 0;
  std::vector<Due> due_;
  std::vector<master::Post> posts_;
};

}  // namespace mkp::server
