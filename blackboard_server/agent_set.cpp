#include "agent_set.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "mkp/blackboard/layout.hpp"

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

namespace {
[[noreturn]] void raiseAgentSetError(const std::string& message) { throw AgentSetError(message); }
}  // namespace

std::vector<AgentSpec> loadAgentSet(const std::filesystem::path& file,
                                    const std::filesystem::path& bin_dir) {
  using json_reader::child;
  using json_reader::element;
  using json_reader::json;
  const json_reader::Reader rd(file.string(), raiseAgentSetError);
  const json doc = rd.parseFile(file, "agent-set");
  rd.object(doc, "", {"agents", "description"});
  const json& agents = rd.array(rd.required(doc, "agents", ""), "agents");
  std::vector<AgentSpec> out;
  std::set<std::string> names;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const json& a = agents[i];
    const std::string at = element("agents", i);
    rd.object(a, at, {"name", "binary", "rate", "paused", "args"});
    AgentSpec spec;
    spec.name = rd.string(rd.required(a, "name", at), child(at, "name"));
    validateSlotName(spec.name, fmt::format("{}: {}", rd.origin(), child(at, "name")));
    if (!names.insert(spec.name).second) {
      rd.fail(child(at, "name"), fmt::format("duplicate slot '{}'", spec.name));
    }
    const std::string bin = rd.string(rd.required(a, "binary", at), child(at, "binary"));
    std::filesystem::path p = bin.find('/') == std::string::npos ? bin_dir / bin
                              : std::filesystem::path(bin).is_absolute()
                                  ? std::filesystem::path(bin)
                                  : file.parent_path() / bin;
    p = std::filesystem::absolute(p).lexically_normal();
    if (access(p.c_str(), X_OK) != 0) {
      rd.fail(child(at, "binary"), fmt::format("'{}' is not an executable file", p.string()));
    }
    spec.binary = p;
    if (const json* r = json_reader::Reader::optional(a, "rate")) {
      spec.rate = static_cast<int>(rd.integer(*r, child(at, "rate"), bb::kRateMin, bb::kRateMax));
    }
    if (const json* b = json_reader::Reader::optional(a, "paused"))
      spec.paused = rd.boolean(*b, child(at, "paused"));
    if (const json* list = json_reader::Reader::optional(a, "args")) {
      const std::string ap = child(at, "args");
      rd.array(*list, ap);
      for (std::size_t k = 0; k < list->size(); ++k)
        spec.args.push_back(rd.string((*list)[k], element(ap, k)));
    }
    out.push_back(std::move(spec));
  }
  return out;
}

}  // namespace mkp::server
