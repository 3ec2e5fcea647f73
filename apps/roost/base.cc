// `roost base`: the landing-station computer's side of the payload link (issue 10) — serve,
// queue commands for the vehicle, export what was received — and `roost link`: the vehicle's
// side run by hand (downlink now, show the onboard store).
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/roost/commands.h"
#include "modules/link/session.h"
#include "modules/link/stores.h"
#include "modules/mission/mission_file.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

void PrintCounters(const char* who, const link::LinkCounters& c) {
  std::printf("%s: records sent %lld, acknowledged %lld, new %lld, duplicate %lld, commands %lld; rejected frames: "
              "malformed %llu, bad tag %llu, replayed %llu%s%s\n",
              who, static_cast<long long>(c.records_sent), static_cast<long long>(c.records_acked),
              static_cast<long long>(c.records_new), static_cast<long long>(c.records_duplicate),
              static_cast<long long>(c.commands), static_cast<unsigned long long>(c.parse.malformed),
              static_cast<unsigned long long>(c.parse.bad_tag), static_cast<unsigned long long>(c.parse.replayed),
              c.error.empty() ? "" : "; ended: ", c.error.c_str());
}

}  // namespace

void ExportBase(const std::string& db, const std::string& out_dir) {
  link::BaseStore store(db);
  fs::create_directories(out_dir + "/images");
  std::ofstream csv(out_dir + "/index.csv");
  csv << "vehicle,record_id,capture_id,sortie,waypoint,t_s,x_m,y_m,z_m,qx,qy,qz,qw,width,height,file,received_unix_s\n";
  int n = 0;
  for (const link::StoredRecord& s : store.All()) {
    const io::PayloadRecord& r = s.record;
    char name[96];
    std::snprintf(name, sizeof name, "images/v%u_r%06llu_s%03d_w%03d.png", r.vehicle_id,
                  static_cast<unsigned long long>(r.record_id), r.sortie, r.waypoint);
    const size_t need = static_cast<size_t>(r.width) * r.height * 2;
    if (r.width == 0 || r.height == 0 || r.pixels.bytes.size() != need) {
      throw ConfigError(db + ": record " + std::to_string(r.record_id) + " of vehicle " + std::to_string(r.vehicle_id) +
                        ": " + std::to_string(r.pixels.bytes.size()) + " pixel bytes for " + std::to_string(r.width) +
                        "x" + std::to_string(r.height));
    }
    cv::Mat img(static_cast<int>(r.height), static_cast<int>(r.width), CV_16UC1);
    for (size_t i = 0; i < need / 2; ++i) {
      img.at<uint16_t>(static_cast<int>(i / r.width), static_cast<int>(i % r.width)) = static_cast<uint16_t>(
          static_cast<uint8_t>(r.pixels.bytes[2 * i]) | (static_cast<uint8_t>(r.pixels.bytes[2 * i + 1]) << 8));
    }
    if (!cv::imwrite(out_dir + "/" + name, img)) throw ConfigError(out_dir + "/" + name + ": cannot write");
    char line[512];
    std::snprintf(line, sizeof line, "%u,%llu,%u,%d,%d,%.3f,%.3f,%.3f,%.3f,%.6f,%.6f,%.6f,%.6f,%u,%u,%s,%lld\n",
                  r.vehicle_id, static_cast<unsigned long long>(r.record_id), r.capture_id, r.sortie, r.waypoint,
                  r.t_ns * 1e-9, r.p_WB_m.x(), r.p_WB_m.y(), r.p_WB_m.z(), r.q_WB.x(), r.q_WB.y(), r.q_WB.z(),
                  r.q_WB.w(), r.width, r.height, name, static_cast<long long>(s.received_unix_s));
    csv << line;
    ++n;
  }
  if (!csv) throw ConfigError(out_dir + "/index.csv: cannot write");
  std::printf("exported %d records to %s (index.csv, images/*.png, 16-bit, 0.01 K per count)\n", n, out_dir.c_str());
}

void AddBaseCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("base", "The base station (landing-station computer) of the payload link");
  cmd->require_subcommand(1);
  struct Opts {
    std::string db = "base.db", key = "link.key", out = "base_export", file;
    int port = 14650;
    uint32_t id = 1;
    int sessions = 0;
  };
  auto* o = Keep<Opts>();
  CLI::App* serve = cmd->add_subcommand("serve", "Listen on 127.0.0.1:PORT, store what vehicles downlink, acknowledge, "
                                                 "send queued commands; until SIGINT/SIGTERM");
  serve->add_option("--db", o->db, "base store (SQLite)");
  serve->add_option("--key", o->key, "pre-shared key file (mode 0600; roost base keygen)");
  serve->add_option("--port", o->port, "TCP port on the loopback interface (0: any)");
  serve->add_option("--id", o->id, "this station's sender id");
  serve->add_option("--sessions", o->sessions, "exit after this many sessions (0: never)");
  serve->callback([o] {
    const link::Key key = link::LoadKeyFile(o->key);
    link::BaseStore store(o->db);
    int port = 0;
    const int fd = link::OpenListener(o->port, &port);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    std::printf("base: listening on 127.0.0.1:%d, store %s (%lld records)\n", port, o->db.c_str(),
                static_cast<long long>(store.Count()));
    std::fflush(stdout);
    const link::LinkCounters c = link::RunBaseServer(&store, key, o->id, fd, &g_stop, &UnixTimeS, o->sessions,
                                                     30'000, &WallClockNs);
    PrintCounters("base", c);
    std::printf("base: %lld records stored\n", static_cast<long long>(store.Count()));
  });
  CLI::App* exp = cmd->add_subcommand("export", "Write received images as PNG with a CSV index");
  exp->add_option("--db", o->db, "base store");
  exp->add_option("--out", o->out, "output folder");
  exp->callback([o] { ExportBase(o->db, o->out); });
  CLI::App* keygen = cmd->add_subcommand("keygen", "Create a new pre-shared key file (mode 0600) for base and vehicle");
  keygen->add_option("file", o->key, "key file to create")->required();
  keygen->callback([o] {
    link::WriteNewKeyFile(o->key);
    std::printf("wrote %s (mode 0600); copy it to the vehicle over a trusted channel\n", o->key.c_str());
  });
  CLI::App* end = cmd->add_subcommand("end-mission", "Queue a mission-end command for the vehicle's next contact");
  end->add_option("--db", o->db, "base store");
  end->callback([o] {
    link::BaseStore store(o->db);
    std::printf("queued mission end as command %llu\n",
                static_cast<unsigned long long>(store.QueueCommand(link::FrameType::kMissionEnd, "")));
  });
  CLI::App* plan = cmd->add_subcommand("send-mission", "Queue a new mission plan (validated here first) for the vehicle");
  plan->add_option("file", o->file, "mission file")->required()->check(CLI::ExistingFile);
  plan->add_option("--db", o->db, "base store");
  plan->callback([o] {
    std::ifstream f(o->file);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    // Validated against the default site and airframe limits here; the vehicle validates it
    // again against its own before applying it between sorties.
    mission::ParseMission(text, o->file, mission::SiteOrigin{}, trajectory::Limits{});  // throws naming file:line:key
    link::BaseStore store(o->db);
    std::printf("queued mission %s as command %llu\n", o->file.c_str(),
                static_cast<unsigned long long>(store.QueueCommand(link::FrameType::kMissionPlan, text)));
  });
  CLI::App* status = cmd->add_subcommand("status", "Records stored and commands not yet delivered");
  status->add_option("--db", o->db, "base store");
  status->callback([o] {
    link::BaseStore store(o->db);
    std::printf("%s: %lld records, %zu commands waiting\n", o->db.c_str(), static_cast<long long>(store.Count()),
                store.Undelivered().size());
  });
}

void AddLinkCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("link", "The vehicle's side of the payload link, by hand");
  cmd->require_subcommand(1);
  struct Opts {
    std::string db = "payload.db", key = "link.key";
    int port = 14650, window = 8;
    uint32_t id = 100;
  };
  auto* o = Keep<Opts>();
  CLI::App* dl = cmd->add_subcommand("downlink", "Send every pending record to the base now and take its commands");
  dl->add_option("--db", o->db, "onboard payload store (SQLite)");
  dl->add_option("--key", o->key, "pre-shared key file (mode 0600)");
  dl->add_option("--port", o->port, "base station port on 127.0.0.1");
  dl->add_option("--vehicle-id", o->id, "this vehicle's sender id");
  dl->add_option("--window", o->window, "records in flight before waiting for acknowledgements")->check(CLI::Range(1, 256));
  dl->callback([o] {
    const link::Key key = link::LoadKeyFile(o->key);
    link::VehicleStore store(o->db);
    const link::LinkCounters c = link::RunDownlink(&store, key, o->id, o->port, o->window, 5000, 60'000, &WallClockNs);
    PrintCounters("vehicle", c);
    std::printf("vehicle: %lld records pending\n", static_cast<long long>(store.PendingCount()));
    if (!c.error.empty()) SetExitCode(3);
  });
  CLI::App* st = cmd->add_subcommand("status", "Records pending in the onboard store and commands received");
  st->add_option("--db", o->db, "onboard payload store");
  st->callback([o] {
    link::VehicleStore store(o->db);
    std::printf("%s: %lld records pending, %zu commands received\n", o->db.c_str(),
                static_cast<long long>(store.PendingCount()), store.Commands().size());
  });
}

}  // namespace roost::app
