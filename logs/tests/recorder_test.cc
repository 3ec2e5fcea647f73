// The recorder on a small seeded graph: every input and sink value is in the log with its tick,
// a ring too small for the load produces LogDrop records that account for every lost message,
// and the tick-side calls do not allocate.
#include "logs/recorder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "logs/log_file.h"
#include "runtime/testing/alloc_counter.h"
#include "runtime/wire.h"

namespace roost::logs {
namespace {

struct Sample {
  int64_t t_ns = 0;
  int32_t counts = 0;
  static constexpr std::string_view kTypeName = "roost.test.RecSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "counts", s.counts);
  }
};

class Doubler final : public Module {
 public:
  explicit Doubler(ModuleInit& init) {
    init.Declare("in", &in_);
    init.Declare("out", &out_);
  }
  void Step(const TickContext& ctx) override { out_.Write({ctx.t_ns, in_.Get().counts * 2}, ctx); }

 private:
  Input<Sample> in_;
  Output<Sample> out_;
};

// A "sortie counter": the value changes every 500 ticks (a file each with log.rotate_on).
class Counter final : public Module {
 public:
  explicit Counter(ModuleInit& init) { init.Declare("out", &out_); }
  void Step(const TickContext& ctx) override { out_.Write({ctx.t_ns, static_cast<int32_t>(ctx.tick / 500)}, ctx); }

 private:
  Output<Sample> out_;
};

// A seeded source standing in for the world.
struct Source final : InputSource {
  uint64_t x = 42;
  void Produce(int64_t tick, InputBoundary& b) override {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const Sample s{tick * 1'000'000, static_cast<int32_t>(x >> 48)};
    b.Deliver(tick, 0, &s);
  }
};

const ModuleRegistry& Registry() {
  static ModuleRegistry reg = [] {
    ModuleRegistry r;
    r.Add({"test.doubler", "", &Make<Doubler>});
    r.Add({"test.counter", "", &Make<Counter>});
    return r;
  }();
  return reg;
}

std::unique_ptr<Graph> Build() {
  return Graph::Build(ParseSchedule(R"(
schedule: rec
inputs: [{name: s, type: roost.test.RecSample}]
outputs: [{name: out, from: d.out}]
instances: [{name: d, module: test.doubler, rate_hz: 1000}]
connections: [{from: input.s, to: d.in}]
log:
  record: [{channel: d.out, every_ticks: 10}]
)",
                                    "rec.yaml"),
                      Registry());
}

// A graph, its seeded source and a started recorder.
struct Rig {
  std::unique_ptr<Graph> g = Build();
  Source src;
  System sys{g.get(), &src};
  RecorderOptions o;
  std::unique_ptr<Recorder> rec;
  Rig(const std::string& dir, size_t queue_bytes = 32 << 20, bool lossless = false) {
    o.dir = dir;
    o.queue_bytes = queue_bytes;
    o.lossless = lossless;
    rec = std::make_unique<Recorder>(sys, LogMeta{}, o);
    std::string err;
    EXPECT_TRUE(rec->Start(0, &err)) << err;
  }
};

std::string Dir(const std::string& n) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("roost_rec_" + std::to_string(::getpid()) + "_" + n);
  std::filesystem::remove_all(d);
  return d.string();
}

std::unique_ptr<Graph> BuildRotating(const std::string& extra_log = "") {
  return Graph::Build(ParseSchedule(R"(
schedule: rot
inputs: [{name: s, type: roost.test.RecSample}]
outputs: [{name: out, from: d.out}]
instances:
  - {name: d, module: test.doubler, rate_hz: 1000}
  - {name: c, module: test.counter, rate_hz: 1000}
connections: [{from: input.s, to: d.in}]
log:
  record: [{channel: d.out, every_ticks: 10}]
  rotate_on: c.out.counts
  keep_if: {field: c.out.counts, values: [3]}
)" + extra_log,
                                    "rot.yaml"),
                      Registry());
}

// The rotating graph, its source and a started recorder with options `o`.
struct RotatingRig {
  std::unique_ptr<Graph> g;
  Source src;
  System sys;
  std::unique_ptr<Recorder> rec;
  explicit RotatingRig(const RecorderOptions& o, const std::string& extra_log = "")
      : g(BuildRotating(extra_log)), sys(g.get(), &src), rec(std::make_unique<Recorder>(sys, LogMeta{}, o)) {
    std::string err;
    EXPECT_TRUE(rec->Start(0, &err)) << err;
  }
};

std::set<std::string> LogFilesIn(const std::string& dir) {
  std::set<std::string> s;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".mcap") s.insert(e.path().filename().string());
  }
  return s;
}

