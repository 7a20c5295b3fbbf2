#pragma once
// Nothing escapes main: the programs (blackboard_server, bbctl, mkp_study, mkp_viewer,
// mkp_topview) answer an exception that leaves their work the way they answer bad input, with
// one line on stderr and exit 2, instead of std::terminate's abort and core dump. CLI11's set-up
// can throw too, so the guard is around the whole of the work. One copy here, so that every
// program words it alike (tests look for "<program>: <problem>").

namespace mkp::process_main {

/// Returns run(argc, argv). When it throws: "<program>: <what()>" (a std::exception) or
/// "<program>: unknown error" (anything else) on one line of stderr, and 2.
int guardedMain(const char* program, int argc, char** argv, int (*run)(int, char**));

}  // namespace mkp::process_main
