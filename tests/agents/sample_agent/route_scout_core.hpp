#pragma once
// route_scout: the smallest useful agent of the contract (mkp/agent/agent.hpp). At its first due
// tick it proposes the intermediate targets of --route (replacing the blackboard's list) and, with
// --cone DEG, a cone half-angle; it remembers in its memory that it did, and posts a zero
// contribution from then on. Options are checked before any server is reached (checkOptions).
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mkp/agent/agent.hpp"

namespace mkp::sample {

class RouteScout final : public agent::Agent {
 public:
  struct Options {
    std::vector<std::pair<double, double>> route;
    double cone_deg = -1;  // < 0: no cone request
  };
  explicit RouteScout(Options options) : options_(std::move(options)) {}
  /// Throws std::invalid_argument naming the bad option.
  static Options parse(const std::vector<std::string>& args);
  static void checkOptions(const std::vector<std::string>& args) { (void)parse(args); }
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);

  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;

  /// What the scout keeps between its ticks.
  struct Remembered {
    std::uint32_t proposed;
    std::uint32_t pad;
    std::uint64_t at_tick;
  };

 private:
  Options options_;
};

}  // namespace mkp::sample
