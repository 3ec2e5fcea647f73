// The MAVLink 2 codec: CRC_EXTRA and lengths of every message, round trips with trimmed
// payloads and extensions, and the parser on corrupt, truncated, unknown, unsigned and replayed
// input (each dropped and counted, never delivered).
#include "modules/mavlink/core/codec.h"

#include <gtest/gtest.h>

#include <vector>

#include "modules/mavlink/tests/sample.h"

namespace roost::mavlink {
namespace {

using testing::Sample;

// From the generated C headers of the official definitions (MAVLINK_MSG_ID_*_CRC and _LEN,
// _MIN_LEN); the interop test checks the same against mavlink-mappings.
TEST(MavlinkCodec, CrcExtraAndLengthsMatchTheDefinitions) {
  struct Want {
    uint32_t id;
    uint8_t crc, base, max;
  };
  const Want want[] = {{0, 50, 9, 9},      {76, 152, 33, 33}, {77, 143, 3, 10}, {82, 49, 39, 51},
                       {83, 22, 37, 37},   {84, 143, 53, 53}, {93, 47, 81, 81}, {107, 108, 64, 65},
                       {113, 124, 36, 39}, {115, 4, 64, 64}};
  for (const Want& w : want) {
    const MessageInfo* m = FindMessage(w.id);
    ASSERT_NE(m, nullptr) << w.id;
    EXPECT_EQ(m->crc_extra, w.crc) << m->name;
    EXPECT_EQ(m->base_length, w.base) << m->name;
    EXPECT_EQ(m->max_length, w.max) << m->name;
  }
  EXPECT_EQ(FindMessage(1), nullptr);
}

// X.25 / MCRF4XX check value.
TEST(MavlinkCodec, CrcOfTheCheckString) {
  const char* s = "123456789";
  EXPECT_EQ(Crc(reinterpret_cast<const uint8_t*>(s), 9), 0x6F91);
}

template <class M>
std::vector<Frame> ParseAll(const std::vector<uint8_t>& bytes, Parser* p, uint64_t now = 0) {
  std::vector<Frame> out;
  p->Feed(bytes.data(), bytes.size(), now, [&](const Frame& f) { out.push_back(f); });
  return out;
}

template <class M>
void RoundTrip(bool with_extensions) {
  const M m = Sample<M>(with_extensions);
  uint8_t buf[kMaxFrame];
  const size_t n = Pack(m, 42, 1, 200, buf);
  Parser p;
  const auto frames = ParseAll<M>({buf, buf + n}, &p);
  ASSERT_EQ(frames.size(), 1u) << M::kName;
  M back{};
  ASSERT_TRUE(frames[0].Decode(&back));
  uint8_t a[kMaxPayload], b[kMaxPayload];
  ASSERT_EQ(EncodePayload(m, a), EncodePayload(back, b));
  EXPECT_EQ(std::memcmp(a, b, EncodePayload(m, a)), 0) << M::kName;
  EXPECT_EQ(frames[0].header.seq, 42);
  EXPECT_EQ(frames[0].header.compid, 200);
  // Trailing zeros are not sent: without extensions the payload is at most the base length.
  if (!with_extensions) {
    EXPECT_LE(frames[0].header.len, InfoOf<M>().base_length) << M::kName;
  }
}

TEST(MavlinkCodec, EveryMessageRoundTripsWithAndWithoutExtensions) {
  for (bool ext : {true, false}) {
    RoundTrip<Heartbeat>(ext);
    RoundTrip<CommandLong>(ext);
    RoundTrip<CommandAck>(ext);
    RoundTrip<SetAttitudeTarget>(ext);
    RoundTrip<AttitudeTarget>(ext);
    RoundTrip<SetPositionTargetLocalNed>(ext);
    RoundTrip<HilActuatorControls>(ext);
    RoundTrip<HilSensor>(ext);
    RoundTrip<HilGps>(ext);
    RoundTrip<HilStateQuaternion>(ext);
  }
}

TEST(MavlinkCodec, WireOrderIsBySizeWithExtensionsLast) {
  HilGps g{};
  g.time_usec = 0x1122334455667788ULL;  // 8 bytes: first
  g.yaw = 0xBEEF;                       // extension: last two bytes
  g.id = 0x5A;                          // extension, before yaw
  uint8_t p[kMaxPayload];
  ASSERT_EQ(EncodePayload(g, p), 39u);
  EXPECT_EQ(p[0], 0x88);
  EXPECT_EQ(p[7], 0x11);
  EXPECT_EQ(p[36], 0x5A);
  EXPECT_EQ(p[37], 0xEF);
  EXPECT_EQ(p[38], 0xBE);
}

// A sender built before HIL_SENSOR gained `id` sends 64 bytes: decoded with id = 0.
TEST(MavlinkCodec, OlderSenderWithoutExtensionsDecodes) {
  HilSensor s = Sample<HilSensor>(false);
  s.temperature = 21.5f;
  uint8_t payload[kMaxPayload];
  EncodePayload(s, payload);
  uint8_t buf[kMaxFrame];
  const size_t n = PackFrame(InfoOf<HilSensor>(), payload, InfoOf<HilSensor>().base_length, 0, 1, 1,
                             nullptr, 0, buf);
  Parser p;
  const auto frames = ParseAll<HilSensor>({buf, buf + n}, &p);
  ASSERT_EQ(frames.size(), 1u);
  HilSensor back{};
  frames[0].Decode(&back);
  EXPECT_EQ(back.id, 0);
  EXPECT_EQ(back.temperature, 21.5f);
}

std::vector<uint8_t> Packed(const Heartbeat& h, uint8_t seq, const SigningKey* key = nullptr,
                            uint64_t ts = 0) {
  uint8_t buf[kMaxFrame];
  const size_t n = Pack(h, seq, 1, 1, buf, key, ts);
  return {buf, buf + n};
}

TEST(MavlinkCodec, ParserSkipsGarbageAndCountsEveryBadFrame) {
  std::vector<uint8_t> s = {0x00, 0x13, kStx, 0x02};  // junk, and an STX whose header goes bad
  const auto good1 = Packed(Sample<Heartbeat>(), 0);
  s.insert(s.end(), good1.begin(), good1.end());
  auto bad_crc = Packed(Sample<Heartbeat>(), 1);
  bad_crc[12] ^= 0x40;  // a payload bit
  s.insert(s.end(), bad_crc.begin(), bad_crc.end());
  auto unknown = Packed(Sample<Heartbeat>(), 2);
  unknown[7] = 0x01;  // msgid 1 (SYS_STATUS): no CRC_EXTRA here
  s.insert(s.end(), unknown.begin(), unknown.end());
  auto too_long = Packed(Sample<Heartbeat>(), 3);
  too_long[1] = 200;
  s.insert(s.end(), too_long.begin(), too_long.end());
  s.push_back(kStxV1);
  const auto good2 = Packed(Sample<Heartbeat>(), 5);  // seq 4 never sent
  s.insert(s.end(), good2.begin(), good2.end());
  const auto truncated = Packed(Sample<Heartbeat>(), 6);
  s.insert(s.end(), truncated.begin(), truncated.end() - 3);
  Parser p;
  const auto frames = ParseAll<Heartbeat>(s, &p);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].header.seq, 0);
  EXPECT_EQ(frames[1].header.seq, 5);
  EXPECT_EQ(p.stats().frames, 2u);
  EXPECT_EQ(p.stats().crc_errors, 1u);
  EXPECT_EQ(p.stats().unknown_msgid, 1u);
  EXPECT_EQ(p.stats().bad_length, 1u);
  EXPECT_EQ(p.stats().mavlink1, 1u);
  EXPECT_EQ(p.stats().seq_gaps, 4u);  // 1..4 lost between seq 0 and seq 5
  EXPECT_GT(p.stats().bytes_skipped, 0u);
  // The truncated frame completes when its last bytes arrive.
  std::vector<Frame> late;
  p.Feed(truncated.data() + truncated.size() - 3, 3, 0, [&](const Frame& f) { late.push_back(f); });
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].header.seq, 6);
}

