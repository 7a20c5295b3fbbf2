#pragma once
// The sampler: attaches to a session's blackboard (read-only state), reads the snapshot and the
// registry at a fixed rate and hands one JSON state frame per period to the WebServer. It waits
// for the session to appear, notices when its server dies or is replaced (a new server on the
// same session) and re-attaches, sending the new scene. The collision-derived values (members in
// collision, cone clear, solve conditions) are computed on a second thread from the newest state,
// so a slow derivation lowers only their refresh rate, never the frame rate; neither thread ever
// waits for a client. Not copyable; run() on one thread, hello() from any.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mkp/viewer/web_server.hpp"

namespace mkp::viewer {

struct SamplerOptions {
  std::string session;
  double hz = 30.0;
  bool quiet = false;
};

class Sampler {
 public:
  Sampler(SamplerOptions options, WebServer& server);
  ~Sampler();
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;

  /// Loops until `stop` becomes true.
  void run(const std::atomic<bool>& stop);
  /// The hello message for a new connection: session, rate, generation, the path so far.
  [[nodiscard]] std::string hello() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mkp::viewer
