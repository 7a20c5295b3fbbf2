#pragma once
// The agent-set file: which agent processes a session runs, in which slots, at which rates.
//   {"agents": [{"name": "attraction", "binary": "attraction", "rate": 3,
//                "paused": false, "args": []}]}
// A binary without '/' is looked up in the directory of the server executable; a relative path
// with '/' is relative to the agent-set file.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mkp/json_reader/json_reader.hpp"

namespace mkp::server {

struct AgentSpec {
  std::string name;
  std::filesystem::path binary;  // resolved, absolute
  int rate = 1;
  bool paused = false;
  std::vector<std::string> args;
};

class AgentSetError : public json_reader::Error {
 public:
  using json_reader::Error::Error;
};

/// Reads and validates an agent-set file; throws AgentSetError (one line naming file and field).
std::vector<AgentSpec> loadAgentSet(const std::filesystem::path& file,
                                    const std::filesystem::path& bin_dir);

/// Throws AgentSetError unless name is a valid slot name ([A-Za-z0-9_-]{1,31}).
void validateSlotName(const std::string& name, const std::string& where);

}  // namespace mkp::server
