#pragma once
// Internal to mkp_study: what the local pool and the MPI coordinator share (the study, the job
// specs, the journal and the progress display).

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mkp/study/job.hpp"
#include "mkp/study/journal.hpp"
#include "mkp/study/study_file.hpp"

namespace mkp::study {

/// Set by SIGINT/SIGTERM: running sessions are stopped, nothing more starts, results so far are
/// written and --resume finishes the study.
extern std::atomic<bool> g_interrupted;

/// One line per ended job when stdout is not a terminal; on a terminal one line, rewritten:
/// "jobs D/T, S solved, F could not run, elapsed, ETA".
class Progress {
 public:
  /// plain: one line per job even on a terminal (under mpirun, whose output goes through a pty).
  Progress(std::size_t total, std::size_t already_done, bool quiet, bool plain);
  void jobEnded(const std::string& what, bool solved, bool ran);
  void redraw();  // on a terminal: the elapsed time moves on
  void finish();

 private:
  std::string line() const;
  std::size_t total_, done_, done_here_ = 0, solved_ = 0, not_run_ = 0;
  bool tty_, quiet_, drawn_ = false;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// nlohmann::json's noexcept move runs its invariant assertion, which clang-tidy 14
// counts as a possible throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct Context {
  Study study;
  RunConfig cfg;
  std::filesystem::path out;
  std::string session_prefix;
  std::optional<Journal> journal;  // rank 0 (or the local pool) only
  std::optional<Progress> progress;
  std::mutex mu;  // journal and progress
  /// Called (under mu) with each job that ran, once journaled: the pictures are drawn from it.
  std::function<void(std::size_t)> on_recorded;

  [[nodiscard]] std::size_t jobCount() const {
    return study.targets.size() * study.manikins.size();
  }
  [[nodiscard]] JobSpec spec(std::size_t index, int attempt) const;
  /// The jobs the journal does not hold yet, in study order.
  [[nodiscard]] std::vector<std::size_t> missing() const;
  /// Journals an ended job (once: a second result for the same job is dropped) and shows it.
  /// Returns false when the job was already recorded.
  bool record(std::size_t index, const JobOutcome& outcome);
  /// Journals an entry built elsewhere (an MPI worker's); same rule.
  bool recordEntry(const nlohmann::json& entry);
};

/// The local pool: `workers` concurrent sessions. Returns when every missing job ended or the
/// study was interrupted.
void runPool(Context& ctx, unsigned workers);

/// The MPI study (MPI_Init done by the caller): rank 0 coordinates, the others run jobs.
/// `lost_after_s`: a rank silent that long while it holds a job is taken as dead and its job goes
/// back to the queue. Returns on every rank once the study is over: true when a rank was lost, and
/// then MPI_Finalize must not be called (its fence would wait for the dead rank for ever).
bool runMpi(Context& ctx, int rank, int size, double lost_after_s);

}  // namespace mkp::study