// A week of sorties must fit onboard: the newest files and every flagged one stay, the rest go,
// and the run index still lists them all.
TEST(RecorderTest, RetentionKeepsTheNewestAndEveryFlaggedFile) {
  RecorderOptions o;
  o.dir = Dir("retention");
  o.keep_files = 3;
  RotatingRig rig(o);
  RunLockstep(rig.sys, 0, 5000);  // files 0 … 9
  const RecorderStats st = rig.rec->Finish();
  std::string err;
  EXPECT_TRUE(st.error.empty()) << st.error;
  EXPECT_EQ(st.files, 10);
  EXPECT_EQ(st.files_deleted, 5);
  // counts = 3 from tick 1500; file 3 starts at the frame boundary after it (1550), so both
  // files that saw the value are flagged.
  const std::set<std::string> want = {"log-002.mcap", "log-003.mcap", "log-007.mcap", "log-008.mcap",
                                      "log-009.mcap"};
  EXPECT_EQ(LogFilesIn(o.dir), want);
  std::ifstream idx(o.dir + "/run_index.yaml");
  std::stringstream ss;
  ss << idx.rdbuf();
  EXPECT_NE(ss.str().find("log-000.mcap"), std::string::npos);
  EXPECT_NE(ss.str().find("deleted: true"), std::string::npos);
  EXPECT_NE(ss.str().find("kept: true"), std::string::npos);
  // A remaining file replays alone: it opens cleanly and starts with a snapshot.
  LogFile f;
  ASSERT_TRUE(f.Open(o.dir + "/log-008.mcap", &err)) << err;
  EXPECT_TRUE(f.report().clean);
}

TEST(RecorderTest, DiskBudgetDeletesTheOldestFirst) {
  RecorderOptions o;
  o.dir = Dir("budget");
  o.budget_bytes = 60'000;
  RotatingRig rig(o);
  RunLockstep(rig.sys, 0, 5000);
  const RecorderStats st = rig.rec->Finish();
  uint64_t bytes = 0;
  for (const auto& e : std::filesystem::directory_iterator(o.dir)) {
    if (e.path().extension() == ".mcap") bytes += std::filesystem::file_size(e.path());
  }
  EXPECT_LE(bytes, o.budget_bytes);
  EXPECT_GT(st.files_deleted, 0);
  EXPECT_TRUE(LogFilesIn(o.dir).count("log-009.mcap"));
  EXPECT_FALSE(LogFilesIn(o.dir).count("log-000.mcap"));
}

// A file also ends when it is rotate_every_s long: a long time between sorties (a night on the
// pad) is cut into files that retention can drop one by one.
TEST(RecorderTest, AFileEndsAfterRotateEverySeconds) {
  auto g = Graph::Build(ParseSchedule(R"(
schedule: rot_every
inputs: [{name: s, type: roost.test.RecSample}]
outputs: [{name: out, from: d.out}]
instances:
  - {name: d, module: test.doubler, rate_hz: 1000}
connections: [{from: input.s, to: d.in}]
log:
  record: [{channel: d.out, every_ticks: 100}]
  rotate_every_s: 60
)",
                                      "rot_every.yaml"),
                        Registry());
  Source src;
  System sys(g.get(), &src);
  RecorderOptions o;
  o.dir = Dir("rotate_every");
  Recorder rec(sys, LogMeta{}, o);
  std::string err;
  ASSERT_TRUE(rec.Start(0, &err)) << err;
  RunLockstep(sys, 0, 150'000);  // 150 s: files of 60, 60 and 30 s
  EXPECT_EQ(rec.Finish().files, 3);
  EXPECT_EQ(LogFilesIn(o.dir).size(), 3u);
}

// A budget smaller than one file still keeps the newest: a run never ends with no log at all.
TEST(RecorderTest, ABudgetBelowOneFileKeepsTheNewest) {
  RecorderOptions o;
  o.dir = Dir("tiny_budget");
  o.budget_bytes = 1;
  RotatingRig rig(o);
  RunLockstep(rig.sys, 0, 5000);
  const RecorderStats st = rig.rec->Finish();
  const auto left = LogFilesIn(o.dir);
  EXPECT_EQ(left.size(), 1u);
  EXPECT_TRUE(left.count("log-009.mcap"));
  EXPECT_EQ(st.files_deleted, 9);
}

// A full disk (injected) never stops the flight: every tick runs, the graph ends in the state an
// unrecorded run reaches, and the loss is counted and named.
TEST(RecorderTest, AFullDiskNeverStopsTheFlight) {
  RecorderOptions o;
  o.dir = Dir("full");
  o.mcap.fail_after_bytes = 3'000;  // past the header and schemas, inside the first chunk
  o.lossless = true;  // even the lockstep mode, which waits for the writer, must not stall
  RotatingRig rig(o);
  RunLockstep(rig.sys, 0, 5000);
  const RecorderStats st = rig.rec->Finish();
  EXPECT_NE(st.error.find("disk full"), std::string::npos) << st.error;
  EXPECT_GT(st.messages_lost_io, 0u);
  auto g2 = BuildRotating();
  Source src2;
  System sys2{g2.get(), &src2};
  RunLockstep(sys2, 0, 5000);
  EXPECT_EQ(rig.g->StateDigest(), g2->StateDigest());
}

