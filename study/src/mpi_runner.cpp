// The MPI study. Rank 0 coordinates: it hands out one job at a time to the rank that asks
// (dynamic load balancing: jobs differ in cost by orders of magnitude), journals each result
// once and writes the results. Ranks 1..N-1 run each job as a real local session (child
// processes) and send a heartbeat about every `kHeartbeatS` while it runs.
//
// A rank that dies: OpenMPI 4.1 aborts the whole job when a process dies, unless mpirun runs with
// --enable-recovery (OMPI_MCA_orte_enable_recovery=1); with it the other ranks go on and MPI
// calls to the dead rank are simply never answered. Rank 0 never waits on one worker: it polls
// with MPI_Iprobe, and a rank that holds a job and has been silent for lost_after_s is taken as
// dead; its job goes back to the front of the queue with a new attempt number (a new session
// name). If the "dead" rank was only slow and reports later, the first result wins and the other
// is dropped, so the journal holds each job once. Without --enable-recovery a dead rank ends the
// study, and --resume finishes it from the journal.
//
// Blocking MPI calls busy-poll in OpenMPI; every wait here is a test-and-sleep loop instead, so
// an idle rank costs no CPU that the sessions need.

#include <fmt/format.h>
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <deque>
#include <map>
#include <set>
#include <thread>

#include "mkp/study/results.hpp"
#include "runner.hpp"

