#include "route_scout_core.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mkp::sample {

namespace {
double number(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v))
    throw std::invalid_argument(what + ": '" + text + "' is not a finite number");
  return v;
}
}  // namespace

RouteScout::Options RouteScout::parse(const std::vector<std::string>& args) {
  Options o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--") continue;
    if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + " needs a value");
    if (args[i] == "--route") {
      std::stringstream points(args[++i]);
      std::string point;
      while (std::getline(points, point, ';')) {
        const auto comma = point.find(',');
        if (comma == std::string::npos)
          throw std::invalid_argument("--route: '" + point + "' is not X,Y");
        o.route.emplace_back(number(point.substr(0, comma), "--route"),
                             number(point.substr(comma + 1), "--route"));
      }
      if (o.route.empty() || o.route.size() > bb::kMaxWaypoints) {
        throw std::invalid_argument("--route needs 1 to " + std::to_string(bb::kMaxWaypoints) +
                                    " points");
      }
    } else if (args[i] == "--cone") {
      o.cone_deg = number(args[++i], "--cone");
    } else {
      throw std::invalid_argument("unknown route_scout option " + args[i]);
    }
  }
  return o;
}

std::unique_ptr<const agent::Agent> RouteScout::make(const agent::Context& context) {
  return std::make_unique<RouteScout>(parse(context.args));
}

agent::Output RouteScout::compute(const bb::DynamicState& s, const agent::Memory& memory) const {
  agent::Output out;
  auto seen = memory.as<Remembered>();
  if (!seen.proposed) {
    if (!options_.route.empty()) out.replaceWaypoints(options_.route);
    if (options_.cone_deg >= 0) out.requestCone(options_.cone_deg * M_PI / 180.0);
    seen.proposed = 1;
    seen.at_tick = s.tick;
  }
  out.memory = agent::Memory::of(seen);
  return out;
}

}  // namespace mkp::sample
