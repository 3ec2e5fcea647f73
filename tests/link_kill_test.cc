// The payload link's exactly-once property across processes: a base-station process and a
// downlinking vehicle process are killed with SIGKILL at random moments (either side, 100
// kills) and restarted, batches of thermal-sized records are added as earlier ones get
// through; in the end every record is at the base once, byte for byte, and none is onboard.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "apps/roost/commands.h"
#include "modules/link/stores.h"

namespace roost {
namespace {

TEST(LinkKill, HundredRandomKillsOfEitherSideLoseAndDuplicateNothing) {
  app::LinkKillOptions o;
  o.dir = (std::filesystem::temp_directory_path() / ("roost_link_kill_" + std::to_string(::getpid()))).string();
  o.records = 100;
  o.kills = 100;
  o.seed = 20261214;
  const app::LinkKillResult r = app::RunLinkKillCampaign(o);
  std::printf("%d records in %.2f s; kills: base %d, vehicle %d, %d mid-transfer; at base %lld, lost %lld, duplicated %lld, corrupt %lld, "
              "pending %lld\n",
              r.added, r.wall_s, r.kills_base, r.kills_vehicle, r.kills_mid_transfer, static_cast<long long>(r.at_base),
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
  // The kills landed while records were on their way (how many batches that spans depends on
  // the machine's load, so it is not checked).
  EXPECT_GE(r.kills_mid_transfer, 75);
  // roost base export: one PNG per record with the same pixels, and a CSV row for each.
  app::ExportBase(o.dir + "/base.db", o.dir + "/export");
  std::ifstream csv(o.dir + "/export/index.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("vehicle,record_id,capture_id,sortie,waypoint,t_s", 0), 0u) << line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, r.added);
  link::BaseStore b(o.dir + "/base.db");
  const auto all = b.All();
  ASSERT_FALSE(all.empty());
  const io::PayloadRecord& first = all.front().record;
  char name[96];
  std::snprintf(name, sizeof name, "/export/images/v%u_r%06llu_s%03d_w%03d.png", first.vehicle_id,
                static_cast<unsigned long long>(first.record_id), first.sortie, first.waypoint);
  const cv::Mat img = cv::imread(o.dir + name, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_16UC1) << name;
  ASSERT_EQ(img.cols, static_cast<int>(first.width));
  int differ = 0;
  for (int i = 0; i < img.rows * img.cols; ++i) {
    const uint16_t want = static_cast<uint16_t>(static_cast<uint8_t>(first.pixels.bytes[2 * i]) |
                                                (static_cast<uint8_t>(first.pixels.bytes[2 * i + 1]) << 8));
    differ += img.at<uint16_t>(i / img.cols, i % img.cols) != want;
  }
  EXPECT_EQ(differ, 0);
  std::filesystem::remove_all(o.dir);
}

}  // namespace
}  // namespace roost
