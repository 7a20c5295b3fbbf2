// The agent-set reader (blackboard_server/agent_set.cpp, compiled in as the server has it):
// JSON -> agent specs, or one AgentSetError line. Accepted specs must hold what the server relies
// on: valid unique slot names, rates >= 1, absolute binaries.
#include <cstdio>
#include <cstdlib>
#include <set>

#include "agent_set.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = mkp::fuzz::writeInput("agents.json", mkp::fuzz::asText(data, size));
  try {
    const auto specs = mkp::server::loadAgentSet(path, mkp::fuzz::scratchDir());
    std::set<std::string> names;
    for (const auto& s : specs) {
      mkp::server::validateSlotName(s.name, "accepted spec");  // throws: a finding (uncaught)
      if (!names.insert(s.name).second || s.rate < 1 || !s.binary.is_absolute()) {
        std::fprintf(stderr, "accepted agent '%s' is not usable\n", s.name.c_str());
        std::abort();
      }
    }
  } catch (const mkp::server::AgentSetError& e) {
    // validateSlotName above throws AgentSetError too: it must not for an accepted spec
    if (std::string_view(e.what()).starts_with("accepted spec")) throw;
  }
  return 0;
}
