// Graph execution semantics: call order, rate groups, delay edges, boundary, snapshots.
#include "runtime/graph.h"

#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "runtime/config_error.h"
#include "runtime/system.h"
#include "runtime/testing/alloc_counter.h"

namespace roost {
namespace {

struct Value {
  int64_t v = 0;
  int64_t tick = -1;
  static constexpr std::string_view kTypeName = "roost.test.Value";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "v", s.v);
    v(2, "tick", s.tick);
  }
};

std::vector<std::string>* g_trace = nullptr;

struct CounterState {
  int64_t n = 0;
  static constexpr std::string_view kTypeName = "roost.test.CounterState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "n", s.n);
  }
};

// Emits its step count; records (name, tick, dt) into the trace.
class Source final : public StatefulModule<CounterState> {
 public:
  explicit Source(ModuleInit& init) : name_(init.instance()) { init.Declare("out", &out_); }
  void Step(const TickContext& ctx) override {
    if (g_trace) g_trace->push_back(name_ + "@" + std::to_string(ctx.tick));
    out_.Write({++state_.n, ctx.tick}, ctx);
  }

 private:
  std::string name_;
  Output<Value> out_;
};

// Reads `in`, records what it saw, emits it plus one.
class Relay final : public StatefulModule<CounterState> {
 public:
  explicit Relay(ModuleInit& init) : name_(init.instance()) {
    init.Declare("in", &in_);
    init.Declare("out", &out_);
  }
  void Step(const TickContext& ctx) override {
    if (g_trace) {
      g_trace->push_back(name_ + "@" + std::to_string(ctx.tick) + " saw " +
                         std::to_string(in_.Get().tick));
    }
    state_.n += in_.Get().v;
    out_.Write({in_.Get().v + 1, ctx.tick}, ctx);
  }
  const Input<Value>& in() const { return in_; }

 private:
  std::string name_;
  Input<Value> in_;
  Output<Value> out_;
};

ModuleRegistry TestRegistry() {
  ModuleRegistry r;
  r.Add({"test.source", "", &Make<Source>});
  r.Add({"test.relay", "", &Make<Relay>});
  return r;
}

std::unique_ptr<Graph> Build(const std::string& yaml) {
  static const ModuleRegistry reg = TestRegistry();
  return Graph::Build(ParseSchedule(yaml, "test.yaml"), reg);
}

class TraceTest : public ::testing::Test {
 protected:
  void SetUp() override { g_trace = &trace_; }
  void TearDown() override { g_trace = nullptr; }
  std::vector<std::string> trace_;
};

TEST_F(TraceTest, CallOrderIsGroupOrderThenScheduleOrder) {
  auto g = Build(R"(
schedule: t
groups: [{rate_hz: 1000}, {rate_hz: 200, phase: 0}, {rate_hz: 20, phase: 0}]
instances:
  - {name: slow, module: test.source, rate_hz: 20}
  - {name: b, module: test.source, rate_hz: 1000}
  - {name: mid, module: test.source, rate_hz: 200}
  - {name: a, module: test.source, rate_hz: 1000}
)");
  for (int64_t t = 0; t < 6; ++t) {
    g->BeginTick(t);
    g->Step(t);
  }
  EXPECT_EQ(trace_, (std::vector<std::string>{"b@0", "a@0", "mid@0", "slow@0", "b@1", "a@1",
                                              "b@2", "a@2", "b@3", "a@3", "b@4", "a@4", "b@5",
                                              "a@5", "mid@5"}));
}

TEST_F(TraceTest, ForwardEdgeSeesThisTickAndDelayEdgeSeesPreviousTick) {
  auto g = Build(R"(
schedule: t
groups: [{rate_hz: 1000}]
instances:
  - {name: src, module: test.source, rate_hz: 1000}
  - {name: now, module: test.relay, rate_hz: 1000}
  - {name: late, module: test.relay, rate_hz: 1000}
connections:
  - {from: src.out, to: now.in}
  - {from: src.out, to: late.in, delay: 1}
)");
  for (int64_t t = 0; t < 3; ++t) {
    g->BeginTick(t);
    g->Step(t);
  }
  EXPECT_EQ(trace_, (std::vector<std::string>{"src@0", "now@0 saw 0", "late@0 saw -1", "src@1",
                                              "now@1 saw 1", "late@1 saw 0", "src@2",
                                              "now@2 saw 2", "late@2 saw 1"}));
}

