// The slot table of the shipped stack schedule over one 50-tick hyperperiod: which groups fire on
// which tick. Printed (so a reviewer sees it) and checked: exact fire counts, and the default
// phases keep the 20 Hz work off the ticks of the 200 Hz and 60 Hz work.
#include <gtest/gtest.h>

#include <cstdio>

#include "modules/registry.h"
#include "runtime/graph.h"

namespace roost {
namespace {

TEST(ScheduleSlotsTest, HyperperiodSlotTableOfTheStack) {
  auto g = Graph::Build(LoadScheduleFile("schedules/hover1d_stack.yaml"), AllModules());
  std::map<int32_t, int> fires;
  std::printf("tick  1000  200  60  20\n");
  for (int64_t t = 0; t < kHyperperiodTicks; ++t) {
    std::map<int32_t, bool> on;
    for (const auto& grp : g->groups()) {
      on[grp.clock.rate_hz()] = grp.clock.FiresAt(t);
      fires[grp.clock.rate_hz()] += on[grp.clock.rate_hz()];
    }
    std::printf("%4lld  %4s  %3s  %2s  %2s\n", static_cast<long long>(t), on[1000] ? "x" : "",
                on[200] ? "x" : "", on[60] ? "x" : "", on[20] ? "x" : "");
    if (on[20]) {
      EXPECT_FALSE(on[200]) << "20 Hz shares tick " << t << " with 200 Hz";
      EXPECT_FALSE(on[60]) << "20 Hz shares tick " << t << " with 60 Hz";
    }
    EXPECT_FALSE(on[60] && on[200]) << "60 Hz shares tick " << t << " with 200 Hz";
  }
  EXPECT_EQ(fires[1000], 50);
  EXPECT_EQ(fires[200], 10);
  EXPECT_EQ(fires[60], 3);
  EXPECT_EQ(fires[20], 1);
}

TEST(ScheduleSlotsTest, DefaultPhasesSeparateTheSlowGroups) {
  // Every tick of the hyperperiod, for the defaults a schedule gets without groups:.
  RateGroupClock g200(200, DefaultPhase(200)), g60(60, DefaultPhase(60)), g20(20, DefaultPhase(20));
  for (int64_t t = 0; t < 10 * kHyperperiodTicks; ++t) {
    const bool a = g200.FiresAt(t), b = g60.FiresAt(t), c = g20.FiresAt(t);
    EXPECT_LE(a + b + c, 1) << "tick " << t;
  }
}

}  // namespace
}  // namespace roost
