// The home store: what is saved is what the next start reads; a foreign file is refused.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "modules/io/home_store.h"
#include "runtime/config_error.h"

namespace roost::io {
namespace {

std::string TempPath(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string(name) + std::to_string(::getpid()) + ".sqlite")).string();
}

TEST(HomeStore, NewestRecordSurvivesReopening) {
  const std::string path = TempPath("roost_home_");
  std::filesystem::remove(path);
  {
    HomeStore s(path);
    EXPECT_FALSE(s.Load().valid);
    s.Save({100, true, 473769000, 85417000, 408000, 0.25f});
    s.Save({200, true, 473769100, 85417200, 408100, 0.5f});
    EXPECT_EQ(s.Count(), 2);
  }
  HomeStore again(path);
  const HomeRecord r = again.Load();
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.lat_e7, 473769100);
  EXPECT_EQ(r.lon_e7, 85417200);
  EXPECT_EQ(r.alt_mm, 408100);
  EXPECT_FLOAT_EQ(r.yaw_rad, 0.5f);
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
}

TEST(HomeStore, ForeignFileIsRefusedWithItsName) {
  const std::string path = TempPath("roost_not_sqlite_");
  {
    std::ofstream f(path);
    f << "this is not a database, it is a note\n";
  }
  try {
    HomeStore s(path);
    FAIL() << "opened a foreign file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace roost::io
