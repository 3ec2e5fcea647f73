// The link's stores: the onboard store keeps records until acknowledged, the base keeps each
// (vehicle, record) once, counters never repeat across reopening, commands are kept once; and
// an in-process downlink to a base server moves every record exactly once, with the key file's
// mode checked.
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "modules/link/session.h"
#include "modules/link/stores.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"

namespace roost::link {
namespace {

namespace fs = std::filesystem;

std::string Temp(const std::string& name) {
  const std::string d = (fs::temp_directory_path() / ("roost_link_" + std::to_string(::getpid()))).string();
  fs::create_directories(d);
  fs::remove(d + "/" + name);
  fs::remove(d + "/" + name + "-wal");
  fs::remove(d + "/" + name + "-shm");
  return d + "/" + name;
}

io::PayloadRecord Capture(int i) {
  io::PayloadRecord r;
  r.t_ns = 1'000'000'000LL * i;
  r.capture_id = static_cast<uint32_t>(i);
  r.sortie = 1 + i / 10;
  r.waypoint = i % 10;
  r.width = 4;
  r.height = 2;
  r.pixels.bytes = std::string(16, static_cast<char>(i));
  return r;
}

TEST(LinkStore, VehicleKeepsRecordsUntilAcknowledged) {
  const std::string path = Temp("vehicle.db");
  {
    VehicleStore v(path);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(v.Add(Capture(i)), static_cast<uint64_t>(i + 1));
    EXPECT_EQ(v.PendingCount(), 5);
    v.Acknowledge(2, 99, 10);
  }
  VehicleStore v(path);  // reopened: what was acknowledged stays gone, the rest stays
  const auto p = v.Pending(10);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].record_id, 1u);
  EXPECT_EQ(p[1].record_id, 3u);
  EXPECT_EQ(p[1].pixels.bytes, std::string(16, '\2'));
  EXPECT_EQ(v.LoadGuard().Last(99), 10u);
  // Ids are never reused, even after the newest record is deleted.
  v.Acknowledge(5, 99, 11);
  EXPECT_EQ(v.Add(Capture(9)), 6u);
}

TEST(LinkStore, CountersNeverRepeatAcrossReopening) {
  const std::string path = Temp("counter.db");
  uint64_t last = 0;
  for (int run = 0; run < 3; ++run) {
    VehicleStore v(path);
    for (int i = 0; i < 5; ++i) {
      const uint64_t c = v.NextCounter();
      EXPECT_GT(c, last);
      last = c;
    }
  }
}

TEST(LinkStore, BaseKeepsEachRecordOnceAndCommandsUntilDelivered) {
  BaseStore b(Temp("base.db"));
  io::PayloadRecord r = Capture(1);
  r.record_id = 1;
  r.vehicle_id = 7;
  EXPECT_TRUE(b.Add(r, 7, 1, 0));
  EXPECT_FALSE(b.Add(r, 7, 2, 0));  // a resend after a lost acknowledgement
  r.vehicle_id = 8;
  EXPECT_TRUE(b.Add(r, 8, 1, 0));  // the same id from another vehicle is another record
  EXPECT_EQ(b.Count(), 2);
  EXPECT_EQ(b.LoadGuard().Last(7), 2u);
  const uint64_t c = b.QueueCommand(FrameType::kMissionEnd, "");
  ASSERT_EQ(b.Undelivered().size(), 1u);
  b.Delivered(c, 7, 3);
  EXPECT_TRUE(b.Undelivered().empty());
}

TEST(LinkStore, KeyFileMustBeMode0600AndHex) {
  const std::string path = Temp("link.key");
  WriteNewKeyFile(path);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const Key k = LoadKeyFile(path);
  EXPECT_THROW(WriteNewKeyFile(path), ConfigError);  // never overwritten
  ::chmod(path.c_str(), 0644);
  try {
    LoadKeyFile(path);
    FAIL() << "loaded a world-readable key";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("must be 0600"), std::string::npos) << e.what();
  }
  ::chmod(path.c_str(), 0600);
  { std::ofstream(path) << "abcd\n"; }
  EXPECT_THROW(LoadKeyFile(path), ConfigError);
  EXPECT_THROW(LoadKeyFile(path + ".missing"), ConfigError);
  (void)k;
}

