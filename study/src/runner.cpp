#include "runner.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <thread>

#include "mkp/study/results.hpp"

namespace mkp::study {

std::atomic<bool> g_interrupted{false};

namespace {
std::string clock(double s) {
  const long t = std::lround(s);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}
}  // namespace

Progress::Progress(std::size_t total, std::size_t already_done, bool quiet, bool plain)
    : total_(total),
      done_(already_done),
      tty_(!plain && isatty(STDOUT_FILENO) == 1),
      quiet_(quiet) {}

std::string Progress::line() const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  std::string eta = "ETA --";
  if (done_here_ > 0 && done_ < total_) {
    eta = "ETA " +
          clock(elapsed / static_cast<double>(done_here_) * static_cast<double>(total_ - done_));
  } else if (done_ >= total_) {
    eta = "done";
  }
  return fmt::format("jobs {}/{}, {} solved, {} could not run, elapsed {}, {}", done_, total_,
                     solved_, not_run_, clock(elapsed), eta);
}

void Progress::jobEnded(const std::string& what, bool solved, bool ran) {
  ++done_;
  ++done_here_;
  solved_ += solved ? 1 : 0;
  not_run_ += ran ? 0 : 1;
  if (quiet_) return;
  if (tty_) {
    redraw();
  } else {
    fmt::print("[{}/{}] {} | {}\n", done_, total_, what, line());
    std::fflush(stdout);
  }
}

void Progress::redraw() {
  if (quiet_ || !tty_) return;
  fmt::print("\r\033[K{}", line());
  std::fflush(stdout);
  drawn_ = true;
}

void Progress::finish() {
  if (drawn_) fmt::print("\n");
  drawn_ = false;
  std::fflush(stdout);
}

JobSpec Context::spec(std::size_t index, int attempt) const {
  const std::size_t nm = study.manikins.size();
  const auto& t = study.targets.at(index / nm);
  const auto& m = study.manikins.at(index % nm);
  JobSpec s;
  s.index = index;
  s.target = t.name;
  s.manikin = m.name;
  s.stature = m.stature;
  s.scene = jobScene(study, index / nm, index % nm);
  s.dir = out / "jobs" / t.name / m.name;
  s.session = sessionName(session_prefix, index, attempt);
  return s;
}

std::vector<std::size_t> Context::missing() const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < jobCount(); ++i) {
    if (!journal || !journal->done().contains(i)) out.push_back(i);
  }
  return out;
}

bool Context::recordEntry(const nlohmann::json& entry) {
  std::lock_guard lock(mu);
  const auto index = entry.at("job").get<std::size_t>();
  if (journal->done().contains(index)) return false;
  journal->append(entry);
  if (progress) {
    const nlohmann::json rec = mkp::study::record(entry);
    std::string what =
        fmt::format("{}/{}: ", entry.value("target", ""), entry.value("manikin", ""));
    if (!rec["ran"].get<bool>()) {
      what += rec["reason"].get<std::string>();
    } else {
      what += fmt::format("{} in {} ticks ({:.1f} s)",
                          rec["solved"].get<bool>() ? "solved" : "not solved",
                          rec["ticks"].is_number() ? rec["ticks"].get<long long>() : 0,
                          rec["wall_s"].get<double>());
    }
    progress->jobEnded(what, rec["solved"].get<bool>(), rec["ran"].get<bool>());
  }
  if (on_recorded && entry.value("ran", false)) on_recorded(index);
  return true;
}

bool Context::record(std::size_t index, const JobOutcome& o) {
  const JobSpec s = spec(index, 0);
  return recordEntry(
      journalEntry(index, s.target, s.manikin, s.stature, o.ran, o.reason, o.wall_s, o.report));
}

void runPool(Context& ctx, unsigned workers) {
  const std::vector<std::size_t> todo = ctx.missing();
  std::atomic<std::size_t> next{0};
  std::atomic<unsigned> running{0};
  std::vector<std::thread> threads;
  const unsigned n = std::max(1u, std::min<unsigned>(workers, static_cast<unsigned>(todo.size())));
  running = n;
  for (unsigned w = 0; w < n; ++w) {
    threads.emplace_back([&] {
      for (;;) {
        if (g_interrupted.load()) break;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) break;
        const JobOutcome o = runJob(ctx.cfg, ctx.spec(todo[k], 0), g_interrupted);
        // An interrupted job is not journaled: --resume runs it again.
        if (g_interrupted.load() && !o.ran) break;
        ctx.record(todo[k], o);
      }
      --running;
    });
  }
  // The main thread keeps the terminal line moving.
  while (running.load() > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::lock_guard lock(ctx.mu);
    if (ctx.progress) ctx.progress->redraw();
  }
  for (auto& t : threads) t.join();
}

}  // namespace mkp::study
