#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "runtime/digest.h"
#include "runtime/message.h"
#include "runtime/wire.h"

namespace roost {
namespace {

struct Inner {
  float f = 0;
  std::array<int16_t, 3> counts{};
  static constexpr std::string_view kTypeName = "roost.test.Inner";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "f", s.f);
    v(2, "counts", s.counts);
  }
  bool operator==(const Inner&) const = default;
};

struct Outer {
  int64_t t_ns = 0;
  double x = 0;
  bool flag = false;
  uint32_t u = 0;
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Inner inner;
  std::array<Inner, 2> pair{};
  std::string name;
  static constexpr std::string_view kTypeName = "roost.test.Outer";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "x", s.x);
    v(3, "flag", s.flag);
    v(4, "u", s.u);
    v(5, "v_W", s.v_W, {.unit = "m/s"});
    v(6, "inner", s.inner);
    v(7, "pair", s.pair);
    v(8, "name", s.name);
  }
};

struct Two {
  int64_t a = -1;
  double b = 1.0;
  static constexpr std::string_view kTypeName = "roost.test.Two";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "a", s.a);
    v(2, "b", s.b);
  }
};

struct Padded {
  bool a = false;   // followed by 7 bytes of padding
  double b = 0.0;
  static constexpr std::string_view kTypeName = "roost.test.Padded";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "a", s.a);
    v(2, "b", s.b);
  }
};

Outer Sample() {
  Outer o;
  o.t_ns = -123456789012LL;
  o.x = 3.25;
  o.flag = true;
  o.u = 4000000000u;
  o.v_W = {1.5, -2.5, 1e-300};
  o.inner = {2.5f, {-1, 0, 32767}};
  o.pair = {Inner{-0.0f, {1, 2, 3}}, Inner{1e30f, {-32768, 5, 6}}};
  o.name = "ekf";
  return o;
}

TEST(WireTest, RoundTripsEveryFieldKind) {
  const Outer o = Sample();
  const std::string bytes = wire::Encode(o);
  Outer back;
  ASSERT_TRUE(wire::Decode(bytes, &back));
  EXPECT_EQ(back.t_ns, o.t_ns);
  EXPECT_EQ(back.x, o.x);
  EXPECT_EQ(back.flag, o.flag);
  EXPECT_EQ(back.u, o.u);
  EXPECT_EQ(back.v_W, o.v_W);
  EXPECT_EQ(back.inner, o.inner);
  EXPECT_EQ(back.pair, o.pair);
  EXPECT_EQ(back.name, o.name);
  EXPECT_TRUE(std::signbit(back.pair[0].f));
  EXPECT_EQ(wire::Encode(back), bytes);
}

TEST(WireTest, KnownEncodingOfScalars) {
  // Field 1 sint64 -1 → tag 0x08, zigzag 1; field 2 double 1.0 → tag 0x11 + 8 bytes.
  const std::string bytes = wire::Encode(Two{});
  const std::string expect("\x08\x01\x11\x00\x00\x00\x00\x00\x00\xf0\x3f", 11);
  EXPECT_EQ(bytes, expect);
}

TEST(WireTest, RejectsTruncatedAndMalformedBytesWithoutCrashing) {
  const std::string bytes = wire::Encode(Sample());
  int rejected = 0;
  for (size_t n = 0; n < bytes.size(); ++n) {
    Outer o;
    if (!wire::Decode(std::string_view(bytes.data(), n), &o)) ++rejected;
  }
  EXPECT_GT(rejected, static_cast<int>(bytes.size()) / 2);
  Outer o;
  EXPECT_FALSE(wire::Decode(std::string("\x0f\x01", 2), &o));  // wire type 7
  EXPECT_FALSE(wire::Decode(std::string("\x10\x05", 2), &o));  // double field sent as varint
}

TEST(DigestTest, SensitiveToEveryFieldAndToBitPatterns) {
  const Outer a = Sample();
  const uint64_t d0 = DigestOf(a);
  EXPECT_EQ(DigestOf(Sample()), d0);
  Outer b = a;
  b.pair[1].counts[2] = 7;
  EXPECT_NE(DigestOf(b), d0);
  b = a;
  b.v_W.z() = std::nextafter(b.v_W.z(), 1.0);
  EXPECT_NE(DigestOf(b), d0);
  b = a;
  b.pair[0].f = 0.0f;  // +0 vs -0: equal values, different bits
  EXPECT_NE(DigestOf(b), d0);
  b = a;
  b.name = "ekg";
  EXPECT_NE(DigestOf(b), d0);
}

TEST(DigestTest, IgnoresStructPadding) {
  alignas(Padded) unsigned char buf1[sizeof(Padded)], buf2[sizeof(Padded)];
  std::memset(buf1, 0x00, sizeof buf1);
  std::memset(buf2, 0xAB, sizeof buf2);
  auto* p1 = new (buf1) Padded{true, 2.0};
  auto* p2 = new (buf2) Padded{true, 2.0};
  EXPECT_EQ(DigestOf(*p1), DigestOf(*p2));
}

TEST(MessageTypeTest, TypeErasedOperationsMatchTypedOnes) {
  const MessageType& t = MessageTypeOf<Outer>();
  EXPECT_EQ(t.name, "roost.test.Outer");
  EXPECT_EQ(&t, &MessageTypeOf<Outer>());
  const Outer o = Sample();
  EXPECT_EQ(t.digest(&o), DigestOf(o));
  std::string bytes;
  t.encode(&o, &bytes);
  Outer back;
  ASSERT_TRUE(t.decode(bytes, &back));
  EXPECT_EQ(DigestOf(back), DigestOf(o));
  auto ch = t.make_channel();
  t.copy(&o, ch->mutable_data());
  EXPECT_EQ(t.digest(ch->data()), DigestOf(o));
}

}  // namespace
}  // namespace roost