namespace mkp::study {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kTagRequest = 1, kTagAssign = 2, kTagHeartbeat = 3, kTagResult = 4;
constexpr double kHeartbeatS = 0.5;
constexpr int kMaxAttempts = 3;  // a job that loses its rank this often is recorded as failed

void nap() { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// Waits for a message (tag) from rank 0 without spinning the CPU.
void receiveFromCoordinator(int* data, int count, int tag) {
  MPI_Request req;
  MPI_Irecv(data, count, MPI_INT, 0, tag, MPI_COMM_WORLD, &req);
  for (;;) {
    int flag = 0;
    MPI_Test(&req, &flag, MPI_STATUS_IGNORE);
    if (flag) return;
    nap();
  }
}

/// Returns whether rank 0 said a rank was lost (then nobody calls MPI_Finalize).
bool worker(Context& ctx, int rank) {
  for (;;) {
    int ask = rank;
    MPI_Send(&ask, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
    int job[2] = {-1, 0};  // job index (-1: stop), attempt (on stop: 1 when a rank was lost)
    receiveFromCoordinator(job, 2, kTagAssign);
    if (job[0] < 0) return job[1] == 1;
    const auto index = static_cast<std::size_t>(job[0]);
    const JobSpec spec = ctx.spec(index, job[1]);
    auto last = Clock::now();
    const JobOutcome o = runJob(ctx.cfg, spec, g_interrupted, [&] {
      if (since(last) < kHeartbeatS) return;
      last = Clock::now();
      MPI_Send(&job[0], 1, MPI_INT, 0, kTagHeartbeat, MPI_COMM_WORLD);
    });
    const std::string entry = journalEntry(index, spec.target, spec.manikin, spec.stature, o.ran,
                                           o.reason, o.wall_s, o.report)
                                  .dump();
    MPI_Send(entry.data(), static_cast<int>(entry.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
  }
}

bool coordinator(Context& ctx, int size, double lost_after_s) {
  std::deque<std::size_t> queue;
  for (std::size_t i : ctx.missing()) queue.push_back(i);
  std::map<std::size_t, int> attempts;
  struct InFlight {
    std::size_t job;
    Clock::time_point heard;
  };
  std::map<int, InFlight> busy;  // rank -> its job
  std::set<int> idle, lost;      // ranks waiting for work; ranks taken as dead
  std::size_t left = queue.size();
  bool ever_lost = false;

  auto assign = [&](int r, int job, int attempt) {
    int msg[2] = {job, attempt};
    MPI_Send(msg, 2, MPI_INT, r, kTagAssign, MPI_COMM_WORLD);
  };
  auto requeue = [&](std::size_t job, const std::string& why) {
    if (++attempts[job] >= kMaxAttempts) {
      const JobSpec s = ctx.spec(job, 0);
      if (ctx.recordEntry(journalEntry(job, s.target, s.manikin, s.stature, false,
                                       fmt::format("{} ({} attempts)", why, attempts[job]), 0,
                                       nullptr))) {
        --left;
      }
    } else {
      queue.push_front(job);
    }
  };

  while (left > 0 && !g_interrupted.load()) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      const int from = st.MPI_SOURCE;
      if (lost.erase(from)) {
        fmt::print("rank {} is heard again\n", from);
      }
      if (st.MPI_TAG == kTagResult) {
        int n = 0;
        MPI_Get_count(&st, MPI_CHAR, &n);
        std::string text(static_cast<std::size_t>(n), '\0');
        MPI_Recv(text.data(), n, MPI_CHAR, from, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        busy.erase(from);
        const auto entry = nlohmann::json::parse(text);
        if (ctx.recordEntry(entry)) --left;  // else: a late duplicate of a requeued job
      } else {
        int v = 0;
        MPI_Recv(&v, 1, MPI_INT, from, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (st.MPI_TAG == kTagRequest) {
          busy.erase(from);
          idle.insert(from);
        } else if (st.MPI_TAG == kTagHeartbeat) {
          auto it = busy.find(from);
          if (it != busy.end()) it->second.heard = Clock::now();
        }
      }
      continue;  // drain the messages before anything else
    }
    for (auto it = busy.begin(); it != busy.end();) {
      if (since(it->second.heard) > lost_after_s) {
        const JobSpec s = ctx.spec(it->second.job, 0);
        fmt::print("rank {} silent for {:.0f} s: taken as dead; job {}/{} goes back to the queue\n",
                   it->first, lost_after_s, s.target, s.manikin);
        std::fflush(stdout);
        lost.insert(it->first);
        ever_lost = true;
        requeue(it->second.job, fmt::format("lost its MPI rank"));
        it = busy.erase(it);
      } else {
        ++it;
      }
    }
    while (!queue.empty() && !idle.empty()) {
      const int r = *idle.begin();
      idle.erase(idle.begin());
      const std::size_t job = queue.front();
      queue.pop_front();
      assign(r, static_cast<int>(job), attempts[job]);
      busy[r] = {job, Clock::now()};
    }
    // No worker left (a single rank, or all of them lost): rank 0 runs the jobs itself.
    const bool no_workers = static_cast<int>(lost.size()) >= size - 1;
    if (!queue.empty() && busy.empty() && idle.empty() && no_workers) {
      const std::size_t job = queue.front();
      queue.pop_front();
      const JobOutcome o = runJob(ctx.cfg, ctx.spec(job, attempts[job]), g_interrupted);
      if (g_interrupted.load() && !o.ran) break;
      if (ctx.record(job, o)) --left;
      continue;
    }
    nap();
  }
  // Stop every rank that is not lost: the idle ones now, the others when they next ask (after an
  // interrupt, or a rank taken as dead that came back). A rank silent for lost_after_s is not
  // waited for.
  std::set<int> stopped;
  const bool any_lost = ever_lost;
  for (int r : idle) {
    assign(r, -1, any_lost ? 1 : 0);
    stopped.insert(r);
  }
  auto heard = Clock::now();
  while (static_cast<int>(stopped.size() + lost.size()) < size - 1 && since(heard) < lost_after_s) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      nap();
      continue;
    }
    heard = Clock::now();
    lost.erase(st.MPI_SOURCE);
    if (st.MPI_TAG == kTagResult) {
      int n = 0;
      MPI_Get_count(&st, MPI_CHAR, &n);
      std::string text(static_cast<std::size_t>(n), '\0');
      MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      const auto entry = nlohmann::json::parse(text);
      // After an interrupt, a job that did not run is left for --resume.
      if (entry.value("ran", false) || !g_interrupted.load()) ctx.recordEntry(entry);
    } else {
      int v = 0;
      MPI_Recv(&v, 1, MPI_INT, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (st.MPI_TAG == kTagRequest) {
        assign(st.MPI_SOURCE, -1, any_lost ? 1 : 0);
        stopped.insert(st.MPI_SOURCE);
      }
    }
  }
  return any_lost;
}

}  // namespace

bool runMpi(Context& ctx, int rank, int size, double lost_after_s) {
  if (rank == 0) {
    const char* recovery = std::getenv("OMPI_MCA_orte_enable_recovery");
    if (size > 1 && (!recovery || std::string(recovery) != "1")) {
      fmt::print(
          "note: mpirun runs without --enable-recovery: a rank that dies ends the whole study "
          "(finish it with --resume)\n");
    }
    fmt::print("MPI study: {} ranks, {} worker(s), {} job(s) to run\n", size, std::max(0, size - 1),
               ctx.missing().size());
    std::fflush(stdout);
    return coordinator(ctx, size, lost_after_s);
  }
  return worker(ctx, rank);
}

}  // namespace mkp::study
