// The real-time executor runs 2 s at 1 kHz and reports its statistics. No timing assertion:
// the machine's load decides the numbers; the test checks that they are measured and complete.
#include "runtime/realtime.h"

#include <sched.h>

#include <thread>

#include <gtest/gtest.h>

#include <cstdio>

namespace roost {
namespace {

struct Value {
  int64_t v = 0;
  static constexpr std::string_view kTypeName = "roost.test.RtValue";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "v", s.v);
  }
};

class Ticker final : public Module {
 public:
  explicit Ticker(ModuleInit& init) { init.Declare("out", &out_); }
  void Step(const TickContext& ctx) override { out_.Write({ctx.tick}, ctx); }

 private:
  Output<Value> out_;
};

struct NoInputs : InputSource {
  void Produce(int64_t, InputBoundary&) override {}
};

// A module that computes for a few milliseconds per step (no clock: the work is the loop).
class Grinder final : public Module {
 public:
  explicit Grinder(ModuleInit& init) { init.Declare("out", &out_); }
  void Step(const TickContext& ctx) override {
    volatile double x = 1.0;
    for (int i = 0; i < 1'000'000; ++i) x = x * 1.0000001 + 1e-9;
    out_.Write({ctx.tick + static_cast<int64_t>(x > 0)}, ctx);
  }

 private:
  Output<Value> out_;
};

// Builds the schedule `yaml` (test.ticker and test.grinder instances) and runs it in real time.
RealtimeReport RunSchedule(const char* yaml, int64_t ticks, const RealtimeOptions& opt) {
  ModuleRegistry reg;
  reg.Add({"test.ticker", "", &Make<Ticker>});
  reg.Add({"test.grinder", "", &Make<Grinder>});
  auto g = Graph::Build(ParseSchedule(yaml, "rt.yaml"), reg);
  NoInputs src;
  System sys(g.get(), &src);
  const RealtimeReport r = RunRealtime(sys, 0, ticks, opt);
  std::printf("%s", r.Format().c_str());
  return r;
}

TEST(RealtimeTest, TwoSecondsAt1kHzReportsLatenessAndCounters) {
  RealtimeOptions opt;
  opt.rt_priority = 10;  // granted or refused, the run must go on and say which
  int status_lines = 0;
  opt.status = [&](const std::string&) { ++status_lines; };
  const RealtimeReport r = RunSchedule(R"(
schedule: rt
instances:
  - {name: a, module: test.ticker, rate_hz: 1000}
  - {name: b, module: test.ticker, rate_hz: 200}
  - {name: c, module: test.ticker, rate_hz: 60}
  - {name: d, module: test.ticker, rate_hz: 20}
)",
                                       2000, opt);
  const std::string text = r.Format();
  // Every header line whole (a 200-byte buffer once ran two of them together).
  EXPECT_NE(text.find("tick overruns (work past next deadline): "), std::string::npos) << text;
  EXPECT_NE(text.find("\nlateness (wake-up minus deadline)"), std::string::npos) << text;
  EXPECT_EQ(r.ticks, 2000);
  EXPECT_EQ(r.lateness.count(), 2000);
  EXPECT_EQ(r.tick_exec.count(), 2000);
  ASSERT_EQ(r.groups.size(), 4u);
  EXPECT_EQ(r.groups[0].fires, 2000);
  EXPECT_EQ(r.groups[1].fires, 400);
  EXPECT_EQ(r.groups[2].fires, 120);
  EXPECT_EQ(r.groups[3].fires, 40);
  EXPECT_GE(r.wall_ns, 1'900'000'000);  // absolute deadlines: it cannot run faster than real time
  EXPECT_GE(status_lines, 1);
  EXPECT_FALSE(r.scheduling.empty());
}

// Groups slower than 1 kHz time each member, so the report names what held the tick thread.
TEST(RealtimeTest, TheSlowGroupsMembersAreTimedAndTheSlowestNamed) {
  const RealtimeReport r = RunSchedule(R"(
schedule: rt
instances:
  - {name: fast, module: test.ticker, rate_hz: 1000}
  - {name: cheap, module: test.ticker, rate_hz: 20}
  - {name: heavy, module: test.grinder, rate_hz: 20}
)",
                                       1000, RealtimeOptions{});
  const std::string text = r.Format();
  ASSERT_EQ(r.groups.size(), 4u);            // 1 kHz, 200, 60 and 20 Hz
  EXPECT_TRUE(r.groups[0].members.empty());  // the 1 kHz group: no clock reads per member
  ASSERT_EQ(r.groups[3].rate_hz, 20);
  ASSERT_EQ(r.groups[3].members.size(), 2u);
  const MemberTiming& cheap = r.groups[3].members[0];
  const MemberTiming& heavy = r.groups[3].members[1];
  EXPECT_EQ(cheap.name, "cheap");
  EXPECT_EQ(heavy.name, "heavy");
  EXPECT_GE(cheap.max_tick, 0);
  EXPECT_GE(heavy.max_tick, 0);
  EXPECT_LT(heavy.max_tick, 1000);
  // A million dependent multiply-adds against one write: a stall would have to last the
  // whole run to turn this round.
  EXPECT_GT(heavy.sum_ns, 10 * cheap.sum_ns);
  const size_t h = text.find("    heavy"), c = text.find("    cheap");
  ASSERT_NE(h, std::string::npos) << text;
  ASSERT_NE(c, std::string::npos) << text;
  EXPECT_LT(h, c) << "the slowest first";
}

