// The payload link under kill -9 (issue 10): a base station process and a downlinking vehicle
// process, each killed at random moments and restarted, until every record is at the base.
// Shared by the suite (tests/link_kill_test.cc) and `roost bench link`.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "apps/roost/commands.h"
#include "modules/link/session.h"
#include "modules/link/stores.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kVehicleId = 100, kBaseId = 1;

// The n-th capture's content, so the base's copy can be checked byte for byte.
io::PayloadRecord SyntheticCapture(int n, int width, int height) {
  io::PayloadRecord r;
  r.t_ns = 1'000'000'000LL * n;
  r.capture_id = static_cast<uint32_t>(n);
  r.sortie = 1 + n / 16;
  r.waypoint = n % 16;
  r.p_WB_m = Eigen::Vector3d(n, -n, 6.0);
  r.width = static_cast<uint32_t>(width);
  r.height = static_cast<uint32_t>(height);
  std::mt19937 g(static_cast<uint32_t>(n));
  r.pixels.bytes.resize(static_cast<size_t>(width) * height * 2);
  for (char& c : r.pixels.bytes) c = static_cast<char>(g());
  return r;
}

pid_t Spawn(const std::function<void()>& body) {
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) throw ConfigError("fork failed");
  if (pid == 0) {
    try {
      body();
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(0);
  }
  return pid;
}

}  // namespace

LinkKillResult RunLinkKillCampaign(const LinkKillOptions& opt) {
  LinkKillResult res;
  fs::remove_all(opt.dir);
  fs::create_directories(opt.dir);
  const std::string vdb = opt.dir + "/payload.db", bdb = opt.dir + "/base.db";
  link::Key key{};
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(opt.seed * 13 + i);
  int added = 0;
  auto add_batch = [&](int n) {
    link::VehicleStore v(vdb);  // opened and closed here: never carried across fork
    for (int i = 0; i < n; ++i) v.Add(SyntheticCapture(added++, opt.width, opt.height));
  };
  add_batch(opt.records);
  // The listening socket belongs to this process and outlives every base process, as a service
  // manager's socket would: connections wait in its backlog while the base restarts.
  int port = 0;
  const int listen_fd = link::OpenListener(0, &port);
  static const std::atomic<bool> never{false};
  auto start_base = [&] {
    return Spawn([&] {
      link::BaseStore b(bdb);
      link::RunBaseServer(&b, key, kBaseId, listen_fd, &never, &UnixTimeS);
    });
  };
  auto start_vehicle = [&] {
    return Spawn([&] {
      link::VehicleStore v(vdb);
      while (v.PendingCount() > 0) {
        const link::LinkCounters c = link::RunDownlink(&v, key, kVehicleId, port, opt.window, 2000);
        if (!c.error.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
  };
  std::mt19937_64 rng(opt.seed);
  const int64_t t0 = WallClockNs();
  pid_t base = start_base(), vehicle = start_vehicle();
  for (;;) {
    // Let the vehicle finish on its own once enough kills were made.
    const bool killing = res.kills_base + res.kills_vehicle < opt.kills;
    std::this_thread::sleep_for(std::chrono::microseconds(opt.min_interval_us +
                                                          rng() % (opt.max_interval_us - opt.min_interval_us + 1)));
    int status = 0;
    if (::waitpid(vehicle, &status, WNOHANG) == vehicle) {
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        res.error = "the vehicle process failed (status " + std::to_string(status) + ")";
        break;
      }
      if (killing) {
        add_batch(opt.records);  // more to send, so the kills keep landing mid-downlink
        vehicle = start_vehicle();
        continue;
      }
      break;
    }
    if (::waitpid(base, &status, WNOHANG) == base) {
      res.error = "the base process exited (status " + std::to_string(status) + ")";
      vehicle = -vehicle;
      break;
    }
    if (!killing) continue;
    {
      // Was a transfer under way? (Opened and closed here: never carried across fork.)
      link::VehicleStore v(vdb);
      if (v.PendingCount() > 0) ++res.kills_mid_transfer;
    }
    if (rng() % 2 == 0) {
      ::kill(base, SIGKILL);
      ::waitpid(base, &status, 0);
      ++res.kills_base;
      base = start_base();
    } else {
      ::kill(vehicle, SIGKILL);
      ::waitpid(vehicle, &status, 0);
      ++res.kills_vehicle;
      vehicle = start_vehicle();
    }
  }
  res.wall_s = static_cast<double>(WallClockNs() - t0) * 1e-9;
  ::kill(base, SIGKILL);
  ::waitpid(base, nullptr, 0);
  if (vehicle < 0) {
    ::kill(-vehicle, SIGKILL);
    ::waitpid(-vehicle, nullptr, 0);
  }
  ::close(listen_fd);
  res.added = added;
  {
    link::VehicleStore v(vdb);
    res.pending_onboard = v.PendingCount();
  }
  link::BaseStore b(bdb);
  const auto all = b.All();
  res.at_base = static_cast<int64_t>(all.size());
  std::vector<int> seen(static_cast<size_t>(added), 0);
  for (const link::StoredRecord& s : all) {
    const io::PayloadRecord& r = s.record;
    if (r.capture_id >= static_cast<uint32_t>(added)) {
      ++res.corrupt;
      continue;
    }
    if (++seen[r.capture_id] > 1) ++res.duplicated;
    const io::PayloadRecord want = SyntheticCapture(static_cast<int>(r.capture_id), opt.width, opt.height);
    if (r.pixels.bytes != want.pixels.bytes || r.sortie != want.sortie || r.waypoint != want.waypoint) ++res.corrupt;
  }
  for (int s : seen) res.lost += s == 0 ? 1 : 0;
  res.bytes = static_cast<int64_t>(added) * opt.width * opt.height * 2;
  return res;
}

void AddLinkBench(CLI::App* bench) {
  auto* o = Keep<LinkKillOptions>();
  o->dir = "out/bench/link";
  CLI::App* c = bench->add_subcommand(
      "link", "Payload downlink throughput, then under random kill -9 of the base and the vehicle (exactly once)");
  c->add_option("--records", o->records, "records per batch");
  c->add_option("--kills", o->kills, "kills in the second run");
  c->add_option("--seed", o->seed, "seed of the kill times");
  c->add_option("--dir", o->dir, "working folder");
  c->callback([o] {
    LinkKillOptions calm = *o;
    calm.kills = 0;
    calm.dir = o->dir + "/calm";
    for (const LinkKillOptions& run : {calm, *o}) {
      LinkKillOptions r = run;
      if (r.kills > 0) r.dir = o->dir + "/kills";
      const LinkKillResult x = RunLinkKillCampaign(r);
      std::printf("%-7s %5d records (%.1f MB) in %.2f s: %.0f records/s, %.1f MB/s; kills base %d, vehicle %d (%d mid-transfer); "
                  "at base %" PRId64 ", lost %" PRId64 ", duplicated %" PRId64 ", corrupt %" PRId64 ", pending %" PRId64 "%s%s\n",
                  r.kills ? "killed" : "calm", x.added, x.bytes * 1e-6, x.wall_s, x.added / x.wall_s,
                  x.bytes * 1e-6 / x.wall_s, x.kills_base, x.kills_vehicle, x.kills_mid_transfer, x.at_base, x.lost, x.duplicated, x.corrupt,
                  x.pending_onboard, x.error.empty() ? "" : "; error: ", x.error.c_str());
      if (!x.error.empty() || x.lost || x.duplicated || x.corrupt || x.pending_onboard) SetExitCode(5);
    }
  });
}

}  // namespace roost::app
