// The real-time executor: runs a System at 1 kHz against absolute deadlines on CLOCK_MONOTONIC
// (clock_nanosleep with TIMER_ABSTIME, so lateness never accumulates into drift). It measures and
// reports — lateness histogram, missed ticks, per-group execution time and overruns — and never
// uses a measurement to skip or reorder work: a late tick still runs every firing group, and the
// executor catches up by running the next ticks back to back (a timing-driven decision would make
// the run impossible to replay).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "runtime/system.h"

namespace roost {

// Log-spaced histogram of non-negative durations in nanoseconds.
class LatencyHistogram {
 public:
  // Finer between 1 and 5 ms, where the HIL link's 2 ms latency goal lies.
  static constexpr std::array<int64_t, 13> kUpperNs = {
      10'000,    20'000,    50'000,    100'000,   200'000,    500'000,  1'000'000,
      1'500'000, 2'000'000, 3'000'000, 5'000'000, 10'000'000, INT64_MAX};
  void Add(int64_t ns);
  int64_t count() const { return count_; }
  int64_t max_ns() const { return max_; }
  double mean_ns() const { return count_ ? static_cast<double>(sum_) / count_ : 0.0; }
  int64_t Percentile(double p) const;  // upper bound of the bucket holding percentile p
  const std::array<int64_t, kUpperNs.size()>& buckets() const { return buckets_; }
  std::string Format(const std::string& title) const;

 private:
  std::array<int64_t, kUpperNs.size()> buckets_{};
  int64_t count_ = 0;
  int64_t sum_ = 0;
  int64_t max_ = 0;
};

struct RealtimeOptions {
  int rt_priority = 0;       // > 0: request SCHED_FIFO at this priority
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  // Called about once per wall-clock second, outside the timed region, with a status line.
  std::function<void(const std::string&)> status;
  // Called for every group firing over its budget (tick, rate, exec, budget), for the log.
  std::function<void(int64_t, int32_t, int64_t, int64_t)> on_overrun;
  // Whether a LET job is running on a worker (the system's graphs); ticks started late while one
  // runs are counted apart from those late with the workers idle (what the VM does on its own).
  std::function<bool()> let_busy;
  // >= 0: the tick thread runs on this CPU alone and every other thread of the process (LET
  // workers, the log writer, I/O) on the others, so a worker never holds the tick thread's CPU
  // when its deadline comes. What a run computes does not depend on it; LET jobs have one CPU
  // fewer, so more of them may be published late.
  int tick_cpu = -1;
  // > 0: sleep until this long before each deadline, then spin on the clock to it, so the tick
  // thread's CPU does not go idle (a VM's vCPU that halts can take hundreds of microseconds to
  // wake). It burns that share of a CPU: meant for a CPU of its own (tick_cpu).
  int64_t spin_ns = 0;
  // Checked about once a second, with the status line: true ends the run early (a HIL peer
  // that closed its link). The ticks run so far are reported.
  std::function<bool()> stop;
};

// One member of a group (an instance, or a LET job's release), timed on the tick thread.
struct MemberTiming {
  std::string name;
  int64_t sum_ns = 0;
  int64_t max_ns = 0;
  int64_t max_tick = -1;  // the tick of the longest
};

struct GroupTiming {
  int32_t rate_hz = 0;
  int64_t budget_ns = 0;
  int64_t fires = 0;
  int64_t overruns = 0;  // firings whose execution took longer than budget_ns
  LatencyHistogram exec;
  // Groups slower than 1 kHz time each member too (which one held the tick thread); the 1 kHz
  // group is not, to keep the clock reads off its path.
  std::vector<MemberTiming> members;
};

struct RealtimeReport {
  int64_t ticks = 0;
  int64_t missed_ticks = 0;   // ticks that started more than one period after their deadline
  int64_t tick_overruns = 0;  // ticks whose work ended after the next tick's deadline
  int64_t wall_ns = 0;
  LatencyHistogram lateness;  // wake-up time minus deadline
  // Ticks started more than kLateNs late, split by what made them late: the tick thread's own
  // work (the 20 Hz group, or the rest of a tick), or, with the tick thread asleep at the
  // deadline, a LET job on a worker, or nothing (the machine's own). The catch-up ticks after a
  // late tick are put down to what made that tick late.
  static constexpr int64_t kLateNs = 200'000;
  int64_t late_during_20hz_inline = 0;
  // The tick thread was still in an earlier tick that ran longer than a period, not for 20 Hz
  // work: the rest of its work (the world's step, releases, publications), or the machine
  // preempting it mid-tick.
  int64_t late_during_tick_work = 0;
  int64_t late_during_let = 0;
  int64_t late_idle = 0;
  int64_t ticks_during_20hz_inline = 0;
  int64_t ticks_during_tick_work = 0;
  int64_t ticks_during_let = 0;
  LatencyHistogram tick_exec;
  std::vector<GroupTiming> groups;
  std::string scheduling;  // what was granted: "SCHED_FIFO 50" or "SCHED_OTHER (…why…)"
  std::string memory_lock;
  std::string placement;  // "tick thread on CPU 1, 3 other threads on CPUs 0" or why not
  std::string Format() const;
};

RealtimeReport RunRealtime(System& system, int64_t first_tick, int64_t count,
                           const RealtimeOptions& options);

}  // namespace roost
