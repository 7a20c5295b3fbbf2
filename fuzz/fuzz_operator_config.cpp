// The operator config reader (operator_input/src/operator_config.cpp): operator.json text ->
// OperatorConfig, or one ConfigError line. Anything else is a finding.
#include "fuzz_support.hpp"
#include "mkp/operator/operator_core.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)mkp::op::parseConfig(std::string(mkp::fuzz::asText(data, size)), "fuzz.json");
  } catch (const mkp::op::ConfigError&) {
  }
  return 0;
}
