#include "attach.hpp"

#include <fmt/format.h>
#include <signal.h>

#include "agent_set.hpp"
#include "mkp/blackboard/sync.hpp"

namespace mkp::server {

void AttachDesk::processRequests() {
  const std::uint32_t seq = bb::atomicRef(s_.mbox().attach_seq).load(std::memory_order_acquire);
  if (seq == attach_seen_) return;
  attach_seen_ = seq;
  for (std::uint32_t c = 0; c < bb::kMaxChannels; ++c) {
    auto& channel = s_.mbox().channels[c];
    const std::uint64_t rseq = bb::atomicRef(channel.request.seq).load(std::memory_order_acquire);
    if (rseq == s_.ch[c].request_seen) continue;
    const bb::AttachRequest req = channel.request;  // copied once, then validated
    handle(c, req, rseq);
  }
}

void AttachDesk::handle(std::uint32_t c, const bb::AttachRequest& req, std::uint64_t rseq) {
  auto& ch = s_.ch;
  // A new request on a channel means its previous holder is gone (the lease is exclusive).
  if (ch[c].status == bb::ChannelStatus::kActive)
    s_.markDead(ch[c].agent, "was replaced on its channel");
  if (ch[c].status == bb::ChannelStatus::kStandby) {
    s_.entry(ch[c].agent).successor_channel = kNoChannel;
  }
  ch[c] = ChannelRt{};
  ch[c].request_seen = rseq;
  const std::string name(bb::fixedString(req.name));
  auto reject = [&](const std::string& why) {
    s_.log()(fmt::format("attach of '{}' (pid {}) refused: {}", name, req.pid, why));
    s_.answer(c, bb::ChannelStatus::kRejected, 0, 0, why, rseq);
  };
  if (name.empty() || name.size() >= bb::kNameLen) return reject("bad slot name");
  try {
    validateSlotName(name, "slot");
  } catch (const AgentSetError& e) {
    return reject(e.what());
  }
  if (req.pid <= 0 || kill(req.pid, 0) != 0) return reject("bad pid");
  if (req.rate < bb::kRateMin || req.rate > bb::kRateMax)
    return reject(fmt::format("rate must be from {} to {}", bb::kRateMin, bb::kRateMax));
  std::string error;
  bool created = false;
  const std::uint32_t a = s_.findOrAdd(name, error, &created);
  if (a >= bb::kMaxAgents) return reject(error);
  auto& e = s_.entry(a);
  if (created) {  // a slot nobody declared: the process brings its own rate and pause state
    e.rate = req.rate;
    s_.paused_intent[a] = req.paused != 0;
  }
  const auto state = static_cast<bb::AgentState>(e.state);
  const bool live = e.channel < kNoChannel;
  ch[c].pid = req.pid;
  ch[c].agent = a;
  if (live) {
    if (!req.successor) {
      return reject(
          fmt::format("slot '{}' is held by live pid {}; use swap to replace it", name, e.pid));
    }
    if (e.successor_channel < kNoChannel)
      return reject(fmt::format("slot '{}' already has a swap pending", name));
    e.successor_channel = c;
    ch[c].status = bb::ChannelStatus::kStandby;
    s_.resetPostProtocol(c);
    s_.registry_dirty = true;
    s_.log()(fmt::format("agent '{}' successor pid {} on standby", name, req.pid));
    s_.answer(c, bb::ChannelStatus::kStandby, a, e.generation + 1, "standby", rseq);
    return;
  }
  // First attach, or reattach after death: rate and pause state of the slot carry over.
  const bool paused = state == bb::AgentState::kPaused || s_.paused_intent[a];
  e.generation += 1;
  e.pid = req.pid;
  e.channel = c;
  bb::copyName(e.binary, bb::fixedString(req.binary).data());
  bb::copyName(e.version, std::string(bb::fixedString(req.version)).c_str());
  e.state = static_cast<std::uint32_t>(paused ? bb::AgentState::kPaused : bb::AgentState::kWorking);
  s_.paused_intent[a] = false;
  ch[c].status = bb::ChannelStatus::kActive;
  s_.resetPostProtocol(c);
  s_.registry_dirty = true;
  if (paused) kill(req.pid, SIGSTOP);
  s_.log()(fmt::format("agent '{}' attached: pid {}, rate {}, generation {}{}", name, req.pid,
                       e.rate, e.generation, paused ? ", paused" : ""));
  s_.answer(c, bb::ChannelStatus::kActive, a, e.generation, "active", rseq);
}

std::vector<Retired> AttachDesk::handOver(std::uint64_t tick) {
  std::vector<Retired> retired;
  auto& ch = s_.ch;
  for (std::uint32_t a = 0; a < s_.reg.count; ++a) {
    auto& e = s_.entry(a);
    if (e.successor_channel >= kNoChannel) continue;
    const std::uint32_t nc = e.successor_channel;
    const std::uint32_t oc = e.channel;
    e.successor_channel = kNoChannel;
    if (oc < kNoChannel) {
      ch[oc].status = bb::ChannelStatus::kRetired;
      ch[oc].retire_deadline = bb::monotonicNs() + 1000 * kMs;
      retired.push_back({oc, ch[oc].pid});
      s_.setChannelStatus(oc, bb::ChannelStatus::kRetired);
      if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused)
        kill(ch[oc].pid, SIGCONT);
    }
    const bool paused = static_cast<bb::AgentState>(e.state) == bb::AgentState::kPaused;
    e.channel = nc;
    e.generation += 1;
    e.pid = ch[nc].pid;
    const auto& req = s_.mbox().channels[nc].request;
    bb::copyName(e.binary, std::string(bb::fixedString(req.binary)).c_str());
    bb::copyName(e.version, std::string(bb::fixedString(req.version)).c_str());
    if (static_cast<bb::AgentState>(e.state) == bb::AgentState::kDead ||
        static_cast<bb::AgentState>(e.state) == bb::AgentState::kWaiting) {
      e.state = static_cast<std::uint32_t>(bb::AgentState::kWorking);
    }
    ch[nc].status = bb::ChannelStatus::kActive;
    if (paused) kill(e.pid, SIGSTOP);
    s_.answer(nc, bb::ChannelStatus::kActive, a, e.generation, "active", 0);
    s_.registry_dirty = true;
    s_.log()(fmt::format("agent '{}' swapped to pid {} at tick {} (generation {})",
                         bb::fixedString(e.name), e.pid, tick, e.generation));
  }
  return retired;
}

}  // namespace mkp::server
