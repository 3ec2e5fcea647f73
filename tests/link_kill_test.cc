// The payload link's exactly-once property across processes: a base-station process and a
// downlinking vehicle process are killed with SIGKILL at random moments (either side, 100
// kills) and restarted, batches of thermal-sized records are added as earlier ones get
// through; in the end every record is at the base once, byte for byte, and none is onboard.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "apps/roost/commands.h"

namespace roost {
namespace {

TEST(LinkKill, HundredRandomKillsOfEitherSideLoseAndDuplicateNothing) {
  app::LinkKillOptions o;
  o.dir = (std::filesystem::temp_directory_path() / ("roost_link_kill_" + std::to_string(::getpid()))).string();
  o.records = 100;
  o.kills = 100;
  o.seed = 20261214;
  const app::LinkKillResult r = app::RunLinkKillCampaign(o);
  std::printf("%d records in %.2f s; kills: base %d, vehicle %d; at base %lld, lost %lld, duplicated %lld, corrupt %lld, "
              "pending %lld\n",
              r.added, r.wall_s, r.kills_base, r.kills_vehicle, static_cast<long long>(r.at_base),
              static_cast<long long>(r.lost), static_cast<long long>(r.duplicated), static_cast<long long>(r.corrupt),
              static_cast<long long>(r.pending_onboard));
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.kills_base + r.kills_vehicle, 100);
  EXPECT_GT(r.kills_base, 20);
  EXPECT_GT(r.kills_vehicle, 20);
  EXPECT_EQ(r.at_base, r.added);
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.duplicated, 0);
  EXPECT_EQ(r.corrupt, 0);
  EXPECT_EQ(r.pending_onboard, 0);
  EXPECT_GE(r.added, 200);  // the kills spanned more than one batch
  std::filesystem::remove_all(o.dir);
}

}  // namespace
}  // namespace roost
