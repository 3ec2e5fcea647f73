// Logical execution time: when a LET job's inputs are latched and its outputs seen, equality
// across executors (inline, one and two worker threads), snapshots with jobs in flight, the
// validator's LET rules, and real-time lateness recorded as events that replay reproduces.
#include <array>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "runtime/config_error.h"
#include "runtime/graph.h"
#include "runtime/testing/alloc_counter.h"

namespace roost {
namespace {

struct Value {
  int64_t v = 0;
  int64_t tick = -1;
  static constexpr std::string_view kTypeName = "roost.test.LetValue";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "v", s.v);
    v(2, "tick", s.tick);
  }
};

struct Acc {
  int64_t n = 0;
  uint64_t h = 0;
  static constexpr std::string_view kTypeName = "roost.test.LetAcc";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "n", s.n);
    v(2, "h", s.h);
  }
};

class Source final : public StatefulModule<Acc> {
 public:
  explicit Source(ModuleInit& init) { init.Declare("out", &out_); }
  void Step(const TickContext& ctx) override { out_.Write({++state_.n, ctx.tick}, ctx); }

 private:
  Output<Value> out_;
};

// Closed by a test around a job's deadline so that the job is late whatever the machine's load
// (burning a fixed wall time was not: on two loaded cores the tick thread's own 1 ms sleeps
// stretched past the job, and it came in on time).
std::atomic<bool> g_gate_closed{false};

struct WorkParams {
  int32_t spin_us = 0;  // wall time burnt per step (tests only: makes a worker late)
  bool wait_gate = false;  // also spin while g_gate_closed
  static constexpr std::string_view kTypeName = "roost.test.WorkParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "spin_us", s.spin_us, {.min = 0, .max = 1e6});
    v(2, "wait_gate", s.wait_gate);
  }
};

// Mixes what it read and the tick into its state; emits the mix and the tick it read.
class Work final : public StatefulModule<Acc> {
 public:
  explicit Work(ModuleInit& init) : p_(init.Params<WorkParams>()) {
    init.Declare("in", &in_);
    init.Declare("out", &out_);
  }
  void Step(const TickContext& ctx) override {
    if (p_.spin_us > 0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(p_.spin_us);
      while (std::chrono::steady_clock::now() < until) {
      }
    }
    // Bounded: a gated job that the tick thread itself ends up running (a worker that did not
    // start it before its next release, on an overloaded machine) would otherwise wait for a
    // gate only that thread opens, and hang the suite instead of failing the test's counts.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (p_.wait_gate && g_gate_closed.load(std::memory_order_acquire) &&
           std::chrono::steady_clock::now() < give_up) {
    }
    ++state_.n;
    state_.h = state_.h * 1099511628211ULL + static_cast<uint64_t>(in_.Get().v * 31 + in_.Get().tick);
    out_.Write({static_cast<int64_t>(state_.h % 1000003), in_.Get().tick}, ctx);
  }

 private:
  WorkParams p_;
  Input<Value> in_;
  Output<Value> out_;
};

// Records, per tick, what it sees on `in`.
std::vector<std::pair<int64_t, Value>>* g_seen = nullptr;
class Probe final : public StatefulModule<Acc> {
 public:
  explicit Probe(ModuleInit& init) { init.Declare("in", &in_); }
  void Step(const TickContext& ctx) override {
    if (in_.seq() != last_) {
      last_ = in_.seq();
      if (g_seen) g_seen->push_back({ctx.tick, in_.Get()});
    }
    state_.h = state_.h * 31 + static_cast<uint64_t>(in_.Get().v);
  }

 private:
  int64_t last_ = 0;
  Input<Value> in_;
};

const ModuleRegistry& Registry() {
  static const ModuleRegistry r = [] {
    ModuleRegistry m;
    m.Add({"test.source", "", &Make<Source>});
    m.Add({"test.work", "", &Make<Work>});
    m.Add({"test.probe", "", &Make<Probe>});
    return m;
  }();
  return r;
}

std::unique_ptr<Graph> Build(const std::string& yaml, LetExecutor* let = nullptr) {
  return Graph::Build(ParseSchedule(yaml, "let.yaml"), Registry(), 0, nullptr, let);
}

// Source at 1 kHz, a 20 Hz LET job reading it, a 1 kHz probe of the job's output, a 20 Hz
// inline job reading the LET output as well, and a LET group at 200 Hz of two chained members.
const char* kPipeline = R"(
schedule: let
groups:
  - {rate_hz: 1000, phase: 0}
  - {rate_hz: 200, phase: 1, execution: let, deadline_ticks: 3}
  - {rate_hz: 20, phase: 4}
