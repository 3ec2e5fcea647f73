#include "runtime/realtime.h"

#include "runtime/wall_clock.h"

#include <dirent.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace roost {
namespace {

int64_t NowNs() { return WallClockNs(); }

void SleepUntil(int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / kNsPerSecond), static_cast<long>(t_ns % kNsPerSecond)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// A spin-wait hint: lets a sibling hyperthread run and saves power while spinning.
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

std::string Us(int64_t ns) {
  char b[32];
  if (ns == INT64_MAX) return "inf";
  std::snprintf(b, sizeof b, "%.0f us", static_cast<double>(ns) / 1000.0);
  return b;
}

class Timer final : public GroupProbe {
 public:
  Timer(std::vector<GroupTiming>* g, const RealtimeOptions* o) : groups_(g), opt_(o) {}
  int64_t tick = 0;
  int64_t tick_20hz_ns = 0;  // how long the 20 Hz group ran in this tick (0: it did not fire)
  void BeginGroup(int) override { start_ = NowNs(); }
  bool TimesMembers(int g) const override { return !(*groups_)[g].members.empty(); }
  void BeginMember(int, int) override { member_start_ = NowNs(); }
  void EndMember(int g, int m) override {
    const int64_t d = NowNs() - member_start_;
    MemberTiming& t = (*groups_)[g].members[m];
    t.sum_ns += d;
    if (d > t.max_ns) {
      t.max_ns = d;
      t.max_tick = tick;
    }
  }
  void EndGroup(int g) override {
    const int64_t end = NowNs();
    const int64_t d = end - start_;
    GroupTiming& t = (*groups_)[g];
    if (t.rate_hz == 20) tick_20hz_ns += d;
    ++t.fires;
    t.exec.Add(d);
    if (d > t.budget_ns) {
      ++t.overruns;
      if (opt_->on_overrun) opt_->on_overrun(tick, t.rate_hz, d, t.budget_ns);
    }
  }

 private:
  std::vector<GroupTiming>* groups_;
  const RealtimeOptions* opt_;
  int64_t start_ = 0;
  int64_t member_start_ = 0;
};

// Lists the CPUs of `set` as "0,2-3".
std::string CpuList(const cpu_set_t& set) {
  std::string out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    int e = c;
    while (e + 1 < CPU_SETSIZE && CPU_ISSET(e + 1, &set)) ++e;
    if (!out.empty()) out += ",";
    out += e == c ? std::to_string(c) : std::to_string(c) + "-" + std::to_string(e);
    c = e;
  }
  return out;
}

// Puts the calling (tick) thread on `cpu` alone and every other thread of the process on the
// rest of the CPUs it may use; says what it did, or why not.
std::string PinTickThread(int cpu) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    return std::string("any CPU (sched_getaffinity: ") + std::strerror(errno) + ")";
  }
  if (cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed) || CPU_COUNT(&allowed) < 2) {
    return "any CPU (tick CPU " + std::to_string(cpu) + " refused: the process may use CPUs " +
           CpuList(allowed) + ", and the tick thread needs one of them to itself)";
  }
  cpu_set_t rest = allowed;
  CPU_CLR(cpu, &rest);
  const pid_t self = static_cast<pid_t>(gettid());
  int moved = 0, refused = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (const dirent* e = readdir(d)) {
      const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
      if (tid <= 0 || tid == self) continue;
      if (sched_setaffinity(tid, sizeof rest, &rest) == 0)
        ++moved;
      else
        ++refused;
    }
    closedir(d);
  }
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  if (sched_setaffinity(0, sizeof one, &one) != 0) {
    return std::string("any CPU (sched_setaffinity: ") + std::strerror(errno) + ")";
  }
  std::string out = "tick thread on CPU " + std::to_string(cpu) + ", " + std::to_string(moved) +
                    " other thread(s) on CPUs " + CpuList(rest);
  if (refused > 0) out += " (" + std::to_string(refused) + " refused)";
  return out;
}

}  // namespace

void LatencyHistogram::Add(int64_t ns) {
  if (ns < 0) ns = 0;
  size_t i = 0;
  while (ns >= kUpperNs[i] && i + 1 < kUpperNs.size()) ++i;
  ++buckets_[i];
  ++count_;
  sum_ += ns;
  if (ns > max_) max_ = ns;
}

int64_t LatencyHistogram::Percentile(double p) const {
  const int64_t target = static_cast<int64_t>(p * static_cast<double>(count_));
  int64_t acc = 0;
  for (size_t i = 0; i < buckets_.size(); ++i) {
    acc += buckets_[i];
    if (acc > target) return kUpperNs[i];
  }
  return kUpperNs.back();
}

