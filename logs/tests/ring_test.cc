#include "logs/ring.h"

#include <gtest/gtest.h>

#include <thread>

namespace roost::logs {
namespace {

void Put(ByteRing& r, uint32_t len, uint32_t value, bool* ok) {
  char* p = r.Reserve(len);
  *ok = p != nullptr;
  if (!p) return;
  std::memcpy(p, &len, 4);
  std::memcpy(p + 4, &value, 4);
  r.Commit();
}

TEST(ByteRingTest, FullRingRefusesWithoutBlocking) {
  ByteRing r(4096);
  bool ok = true;
  int accepted = 0;
  while (ok) {
    Put(r, 64, accepted, &ok);
    accepted += ok;
  }
  EXPECT_EQ(accepted, 4096 / 64);
  const char* p = r.Peek();
  ASSERT_NE(p, nullptr);
  uint32_t v;
  std::memcpy(&v, p + 4, 4);
  EXPECT_EQ(v, 0u);
  r.Release();
  Put(r, 64, 999, &ok);
  EXPECT_TRUE(ok);
}

TEST(ByteRingTest, ThreadedProducerConsumerKeepsOrderAcrossWraps) {
  ByteRing r(8192);
  constexpr uint32_t kN = 200'000;
  std::thread consumer([&] {
    uint32_t expect = 0;
    while (expect < kN) {
      const char* p = r.Peek();
      if (!p) continue;
      uint32_t len, v;
      std::memcpy(&len, p, 4);
      std::memcpy(&v, p + 4, 4);
      ASSERT_EQ(v, expect);
      ASSERT_EQ(len, 8 + (v % 13) * 8);
      r.Release();
      ++expect;
    }
  });
  for (uint32_t i = 0; i < kN;) {
    bool ok;
    Put(r, 8 + (i % 13) * 8, i, &ok);
    if (ok) ++i;
  }
  consumer.join();
  EXPECT_EQ(r.used(), 0u);
}

}  // namespace
}  // namespace roost::logs
