#include "agent_set.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace mkp::server {

void validateSlotName(const std::string& name, const std::string& where) {
  auto slot_char = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  };
  if (name.empty() || name.size() > 31 || !std::all_of(name.begin(), name.end(), slot_char)) {
    throw AgentSetError(
        fmt::format("{}: slot name '{}' is invalid: use 1 to 31 characters among "
                    "A-Z a-z 0-9 _ -",
                    where, name));
  }
}

std::vector<AgentSpec> loadAgentSet(const std::filesystem::path& file,
                                    const std::filesystem::path& bin_dir) {
  const std::string f = file.string();
  std::ifstream in(file);
  if (!in) throw AgentSetError(fmt::format("{}: cannot open the agent-set file", f));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e400): found by fuzzing.
    throw AgentSetError(fmt::format("{}: not valid JSON: {}", f, e.what()));
  }
  if (!doc.is_object() || !doc.contains("agents") || !doc["agents"].is_array()) {
    throw AgentSetError(fmt::format("{}: agents: expected an array of agent objects", f));
  }
  for (const auto& [key, _] : doc.items()) {
    if (key != "agents" && key != "description") {
      throw AgentSetError(fmt::format("{}: {}: unknown key", f, key));
    }
  }
  std::vector<AgentSpec> out;
  std::set<std::string> names;
  const auto& agents = doc["agents"];
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const auto& a = agents[i];
    const std::string at = fmt::format("{}: agents[{}]", f, i);
    if (!a.is_object()) throw AgentSetError(at + ": expected an object");
    for (const auto& [key, _] : a.items()) {
      if (key != "name" && key != "binary" && key != "rate" && key != "paused" && key != "args") {
        throw AgentSetError(fmt::format("{}.{}: unknown key", at, key));
      }
    }
    AgentSpec spec;
    if (!a.contains("name") || !a["name"].is_string())
      throw AgentSetError(at + ".name: expected a string");
    spec.name = a["name"].get<std::string>();
    validateSlotName(spec.name, at + ".name");
    if (!names.insert(spec.name).second) {
      throw AgentSetError(fmt::format("{}.name: duplicate slot '{}'", at, spec.name));
    }
    if (!a.contains("binary") || !a["binary"].is_string()) {
      throw AgentSetError(at + ".binary: expected a string");
    }
    const std::string bin = a["binary"].get<std::string>();
    std::filesystem::path p = bin.find('/') == std::string::npos ? bin_dir / bin
                              : std::filesystem::path(bin).is_absolute()
                                  ? std::filesystem::path(bin)
                                  : file.parent_path() / bin;
    p = std::filesystem::absolute(p).lexically_normal();
    if (access(p.c_str(), X_OK) != 0) {
      throw AgentSetError(fmt::format("{}.binary: '{}' is not an executable file", at, p.string()));
    }
    spec.binary = p;
    if (a.contains("rate")) {
      if (!a["rate"].is_number_integer() || a["rate"].get<long long>() < 1 ||
          a["rate"].get<long long>() > 1000000) {
        throw AgentSetError(at + ".rate: expected an integer from 1 to 1000000");
      }
      spec.rate = a["rate"].get<int>();
    }
    if (a.contains("paused")) {
      if (!a["paused"].is_boolean()) throw AgentSetError(at + ".paused: expected true or false");
      spec.paused = a["paused"].get<bool>();
    }
    if (a.contains("args")) {
      if (!a["args"].is_array()) throw AgentSetError(at + ".args: expected an array of strings");
      for (const auto& s : a["args"]) {
        if (!s.is_string()) throw AgentSetError(at + ".args: expected an array of strings");
        spec.args.push_back(s.get<std::string>());
      }
    }
    out.push_back(std::move(spec));
  }
  return out;
}

}  // namespace mkp::server