TEST(RecorderTest, RecordsEveryInputAndSinkWithItsTick) {
  Rig rig(Dir("all"));
  RunLockstep(rig.sys, 0, 3000);
  const RecorderStats st = rig.rec->Finish();
  const RecorderOptions& o = rig.o;
  std::string err;
  EXPECT_EQ(st.dropped, 0);
  EXPECT_TRUE(st.error.empty()) << st.error;
  LogFile f;
  ASSERT_TRUE(f.Open(o.dir + "/log-000.mcap", &err)) << err;
  EXPECT_TRUE(f.report().clean);
  const uint16_t in = f.FindChannel("input", "s"), sink = f.FindChannel("sink", "out");
  const uint16_t out = f.FindChannel("output", "d.out"), dig = f.FindChannel("digest");
  int64_t n_in = 0, n_sink = 0, n_out = 0, n_dig = 0;
  for (const auto& m : f.messages()) {
    Sample s;
    if (m.channel_id == in) {
      ASSERT_TRUE(wire::Decode(f.data(m), &s));
      EXPECT_EQ(s.t_ns, m.tick * 1'000'000);
      ASSERT_EQ(m.tick, n_in);
      ++n_in;
    }
    n_sink += m.channel_id == sink;
    n_out += m.channel_id == out;
    n_dig += m.channel_id == dig;
  }
  EXPECT_EQ(n_in, 3000);
  EXPECT_EQ(n_sink, 3000);
  EXPECT_EQ(n_out, 300);
  EXPECT_EQ(n_dig, 60);
}

TEST(RecorderTest, FullQueueGivesDropRecordsNeverSilentGaps) {
  Rig rig(Dir("drops"), 4096);  // far too small for a burst of 20000 ticks
  RunLockstep(rig.sys, 0, 20000);
  const RecorderStats st = rig.rec->Finish();
  const RecorderOptions& o = rig.o;
  std::string err;
  ASSERT_GT(st.dropped, 0) << "the ring must have overflowed";
  LogFile f;
  ASSERT_TRUE(f.Open(o.dir + "/log-000.mcap", &err)) << err;
  const uint16_t drop = f.FindChannel("drop"), in = f.FindChannel("input", "s");
  uint64_t recorded_drops = 0, inputs = 0;
  for (const auto& m : f.messages()) {
    if (m.channel_id == drop) {
      LogDrop d;
      ASSERT_TRUE(wire::Decode(f.data(m), &d));
      recorded_drops += d.count;
      EXPECT_LE(d.first_tick, d.last_tick);
    }
    inputs += m.channel_id == in;
  }
  // Every lost message is accounted for, and inputs present + dropped = all inputs.
  EXPECT_EQ(static_cast<int64_t>(recorded_drops), st.dropped);
  uint64_t dropped_inputs = 0;
  for (const auto& m : f.messages()) {
    if (m.channel_id != drop) continue;
    LogDrop d;
    wire::Decode(f.data(m), &d);
    if (d.channel_id == in) dropped_inputs += d.count;
  }
  EXPECT_EQ(inputs + dropped_inputs, 20000u);
}

// Lockstep simulation: the same overflowing burst waits for the writer and loses nothing.
TEST(RecorderTest, LosslessModeWaitsForTheWriterInsteadOfDropping) {
  Rig rig(Dir("lossless"), 4096, /*lossless=*/true);
  RunLockstep(rig.sys, 0, 20000);
  const RecorderStats st = rig.rec->Finish();
  EXPECT_EQ(st.dropped, 0);
  std::string err;
  LogFile f;
  ASSERT_TRUE(f.Open(rig.o.dir + "/log-000.mcap", &err)) << err;
  const uint16_t drop = f.FindChannel("drop"), in = f.FindChannel("input", "s");
  uint64_t inputs = 0, drops = 0;
  for (const auto& m : f.messages()) {
    inputs += m.channel_id == in;
    drops += m.channel_id == drop;
  }
  EXPECT_EQ(drops, 0u);
  EXPECT_EQ(inputs, 20000u);
}

TEST(RecorderTest, TickPathDoesNotAllocate) {
  Rig rig(Dir("alloc"));
  RunLockstep(rig.sys, 0, 100);
  {
    testing::ScopedAllocCounter allocs;  // counts this (tick) thread only
    RunLockstep(rig.sys, 100, 9800);     // no snapshot falls in [100, 9900)
    EXPECT_EQ(allocs.count(), 0);
  }
  rig.rec->Finish();
}

}  // namespace
}  // namespace roost::logs
