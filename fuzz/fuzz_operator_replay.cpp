// The operator's replay-line parser (operator_input/src/event_log.cpp, what --replay reads):
// bad lines become warnings, never exceptions. Kept events hold the documented invariants:
// t finite and non-decreasing, axes finite within [-1, 1].
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "fuzz_support.hpp"
#include "mkp/operator/event_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in{std::string(mkp::fuzz::asText(data, size))};
  const mkp::op::EventLog log = mkp::op::parseEventLog(in, "fuzz.jsonl");
  double last = -INFINITY;
  for (const auto& e : log.events) {
    bool ok = std::isfinite(e.t) && e.t >= last;
    for (const double a : e.axes) ok = ok && std::isfinite(a) && a >= -1.0 && a <= 1.0;
    if (!ok) {
      std::fprintf(stderr, "replay kept a bad event: %s\n", mkp::op::formatEvent(e).c_str());
      std::abort();
    }
    last = e.t;
  }
  return 0;
}
