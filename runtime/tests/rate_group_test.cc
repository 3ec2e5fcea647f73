#include "runtime/rate_group.h"

#include <gtest/gtest.h>

#include <map>
#include <vector>

namespace roost {
namespace {

struct Counts {
  int64_t fires = 0;
  std::map<int64_t, int64_t> periods;  // period in ticks → count
  int64_t mismatches_with_pure = 0;
};

Counts RunClock(int32_t rate, int32_t phase, int64_t ticks) {
  RateGroupClock c(rate, phase);
  Counts out;
  int64_t last = -1;
  for (int64_t t = 0; t < ticks; ++t) {
    const bool f = c.Advance(t);
    if (f != c.FiresAt(t)) ++out.mismatches_with_pure;
    if (!f) continue;
    ++out.fires;
    if (last >= 0) ++out.periods[t - last];
    EXPECT_EQ(c.last_dt_ns(), last >= 0 ? (t - last) * 1'000'000 : c.last_dt_ns());
    last = t;
  }
  return out;
}

// One simulated hour: 3,600,000 ticks.
constexpr int64_t kHour = 3'600'000;

TEST(RateGroupTest, SixtyHzFiresExactly216000TimesPerHourWith16And17TickPeriods) {
  const Counts c = RunClock(60, 0, kHour);
  EXPECT_EQ(c.fires, 216'000);
  EXPECT_EQ(c.mismatches_with_pure, 0);
  ASSERT_EQ(c.periods.size(), 2u);
  EXPECT_EQ(c.periods.begin()->first, 16);
  EXPECT_EQ(c.periods.rbegin()->first, 17);
  // Per 50-tick hyperperiod two 17s and one 16; 215,999 intervals between 216,000 fires.
  EXPECT_EQ(c.periods.at(17), 144'000);
  EXPECT_EQ(c.periods.at(16), 71'999);
}

TEST(RateGroupTest, DivisorGroupsAreExactWithConstantPeriods) {
  for (auto [rate, period] : std::vector<std::pair<int, int>>{{1000, 1}, {200, 5}, {20, 50}}) {
    const Counts c = RunClock(rate, 0, kHour);
    EXPECT_EQ(c.fires, rate * 3600) << rate;
    ASSERT_EQ(c.periods.size(), 1u) << rate;
    EXPECT_EQ(c.periods.begin()->first, period) << rate;
    EXPECT_EQ(c.mismatches_with_pure, 0) << rate;
  }
}

TEST(RateGroupTest, PhaseDelaysFirstFireAndKeepsTheRate) {
  for (int32_t phase : {1, 3, 4, 49}) {
    RateGroupClock c(60, phase);
    int64_t first = -1, fires = 0;
    for (int64_t t = 0; t < 1000 + phase; ++t) {
      if (c.Advance(t)) {
        if (first < 0) first = t;
        ++fires;
      }
    }
    EXPECT_EQ(first, phase);
    EXPECT_EQ(fires, 60);
  }
}

TEST(RateGroupTest, SixtyHzPeriodPatternIs17_17_16) {
  RateGroupClock c(60, 0);
  std::vector<int64_t> fires;
  for (int64_t t = 0; t < 101; ++t) {
    if (c.Advance(t)) fires.push_back(t);
  }
  EXPECT_EQ(fires, (std::vector<int64_t>{0, 17, 34, 50, 67, 84, 100}));
  // dt of the first fire is the period the pattern implies before tick 0 (16 ms).
  RateGroupClock d(60, 0);
  ASSERT_TRUE(d.Advance(0));
  EXPECT_EQ(d.last_dt_ns(), 16'000'000);
}

TEST(RateGroupTest, ResetToMidRunContinuesIdentically) {
  RateGroupClock a(60, 3);
  for (int64_t t = 0; t < 12'345; ++t) a.Advance(t);
  RateGroupClock b(60, 3);
  b.ResetTo(12'345);
  for (int64_t t = 12'345; t < 20'000; ++t) {
    ASSERT_EQ(a.Advance(t), b.Advance(t)) << t;
    ASSERT_EQ(a.last_dt_ns(), b.last_dt_ns()) << t;
  }
}

TEST(RateGroupTest, RejectsRatesOutsideTheAllowedSet) {
  EXPECT_THROW(RateGroupClock(50, 0), std::invalid_argument);
  EXPECT_THROW(RateGroupClock(100, 0), std::invalid_argument);
  EXPECT_THROW(RateGroupClock(60, 50), std::invalid_argument);
  EXPECT_THROW(RateGroupClock(60, -1), std::invalid_argument);
}

}  // namespace
}  // namespace roost
