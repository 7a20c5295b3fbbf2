#include "slots.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "mkp/blackboard/sync.hpp"

namespace mkp::server {

void Log::operator()(const std::string& line) const {
  if (!quiet) fmt::print(stderr, "blackboard_server[{}]: {}\n", session, line);
}

void Slots::answer(std::uint32_t c, bb::ChannelStatus status, std::uint32_t agent,
                   std::uint64_t generation, const std::string& message, std::uint64_t seq) {
  auto& a = header().answers[c];
  bb::atomicRef(a.status).store(static_cast<std::uint32_t>(status), std::memory_order_relaxed);
  a.agent = agent;
  bb::atomicRef(a.generation).store(generation, std::memory_order_relaxed);
  bb::copyName(a.message, message.c_str());
  if (seq) bb::atomicRef(a.answered_seq).store(seq, std::memory_order_release);
  std::atomic_thread_fence(std::memory_order_seq_cst);
  wakeChannel(c);
}

void Slots::setChannelStatus(std::uint32_t c, bb::ChannelStatus s) {
  ch[c].status = s;
  bb::atomicRef(header().answers[c].status)
      .store(static_cast<std::uint32_t>(s), std::memory_order_release);
  wakeChannel(c);
}

void Slots::wakeChannels(std::uint32_t bits) {
  bb::atomicRef(header().wake_word).fetch_add(1, std::memory_order_seq_cst);
  bb::futexWakeBits(header().wake_word, bits);
}

void Slots::publishRegistry(bool force) {
  const std::uint64_t now = bb::monotonicNs();
  if (!force && !registry_dirty && now - registry_published_ns_ < 10 * kMs) return;
  board_.publishRegistry(reg);
  registry_dirty = false;
  registry_published_ns_ = now;
}

void Slots::reply(std::uint64_t id, bool ok, const std::string& message) {
  // Registry effects (pause, rate) are visible before the answer; state effects are answered
  // once a snapshot carries them (the server's answerOnPublish).
  publishRegistry(false);
  auto& r = header().results[id % bb::kResultRing];
  r.ok = ok ? 1 : 0;
  bb::copyName(r.message, message.c_str());
  bb::atomicRef(r.id).store(id, std::memory_order_release);
  bb::atomicRef(header().result_seq).fetch_add(1, std::memory_order_release);
  bb::futexWake(header().result_seq);
  if (!ok) log_("command refused: " + message);
}

std::uint32_t Slots::findOrAdd(std::string_view name, std::string& error, bool* created) {
  if (created) *created = false;
  const std::size_t i = bb::findAgent(reg, name);
  if (i < bb::kMaxAgents) return static_cast<std::uint32_t>(i);
  if (created) *created = true;
  if (reg.count >= bb::kMaxAgents) {
    error = fmt::format("the registry is full ({} slots)", bb::kMaxAgents);
    return bb::kMaxAgents;
  }
  const std::uint32_t n = reg.count++;
  auto& e = entry(n);
  e = bb::AgentEntry{};
  bb::copyName(e.name, std::string(name).c_str());
  e.state = static_cast<std::uint32_t>(bb::AgentState::kWaiting);
  e.rate = 1;
  e.channel = kNoChannel;
  e.successor_channel = kNoChannel;
  registry_dirty = true;
  return n;
}

void Slots::resetPostProtocol(std::uint32_t c) {
  bb::atomicRef(mbox().channels[c].post_seq).store(0, std::memory_order_release);
  ch[c].post_seen = 0;
}

void Slots::markDead(std::uint32_t agent, const char* why) {
  auto& e = entry(agent);
  if (e.channel < kNoChannel) {
    const std::uint32_t c = e.channel;
    ch[c] = ChannelRt{};
    ch[c].status = bb::ChannelStatus::kFree;
    resetPostProtocol(c);
    bb::atomicRef(header().answers[c].status).store(0, std::memory_order_release);
  }
  // A paused slot stays paused for the next process (the registry shows it dead meanwhile).
  if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused) paused_intent[agent] = true;
  e.channel = kNoChannel;
  e.state = static_cast<std::uint32_t>(bb::AgentState::kDead);
  registry_dirty = true;
  log_(
      fmt::format("agent '{}' (pid {}) {}; slot marked dead", bb::fixedString(e.name), e.pid, why));
}

bool Slots::anyWorking() const {
  for (std::uint32_t a = 0; a < reg.count; ++a) {
    const auto& e = reg.agents[a];
    if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kWorking && e.channel < kNoChannel)
      return true;
  }
  return false;
}

}  // namespace mkp::server
