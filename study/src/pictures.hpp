#pragma once
// Internal to mkp_study: eye_view.png and side_view.png for every job, drawn by
// scripts/pictures.sh --stdin (three.js in headless Chromium) in ONE browser session for the
// whole study. It starts with the study and is fed each job as it ends, so the pictures are
// drawn while the other jobs still run: the study waits only for the last job's pictures.

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <string>

namespace mkp::study {

class Pictures {
 public:
  /// Starts `script --stdin --quiet` (niced: the sessions come first) with its output in `log`.
  /// An empty script, or one that cannot be started, gives a renderer that is off; note() says
  /// why.
  Pictures(const std::filesystem::path& script, const std::filesystem::path& log);
  Pictures(const Pictures&) = delete;
  Pictures& operator=(const Pictures&) = delete;
  ~Pictures();

  /// Queues a job directory (with report.json and posture.glb). Never blocks for long: the
  /// renderer reads its input as it goes, and a renderer that died is switched off.
  void add(const std::filesystem::path& job_dir);
  /// Ends the input and waits (at most timeout_s, then SIGTERM/SIGKILL) for the last pictures.
  /// Returns the line to print: the renderer's summary, "pictures skipped: why", or a failure.
  std::string finish(double timeout_s);
  [[nodiscard]] std::size_t queued() const { return queued_; }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  int fd_ = -1;
  std::size_t queued_ = 0;
  std::string off_;  // why there is no renderer ("" while it runs)
};

}  // namespace mkp::study
