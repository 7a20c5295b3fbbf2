// probe_agent: an agent that posts a known contribution, for the runtime's multi-process tests.
//   probe_agent --session S --slot NAME [--rate N] -- [--contrib dx,dy,dth,dz,da,db,dtb,de]
//               [--sleep-us N] [--nan-at TICK] [--log FILE] [--tag TEXT] [--log-delta FILE]
// --log appends "tick <t> <tag>" per computed tick and flushes, so a test sees exactly which
// ticks the process acted on, even if it is killed right after. --log-delta appends
// "<tick> <delta_pos>" per computed tick: the Δ_pos of the snapshot the contribution was computed
// on. --log-model appends "model <triangles> <bytes> <hash>" (or "model none") once, when the
// factory runs: the session's collision model the agent was handed.
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mkp/collision/collision_geometry.hpp"
#include "mkp/runtime/agent_shell.hpp"

namespace {

class ProbeCore final : public mkp::agent::Agent {
 public:
  explicit ProbeCore(const std::vector<std::string>& args) {
    for (std::size_t i = 0; i < args.size(); ++i) {
      auto next = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument("missing value after " + args[i]);
        return args[++i];
      };
      if (args[i] == "--contrib") {
        std::stringstream ss(next());
        std::string item;
        int k = 0;
        while (std::getline(ss, item, ',') && k < 8) c_.v[k++] = std::stod(item);
        if (k != 8) throw std::invalid_argument("--contrib needs 8 comma-separated numbers");
      } else if (args[i] == "--sleep-us") {
        sleep_us_ = std::stoi(next());
      } else if (args[i] == "--nan-at") {
        nan_at_ = std::stoll(next());
      } else if (args[i] == "--log") {
        log_ = std::fopen(next().c_str(), "a");
        if (!log_) throw std::invalid_argument("cannot open the log file");
      } else if (args[i] == "--log-delta") {
        delta_log_ = std::fopen(next().c_str(), "a");
        if (!delta_log_) throw std::invalid_argument("cannot open the delta log file");
      } else if (args[i] == "--log-model") {
        model_log_ = next();
      } else if (args[i] == "--tag") {
        tag_ = next();
      } else if (args[i] != "--") {
        throw std::invalid_argument("unknown option " + args[i]);
      }
    }
  }
  ~ProbeCore() override {
    if (log_) std::fclose(log_);
    if (delta_log_) std::fclose(delta_log_);
  }
  ProbeCore(const ProbeCore&) = delete;
  ProbeCore& operator=(const ProbeCore&) = delete;

  mkp::agent::Output compute(const mkp::bb::DynamicState& s,
                             const mkp::agent::Memory&) const override {
    if (log_) {
      fmt::print(log_, "tick {} {}\n", s.tick, exe_);
      std::fflush(log_);
    }
    if (delta_log_) {
      fmt::print(delta_log_, "{} {:.17g}\n", s.tick, s.delta_pos);
      std::fflush(delta_log_);
    }
    if (sleep_us_ > 0) usleep(static_cast<useconds_t>(sleep_us_));
    mkp::agent::Output out;
    out.delta = c_;
    if (nan_at_ >= 0 && s.tick == static_cast<std::uint64_t>(nan_at_))
      out.delta.v[0] = std::numeric_limits<double>::quiet_NaN();
    return out;
  }

 private:
  mkp::bb::Contribution c_{};
  int sleep_us_ = 0;
  long long nan_at_ = -1;
  std::FILE* log_ = nullptr;
  std::FILE* delta_log_ = nullptr;
  std::string tag_ = "-";

 public:
  std::string exe_ = "probe_agent";
  std::string model_log_;
};

}  // namespace

int main(int argc, char** argv) {
  // The log names the executable, so a swap between two copies of the probe shows in the log.
  const std::string exe = std::filesystem::path(argv[0]).filename().string();
  return mkp::runtime::runAgent(
      argc, argv, {"probe", "probe-1.0", "probe_agent: posts a fixed contribution"},
      [exe](const mkp::agent::Context& context) -> std::unique_ptr<const mkp::agent::Agent> {
        auto core = std::make_unique<ProbeCore>(context.args);
        core->exe_ = exe;
        if (!core->model_log_.empty()) {
          std::FILE* f = std::fopen(core->model_log_.c_str(), "a");
          if (f == nullptr) throw std::invalid_argument("cannot open the model log file");
          if (context.environment) {
            fmt::print(f, "model {} {} {:016x}\n", context.environment->triangleCount(),
                       context.environment->model().size(), context.environment->geometryHash());
          } else {
            fmt::print(f, "model none\n");
          }
          std::fclose(f);
        }
        return core;
      });
}