TEST(MavlinkCodec, SignedFramesVerifyAndReplaysAreDropped) {
  SigningKey key;
  for (size_t i = 0; i < key.secret.size(); ++i) key.secret[i] = static_cast<uint8_t>(i * 7 + 1);
  key.link_id = 3;
  const uint64_t now = SigningTimestamp(1'766'000'000'000'000'000LL);
  Parser::Options o;
  o.key = &key;
  o.require_signed = true;
  Parser p(o);
  std::vector<uint8_t> s;
  for (const auto& f : {Packed(Sample<Heartbeat>(), 0, &key, now + 1),
                        Packed(Sample<Heartbeat>(), 1, &key, now + 2),
                        Packed(Sample<Heartbeat>(), 2, &key, now + 2),  // replayed timestamp
                        Packed(Sample<Heartbeat>(), 3),                 // unsigned
                        Packed(Sample<Heartbeat>(), 4, &key, now + 5)}) {
    s.insert(s.end(), f.begin(), f.end());
  }
  SigningKey wrong = key;
  wrong.secret[0] ^= 1;
  const auto forged = Packed(Sample<Heartbeat>(), 5, &wrong, now + 9);
  s.insert(s.end(), forged.begin(), forged.end());
  const auto frames = ParseAll<Heartbeat>(s, &p, now);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_TRUE(frames[0].is_signed);
  EXPECT_EQ(frames[0].link_id, 3);
  EXPECT_EQ(frames[0].timestamp, now + 1);
  EXPECT_EQ(frames[2].header.seq, 4);
  EXPECT_EQ(p.stats().replayed, 1u);
  EXPECT_EQ(p.stats().unsigned_rejected, 1u);
  EXPECT_EQ(p.stats().bad_signature, 1u);
  // A new stream whose clock is an hour off is refused (replayed old traffic).
  Parser fresh(o);
  const auto old = Packed(Sample<Heartbeat>(), 0, &key, now - 360'000'000);
  EXPECT_TRUE(ParseAll<Heartbeat>(old, &fresh, now).empty());
  EXPECT_EQ(fresh.stats().replayed, 1u);
}

// Every byte string is safe: random bytes and every truncation of a good stream.
TEST(MavlinkCodec, RandomAndTruncatedInputNeverDeliversGarbage) {
  uint64_t x = 0x9E3779B97F4A7C15ULL;
  std::vector<uint8_t> junk(20000);
  for (auto& b : junk) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    b = static_cast<uint8_t>(x);
  }
  Parser p;
  size_t delivered = 0;
  p.Feed(junk.data(), junk.size(), 0, [&](const Frame&) { ++delivered; });
  EXPECT_EQ(delivered, 0u);  // 16-bit CRC with CRC_EXTRA: a random pass is ~1e-5 per candidate
  const auto good = Packed(Sample<Heartbeat>(), 9);
  for (size_t cut = 0; cut < good.size(); ++cut) {
    Parser q;
    size_t n = 0;
    q.Feed(good.data(), cut, 0, [&](const Frame&) { ++n; });
    EXPECT_EQ(n, 0u) << cut;
  }
}

}  // namespace
}  // namespace roost::mavlink
