#pragma once
// The process shell around an agent (mkp/agent/agent.hpp): command line, attach to a slot, build
// the agent from the session's scene, sleep on the channel's wake word, read one snapshot,
// compute, post the contribution and the proposals, repeat. The agent never sees shared memory;
// the shell holds its memory between ticks.

#include "mkp/agent/agent.hpp"

namespace mkp::runtime {

/// Runs an agent process. Exit codes: 0 normal end (run over, retired by a swap, SIGTERM),
/// 2 bad command line, bad agent options or rejected attach, 3 server gone or unreachable.
int runAgent(int argc, char** argv, const agent::Info& info, const agent::Factory& factory);

}  // namespace mkp::runtime
