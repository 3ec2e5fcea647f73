// The executor of logical-execution-time jobs (DESIGN.md §3 rule 8; Giotto, AUTOSAR LET).
//
// A graph registers each LET job once, at build. At the job's release tick the tick thread
// latches its inputs and calls Release(); the job runs on one of the executor's worker threads
// (or, with zero threads, at once on the tick thread: the reference). At release + deadline the
// graph asks Done() and, when it must, Wait()s. What the job computes is a function of its
// latched inputs and its state only, so results are the same for any thread count, and the
// executor is free to choose where a job runs: only when its results are taken up is defined,
// in ticks, by the graph.
//
// Where a job runs, for wall time only:
//   - a job whose last run took less than inline_below_ns runs at once on the tick thread
//     (lockstep simulation: a hand-off and a wake-up cost more than a cheap job; never in real
//     time, where the tick thread must not run long work);
//   - a job still queued when the tick thread has to wait for it is run by the tick thread
//     itself rather than waiting for a worker to wake up;
//   - while the tick thread waits for a job a worker runs, it may run other queued jobs
//     (lockstep simulation only: in real time it must not run long work);
//   - an idle worker may spin for idle_spin_ns before it sleeps (lockstep simulation: the next
//     release comes within a few hundred microseconds, and a futex wake-up on a VM can take as
//     long, so a sleeping worker would often start a job only after the tick thread has reached
//     its deadline and taken it back; never in real time, where it would burn a core).
//
// The hand-off is lock-free and allocation-free: a fixed ring of job ids indexed by two
// counters, a per-job state word claimed by compare-and-swap, futex wake-ups (std::atomic
// wait/notify) for idle workers and for a waiting tick thread. The ring has room for every
// registered job, and a job is never released while queued or running, so a push never finds
// the ring full.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "runtime/parts.h"

namespace roost {

class LetExecutor final : public PartRunner {
 public:
  static constexpr int kMaxJobs = 64;
  using RunFn = void (*)(void* arg);

  // threads = 0: jobs run inline at Release (the reference executor).
  explicit LetExecutor(int threads);
  ~LetExecutor();  // waits for running jobs, joins the workers
  LetExecutor(const LetExecutor&) = delete;
  LetExecutor& operator=(const LetExecutor&) = delete;

  int threads() const { return static_cast<int>(workers_.size()); }
  // Emulates a slower computer: every job takes at least this much wall time (the worker, or the
  // tick thread inline, sleeps out the rest). Timing only: what a job computes does not change.
  // Set before the first Release.
  void set_min_job_ns(int64_t ns) { min_job_ns_ = ns; }
  // See above; 0 (the default): every job goes to a worker when there are workers.
  void set_inline_below_ns(int64_t ns) { inline_below_ns_ = ns; }
  // See above; 0 (the default): an idle worker sleeps at once. Set before the first Release.
  void set_idle_spin_ns(int64_t ns) { idle_spin_ns_.store(ns, std::memory_order_relaxed); }
  // See above; false (the default): a waiting tick thread only waits.
  void set_help_while_waiting(bool on) { help_while_waiting_ = on; }


  // Any thread: a job's parts (runtime/parts.h) run on the calling thread and on any idle
  // worker that is spinning or tick thread that is waiting; one job's parts at a time (another
  // job's run in order on its own thread meanwhile). With no workers they run in order here.
  void RunParts(int parts, PartFn fn, void* arg) const override;

  // Registers a job (at graph build, before any Release); returns its id. Throws when more than
  // kMaxJobs are registered.
  int Register(RunFn run, void* arg);
  // Tick thread: starts job `id`. It must not be queued or running (the graph waits first).
  void Release(int id);
  // Tick thread: whether job `id` has finished; after true its writes are visible.
  bool Done(int id) const { return slots_[id].state.load(std::memory_order_acquire) == kIdle; }
  // Tick thread: returns once job `id` has finished (running it here if no worker has started
  // it). Returns true if it was not finished yet.
  bool Wait(int id);

  struct JobTiming {
    int64_t runs = 0;
    int64_t total_ns = 0;
    int64_t max_ns = 0;
    int64_t worker_runs = 0;  // started by a worker
    int64_t queued_ns = 0;    // their total time from release to start (the hand-off and wake-up)
  };
  JobTiming timing(int id) const;
  struct Stats {
    int64_t released = 0;
    int64_t inline_runs = 0;   // run at release on the tick thread
    int64_t waits = 0;         // Wait() found the job not finished
    int64_t taken_back = 0;    // of which the tick thread ran the job itself
    int64_t helped = 0;        // other queued jobs the tick thread ran while it waited
    int64_t parts_helped = 0;  // parts of a job run by a thread other than the job's
    int64_t exceptions = 0;    // jobs that threw on a worker (a module broke the no-throw rule)
  };
  Stats stats() const {
    return {released_, inline_runs_, waits_, taken_back_, helped_,
            parts_helped_.load(std::memory_order_relaxed), exceptions_.load(std::memory_order_relaxed)};
  }

 private:
  static constexpr uint32_t kIdle = 0, kQueued = 1, kRunning = 2;
  struct Slot {
    RunFn run = nullptr;
    void* arg = nullptr;
    std::atomic<uint32_t> state{kIdle};
    std::atomic<int64_t> last_ns{0};
    std::atomic<int64_t> runs{0}, total_ns{0}, max_ns{0};
    std::atomic<int64_t> released_at_ns{0};
    std::atomic<int64_t> queued_runs{0}, queued_ns{0};  // release → a worker starts it
  };
  void WorkerLoop();
  // Claims the oldest queued job from the ring and runs it; false when the ring is empty.
  // `from_worker` says who counts the start (timing only).
  bool RunOneQueued(bool from_worker);
  // Claims and runs one part of the open parts region; false when there is none to claim.
  bool HelpParts() const;
  // Runs the job (claimed by the caller) and marks it idle.
  void RunClaimed(Slot& s);

  Slot slots_[kMaxJobs];
  int registered_ = 0;
  // Ring of released job ids: the tick thread writes ring_[head_ % kMaxJobs] then bumps head_;
  // a worker claims index tail_ by compare-and-swap, then the job by its state word.
  std::atomic<int32_t> ring_[kMaxJobs];
  std::atomic<uint32_t> head_{0};
  std::atomic<uint32_t> tail_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
  int64_t released_ = 0, inline_runs_ = 0, waits_ = 0, taken_back_ = 0, helped_ = 0;
  std::atomic<int64_t> idle_spin_ns_{0};
  bool help_while_waiting_ = false;
  // The parts region: one at a time (busy), its word = generation << 32 | next part (kClosed
  // while a generation's fields are being written), its fields, and how many parts finished.
  static constexpr uint32_t kClosed = 0xffffffffu;
  mutable std::atomic<bool> region_busy_{false};
  mutable std::atomic<uint64_t> region_word_{kClosed};
  mutable std::atomic<PartFn> region_fn_{nullptr};
  mutable std::atomic<void*> region_arg_{nullptr};
  mutable std::atomic<uint32_t> region_parts_{0};
  mutable std::atomic<uint32_t> region_done_{0};
  mutable std::atomic<int64_t> parts_helped_{0};
  std::atomic<int64_t> exceptions_{0};
  int64_t min_job_ns_ = 0;
  int64_t inline_below_ns_ = 0;
};

}  // namespace roost