TEST(LinkStore, DownlinkMovesEveryRecordOnceAndTakesTheBaseCommands) {
  VehicleStore v(Temp("dl_vehicle.db"));
  BaseStore b(Temp("dl_base.db"));
  for (int i = 0; i < 30; ++i) v.Add(Capture(i));
  b.QueueCommand(FrameType::kMissionEnd, "");
  Key key{};
  key[3] = 9;
  int port = 0;
  const int fd = OpenListener(0, &port);
  std::atomic<bool> stop{false};
  LinkCounters base;
  std::thread server([&] { base = RunBaseServer(&b, key, 1, fd, &stop, &UnixTimeS, 2); });
  const LinkCounters first = RunDownlink(&v, key, 7, port);
  EXPECT_EQ(first.error, "");
  EXPECT_EQ(first.records_acked, 30);
  EXPECT_EQ(first.commands, 1);
  EXPECT_EQ(v.PendingCount(), 0);
  ASSERT_EQ(v.Commands().size(), 1u);
  EXPECT_EQ(v.Commands()[0].type, FrameType::kMissionEnd);
  // A second session with a wrong key moves nothing and is counted as rejected by the base.
  v.Add(Capture(99));
  Key wrong = key;
  wrong[0] ^= 1;
  const LinkCounters bad = RunDownlink(&v, wrong, 7, port, 8, 500);
  EXPECT_NE(bad.error, "");
  server.join();
  ::close(fd);
  EXPECT_EQ(b.Count(), 30);
  EXPECT_EQ(base.records_new, 30);
  EXPECT_EQ(base.records_duplicate, 0);
  EXPECT_GT(base.parse.bad_tag, 0u);
  EXPECT_TRUE(b.Undelivered().empty());
  EXPECT_EQ(v.PendingCount(), 1);  // still onboard, for the next good session
}

// A base that trickles valid frames a byte at a time resets the silence timeout at every byte;
// the whole-session deadline still ends the downlink (issue 17). The clock is a fake one that
// advances 50 ms at every read, so the test does not depend on how fast the machine is.
std::atomic<int64_t> g_fake_now_ns{0};
int64_t FakeNow() { return g_fake_now_ns.fetch_add(50'000'000); }

TEST(LinkStore, ATricklingPeerCannotStretchTheDownlinkPastItsDeadline) {
  VehicleStore v(Temp("trickle_vehicle.db"));
  for (int i = 0; i < 3; ++i) v.Add(Capture(i));
  Key key{};
  key[5] = 4;
  int port = 0;
  const int fd = OpenListener(0, &port);
  std::atomic<bool> stop{false};
  std::thread peer([&] {
    const int conn = ::accept(fd, nullptr, nullptr);
    ASSERT_GE(conn, 0);
    for (uint64_t counter = 1; !stop.load(); ++counter) {
      // Acknowledgements of records that do not exist: valid, authenticated, never completing.
      std::string ack;
      for (int k = 0; k < 8; ++k) ack.push_back(static_cast<char>(k == 0 ? 200 : 0));
      const std::string frame = EncodeFrame({FrameType::kAck, 1, counter, ack}, key);
      for (char ch : frame) {
        if (stop.load() || ::send(conn, &ch, 1, MSG_NOSIGNAL) != 1) break;
        ::usleep(2000);
      }
    }
    ::close(conn);
  });
  const LinkCounters c = RunDownlink(&v, key, 7, port, 8, 1000, 3000, &FakeNow);
  stop = true;
  peer.join();
  ::close(fd);
  EXPECT_EQ(c.error, "session deadline of 3000 ms passed");
  EXPECT_EQ(c.records_acked, 0);
  EXPECT_EQ(v.PendingCount(), 3);  // nothing lost: still onboard for the next session
}

}  // namespace
}  // namespace roost::link
