#pragma once
// bbctl's command line -> what to do, without touching any session: every value is checked here
// (one line naming it and its valid range), so a bad value never reaches the server. Kept apart
// from bbctl's main so the fuzz target (fuzz/fuzz_control.cpp) drives the very same parser.

#include <stdexcept>
#include <string>

#include "mkp/blackboard/blackboard.hpp"

namespace mkp::bbctl {

/// A bad value or usage on the command line; what() is one line, bbctl exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Invocation {
  enum class Action { kExit, kStatus, kAgents, kSend };
  Action action = Action::kSend;
  int exit_code = 0;  // kExit: --help or --version was printed
  std::string session;
  bool as_json = false;
  double wait_s = 3.0;  // how long kSend waits for the server's answer
  bb::Command cmd{};    // kSend
};

/// Parses argv (argv[0] is the program name). Prints --help / --version itself (kExit).
/// Throws UsageError.
Invocation parseCommandLine(int argc, const char* const* argv);

}  // namespace mkp::bbctl
