// The real-time executor runs 2 s at 1 kHz and reports its statistics. No timing assertion:
// the machine's load decides the numbers; the test checks that they are measured and complete.
#include "runtime/realtime.h"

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

TEST(RealtimeTest, TwoSecondsAt1kHzReportsLatenessAndCounters) {
  ModuleRegistry reg;
  reg.Add({"test.ticker", "", &Make<Ticker>});
  auto g = Graph::Build(ParseSchedule(R"(
schedule: rt
instances:
  - {name: a, module: test.ticker, rate_hz: 1000}
  - {name: b, module: test.ticker, rate_hz: 200}
  - {name: c, module: test.ticker, rate_hz: 60}
  - {name: d, module: test.ticker, rate_hz: 20}
)",
                                                "rt.yaml"),
                        reg);
  NoInputs src;
  System sys(g.get(), &src);
  RealtimeOptions opt;
  opt.rt_priority = 10;  // granted or refused, the run must go on and say which
  int status_lines = 0;
  opt.status = [&](const std::string&) { ++status_lines; };
  const RealtimeReport r = RunRealtime(sys, 0, 2000, opt);
  const std::string text = r.Format();
  std::printf("%s", text.c_str());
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

TEST(LatencyHistogramTest, BucketsAndPercentiles) {
  LatencyHistogram h;
  for (int i = 0; i < 98; ++i) h.Add(5'000);
  h.Add(150'000);
  h.Add(3'000'000);
  EXPECT_EQ(h.count(), 100);
  EXPECT_EQ(h.buckets()[0], 98);
  EXPECT_EQ(h.Percentile(0.5), 10'000);
  EXPECT_EQ(h.Percentile(0.985), 200'000);
  EXPECT_EQ(h.max_ns(), 3'000'000);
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
  EXPECT_NE(text.find("tick overruns (work past next deadline): 987654321\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nlateness (wake-up minus deadline)"), std::string::npos) << text;
}

}  // namespace roost
