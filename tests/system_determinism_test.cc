// The hover1d system (world + stack through the input boundary and output sinks): two runs with
// one seed are bit-identical; another seed differs; a snapshot restored mid-flight continues
// bit-identically; the 1 kHz path allocates nothing; and it really flies.
#include <gtest/gtest.h>

#include "apps/roost/flight_report.h"
#include "apps/roost/system_setup.h"
#include "runtime/testing/alloc_counter.h"

namespace roost::app {
namespace {

constexpr const char* kStack = "schedules/hover1d_stack.yaml";

struct Result {
  uint64_t chain;
  int32_t sorties;
  double track_rms;
  double est_rms;
};

Result Fly(uint64_t seed, int64_t ticks) {
  SimSystem s = BuildSimSystem(kStack, "", seed);
  DigestChain chain;
  Hover1dReport report(*s.world, *s.stack);
  s.system->AddTickObserver(&chain);
  s.system->AddTickObserver(&report);
  RunLockstep(*s.system, 0, ticks);
  return {chain.value(), report.sorties_done(), report.height_error_rms_m(),
          report.estimate_error_rms_m()};
}

TEST(SystemDeterminismTest, SameSeedSameBitsOtherSeedOtherBits) {
  const Result a = Fly(7, 20'000);
  const Result b = Fly(7, 20'000);
  const Result c = Fly(8, 20'000);
  EXPECT_EQ(a.chain, b.chain);
  EXPECT_NE(a.chain, c.chain);
}

TEST(SystemDeterminismTest, FliesThreeSortiesAndHoldsHeight) {
  const Result r = Fly(1, 90'000);
  EXPECT_EQ(r.sorties, 3);
  EXPECT_LT(r.track_rms, 0.25);  // altimeter white σ 0.08 m + drift; controller on the estimate
  EXPECT_LT(r.est_rms, 0.5);
  EXPECT_GT(r.track_rms, 0.0);
}

TEST(SystemDeterminismTest, SnapshotMidFlightContinuesBitIdentically) {
  SimSystem a = BuildSimSystem(kStack, "", 3);
  RunLockstep(*a.system, 0, 12'345);  // mid-climb of the first sortie
  const GraphSnapshot ss = a.stack->Snapshot(12'345);
  const GraphSnapshot ws = a.world->Snapshot(12'345);

  SimSystem b = BuildSimSystem(kStack, "", 3);
  std::string err;
  ASSERT_TRUE(b.stack->Restore(ss, &err)) << err;
  ASSERT_TRUE(b.world->Restore(ws, &err)) << err;
  DigestChain ca, cb;
  a.system->AddTickObserver(&ca);
  b.system->AddTickObserver(&cb);
  for (int64_t t = 12'345; t < 20'000; ++t) {
    a.system->Step(t);
    b.system->Step(t);
    ASSERT_EQ(a.stack->TickDigest(), b.stack->TickDigest()) << "tick " << t;
  }
  EXPECT_EQ(ca.value(), cb.value());
  EXPECT_EQ(a.stack->StateDigest(), b.stack->StateDigest());
}

TEST(SystemDeterminismTest, TicksDoNotAllocate) {
  SimSystem s = BuildSimSystem(kStack, "", 1);
  RunLockstep(*s.system, 0, 1000);
  testing::ScopedAllocCounter allocs;
  RunLockstep(*s.system, 1000, 10'000);
  EXPECT_EQ(allocs.count(), 0);
}

}  // namespace
}  // namespace roost::app
