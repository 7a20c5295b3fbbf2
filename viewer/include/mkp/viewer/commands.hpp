#pragma once
// The page's commands, mapped onto the one control path (mkp::control), exactly as bbctl maps its
// subcommands, so the page and the command line always agree. Requests are JSON objects:
//   {"op": "pause" | "resume", "agent": NAME}
//   {"op": "rate", "agent": NAME, "rate": N}           λ_i, integer >= 1 (checked by the server)
//   {"op": "delta_pos", "value": METRES}
//   {"op": "delta_or", "deg": DEGREES}
//   {"op": "waypoint_add", "x": X, "y": Y}  {"op": "waypoint_clear"}
//   {"op": "target", "x": X, "y": Y, "z": Z}
//   {"op": "pause_all" | "resume_all", "except": NAME?}
// with an optional "id" echoed in the reply {"type": "result", "id", "op", "ok", "message"}.
// There is no "stop" and no "swap": ending a run or starting binaries stays with bbctl.

#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "mkp/blackboard/blackboard.hpp"

namespace mkp::viewer {

/// The command for a request, or a one-line error naming the bad field.
[[nodiscard]] std::variant<bb::Command, std::string> commandFromJson(const nlohmann::json& request);

/// Executes requests against a session: opens the blackboard when needed and again after the
/// server was replaced. Thread-compatible (used by the one command thread).
class CommandExecutor {
 public:
  explicit CommandExecutor(std::string session, double timeout_s = 3.0);
  [[nodiscard]] nlohmann::json execute(const nlohmann::json& request);

 private:
  std::string session_;
  double timeout_s_;
  std::optional<bb::ClientBlackboard> board_;
};

}  // namespace mkp::viewer