TEST_F(TraceTest, FeedbackLoopWithDeclaredDelayRuns) {
  auto g = Build(R"(
schedule: t
groups: [{rate_hz: 1000}]
instances:
  - {name: a, module: test.relay, rate_hz: 1000}
  - {name: b, module: test.relay, rate_hz: 1000}
connections:
  - {from: a.out, to: b.in}
  - {from: b.out, to: a.in, delay: 1}
)");
  for (int64_t t = 0; t < 3; ++t) {
    g->BeginTick(t);
    g->Step(t);
  }
  EXPECT_EQ(trace_, (std::vector<std::string>{"a@0 saw -1", "b@0 saw 0", "a@1 saw 0",
                                              "b@1 saw 1", "a@2 saw 1", "b@2 saw 2"}));
}

TEST_F(TraceTest, SlowProducerIsHeldBetweenItsFires) {
  auto g = Build(R"(
schedule: t
groups: [{rate_hz: 1000}, {rate_hz: 200, phase: 2}]
instances:
  - {name: src, module: test.source, rate_hz: 200}
  - {name: fast, module: test.relay, rate_hz: 1000}
connections:
  - {from: src.out, to: fast.in, delay: 1}
)");
  for (int64_t t = 0; t < 9; ++t) {
    g->BeginTick(t);
    g->Step(t);
  }
  // src fires at 2 and 7; fast (before src in the tick) sees each value from the next tick on.
  EXPECT_EQ(trace_[0], "fast@0 saw -1");
  EXPECT_EQ(trace_[3], "src@2");
  EXPECT_EQ(trace_[4], "fast@3 saw 2");
  EXPECT_EQ(trace_[8], "fast@7 saw 2");
  EXPECT_EQ(trace_[9], "src@7");
  EXPECT_EQ(trace_[10], "fast@8 saw 7");
}

TEST(GraphTest, SnapshotRestoreContinuesBitIdentically) {
  const std::string y = R"(
schedule: t
instances:
  - {name: src, module: test.source, rate_hz: 60}
  - {name: r1, module: test.relay, rate_hz: 1000}
  - {name: r2, module: test.relay, rate_hz: 20}
connections:
  - {from: src.out, to: r1.in, delay: 1}
  - {from: r1.out, to: r2.in}
)";
  auto a = Build(y);
  for (int64_t t = 0; t < 777; ++t) {
    a->BeginTick(t);
    a->Step(t);
  }
  const GraphSnapshot snap = a->Snapshot(777);
  auto b = Build(y);
  std::string err;
  ASSERT_TRUE(b->Restore(snap, &err)) << err;
  for (int64_t t = 777; t < 2000; ++t) {
    a->BeginTick(t);
    a->Step(t);
    b->BeginTick(t);
    b->Step(t);
    ASSERT_EQ(a->TickDigest(), b->TickDigest()) << t;
    ASSERT_EQ(a->StateDigest(), b->StateDigest()) << t;
  }
}

TEST(GraphTest, StepDoesNotAllocate) {
  auto g = Build(R"(
schedule: t
instances:
  - {name: src, module: test.source, rate_hz: 1000}
  - {name: r1, module: test.relay, rate_hz: 1000}
  - {name: r2, module: test.relay, rate_hz: 60}
connections:
  - {from: src.out, to: r1.in}
  - {from: r1.out, to: r2.in, delay: 1}
)");
  g->BeginTick(0);
  g->Step(0);
  testing::ScopedAllocCounter allocs;
  uint64_t d = 0;
  for (int64_t t = 1; t < 5000; ++t) {
    g->BeginTick(t);
    g->Step(t);
    d ^= g->TickDigest();
  }
  EXPECT_EQ(allocs.count(), 0);
  EXPECT_NE(d, 0u);
}

TEST(GraphTest, AllocCounterSeesAllocations) {
  testing::ScopedAllocCounter allocs;
  auto p = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(allocs.count(), 2);
}

TEST(GraphTest, BoundaryStreamIsWrittenBeforeGroupsAndObserved) {
  auto g = Build(R"(
schedule: t
inputs: [{name: sensor, type: roost.test.Value}]
outputs: [{name: cmd, from: r.out}]
instances:
  - {name: r, module: test.relay, rate_hz: 1000}
connections:
  - {from: input.sensor, to: r.in}
)");
  struct Src : InputSource {
    void Produce(int64_t tick, InputBoundary& b) override {
      const Value v{tick * 10, tick};
      if (tick % 2 == 0) b.Deliver(tick, 0, &v);
    }
  } src;
  struct Obs : InputObserver, OutputSink {
    std::vector<int64_t> in, out;
    void OnInput(int64_t tick, int, const Channel& c) override {
      in.push_back(tick);
      EXPECT_EQ(static_cast<const Value*>(c.data())->v, tick * 10);
    }
    void OnOutput(int64_t, int, const Channel& c) override {
      out.push_back(static_cast<const Value*>(c.data())->v);
    }
  } obs;
  System sys(g.get(), &src);
  sys.boundary().AddObserver(&obs);
  sys.AddSink(&obs);
  RunLockstep(sys, 0, 4);
  EXPECT_EQ(obs.in, (std::vector<int64_t>{0, 2}));
  EXPECT_EQ(obs.out, (std::vector<int64_t>{1, 1, 21, 21}));  // held sample between deliveries
}

