// Record, then replay: bit-exact on the shipped SITL schedule; a changed parameter diverges at
// the right tick and module; replay from a snapshot; a truncated log replays its complete part;
// a log from another build warns; and a committed golden log replays to committed outputs.
#include "replay/replay.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/roost/system_setup.h"
#include "logs/log_file.h"
#include "logs/recorder.h"
#include "modules/registry.h"
#include "runtime/wire.h"

namespace roost {
namespace {

namespace fs = std::filesystem;

std::string Record(const std::string& name, int64_t ticks, uint64_t seed = 5) {
  // Per process: ctest runs each test case in its own process, two at a time.
  const std::string dir =
      (fs::temp_directory_path() / ("roost_replay_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  app::SimSystem s = app::BuildSimSystem("schedules/hover1d_stack.yaml", "", seed);
  logs::RecorderOptions o;
  o.dir = dir;
  o.world = s.world.get();  // ground truth recorded beside the inputs, never replayed
  logs::Recorder rec(*s.system, app::MakeLogMeta(s, seed, name), o);
  std::string err;
  EXPECT_TRUE(rec.Start(0, &err)) << err;
  RunLockstep(*s.system, 0, ticks);
  const logs::RecorderStats st = rec.Finish();
  EXPECT_EQ(st.dropped, 0);
  return dir;
}

std::vector<std::string> Files(const std::string& dir) {
  std::string err;
  auto f = replay::LogFilesOf(dir, &err);
  EXPECT_FALSE(f.empty()) << err;
  return f;
}

class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new std::string(Record("main", 60'000)); }
  static std::string* dir_;
};
std::string* ReplayTest::dir_ = nullptr;

TEST_F(ReplayTest, RecordThenReplayIsBitExactAcrossSortieFiles) {
  const auto files = Files(*dir_);
  EXPECT_GE(files.size(), 3u);  // one file per sortie
  const auto r = replay::Replay(files, AllModules(), {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.bit_exact) << r.Format();
  EXPECT_EQ(r.ticks, 60'000);
  EXPECT_EQ(r.inputs, 60'000 + 1'200);  // accelerometer 1 kHz + altimeter 20 Hz
  EXPECT_EQ(r.digests, 1'200);
  EXPECT_GT(r.values_compared, 12'000);
  // The world's truth is in the log, for evaluation.
  logs::LogFile f;
  std::string err;
  ASSERT_TRUE(f.Open(files[0], &err)) << err;
  const uint16_t truth = f.FindChannel("truth", "truth");
  ASSERT_NE(truth, 0);
  int64_t n = 0;
  for (const auto& m : f.messages()) n += m.channel_id == truth;
  EXPECT_EQ(n, (f.messages().back().tick - f.messages().front().tick + 1) / 10);  // 100 Hz
}

TEST_F(ReplayTest, ChangedParameterDivergesAtTheFirstAffectedTickAndModule) {
  const auto files = Files(*dir_);
  // The first tick the controller commands thrust: there a mass change must show.
  int64_t first_thrust_tick = -1;
  logs::LogFile f;
  std::string err;
  ASSERT_TRUE(f.Open(files[0], &err)) << err;
  const uint16_t sink = f.FindChannel("sink", "thrust");
  for (const auto& m : f.messages()) {
    if (m.channel_id != sink) continue;
    struct { int64_t t_ns; double thrust_n; } v{};
    std::string_view d = f.data(m);
    std::vector<wire::RawField> fields;
    ASSERT_TRUE(wire::SplitFields(d, &fields));
    for (const auto& x : fields) {
      if (x.number == 2) std::memcpy(&v.thrust_n, &x.varint, 8);
    }
    if (v.thrust_n > 0) {
      first_thrust_tick = m.tick;
      break;
    }
  }
  ASSERT_GT(first_thrust_tick, 0);
  replay::ReplayOptions o;
  o.sets = {"controller.mass_kg=1.7"};
  o.compare = {"controller.thrust", "estimator.estimate"};
  const auto r = replay::Replay(files, AllModules(), o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.bit_exact);
  EXPECT_EQ(r.first.tick, first_thrust_tick) << r.Format();
  EXPECT_EQ(r.first.module, "controller");
  EXPECT_EQ(r.first.channel, "controller.thrust");
  EXPECT_EQ(r.first.field, "thrust_n");
  ASSERT_EQ(r.summaries.size(), 2u);
  EXPECT_GT(r.summaries[0].differing, 0);   // controller.thrust
  EXPECT_EQ(r.summaries[1].differing, 0);   // the estimator does not see thrust: open loop
}

TEST_F(ReplayTest, BadSetIsRefusedWithTheKey) {
  replay::ReplayOptions o;
  o.sets = {"controller.kq=1"};
  const auto r = replay::Replay(Files(*dir_), AllModules(), o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("controller.params.kq: unknown parameter"), std::string::npos) << r.error;
}

TEST_F(ReplayTest, FromStartsAtTheNearestSnapshot) {
  replay::ReplayOptions o;
  o.from_s = 42.5;
  const auto r = replay::Replay(Files(*dir_), AllModules(), o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.bit_exact) << r.Format();
  EXPECT_LE(r.first_tick, 42'500);
  EXPECT_GT(r.first_tick, 30'000);
  EXPECT_EQ(r.first_tick + r.ticks, 60'000);
}

TEST_F(ReplayTest, TruncatedLogReplaysItsCompletePartAndSaysSo) {
  const auto files = Files(*dir_);
  std::ifstream in(files[0], std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  const std::string cut =
      (fs::temp_directory_path() / ("roost_replay_cut_" + std::to_string(::getpid()) + ".mcap")).string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 6 / 10);
  const auto r = replay::Replay({cut}, AllModules(), {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.bit_exact) << r.Format();
  EXPECT_GT(r.ticks, 1000);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("truncated"), std::string::npos) << r.warnings[0];
}

TEST_F(ReplayTest, LogFromAnotherBuildWarnsAndStillReportsHonestly) {
  // Rewrite the first file with a foreign build identity in its metadata.
  const auto files = Files(*dir_);
  logs::LogFile f;
  std::string err;
  ASSERT_TRUE(f.Open(files[0], &err)) << err;
  const std::string out =
      (fs::temp_directory_path() / ("roost_replay_foreign_" + std::to_string(::getpid()) + ".mcap")).string();
  logs::McapWriter w;
  ASSERT_TRUE(w.Open(out, &err));
  for (const auto& [id, s] : f.mcap().schemas()) w.AddSchema(s.name, s.encoding, s.data);
  for (const auto& [id, c] : f.mcap().channels()) w.AddChannel(c.schema_id, c.topic, c.message_encoding, c.metadata);
  const uint16_t meta = f.FindChannel("meta");
  logs::McapReader raw;
  ASSERT_TRUE(raw.Open(files[0], &err)) << err;
  raw.Scan([&](const logs::McapMessage& m) {  // the records as stored (batches stay batches)
    std::string d(m.data);
    if (m.channel_id == meta) {
      logs::LogMeta lm = f.meta();
      lm.git_hash = "0123456789ab";
      lm.compiler = "some other compiler";
      d = wire::Encode(lm);
    }
    w.WriteMessage(m.channel_id, m.sequence, m.log_time, m.publish_time, d.data(), d.size());
  });
  ASSERT_TRUE(w.Close(&err));
  const auto r = replay::Replay({out}, AllModules(), {});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("another build"), std::string::npos) << r.warnings[0];
  EXPECT_TRUE(r.bit_exact);  // same code in fact: it says so rather than guessing
}

// Golden change indicator: a committed 6 s input log replays to committed outputs. A numerical
// change anywhere in the stack changes tests/golden/hover1d_6s.txt, visibly, in review.
// Regenerate: ROOST_UPDATE_GOLDEN=1 ctest -R Golden (after re-recording, see the README there).
TEST(ReplayGoldenTest, CommittedLogReplaysToCommittedOutputs) {
  const std::string log = "tests/golden/hover1d_6s.mcap";
  const std::string golden = "tests/golden/hover1d_6s.txt";
  std::ostringstream out;
  Digester chain;
  replay::ReplayOptions o;
  o.on_tick = [&](int64_t tick, const Graph& g) {
    chain.Add(tick);
    chain.Add(g.TickDigest());
    if (tick % 500 == 499) {
      for (size_t i = 0; i < g.channel_count(); ++i) {
        const std::string& n = g.channel_names()[i];
        if (n == "estimator.estimate" || n == "controller.thrust" || n == "sequencer.setpoint") {
          out << tick << " " << n << " " << g.channel(i).type().to_text(g.channel(i).data()) << "\n";
        }
      }
    }
  };
  const auto r = replay::Replay({log}, AllModules(), o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.bit_exact) << r.Format();
  char d[32];
  std::snprintf(d, sizeof d, "%016llx", static_cast<unsigned long long>(chain.Finish()));
  const std::string text = "replayed output digest chain " + std::string(d) + "\n" + out.str();
  if (std::getenv("ROOST_UPDATE_GOLDEN")) {
    std::ofstream(golden) << text;
    GTEST_SKIP() << "golden rewritten: " << golden;
  }
  std::ifstream in(golden);
  std::stringstream want;
  want << in.rdbuf();
  EXPECT_EQ(text, want.str()) << "outputs changed: review, then ROOST_UPDATE_GOLDEN=1";
}

}  // namespace
}  // namespace roost