instances:
  - {name: src, module: test.source, rate_hz: 1000}
  - {name: probe, module: test.probe, rate_hz: 1000}
  - {name: g1, module: test.work, rate_hz: 200}
  - {name: g2, module: test.work, rate_hz: 200}
  - {name: vision, module: test.work, rate_hz: 20, execution: let, deadline_ticks: 25}
  - {name: after, module: test.work, rate_hz: 20}
  - {name: gprobe, module: test.probe, rate_hz: 1000}
connections:
  - {from: src.out, to: vision.in}
  - {from: vision.out, to: probe.in}
  - {from: vision.out, to: after.in}
  - {from: src.out, to: g1.in}
  - {from: g1.out, to: g2.in}
  - {from: g2.out, to: gprobe.in}
)";

uint64_t RunChain(Graph& g, int64_t from, int64_t to, uint64_t chain = 0) {
  for (int64_t t = from; t < to; ++t) {
    g.BeginTick(t);
    g.Step(t);
    chain = chain * 1000003u ^ g.TickDigest();
  }
  return chain;
}

TEST(LetTest, OutputsAppearAtReleasePlusDeadlineFromInputsLatchedAtRelease) {
  std::vector<std::pair<int64_t, Value>> seen;
  g_seen = &seen;
  auto g = Build(kPipeline);
  RunChain(*g, 0, 200);
  g_seen = nullptr;
  // probe (1 kHz) and gprobe both record; keep vision's: it publishes at 4+25, 54+25, ...
  std::vector<int64_t> vision_ticks;
  for (const auto& [tick, v] : seen) {
    if (v.tick % 50 != 4) continue;
    vision_ticks.push_back(tick);
    EXPECT_EQ(tick, v.tick + 25);
  }
  EXPECT_EQ(vision_ticks, (std::vector<int64_t>{29, 79, 129, 179}));
  // The group job: released at 1, 6, 11, ... published 3 ticks later; g2 read g1 of the same
  // release (within a job members read each other in call order).
  int group = 0;
  for (const auto& [tick, v] : seen) {
    if (v.tick % 5 == 1 && v.tick % 50 != 4) {
      EXPECT_EQ(tick, v.tick + 3);
      ++group;
    }
  }
  EXPECT_GE(group, 30);
}

TEST(LetTest, DigestsAreEqualAcrossThreadCounts) {
  uint64_t reference = 0;
  uint64_t state = 0;
  for (int threads : {0, 1, 2}) {
    LetExecutor ex(threads);
    auto g = Build(kPipeline, &ex);
    const uint64_t chain = RunChain(*g, 0, 3000);
    if (threads == 0) {
      reference = chain;
      state = g->StateDigest();
    } else {
      EXPECT_EQ(chain, reference) << threads << " threads";
      EXPECT_EQ(g->StateDigest(), state) << threads << " threads";
    }
  }
  EXPECT_NE(reference, 0u);
}