struct Reading {
  double x = 0.0;
  std::array<float, 2> f{};
  static constexpr std::string_view kTypeName = "roost.test.Reading";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "x", s.x);
    v(2, "f", s.f);
  }
};

class ReadingSink final : public Module {
 public:
  explicit ReadingSink(ModuleInit& init) { init.Declare("in", &in_); }
  void Step(const TickContext&) override { last_ = in_.Get().x; }
  double last_ = 0;

 private:
  Input<Reading> in_;
};

TEST(InputBoundaryTest, NonFiniteSamplesAreCountedNamedAndStillDelivered) {
  ModuleRegistry reg;
  reg.Add({"test.reading_sink", "", &Make<ReadingSink>});
  auto g = Graph::Build(ParseSchedule(R"(
schedule: t
inputs: [{name: sensor, type: roost.test.Reading}]
instances: [{name: s, module: test.reading_sink, rate_hz: 1000}]
connections: [{from: input.sensor, to: s.in}]
)",
                                      "t.yaml"),
                        reg);
  struct Obs : InputObserver {
    std::vector<std::string> seen;
    void OnInput(int64_t, int, const Channel&) override {}
    void OnInvalidInput(int64_t tick, int, const std::string& field) override {
      seen.push_back(std::to_string(tick) + " " + field);
    }
  } obs;
  InputBoundary b(g.get());
  b.AddObserver(&obs);
  Reading ok{1.0, {2.0f, 3.0f}};
  Reading bad{1.0, {2.0f, std::numeric_limits<float>::quiet_NaN()}};
  Reading inf{std::numeric_limits<double>::infinity(), {0.0f, 0.0f}};
  b.Deliver(0, 0, &ok);
  b.Deliver(7, 0, &bad);
  b.Deliver(9, 0, &inf);
  ASSERT_EQ(obs.seen.size(), 2u);
  EXPECT_EQ(obs.seen[0], "7 f[1]=nan");
  EXPECT_EQ(obs.seen[1], "9 x=inf");
  EXPECT_EQ(b.invalid()[0].count, 2);
  EXPECT_EQ(b.invalid()[0].first_tick, 7);
  EXPECT_EQ(b.InvalidSummary(), "input 'sensor': 2 non-finite sample(s), first at tick 7 (f[1]=nan)\n");
  // Delivered as it came: the stack's modules decide what a NaN means.
  EXPECT_TRUE(std::isinf(static_cast<const Reading*>(g->input_channel(0).data())->x));
}

// The vehicle's driver graph between the world and the stack (issue 21): a driver sees the
// world's value of the tick and the stack's of the tick before, and the stack sees the
// drivers' value of the tick.
constexpr const char* kDriverWorld = R"(
schedule: w
outputs: [{name: raw, from: src.out}]
instances: [{name: src, module: test.source, rate_hz: 1000}]
)";
std::string Drivers(int rate_hz) {
  const std::string r = std::to_string(rate_hz);
  return "schedule: d\ngroups: [{rate_hz: " + r + ", phase: 0}]\n" + R"(
inputs: [{name: raw, type: roost.test.Value}, {name: cmd, type: roost.test.Value}]
outputs: [{name: fix, from: drv.out}, {name: echo, from: echo.out}]
instances:
  - {name: drv, module: test.relay, rate_hz: )" + r + R"(}
  - {name: echo, module: test.relay, rate_hz: )" + r + R"(}
connections:
  - {from: input.raw, to: drv.in}
  - {from: input.cmd, to: echo.in}
)";
}
constexpr const char* kDriverStack = R"(
schedule: s
inputs: [{name: fix, type: roost.test.Value}, {name: echo, type: roost.test.Value}]
outputs: [{name: cmd, from: s.out}]
instances:
  - {name: s, module: test.relay, rate_hz: 1000}
  - {name: se, module: test.relay, rate_hz: 1000}
connections: [{from: input.fix, to: s.in}, {from: input.echo, to: se.in}]
)";

