#pragma once
// The attach protocol: agent processes ask for a slot through their channel's request word; the
// server accepts (active), queues a successor for a swap (standby) or refuses with one line, and
// hands a slot over to its successor at a tick boundary. Separate from supervision (which finds
// out that a process is gone) and from the command executor (which only asks for a swap).

#include <cstdint>
#include <vector>

#include "slots.hpp"

namespace mkp::server {

/// A channel whose process lost its slot to a successor: told to exit, then made to.
struct Retired {
  std::uint32_t channel;
  std::int32_t pid;
};

class AttachDesk {
 public:
  explicit AttachDesk(Slots& slots) : s_(slots) {}

  /// Answers the attach requests posted since the last call.
  void processRequests();
  /// Swaps pending successors in (call between ticks only); returns the retired channels.
  std::vector<Retired> handOver(std::uint64_t tick);

 private:
  void handle(std::uint32_t c, const bb::AttachRequest& req, std::uint64_t rseq);

  Slots& s_;
  std::uint32_t attach_seen_ = 0;
};

}  // namespace mkp::server
