// MCAP writer and reader: round trip, summary, and crash safety — a file cut at thousands of
// offsets and files with flipped bytes never crash the reader, never yield wrong messages, and
// recover to valid files holding every complete chunk.
#include "logs/mcap.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace roost::logs {
namespace {

struct Msg {
  uint16_t ch;
  uint64_t t;
  std::string data;
  bool operator==(const Msg&) const = default;
};

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("roost_mcap_" + std::to_string(::getpid()) + "_" + name)).string();
}

// 12 chunks of 0.1 s, two channels, metadata between.
std::vector<Msg> WriteSample(const std::string& path) {
  McapWriterOptions o;
  o.chunk_duration_ns = 100'000'000;
  McapWriter w(o);
  std::string err;
  EXPECT_TRUE(w.Open(path, &err)) << err;
  const uint16_t s = w.AddSchema("roost.test.X", "protobuf", std::string("\x0a\x03" "abc", 5));
  const uint16_t a = w.AddChannel(s, "/a", "protobuf", {{"roost.kind", "input"}});
  const uint16_t b = w.AddChannel(s, "/b", "protobuf", {});
  std::vector<Msg> msgs;
  for (int i = 0; i < 1200; ++i) {
    const uint64_t t = static_cast<uint64_t>(i) * 1'000'000;
    Msg m{static_cast<uint16_t>(i % 5 == 0 ? b : a), t, "payload-" + std::to_string(i * 7919 % 1000)};
    w.WriteMessage(m.ch, i, t, t, m.data.data(), m.data.size());
    msgs.push_back(m);
    if (i == 600) w.AddMetadata("mid", {{"k", "v"}});
  }
  EXPECT_TRUE(w.Close(&err)) << err;
  return msgs;
}

std::vector<Msg> ReadAll(McapReader& r, McapScanReport* rep) {
  std::vector<Msg> out;
  *rep = r.Scan([&](const McapMessage& m) {
    out.push_back({m.channel_id, m.log_time, std::string(m.data)});
  });
  return out;
}

std::string Slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(McapTest, RoundTripWithValidSummary) {
  const std::string path = TempPath("roundtrip.mcap");
  const auto msgs = WriteSample(path);
  McapReader r;
  std::string err;
  ASSERT_TRUE(r.Open(path, &err)) << err;
  McapScanReport rep;
  EXPECT_EQ(ReadAll(r, &rep), msgs);
  EXPECT_TRUE(rep.clean) << (rep.problems.empty() ? "" : rep.problems[0]);
  EXPECT_EQ(rep.chunks, 13u);  // 12 by time, one more: metadata closes the open chunk
  EXPECT_EQ(r.channels().size(), 2u);
  EXPECT_EQ(r.channels().at(1).metadata.at("roost.kind"), "input");
  ASSERT_EQ(r.metadata().size(), 1u);
  McapStatistics st;
  ASSERT_TRUE(r.ReadStatistics(&st, &err)) << err;
  EXPECT_EQ(st.message_count, 1200u);
  EXPECT_EQ(st.chunk_count, 13u);
  EXPECT_EQ(st.channel_message_counts.at(2), 240u);
  EXPECT_EQ(st.end_time, 1199'000'000u);
}

TEST(McapTest, CutAtThousandsOfOffsetsRecoversEveryCompleteChunk) {
  const std::string path = TempPath("cut_src.mcap");
  const auto msgs = WriteSample(path);
  const std::string bytes = Slurp(path);
  const std::string cut = TempPath("cut.mcap"), rec = TempPath("cut_rec.mcap");
  size_t last_count = 0;
  int checked = 0;
  // Every byte of the first 2 KiB (headers, schemas, first chunk), then a stride across the rest.
  for (size_t n = 0; n <= bytes.size(); n += (n < 2048 ? 1 : 37)) {
    McapReader r;
    std::string err;
    const bool opened = r.OpenBytes(bytes.substr(0, n), &err);
    if (n < 8) {
      EXPECT_FALSE(opened);
      continue;
    }
    ASSERT_TRUE(opened) << n;
    McapScanReport rep;
    const auto got = ReadAll(r, &rep);
    // A prefix of what was written, growing with the cut, never a wrong message.
    ASSERT_LE(got.size(), msgs.size());
    ASSERT_TRUE(std::equal(got.begin(), got.end(), msgs.begin())) << "cut at " << n;
    ASSERT_GE(got.size(), last_count) << n;
    last_count = got.size();
    if (n < bytes.size()) {
      ASSERT_FALSE(rep.clean) << n;
      ASSERT_FALSE(rep.problems.empty()) << n;
      EXPECT_NE(rep.problems[0].find("offset"), std::string::npos) << rep.problems[0];
    }
    // Lost at most one chunk (100 messages) plus what was never flushed.
    if (n > bytes.size() / 2) {
      ASSERT_GE(got.size() + 100, msgs.size() * (n - 2048) / bytes.size());
    }
    if (checked++ % 25 == 0) {
      std::ofstream(cut, std::ios::binary) << bytes.substr(0, n);
      const McapScanReport rr = RecoverMcap(cut, rec, &err);
      McapReader back;
      ASSERT_TRUE(back.Open(rec, &err)) << err;
      McapScanReport brep;
      EXPECT_EQ(ReadAll(back, &brep), got) << n;
      EXPECT_TRUE(brep.clean) << n << ": " << (brep.problems.empty() ? "" : brep.problems[0]);
    }
  }
  EXPECT_EQ(last_count, msgs.size());
  EXPECT_GT(checked, 1000);
}

TEST(McapTest, FlippedBytesAreCaughtNeverDeliveredAsData) {
  const std::string path = TempPath("flip_src.mcap");
  const auto msgs = WriteSample(path);
  const std::string bytes = Slurp(path);
  int caught = 0, total = 0;
  for (size_t pos = 8; pos < bytes.size(); pos += 53) {
    std::string damaged = bytes;
    damaged[pos] = static_cast<char>(damaged[pos] ^ 0x5a);
    McapReader r;
    std::string err;
    ASSERT_TRUE(r.OpenBytes(damaged, &err));
    McapScanReport rep;
    const auto got = ReadAll(r, &rep);
    ++total;
    if (!rep.clean) ++caught;
    // Whatever is delivered is exactly what was written (chunk CRCs and zstd checks): the
    // only bytes that may change undetected are in uncompressed record fields we do not
    // deliver (message index, chunk index times) -- and those make the summary CRC fail.
    for (size_t i = 0; i < got.size() && i < msgs.size(); ++i) {
      if (got[i].ch == msgs[i].ch && got[i].t == msgs[i].t) {
        ASSERT_EQ(got[i].data, msgs[i].data) << pos;
      }
    }
  }
  EXPECT_EQ(caught, total) << "every flip must be reported";
}

TEST(McapTest, GarbageNeverCrashes) {
  std::string junk(std::string(kMcapMagic, 8));
  uint64_t x = 12345;
  for (int i = 0; i < 20000; ++i) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    junk.push_back(static_cast<char>(x >> 56));
  }
  McapReader r;
  std::string err;
  ASSERT_TRUE(r.OpenBytes(junk, &err));
  McapScanReport rep;
  ReadAll(r, &rep);
  EXPECT_FALSE(rep.clean);
  McapReader bad;
  EXPECT_FALSE(bad.OpenBytes("not an mcap file", &err));
  EXPECT_NE(err.find("bad magic"), std::string::npos);
}

}  // namespace
}  // namespace roost::logs