TEST_F(TraceTest, DriversStepAfterTheWorldAndBeforeTheStack) {
  auto world = Build(kDriverWorld);
  auto drivers = Build(Drivers(1000));
  auto stack = Build(kDriverStack);
  WorldSource src(world.get(), drivers.get(), *stack);
  System sys(stack.get(), &src);
  sys.AddSink(&src);
  RunLockstep(sys, 0, 3);
  const std::vector<std::string> tick2(trace_.end() - 5, trace_.end());
  EXPECT_EQ(tick2, (std::vector<std::string>{"src@2", "drv@2 saw 2", "echo@2 saw 1", "s@2 saw 2",
                                             "se@2 saw 2"}));
  // The stack's input is the world's count plus one (the driver), its output plus two.
  EXPECT_EQ(static_cast<const Value*>(stack->input_channel(0).data())->v, 4);
  EXPECT_EQ(static_cast<const Value*>(stack->output_channel(0).data())->v, 5);
}

TEST(DriverBindingTest, EveryStreamHasExactlyOneSource) {
  auto world = Build(kDriverWorld);
  auto stack = Build(kDriverStack);
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A driver input the world's output and the stack's output would both feed.
  auto both = Build(R"(
schedule: d
inputs: [{name: raw, type: roost.test.Value}, {name: cmd, type: roost.test.Value}]
outputs: [{name: fix, from: drv.out}]
instances:
  - {name: drv, module: test.relay, rate_hz: 1000}
  - {name: drv2, module: test.relay, rate_hz: 1000}
connections: [{from: input.raw, to: drv.in}, {from: input.cmd, to: drv2.in}]
)");
  auto world_cmd = Build(R"(
schedule: w
outputs: [{name: raw, from: src.out}, {name: cmd, from: src.out}, {name: echo, from: src.out}]
instances: [{name: src, module: test.source, rate_hz: 1000}]
)");
  EXPECT_NE(message([&] { WorldSource(world_cmd.get(), both.get(), *stack); }).find("driver input 'cmd': both stack schedule"),
            std::string::npos);
  // One no one feeds.
  auto orphan = Build(R"(
schedule: d
inputs: [{name: lidar, type: roost.test.Value}]
outputs: [{name: fix, from: drv.out}, {name: echo, from: drv.out}]
instances: [{name: drv, module: test.relay, rate_hz: 1000}]
connections: [{from: input.lidar, to: drv.in}]
)");
  EXPECT_NE(message([&] { WorldSource(world.get(), orphan.get(), *stack); }).find("driver input 'lidar': neither"),
            std::string::npos);
  // A stack input both the world and the drivers have.
  auto drivers = Build(Drivers(1000));
  EXPECT_NE(message([&] { WorldSource(world_cmd.get(), drivers.get(), *stack); }).find("both"), std::string::npos);
  // A stack input neither has.
  EXPECT_NE(message([&] { WorldSource(world.get(), nullptr, *stack); }).find("input 'fix': world schedule"),
            std::string::npos);
  EXPECT_EQ(message([&] { WorldSource(world.get(), drivers.get(), *stack); }), "no error");
}

// A stack input another source delivered at the tick (a ground station's kill switch over a
// HIL link): the driver's value of that tick comes one tick later, counted, never lost.
TEST(DriverBindingTest, AValueForAnInputTakenAtItsTickWaitsForTheNext) {
  auto drivers = Build(Drivers(200));
  auto stack = Build(kDriverStack);
  DriverBinding binding(drivers.get(), nullptr, *stack);
  ASSERT_EQ(binding.world_fed(), (std::vector<int>{0}));  // raw: the world's, cmd: the stack's
  EXPECT_TRUE(binding.Feeds(0));
  struct Upstream : InputSource {
    DriverBinding* b;
    void Produce(int64_t tick, InputBoundary& boundary) override {
      const Value raw{100 + tick, tick};
      b->drivers().WriteInput(0, &raw, tick);  // as a HIL link writes the world's values
      if (tick == 5) {
        const Value kill{-1, tick};
        boundary.Deliver(tick, 0, &kill);
      }
    }
  } up;
  up.b = &binding;
  DriverSource source(&binding, &up);
  struct Obs : InputObserver {
    std::vector<std::string> fix;
    void OnInput(int64_t tick, int stream, const Channel& c) override {
      if (stream == 0) fix.push_back(std::to_string(tick) + ":" + std::to_string(static_cast<const Value*>(c.data())->v));
    }
  } obs;
  System sys(stack.get(), &source);
  sys.AddSink(&source);
  sys.boundary().AddObserver(&obs);
  RunLockstep(sys, 0, 11);
  EXPECT_EQ(obs.fix, (std::vector<std::string>{"0:101", "5:-1", "6:106", "10:111"}));
  EXPECT_EQ(binding.deferred(), 1);
  EXPECT_EQ(binding.lost(), 0);
}

}  // namespace
}  // namespace roost
