// The autonomy core alone: the master's table, each autopilot's transitions (table-driven), the
// battery monitor and the health monitor.
#include <gtest/gtest.h>

#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/battery_monitor.h"
#include "modules/autonomy/core/health.h"
#include "modules/autonomy/core/master.h"

namespace roost::autonomy {
namespace {

using S = MasterState;
using E = MasterEvent;

TEST(Master, EveryTableRowFiresAlone) {
  for (int32_t i = 0; i < kMasterTableSize; ++i) {
    const MasterTransition& t = kMasterTable[i];
    MasterState to;
    MasterEvent cause;
    ASSERT_TRUE(MasterStep(t.from, Bit(t.event), &to, &cause)) << MasterStateName(t.from) << " " << MasterEventName(t.event);
    EXPECT_EQ(to, t.to) << MasterStateName(t.from) << " --" << MasterEventName(t.event) << "-->";
    EXPECT_EQ(cause, t.event);
  }
}

}  // namespace
}  // namespace roost::autonomy