std::string LatencyHistogram::Format(const std::string& title) const {
  std::ostringstream os;
  char line[160];
  // The title apart: a long one must not cut the numbers off.
  std::snprintf(line, sizeof line, ": n=%lld mean=%.1f us max=%.1f us\n",
                static_cast<long long>(count_), mean_ns() / 1000.0,
                static_cast<double>(max_) / 1000.0);
  os << title << line;
  int64_t lo = 0;
  for (size_t i = 0; i < buckets_.size(); ++i) {
    if (buckets_[i] > 0) {
      std::snprintf(line, sizeof line, "  [%8s, %8s)  %10lld  %6.2f %%\n", Us(lo).c_str(),
                    Us(kUpperNs[i]).c_str(), static_cast<long long>(buckets_[i]),
                    100.0 * static_cast<double>(buckets_[i]) / static_cast<double>(count_));
      os << line;
    }
    lo = kUpperNs[i];
  }
  return os.str();
}

std::string RealtimeReport::Format() const {
  std::ostringstream os;
  char line[1024];  // the header is three lines; 200 bytes cut the third mid-word (issue 19)
  std::snprintf(line, sizeof line,
                "real-time run: %lld ticks in %.3f s wall (%.4f s simulated)\n"
                "scheduling: %s; memory: %s; placement: %s\n"
                "missed ticks (started > 1 period late): %lld; tick overruns (work past next "
                "deadline): %lld\n",
                static_cast<long long>(ticks), static_cast<double>(wall_ns) * 1e-9,
                static_cast<double>(ticks) * 1e-3, scheduling.c_str(), memory_lock.c_str(),
                placement.empty() ? "any CPU" : placement.c_str(),
                static_cast<long long>(missed_ticks), static_cast<long long>(tick_overruns));
  os << line;
  std::snprintf(
      line, sizeof line,
      "lateness p99 <= %s, p99.9 <= %s; ticks started > %s late: %lld during 20 Hz work on "
      "the tick thread (%lld ticks), %lld with the tick thread still in an earlier tick "
      "(%lld ticks), %lld while a LET job ran on a worker (%lld ticks), %lld otherwise\n",
      Us(lateness.Percentile(0.99)).c_str(), Us(lateness.Percentile(0.999)).c_str(),
      Us(kLateNs).c_str(), static_cast<long long>(late_during_20hz_inline),
      static_cast<long long>(ticks_during_20hz_inline),
      static_cast<long long>(late_during_tick_work), static_cast<long long>(ticks_during_tick_work),
      static_cast<long long>(late_during_let), static_cast<long long>(ticks_during_let),
      static_cast<long long>(late_idle));
  os << line;
  os << lateness.Format("lateness (wake-up minus deadline)");
  os << tick_exec.Format("tick execution time");
  for (const auto& g : groups) {
    std::snprintf(line, sizeof line,
                  "group %4d Hz: fires %lld, exec mean %.1f us max %.1f us, overruns (> %s) %lld\n",
                  g.rate_hz, static_cast<long long>(g.fires), g.exec.mean_ns() / 1000.0,
                  static_cast<double>(g.exec.max_ns()) / 1000.0, Us(g.budget_ns).c_str(),
                  static_cast<long long>(g.overruns));
    os << line;
    // The slowest members by their longest run: what held the tick thread.
    std::vector<const MemberTiming*> by_max;
    for (const auto& m : g.members) {
      if (m.max_tick >= 0) by_max.push_back(&m);
    }
    std::sort(by_max.begin(), by_max.end(), [](const MemberTiming* a, const MemberTiming* b) {
      return a->max_ns > b->max_ns || (a->max_ns == b->max_ns && a->name < b->name);
    });
    if (by_max.size() > 4) by_max.resize(4);
    for (const MemberTiming* m : by_max) {
      std::snprintf(
          line, sizeof line, "    %-22s max %8.1f us (tick %lld), mean %.1f us\n", m->name.c_str(),
          static_cast<double>(m->max_ns) / 1000.0, static_cast<long long>(m->max_tick),
          g.fires > 0 ? static_cast<double>(m->sum_ns) / 1000.0 / static_cast<double>(g.fires)
                      : 0.0);
      os << line;
    }
  }
  return os.str();
}

