#include "collector.hpp"

#include <sched.h>

#include <algorithm>

#include "mkp/blackboard/sync.hpp"

namespace mkp::server {

Collector::Collector(Slots& slots, double spin_us) : s_(slots), spin_us_(spin_us) {
  due_.reserve(bb::kMaxAgents);
}

void Collector::begin(std::uint64_t tick) {
  tick_ = tick;
  due_.clear();
  for (std::uint32_t a = 0; a < s_.reg.count; ++a) {
    const auto& e = s_.reg.agents[a];
    if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kWorking &&
        e.channel < kNoChannel && master::isDue(tick, e.rate)) {
      due_.push_back(Due{a, e.channel});
    }
  }
  posts_.assign(due_.size(), master::Post{});
  for (std::size_t i = 0; i < due_.size(); ++i)
    posts_[i].expected_generation = s_.entry(due_[i].agent).generation;
  std::uint32_t bits = 0;
  for (const auto& d : due_) {
    bb::atomicRef(s_.header().wake[d.channel].tick).store(tick, std::memory_order_release);
    bits |= 1U << d.channel;
  }
  bb::atomicRef(s_.mbox().outstanding)
      .store(static_cast<std::uint32_t>(due_.size()), std::memory_order_seq_cst);
  if (bits) s_.wakeChannels(bits);
}

/// Reads the mailbox of due agent i; true when a new post for this tick was taken (the master
/// tick validates it).
bool Collector::takePost(std::size_t i) {
  Due& d = due_[i];
  auto& channel = s_.mbox().channels[d.channel];
  const std::uint64_t seq = bb::atomicRef(channel.post_seq).load(std::memory_order_acquire);
  if (seq == s_.ch[d.channel].post_seen || (seq & 1U)) return false;
  bb::MailboxPost post{};
  if (!bb::seqlockTryRead(channel.post_seq, channel.post, post)) return false;
  s_.ch[d.channel].post_seen = seq;
  if (post.tick < tick_) return false;  // a late post for an earlier tick: already counted late
  d.done = true;
  posts_[i].arrived = true;
  posts_[i].post = post;
  return true;
}

void Collector::collect(std::uint64_t deadline, const std::function<void()>& quiet_slice) {
  auto& m = s_.mbox();
  std::vector<Due>& due = due_;
  const auto take = [&](Due& d) { return takePost(static_cast<std::size_t>(&d - due.data())); };
  std::size_t remaining = due.size();
  const std::uint64_t spin_until = bb::monotonicNs() + static_cast<std::uint64_t>(spin_us_ * 1000);
  for (;;) {
    for (auto& d : due) {
      if (!d.done && take(d)) --remaining;
    }
    if (remaining == 0) return;
    std::uint64_t now = bb::monotonicNs();
    if (now >= deadline) break;
    // Yield-spin first: posts usually land within microseconds, and yielding lets the agents
    // run on this core meanwhile; only then sleep on the doorbell.
    if (now < spin_until) {
      sched_yield();
      continue;
    }
    // Sleep on the doorbell; the flag lets posting agents skip the wake syscall when we spin.
    const std::uint32_t seen = bb::atomicRef(m.doorbell).load(std::memory_order_seq_cst);
    bb::atomicRef(m.server_waiting).store(1, std::memory_order_seq_cst);
    bool any = false;
    for (auto& d : due) {
      if (!d.done && take(d)) {
        --remaining;
        any = true;
      }
    }
    if (!any && remaining > 0) {
      const bool woken =
          bb::futexWait(m.doorbell, seen, std::min<std::uint64_t>(deadline - now, 5 * kMs));
      if (!woken) {
        // A quiet slice: look for deaths, pauses and commands so that nobody waits on a corpse.
        bb::atomicRef(m.server_waiting).store(0, std::memory_order_relaxed);
        quiet_slice();
        for (auto& d : due) {
          const auto& e = s_.entry(d.agent);
          if (!d.done && (e.channel != d.channel ||
                          static_cast<bb::AgentState>(e.state) != bb::AgentState::kWorking)) {
            d.done = true;
            --remaining;
          }
        }
      }
    }
    bb::atomicRef(m.server_waiting).store(0, std::memory_order_relaxed);
    if (remaining == 0) return;
  }
  for (auto& d : due) {
    if (!d.done) {
      s_.entry(d.agent).late += 1;
      d.done = true;
    }
  }
}

}  // namespace mkp::server
