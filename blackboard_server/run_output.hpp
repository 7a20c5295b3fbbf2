#pragma once
// The run's output: the JSON-lines trajectory (buffered whole lines, flushed at most every half
// second and on every exit path: the destructor flushes and closes) and the JSON report with the
// summary on stdout. Separate so that nothing in the tick loop deals with files, and so that an
// exception leaving the server still leaves a trajectory of whole lines.

#include <cstdint>
#include <filesystem>
#include <string>

#include "mkp/blackboard/layout.hpp"
#include "mkp/scene/scene.hpp"
#include "resume.hpp"
#include "solve_check.hpp"

namespace mkp::server {

struct Log;

class TrajectoryWriter {
 public:
  /// No file when `path` is empty. Truncates it, or when resuming cuts it to the resume point's
  /// complete lines and appends. Throws std::runtime_error when it cannot be written.
  TrajectoryWriter(std::filesystem::path path, const ResumePoint* resume, const Log& log);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  bool open() const { return fd_ >= 0; }
  /// Buffers one whole line (with its newline), flushed when due.
  void append(const std::string& line);
  void flushIfDue();
  /// Writes the buffered lines. Lines are only ever written whole, in one write(2) per flush, so
  /// a crash loses at most the last half second and leaves no torn line (except the rare write
  /// the kernel cuts short at a page boundary when the process is killed during it:
  /// mkp::report::readCompleteLines drops such a tail).
  void flush();

 private:
  std::filesystem::path path_;
  const Log& log_;
  int fd_ = -1;
  std::string buf_;  // whole lines not yet written
  std::uint64_t flushed_ns_ = 0;
};

/// What the report and the summary say about a finished run.
struct RunSummary {
  const std::string& session;
  bool realtime;
  double hz;
  const scene::Scene& scene;
  const bb::DynamicState& state;
  const bb::Registry& reg;
  SolveCheck& check;  // report() and summary() are not const
  bb::RunStatus status;
  const std::string& reason;
  std::uint64_t ticks_done;
  double wall_s;
};

/// Writes the JSON report to `path` (none when empty; a failure is logged) and, unless quiet, the
/// summary on stdout.
void writeReport(const RunSummary& run, const std::filesystem::path& path, bool quiet,
                 const Log& log);

/// Writes the scene and the final posture as glTF 2.0 (mkp/gltf_export). A failure is one line
/// on stderr, even when quiet (the exit code says it too): returns false.
bool exportGltf(const std::filesystem::path& path, const scene::Scene& scene,
                const bb::DynamicState& state, const Log& log);

}  // namespace mkp::server
