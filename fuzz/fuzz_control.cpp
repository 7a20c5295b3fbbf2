// The control path's two command parsers, as a user or a page reaches them:
//  - first byte even: bbctl's command line (blackboard_server/bbctl_cli.cpp); the rest is split at
//    NUL bytes into argv. It parses or throws UsageError; an accepted command carries only finite
//    values and names and paths that fit their fields (nothing silently truncated).
//  - first byte odd: the page's JSON command (viewer commandFromJson); a command or an error text.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "bbctl_cli.hpp"
#include "fuzz_support.hpp"
#include "mkp/viewer/commands.hpp"

namespace {

void checkCommand(const mkp::bb::Command& c, const char* who) {
  bool ok = true;
  for (const double a : c.args) ok = ok && std::isfinite(a);
  ok = ok && std::memchr(c.agent, 0, sizeof c.agent) != nullptr;
  ok = ok && std::memchr(c.path, 0, sizeof c.path) != nullptr;
  if (!ok) {
    std::fprintf(stderr, "%s accepted a command with a non-finite value or unterminated name\n",
                 who);
    std::abort();
  }
}

void bbctl(std::string_view text) {
  std::vector<std::string> words{"bbctl"};
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t nul = text.find('\0', start);
    const std::size_t end = nul == std::string_view::npos ? text.size() : nul;
    words.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
  std::vector<const char*> argv;
  argv.reserve(words.size());
  for (const auto& w : words) argv.push_back(w.c_str());
  try {
    const auto inv = mkp::bbctl::parseCommandLine(static_cast<int>(argv.size()), argv.data());
    checkCommand(inv.cmd, "bbctl");
  } catch (const mkp::bbctl::UsageError&) {
  }
}

void page(std::string_view text) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return;
  const auto r = mkp::viewer::commandFromJson(j);
  if (const auto* c = std::get_if<mkp::bb::Command>(&r)) checkCommand(*c, "commandFromJson");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return -1;
  const auto text = mkp::fuzz::asText(data + 1, size - 1);
  if (data[0] % 2 == 0) {
    bbctl(text);
  } else {
    page(text);
  }
  return 0;
}
