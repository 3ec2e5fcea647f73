// The link's frame: round trip, authentication (no key, wrong key, every byte tampered),
// replay and counter rollback, resynchronisation after garbage, and a seeded random-frame fuzz
// of the parser (the libFuzzer target, link_frame_fuzz, runs the same property unbounded).
#include <random>

#include <gtest/gtest.h>

#include "modules/link/core/frame.h"

namespace roost::link {
namespace {

Key MakeKey(uint8_t seed) {
  Key k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(seed * 31 + i * 7);
  return k;
}

std::vector<Frame> ParseAll(FrameParser* p, std::vector<std::string>* why = nullptr) {
  std::vector<Frame> out;
  Frame f;
  std::string w;
  for (;;) {
    const auto r = p->Next(&f, &w);
    if (r == FrameParser::Result::kNeedMore) return out;
    if (r == FrameParser::Result::kFrame) out.push_back(f);
    if (r == FrameParser::Result::kRejected && why) why->push_back(w);
  }
}

TEST(LinkFrame, RoundTripsEveryTypeAndPayloadSize) {
  const Key key = MakeKey(1);
  ReplayGuard guard;
  FrameParser p(key, &guard);
  uint64_t counter = 10;
  for (uint8_t t = 1; t <= 7; ++t) {
    for (size_t n : {0, 1, 19, 20, 52, 4096}) {
      Frame f{static_cast<FrameType>(t), 42, ++counter, std::string(n, static_cast<char>('a' + t))};
      p.Feed(EncodeFrame(f, key));
      const auto got = ParseAll(&p);
      ASSERT_EQ(got.size(), 1u);
      EXPECT_EQ(got[0].type, f.type);
      EXPECT_EQ(got[0].sender, 42u);
      EXPECT_EQ(got[0].counter, counter);
      EXPECT_EQ(got[0].payload, f.payload);
    }
  }
  EXPECT_EQ(p.counters().frames, 42u);
  EXPECT_EQ(p.counters().bad_tag + p.counters().malformed + p.counters().replayed, 0u);
}

TEST(LinkFrame, ByteByByteDeliveryGivesTheSameFrames) {
  const Key key = MakeKey(2);
  std::string stream;
  for (uint64_t c = 1; c <= 5; ++c) stream += EncodeFrame({FrameType::kRecord, 7, c, std::string(100, 'x')}, key);
  ReplayGuard guard;
  FrameParser p(key, &guard);
  size_t frames = 0;
  for (char ch : stream) {
    p.Feed(std::string_view(&ch, 1));
    frames += ParseAll(&p).size();
  }
  EXPECT_EQ(frames, 5u);
  EXPECT_EQ(p.buffered(), 0u);
}

TEST(LinkFrame, WrongKeyOrNoKeyIsRejectedAndCounted) {
  const std::string frame = EncodeFrame({FrameType::kMissionEnd, 1, 5, "end"}, MakeKey(3));
  ReplayGuard guard;
  FrameParser wrong(MakeKey(4), &guard);
  wrong.Feed(frame);
  std::vector<std::string> why;
  EXPECT_TRUE(ParseAll(&wrong, &why).empty());
  EXPECT_EQ(wrong.counters().bad_tag, 1u);
  ASSERT_FALSE(why.empty());
  EXPECT_EQ(why[0], "authentication failed");
  // "No key": a sender without the key can only send a frame with some tag - here all zeros.
  std::string unsigned_frame = frame;
  std::fill(unsigned_frame.end() - kTagSize, unsigned_frame.end(), '\0');
  FrameParser right(MakeKey(3), &guard);
  right.Feed(unsigned_frame);
  EXPECT_TRUE(ParseAll(&right).empty());
  EXPECT_EQ(right.counters().bad_tag, 1u);
  EXPECT_EQ(guard.Last(1), 0u);  // nothing rejected moved the guard
}

TEST(LinkFrame, EveryTamperedByteIsRejected) {
  const Key key = MakeKey(5);
  const std::string frame = EncodeFrame({FrameType::kRecord, 9, 77, "payload bytes of a record"}, key);
  for (size_t i = 0; i < frame.size(); ++i) {
    for (uint8_t flip : {0x01, 0x80, 0xff}) {
      std::string t = frame;
      t[i] = static_cast<char>(t[i] ^ flip);
      ReplayGuard guard;
      FrameParser p(key, &guard);
      p.Feed(t);
      p.Feed(std::string(200, '\0'));  // so a grown length field cannot just wait for more
      EXPECT_TRUE(ParseAll(&p).empty()) << "byte " << i << " flip " << int(flip);
    }
  }
}

TEST(LinkFrame, ReplayAndCounterRollbackAreRejected) {
  const Key key = MakeKey(6);
  ReplayGuard guard;
  FrameParser p(key, &guard);
  const std::string f100 = EncodeFrame({FrameType::kAck, 3, 100, "a"}, key);
  p.Feed(f100);
  EXPECT_EQ(ParseAll(&p).size(), 1u);
  p.Feed(f100);  // the same frame again
  std::vector<std::string> why;
  EXPECT_TRUE(ParseAll(&p, &why).empty());
  p.Feed(EncodeFrame({FrameType::kAck, 3, 99, "b"}, key));  // a rolled-back counter
  EXPECT_TRUE(ParseAll(&p, &why).empty());
  EXPECT_EQ(p.counters().replayed, 2u);
  ASSERT_EQ(why.size(), 2u);
  EXPECT_NE(why[0].find("not above 100"), std::string::npos) << why[0];
  // Another sender has its own counter; the next of this sender is accepted.
  p.Feed(EncodeFrame({FrameType::kAck, 4, 1, "c"}, key));
  p.Feed(EncodeFrame({FrameType::kAck, 3, 101, "d"}, key));
  EXPECT_EQ(ParseAll(&p).size(), 2u);
}

TEST(LinkFrame, GarbageBetweenFramesIsSkippedAndTheStreamResynchronises) {
  const Key key = MakeKey(7);
  std::mt19937_64 rng(7);
  std::string stream;
  for (uint64_t c = 1; c <= 20; ++c) {
    std::string junk(rng() % 64, '\0');
    for (char& ch : junk) ch = static_cast<char>(rng());
    if (c % 3 == 0) junk += "RL";  // a false magic
    stream += junk + EncodeFrame({FrameType::kRecord, 1, c, std::string(c, 'p')}, key);
  }
  ReplayGuard guard;
  FrameParser p(key, &guard);
  p.Feed(stream);
  EXPECT_EQ(ParseAll(&p).size(), 20u);
  EXPECT_GT(p.counters().malformed + p.counters().bad_tag, 0u);
}

TEST(LinkFrame, AnOversizedLengthIsRejectedWithoutWaitingForIt) {
  const Key key = MakeKey(8);
  std::string f = EncodeFrame({FrameType::kRecord, 1, 1, "x"}, key);
  f[16] = f[17] = f[18] = f[19] = '\xff';  // 4 GiB
  ReplayGuard guard;
  FrameParser p(key, &guard);
  p.Feed(f + EncodeFrame({FrameType::kRecord, 1, 2, "y"}, key));
  const auto got = ParseAll(&p);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload, "y");
  EXPECT_GE(p.counters().malformed, 1u);
}

// Seeded random-frame fuzz: valid frames mutated (flips, truncations, insertions, splices,
// random bytes), fed in random chunks. Never a crash; never a frame that was not sent intact.
TEST(LinkFrame, SeededFuzzNeverCrashesNorAcceptsAMutatedFrame) {
  const Key key = MakeKey(9);
  std::mt19937_64 rng(20261214);
  uint64_t accepted = 0, intact = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::string stream;
    std::vector<std::string> sent_intact;
    const int n = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < n; ++i) {
      std::string payload(rng() % 300, '\0');
      for (char& c : payload) c = static_cast<char>(rng());
      const std::string original = EncodeFrame({static_cast<FrameType>(1 + rng() % 7), static_cast<uint32_t>(rng() % 3),
                                    static_cast<uint64_t>(iter) * 8 + i + 1, payload}, key);
      std::string fr = original;
      switch (rng() % 6) {
        case 0: break;
        case 1: fr[rng() % fr.size()] ^= static_cast<char>(1 + rng() % 255); break;
        case 2: fr.resize(rng() % fr.size()); break;
        case 3: fr.insert(rng() % fr.size(), 1, static_cast<char>(rng())); break;
        case 4: fr.erase(rng() % fr.size(), 1); break;
        case 5: for (char& c : fr) c = static_cast<char>(rng()); break;
      }
      // Intact if the frame's bytes survive whole: a byte inserted in front, or an 'R' inserted
      // after the leading 'R', leaves them so.
      if (fr.find(original) != std::string::npos) sent_intact.push_back(payload);
      stream += fr;
    }
    ReplayGuard guard;
    FrameParser p(key, &guard);
    size_t off = 0;
    std::vector<std::string> got;
    while (off < stream.size()) {
      const size_t k = std::min(stream.size() - off, 1 + static_cast<size_t>(rng() % 200));
      p.Feed(std::string_view(stream).substr(off, k));
      off += k;
      for (const Frame& f : ParseAll(&p)) got.push_back(f.payload);
    }
    accepted += got.size();
    intact += sent_intact.size();
    // Every accepted payload is one sent intact (a truncated frame followed by an intact one can
    // cost the intact one, never the other way round).
    for (const std::string& g : got) {
      EXPECT_NE(std::find(sent_intact.begin(), sent_intact.end(), g), sent_intact.end())
          << "iteration " << iter << " payload size " << g.size() << " stream " << stream.size();
    }
  }
  EXPECT_GT(accepted, intact * 8 / 10);  // most intact frames survive their mutated neighbours
  std::printf("fuzz: %llu of %llu intact frames recovered\n", static_cast<unsigned long long>(accepted),
              static_cast<unsigned long long>(intact));
}

}  // namespace
}  // namespace roost::link
