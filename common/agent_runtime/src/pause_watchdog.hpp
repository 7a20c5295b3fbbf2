#pragma once
// A paused agent is SIGSTOPped: it costs nothing and the server never waits for it, but a stopped
// process cannot notice anything itself, so it would outlive a server that dies meanwhile. Each
// agent process therefore forks this watchdog once at start: a tiny single-threaded child that
// sleeps, and only while its parent is stopped looks at the session's server (heartbeat and pid,
// the same test agents use). When the server is gone it sends SIGCONT; the agent's own
// server-gone path then makes it exit (or wait for a new server with --wait-server) within a
// second. The child dies with its parent (PR_SET_PDEATHSIG), so it never outlives the agent.
//
// Why not another design: the server cannot SIGCONT anyone once it is dead; pausing without
// SIGSTOP would keep the process runnable (and the pause tests check state T); a thread in the
// agent would be stopped with it.

#include <string>

namespace mkp::runtime {

/// Forks the watchdog for `session`. Call from the main thread while the process is still
/// single-threaded (before the core is built). Failure to fork is not fatal: the agent then only
/// lacks this guarantee, and says so on stderr.
void startPauseWatchdog(const std::string& session, const std::string& who);

}  // namespace mkp::runtime