// A tick that starts late because the last tick's own work (here a 200 Hz member) ran past its
// deadline is the tick thread's doing, not the machine's nor a worker's.
TEST(RealtimeTest, LatenessAfterTheTickThreadsOwnLongWorkIsCountedAsSuch) {
  const RealtimeReport r = RunSchedule(R"(
schedule: rt
instances:
  - {name: fast, module: test.ticker, rate_hz: 1000}
  - {name: heavy, module: test.grinder, rate_hz: 200}
)",
                                       200, RealtimeOptions{});
  // 40 firings of a few milliseconds each: most of the ticks after one start late.
  EXPECT_GE(r.ticks_during_tick_work, 20);
  EXPECT_GE(r.late_during_tick_work, 20);
  EXPECT_EQ(r.ticks_during_20hz_inline, 0);
  EXPECT_EQ(r.ticks_during_let, 0);
  EXPECT_LE(r.late_idle, r.late_during_tick_work);
}

// --tick-cpu: the tick thread alone on one CPU, every other thread on the rest, or a reason.
TEST(RealtimeTest, TheTickThreadIsPinnedAloneOrTheReportSaysWhyNot) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  int first = -1;
  for (int c = 0; c < CPU_SETSIZE && first < 0; ++c) {
    if (CPU_ISSET(c, &allowed)) first = c;
  }
  const char* kYaml = R"(
schedule: rt
instances:
  - {name: fast, module: test.ticker, rate_hz: 1000}
)";
  // Run on a thread of its own, so the pinning does not follow the rest of the tests.
  RealtimeReport pinned, refused;
  std::thread([&] {
    RealtimeOptions opt;
    opt.tick_cpu = first;
    pinned = RunSchedule(kYaml, 20, opt);
    cpu_set_t now;
    CPU_ZERO(&now);
    ASSERT_EQ(sched_getaffinity(0, sizeof now, &now), 0);
    if (CPU_COUNT(&allowed) >= 2) {
      EXPECT_EQ(CPU_COUNT(&now), 1);
      EXPECT_TRUE(CPU_ISSET(first, &now));
    }
  }).join();
  if (CPU_COUNT(&allowed) >= 2) {
    EXPECT_EQ(pinned.placement.rfind("tick thread on CPU " + std::to_string(first) + ", ", 0), 0u)
        << pinned.placement;
    // This (main) thread was one of the others: it is off the tick CPU now; put it back.
    cpu_set_t mine;
    CPU_ZERO(&mine);
    ASSERT_EQ(sched_getaffinity(0, sizeof mine, &mine), 0);
    EXPECT_FALSE(CPU_ISSET(first, &mine));
    ASSERT_EQ(sched_setaffinity(0, sizeof allowed, &allowed), 0);
  } else {
    EXPECT_NE(pinned.placement.find("refused"), std::string::npos) << pinned.placement;
  }
  std::thread([&] {
    RealtimeOptions opt;
    opt.tick_cpu = CPU_SETSIZE + 5;
    opt.spin_ns = 300'000;  // and the spin before each deadline: every tick still runs once
    refused = RunSchedule(kYaml, 20, opt);
  }).join();
  EXPECT_EQ(refused.ticks, 20);
  EXPECT_EQ(refused.lateness.count(), 20);
  EXPECT_EQ(refused.groups[0].fires, 20);
  EXPECT_NE(refused.placement.find("refused"), std::string::npos) << refused.placement;
  EXPECT_NE(refused.Format().find("placement: any CPU (tick CPU"), std::string::npos)
      << refused.Format();
}

TEST(LatencyHistogramTest, BucketsAndPercentiles) {
  LatencyHistogram h;
  for (int i = 0; i < 98; ++i) h.Add(5'000);
  h.Add(150'000);
  h.Add(3'000'000);
  EXPECT_EQ(h.count(), 100);
  EXPECT_EQ(h.buckets()[0], 98);
  EXPECT_EQ(h.Percentile(0.5), 10'000);
  EXPECT_EQ(h.Percentile(0.985), 200'000);
  EXPECT_EQ(h.Percentile(0.995), 5'000'000);  // 3 ms is the 3-5 ms bucket's lower edge
  EXPECT_EQ(h.max_ns(), 3'000'000);
  // Between 1 and 5 ms the buckets are 1-1.5, 1.5-2, 2-3 and 3-5 ms (the HIL latency goal).
  LatencyHistogram f;
  for (int64_t us : {1'200, 1'700, 2'500, 4'000}) f.Add(us * 1000);
  EXPECT_EQ(f.Percentile(0.0), 1'500'000);
  EXPECT_EQ(f.Percentile(0.3), 2'000'000);
  EXPECT_EQ(f.Percentile(0.6), 3'000'000);
  EXPECT_EQ(f.Percentile(0.9), 5'000'000);
}

}  // namespace
// The longest header the runner can produce (both requests refused, large counts) stays whole.
TEST(RealtimeTest, ReportHeaderIsNeverCut) {
  RealtimeReport r;
  r.ticks = 600'000'000;
  r.wall_ns = 600'000'000'000'000;
  r.scheduling = "SCHED_OTHER (SCHED_FIFO refused: Operation not permitted)";
  r.memory_lock = "not locked (mlockall refused: Cannot allocate memory)";
  r.missed_ticks = 123'456'789;
  r.tick_overruns = 987'654'321;
  const std::string text = r.Format();
  EXPECT_NE(text.find("tick overruns (work past next deadline): 987654321\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\nlateness (wake-up minus deadline)"), std::string::npos) << text;
}

}  // namespace roost
