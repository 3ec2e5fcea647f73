// The executor of logical-execution-time jobs (DESIGN.md §3 rule 8; Giotto, AUTOSAR LET).
//
// A graph registers each LET job once, at build. At the job's release tick the tick thread
// latches its inputs and calls Release(); the job runs on one of the executor's worker threads
// (or, with zero threads, at once on the tick thread: the reference). At release + deadline the
// graph asks Done() and, when it must, Wait()s. What the job computes is a function of its
// latched inputs and its state only, so results are the same for any thread count; only when
// they are taken up is up to the graph, in ticks.
//
// The hand-off is lock-free and allocation-free: a fixed ring of job slots indexed by two
// counters, a futex wake-up (std::atomic wait/notify) for idle workers and for a waiting tick
// thread. The ring has room for every registered job, and a job is never released while it runs,
// so the tick thread's push can never find the ring full.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace roost {

class LetExecutor {
 public:
  static constexpr int kMaxJobs = 64;
  using RunFn = void (*)(void* arg);

  // threads = 0: jobs run inline at Release (the reference executor).
  explicit LetExecutor(int threads);
  ~LetExecutor();  // waits for running jobs, joins the workers
  LetExecutor(const LetExecutor&) = delete;
  LetExecutor& operator=(const LetExecutor&) = delete;

  int threads() const { return static_cast<int>(workers_.size()); }
  // Registers a job (at graph build, before any Release); returns its id. Throws when more than
  // kMaxJobs are registered.
  int Register(RunFn run, void* arg);
  // Tick thread: starts job `id`. It must not be running (the graph waits for it first).
  void Release(int id);
  // Tick thread: whether job `id` has finished; after true its writes are visible.
  bool Done(int id) const { return slots_[id].done.load(std::memory_order_acquire) != 0; }
  // Tick thread: blocks until job `id` has finished. Returns true if it had to wait.
  bool Wait(int id);

  struct Stats {
    int64_t released = 0;
    int64_t waits = 0;  // Wait() calls that found the job still running
  };
  Stats stats() const { return {released_, waits_}; }

 private:
  struct Slot {
    RunFn run = nullptr;
    void* arg = nullptr;
    std::atomic<uint32_t> done{1};
  };
  void WorkerLoop();

  Slot slots_[kMaxJobs];
  int registered_ = 0;
  // Ring of released job ids: the tick thread writes ring_[head_ % kMaxJobs] then bumps head_;
  // a worker claims index tail_ by compare-and-swap.
  std::atomic<int32_t> ring_[kMaxJobs];
  std::atomic<uint32_t> head_{0};
  std::atomic<uint32_t> tail_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
  int64_t released_ = 0;
  int64_t waits_ = 0;
};

}  // namespace roost