RealtimeReport RunRealtime(System& system, int64_t first_tick, int64_t count,
                           const RealtimeOptions& options) {
  RealtimeReport r;
  const Graph& stack = system.stack();
  for (const auto& g : stack.groups()) {
    GroupTiming t;
    t.rate_hz = g.clock.rate_hz();
    t.budget_ns = g.budget_ns;
    if (t.rate_hz < 1000) {
      for (int inst : g.member_instances)
        t.members.push_back({.name = stack.instances()[inst].name});
    }
    r.groups.push_back(t);
  }

  r.scheduling = "SCHED_OTHER";
  if (options.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = options.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      r.scheduling = "SCHED_FIFO " + std::to_string(options.rt_priority);
    } else {
      r.scheduling = std::string("SCHED_OTHER (SCHED_FIFO refused: ") + std::strerror(errno) + ")";
    }
  }
  r.memory_lock = "not locked";
  if (options.lock_memory) {
    r.memory_lock = mlockall(MCL_CURRENT | MCL_FUTURE) == 0
                        ? "locked (mlockall)"
                        : std::string("not locked (mlockall: ") + std::strerror(errno) + ")";
  }

  if (options.tick_cpu >= 0) r.placement = PinTickThread(options.tick_cpu);

  // The default 50 us timer slack would show up as lateness on every tick.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);

  Timer timer(&r.groups, &options);
  const int64_t start = NowNs() + kNsPerTick;  // first deadline one period out
  int64_t next_status = start + kNsPerSecond;
  int64_t next_stop_check = start + kNsPerSecond;
  int64_t stat_missed = 0, stat_overruns = 0;
  int64_t last_end = 0;
  // Why the tick thread is still at work at the next deadline. A backlog keeps the cause of the
  // tick that began it: that tick's own work (its 20 Hz group, or the rest), or, for a tick that
  // would have ended in time had it begun on time, the lateness it began with (a worker's, or
  // the machine's); the catch-up ticks after a late wake-up are that wake-up's.
  enum class Busy { k20Hz, kOther, kLet, kMachine } busy_cause = Busy::kMachine;
  for (int64_t k = 0; k < count; ++k) {
    const int64_t deadline = start + k * kNsPerTick;
    int64_t now = NowNs();
    if (now < deadline) {
      if (options.spin_ns > 0) {
        if (now < deadline - options.spin_ns) SleepUntil(deadline - options.spin_ns);
        while ((now = NowNs()) < deadline) CpuRelax();
      } else {
        SleepUntil(deadline);
        now = NowNs();
      }
    }
    const int64_t late = now - deadline;
    r.lateness.Add(late);
    if (late > kNsPerTick) ++r.missed_ticks;
    const bool backlog = last_end > deadline;
    const bool inline_20hz = backlog && busy_cause == Busy::k20Hz;
    const bool tick_work = backlog && busy_cause == Busy::kOther;
    const bool let_busy =
        backlog ? busy_cause == Busy::kLet : options.let_busy && options.let_busy();
    r.ticks_during_20hz_inline += inline_20hz;
    r.ticks_during_tick_work += tick_work;
    r.ticks_during_let += let_busy;
    if (late > RealtimeReport::kLateNs) {
      if (inline_20hz)
        ++r.late_during_20hz_inline;
      else if (tick_work)
        ++r.late_during_tick_work;
      else if (let_busy)
        ++r.late_during_let;
      else
        ++r.late_idle;
    }

    timer.tick = first_tick + k;
    timer.tick_20hz_ns = 0;
    system.Step(first_tick + k, &timer);

    const int64_t end = NowNs();
    const int64_t exec = end - now;
    const bool overran = end > deadline + kNsPerTick;
    last_end = end;
    if (overran) {
      if (exec > kNsPerTick) {
        const bool by_20hz = timer.tick_20hz_ns > 0 && exec - timer.tick_20hz_ns <= kNsPerTick;
        busy_cause = by_20hz ? Busy::k20Hz : Busy::kOther;
      } else if (!backlog) {
        busy_cause = let_busy ? Busy::kLet : Busy::kMachine;
      }
    }
    r.tick_exec.Add(exec);
    r.tick_overruns += overran;
    ++r.ticks;

    if (options.status && end >= next_status) {
      // Throttled to once a second; reports the deltas since the last line.
      char line[200];
      std::snprintf(line, sizeof line,
                    "t=%7.3f s  tick %lld  lateness p99 <= %s max %.0f us  missed +%lld  "
                    "overruns +%lld",
                    static_cast<double>(TickToNs(first_tick + k)) * 1e-9,
                    static_cast<long long>(first_tick + k), Us(r.lateness.Percentile(0.99)).c_str(),
                    static_cast<double>(r.lateness.max_ns()) / 1000.0,
                    static_cast<long long>(r.missed_ticks - stat_missed),
                    static_cast<long long>(r.tick_overruns - stat_overruns));
      stat_missed = r.missed_ticks;
      stat_overruns = r.tick_overruns;
      options.status(line);
      next_status += kNsPerSecond;
    }
    if (end >= next_stop_check) {
      next_stop_check += kNsPerSecond;
      if (options.stop && options.stop()) break;
    }
  }
  r.wall_ns = NowNs() - start + kNsPerTick;
  return r;
}

}  // namespace roost