// The lockstep placement (jobs inline when cheap, idle workers spinning, the tick thread running
// other queued jobs while it waits) moves only where jobs run; the digests stay the reference's.
// Under ThreadSanitizer this is also the test of the tick thread claiming from the ring.
TEST(LetTest, LockstepPlacementKeepsTheDigests) {
  LetExecutor ref_ex(0);
  auto ref = Build(kPipeline, &ref_ex);
  const uint64_t reference = RunChain(*ref, 0, 3000);
  for (int threads : {1, 2}) {
    LetExecutor ex(threads);
    ex.set_idle_spin_ns(200'000);
    ex.set_help_while_waiting(true);
    ex.set_min_job_ns(20'000);  // long enough for the tick thread to reach deadlines while jobs run
    auto g = Build(kPipeline, &ex);
    EXPECT_EQ(RunChain(*g, 0, 3000), reference) << threads << " threads";
    EXPECT_EQ(g->StateDigest(), ref->StateDigest()) << threads << " threads";
    const LetExecutor::Stats st = ex.stats();
    EXPECT_GT(st.waits, 0) << threads << " threads";
  }
}

TEST(LetTest, SnapshotWithJobsInFlightRestoresAcrossExecutors) {
  auto ref = Build(kPipeline);
  const uint64_t whole = RunChain(*ref, 0, 1000);
  for (int64_t cut : {10, 30, 55, 502}) {  // vision in flight at 10, 30(no), 55, 502; group at some
    LetExecutor two(2);
    auto a = Build(kPipeline, &two);
    uint64_t chain = RunChain(*a, 0, cut);
    const GraphSnapshot snap = a->Snapshot(cut);
    auto b = Build(kPipeline);  // inline
    std::string err;
    ASSERT_TRUE(b->Restore(snap, &err)) << err;
    EXPECT_EQ(RunChain(*b, cut, 1000, chain), whole) << "cut at " << cut;
  }
}

// A job's parts (runtime/parts.h) each run exactly once, whichever threads run them, and what
// they wrote is visible to the job when RunParts returns; two jobs splitting at once each get
// all of their parts (one of them in order on its own thread). Under ThreadSanitizer this is the
// test of the parts region's hand-off.
struct PartsJob {
  const LetExecutor* ex = nullptr;
  std::array<std::atomic<int>, 16> runs{};
  std::array<uint64_t, 16> out{};
  uint64_t sum = 0;
  int round = 0;
  static void Part(void* self, int k) {
    auto* j = static_cast<PartsJob*>(self);
    j->runs[static_cast<size_t>(k)].fetch_add(1, std::memory_order_relaxed);
    uint64_t h = static_cast<uint64_t>(j->round) * 1000003u + static_cast<uint64_t>(k);
    for (int i = 0; i < 2000; ++i) h = h * 6364136223846793005ULL + 1442695040888963407ULL;
    j->out[static_cast<size_t>(k)] = h;
  }
  static void Run(void* self) {
    auto* j = static_cast<PartsJob*>(self);
    ++j->round;
    RunParts(j->ex, 16, &PartsJob::Part, j);
    for (uint64_t v : j->out) j->sum ^= v;
  }
};

TEST(LetTest, PartsOfAJobRunOnceEachOnAnyThread) {
  auto reference = [] {
    PartsJob j;  // no runner: in order
    for (int r = 0; r < 200; ++r) PartsJob::Run(&j);
    return j.sum;
  }();
  for (int threads : {0, 1, 2}) {
    LetExecutor ex(threads);
    ex.set_idle_spin_ns(500'000);
    ex.set_help_while_waiting(true);
    PartsJob a, b;
    a.ex = b.ex = &ex;
    const int ia = ex.Register(&PartsJob::Run, &a), ib = ex.Register(&PartsJob::Run, &b);
    for (int r = 0; r < 200; ++r) {
      ex.Release(ia);
      ex.Release(ib);
      ex.Wait(ia);
      ex.Wait(ib);
    }
    for (const PartsJob* j : {&a, &b}) {
      EXPECT_EQ(j->sum, reference) << threads << " threads";
      for (const auto& n : j->runs) EXPECT_EQ(n.load(), 200) << threads << " threads";
    }
  }
}

TEST(LetTest, ReleaseAndPublishDoNotAllocate) {
  LetExecutor two(2);
  auto g = Build(kPipeline, &two);
  RunChain(*g, 0, 100);
  testing::ScopedAllocCounter allocs;
  RunChain(*g, 100, 2100);
  EXPECT_EQ(allocs.count(), 0);
}

std::string Expect(const std::string& yaml) {
  try {
    Build(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LetTest, ValidatorChecksDeclarations) {
  const std::string head = "schedule: v\ngroups: [{rate_hz: 1000}, {rate_hz: 60, phase: 3}, {rate_hz: 20, phase: 4}]\n";
  EXPECT_NE(Expect(head + "instances:\n  - {name: a, module: test.source, rate_hz: 20, execution: let, deadline_ticks: 0}\n")
                .find("let.yaml:4: instances[0] 'a': deadline_ticks 0 outside [1, 50]"),
            std::string::npos);
  EXPECT_NE(Expect(head + "instances:\n  - {name: a, module: test.source, rate_hz: 60, execution: let, deadline_ticks: 17}\n")
                .find("deadline_ticks 17 outside [1, 16]"),
            std::string::npos);
  EXPECT_NE(Expect(head + "instances:\n  - {name: a, module: test.source, rate_hz: 20, deadline_ticks: 5}\n")
                .find("deadline_ticks needs 'execution: let'"),
            std::string::npos);
  EXPECT_NE(Expect(head + "instances:\n  - {name: a, module: test.source, rate_hz: 20, execution: later}\n")
                .find("execution must be 'inline' or 'let'"),
            std::string::npos);
  EXPECT_NE(Expect("schedule: v\ngroups: [{rate_hz: 20, execution: let}]\ninstances:\n"
                   "  - {name: a, module: test.source, rate_hz: 20, execution: let}\n")
                .find("instance 'a': execution: let inside the 20 Hz group"),
            std::string::npos);
  EXPECT_NE(Expect("schedule: v\ngroups: [{rate_hz: 20, execution: let}]\ninstances:\n"
                   "  - {name: s, module: test.source, rate_hz: 20}\n  - {name: a, module: test.work, rate_hz: 20}\n"
                   "connections:\n  - {from: s.out, to: a.in, delay: 1}\n")
                .find("'delay: 1' between two members of the LET job 'group 20 Hz'"),
            std::string::npos);
  // A cycle through a LET job needs no declared delay, and a consumer may run before its LET
  // producer in the call order: the value is the one published at release + deadline.
  EXPECT_EQ(Expect(head + "instances:\n  - {name: a, module: test.work, rate_hz: 20}\n"
                          "  - {name: b, module: test.work, rate_hz: 20, execution: let}\n"
                          "connections:\n  - {from: a.out, to: b.in}\n  - {from: b.out, to: a.in}\n"),
            "");
  // Without LET the same cycle is rejected.
  EXPECT_NE(Expect(head + "instances:\n  - {name: a, module: test.work, rate_hz: 20}\n"
                          "  - {name: b, module: test.work, rate_hz: 20}\n"
                          "connections:\n  - {from: a.out, to: b.in}\n  - {from: b.out, to: a.in}\n")
                .find("undeclared cycle"),
            std::string::npos);
}

const char* kSlow = R"(
schedule: slow
groups: [{rate_hz: 1000}, {rate_hz: 20, phase: 4}]
instances:
  - {name: src, module: test.source, rate_hz: 1000}
  - {name: probe, module: test.probe, rate_hz: 1000}
  - name: vision
    module: test.work
    rate_hz: 20
    execution: let
    deadline_ticks: 2
    params: {spin_us: 100, wait_gate: true}
connections:
  - {from: src.out, to: vision.in}
  - {from: vision.out, to: probe.in}
)";

// Real time: a job late at its deadline is published at the first tick after it finished, the
// graph says so in two events, and a replay that applies them publishes at the same ticks.
TEST(LetTest, LateJobsInRealTimeAreEventsThatReplayReproduces) {
  LetExecutor one(1);
  auto rt = Build(kSlow, &one);
  rt->set_let_lateness(LetLateness::kDefer);
  std::vector<LetEvent> events;
  uint64_t chain = 0;
  for (int64_t t = 0; t < 400; ++t) {
    // Each release (t = 4 mod 50) runs behind a closed gate until two ticks past its deadline.
    if (t % 50 == 4) g_gate_closed.store(true, std::memory_order_release);
    if (t % 50 == 8) g_gate_closed.store(false, std::memory_order_release);
    rt->BeginTick(t);
    rt->Step(t);
    chain = chain * 1000003u ^ rt->TickDigest();
    for (const LetEvent& e : rt->let_events()) events.push_back(e);
    // Ticks paced at about 1 ms of wall time, as the real-time executor paces them.
    std::this_thread::sleep_for(std::chrono::microseconds(1000));
  }
  g_gate_closed.store(false, std::memory_order_release);
  ASSERT_EQ(rt->let_stats().late, 8);  // every release
  ASSERT_EQ(events.size(), 2 * static_cast<size_t>(rt->let_stats().late));
  for (size_t i = 0; i < events.size(); i += 2) {
    EXPECT_FALSE(events[i].published);
    EXPECT_EQ(events[i].tick, events[i].release_tick + 2);
    EXPECT_TRUE(events[i + 1].published);
    EXPECT_GT(events[i + 1].tick, events[i].tick);
  }
  auto replay = Build(kSlow);  // inline, waiting policy: the events alone make it late
  size_t next = 0;
  uint64_t again = 0;
  for (int64_t t = 0; t < 400; ++t) {
    replay->BeginTick(t);
    while (next < events.size() && events[next].tick == t) {
      ASSERT_TRUE(replay->ApplyLetEvent(events[next])) << "event at " << t;
      ++next;
    }
    replay->Step(t);
    again = again * 1000003u ^ replay->TickDigest();
  }
  EXPECT_EQ(again, chain);
  // Without the events the replay publishes on time and differs.
  auto on_time = Build(kSlow);
  EXPECT_NE(RunChain(*on_time, 0, 400), chain);
}

// A job that throws on a worker (a module breaking the no-throw rule) is counted and finishes;
// it does not take the process down or leave the tick thread waiting for ever.
TEST(LetTest, AJobThatThrowsOnAWorkerIsCountedAndFinishes) {
  LetExecutor ex(1);
  int runs = 0;
  const int id = ex.Register(
      [](void* arg) {
        ++*static_cast<int*>(arg);
        throw std::runtime_error("module threw");
      },
      &runs);
  ex.Release(id);
  ex.Wait(id);
  EXPECT_TRUE(ex.Done(id));
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(ex.stats().exceptions, 1);
}

// Shutting down right after a job finished: a worker back from that job, past its stop check
// but not yet at the ring, must not take the destructor's wake-up for released work. (It once
// did: it walked 2^31 stale ring entries, then slept on a head that never moved again, and the
// destructor's join hung; seen about once in 15 runs of this file under ASan.)
TEST(LetTest, DestroyingRightAfterAJobNeverStrandsAWorker) {
  for (int round = 0; round < 3000; ++round) {
    LetExecutor ex(2);
    int runs = 0;
    const int id = ex.Register([](void* arg) { ++*static_cast<int*>(arg); }, &runs);
    ex.Release(id);
    ex.Wait(id);
    ASSERT_EQ(runs, 1) << "round " << round;
  }
}

}  // namespace
}  // namespace roost
