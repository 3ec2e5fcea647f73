// The runtime's I/O facility (DESIGN.md §3 rule 9): socket sessions and database writes of the
// drivers run here, off the tick thread, and their results are taken up at ticks the runtime
// defines. A driver posts a job at its release tick with a deadline in ticks and polls its
// ticket in later steps:
//   inline    the job runs when posted; its result is taken up at release + deadline
//             (tests, tools: the reference);
//   lockstep  the job runs on the I/O thread; at release + deadline the tick thread waits for it
//             if it must (counted), so what a simulation does is a function of its ticks alone,
//             however long the disk or the socket took;
//   realtime  the job runs on the I/O thread; the tick thread never waits: a job done by its
//             deadline is taken up there, a late one at the first poll after it finished
//             (counted). What it brings enters the stack through the input boundary at that tick
//             and is recorded, so replay never needs the device.
// Jobs run one at a time in the order posted (a driver's writes stay ordered). A job owns what it
// captures (shared_ptr to a store, a moved record) and reports through it; it must not touch the
// graph. One that throws is caught and counted, never lost silently.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace roost {

class IoFacility {
 public:
  enum class Mode { kInline, kLockstep, kRealtime };
  using Job = std::function<void()>;
  struct Ticket {
    uint64_t id = 0;        // 0: none
    int64_t due_tick = 0;   // release + deadline
    bool late = false;      // realtime: finished after its deadline
    bool valid() const { return id != 0; }
  };
  struct Stats {
    int64_t jobs = 0;
    int64_t lockstep_waits = 0;   // deadlines the tick thread waited at
    int64_t late = 0;             // realtime jobs taken up after their deadline
    int64_t exceptions = 0;       // jobs that threw (the job's own report is missing)
    std::string last_exception;
  };

  explicit IoFacility(Mode mode);
  // Runs the jobs still queued, then joins the I/O thread.
  ~IoFacility();
  IoFacility(const IoFacility&) = delete;
  IoFacility& operator=(const IoFacility&) = delete;

  Mode mode() const { return mode_; }
  // Called on the tick thread. deadline_ticks ≥ 1.
  Ticket Post(int64_t tick, int64_t deadline_ticks, Job job);
  // True when the job's result may be taken up at `tick` (see the modes above); after that the
  // job has finished and what it wrote is visible to the caller.
  bool Ready(Ticket* t, int64_t tick);
  // Waits until every job posted so far has finished (shutdown, tests).
  void Drain();
  Stats stats() const;

 private:
  void Run(uint64_t id, Job& job);
  void Loop();
  bool Finished(uint64_t id) const { return done_.load(std::memory_order_acquire) >= id; }

  const Mode mode_;
  uint64_t next_id_ = 0;
  std::atomic<uint64_t> done_{0};  // jobs finish in order: every id ≤ done_ has
  mutable std::mutex mu_;
  std::condition_variable work_cv_, done_cv_;
  std::deque<std::pair<uint64_t, Job>> queue_;
  bool stop_ = false;
  Stats stats_;
  std::thread thread_;
};

}  // namespace roost
