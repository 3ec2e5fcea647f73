// The autonomy engine flying the 6-DoF stack in the simulated world: a three-sortie campaign
// with recharging, each operator command, low and critical battery, tag loss in the descent,
// a charger without current and a GPS outage under each configured policy. Every flight is
// recorded and replayed, and must replay bit-exactly. Truth is read here, never by the stack.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "apps/roost/sortie_report.h"
#include "apps/roost/system_setup.h"
#include "logs/recorder.h"
#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/failure_detector.h"
#include "modules/autonomy/core/master.h"
#include "modules/autonomy/msgs.h"
#include "modules/io/home_store.h"
#include "modules/io/msgs.h"
#include "modules/link/session.h"
#include "modules/link/stores.h"
#include "modules/registry.h"
#include "modules/sim/msgs.h"
#include "replay/replay.h"
#include "runtime/wall_clock.h"

namespace roost {
namespace {

namespace fs = std::filesystem;
using autonomy::MasterState;

struct Outcome {
  std::vector<app::SortieRecord> sorties;
  std::vector<MasterState> states;  // every master state entered, in order
  autonomy::AutonomyStatus status;
  autonomy::AutopilotStatus pilots;
  int captures = 0;  // payload triggers (autonomy.payload's capture ids)
  bool crashed = false;
  int64_t ticks = 0;
  bool replay_bit_exact = false;
  std::string replay_report;
};

class StateTrace final : public TickObserver {
 public:
  explicit StateTrace(const Graph& stack) : st_(stack.FindValue<autonomy::AutonomyStatus>("master.status")) {}
  void OnTickEnd(int64_t, const Graph&) override {
    const auto s = static_cast<MasterState>(st_->state);
    if (states.empty() || states.back() != s) states.push_back(s);
  }
  std::vector<MasterState> states;

 private:
  const autonomy::AutonomyStatus* st_;
};

bool Entered(const Outcome& o, MasterState s) {
  for (MasterState x : o.states) {
    if (x == s) return true;
  }
  return false;
}

// Flies until the campaign is finished or `max_s`, recording, then replays the log.
Outcome Fly(const std::string& name, app::SimOverrides ov, double max_s, uint64_t seed = 1,
            std::function<bool(const Outcome&, const app::SortieReport&)> stop = nullptr) {
  const std::string dir = (fs::temp_directory_path() / ("roost_autonomy_" + name + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  Outcome o;
  {
    app::SimSystem s = app::BuildSimSystem("schedules/roost_stack.yaml", "", seed, ov);
    app::SortieReport report(*s.world, *s.stack, s.drivers.get());
    s.system->AddTickObserver(&report);
    StateTrace trace(*s.stack);
    s.system->AddTickObserver(&trace);
    logs::RecorderOptions ro;
    ro.dir = dir;
    ro.world = s.world.get();
    ro.lossless = true;
    logs::Recorder rec(*s.system, app::MakeLogMeta(s, seed, name), ro);
    std::string err;
    EXPECT_TRUE(rec.Start(0, &err)) << err;
    int64_t t = 0;
    for (; t < static_cast<int64_t>(max_s * 1000); ++t) {
      s.system->Step(t);
      if (report.finished()) break;
      if (stop && t % 50 == 0) {
        o.states = trace.states;
        if (stop(o, report)) break;
      }
    }
    EXPECT_EQ(rec.Finish().dropped, 0);
    o.ticks = t;
    o.sorties = report.sorties();
    o.states = trace.states;
    o.status = *s.stack->FindValue<autonomy::AutonomyStatus>("master.status");
    o.pilots = *s.stack->FindValue<autonomy::AutopilotStatus>("pilots.status");
    o.captures = static_cast<int>(s.stack->FindValue<io::PayloadTrigger>("payload.trigger")->capture_id);
    o.crashed = report.crashed();
    std::printf("[%s] %.1f s simulated\n%s%s", name.c_str(), t * 1e-3, report.SortieTable().c_str(),
                report.Summary().c_str());
    std::string states;
    for (MasterState x : o.states) states += std::string(autonomy::MasterStateName(x)) + " ";
    std::printf("master: %s\n", states.c_str());
  }
  std::string err;
  const auto files = replay::LogFilesOf(dir, &err);
  EXPECT_FALSE(files.empty()) << err;
  const replay::ReplayResult r = replay::Replay(files, AllModules(), {});
  EXPECT_TRUE(r.ok) << r.error;
  o.replay_bit_exact = r.bit_exact;
  o.replay_report = r.Format();
  fs::remove_all(dir);
  return o;
}

app::SimOverrides Sets(std::vector<std::string> stack, std::vector<std::string> world = {},
                       std::vector<std::string> drivers = {}) {
  app::SimOverrides o;
  o.stack_sets = std::move(stack);
  o.world_sets = std::move(world);
  o.driver_sets = std::move(drivers);
  return o;
}

TEST(AutonomySitl, OneSortieEndToEnd) {
  const Outcome o = Fly("one", Sets({"master.sorties=1"}), 300);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_TRUE(o.sorties[0].vision);
  EXPECT_LT(o.sorties[0].touchdown_W_m.norm(), 0.1);
  EXPECT_EQ(o.status.state, static_cast<int32_t>(MasterState::kDone));
  EXPECT_EQ(o.pilots.invalid_transitions, 0);
  const std::vector<MasterState> want = {MasterState::kBoot, MasterState::kCharging, MasterState::kTakeoff,
                                         MasterState::kMission, MasterState::kLanding, MasterState::kCharging,
                                         MasterState::kDone};
  EXPECT_EQ(o.states, want);
  EXPECT_FALSE(o.crashed);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// Three sorties, recharging to 95 % between them: every landing on the pad, every charge
// counted, and the battery is full again before each take-off.
TEST(AutonomySitl, ThreeSortieCampaignWithRecharging) {
  const Outcome o = Fly("campaign", Sets({"master.sorties=3", "health.takeoff_soc=0.95"}), 1800);
  ASSERT_EQ(o.sorties.size(), 3u);
  for (const auto& s : o.sorties) {
    EXPECT_TRUE(s.on_pad) << s.sortie;
    EXPECT_LT(s.touchdown_W_m.norm(), 0.1) << s.sortie;
    EXPECT_GE(s.soc_takeoff, 0.94) << s.sortie;
    EXPECT_LT(s.soc_landing, s.soc_takeoff) << s.sortie;
  }
  EXPECT_GT(o.sorties[0].charge_s, 60.0);
  EXPECT_GT(o.sorties[1].charge_s, 60.0);
  EXPECT_EQ(o.status.charge_cycles, 2);
  EXPECT_EQ(o.status.sorties_done, 3);
  EXPECT_EQ(o.pilots.invalid_transitions, 0);
  EXPECT_FALSE(o.crashed);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

TEST(AutonomySitl, ReturnToHomeCommand) {
  const Outcome o = Fly("rth", Sets({"master.sorties=1"}, {"faults.scenario=tests/data/scenarios/cmd_return_to_home.yaml"}), 300);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_NE(o.sorties[0].events.find("cmd_return_to_home"), std::string::npos) << o.sorties[0].events;
  EXPECT_LT(o.sorties[0].touchdown_s, 80.0);  // the mission alone runs to ≈ 84 s before the return
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_EQ(o.status.commands, 1);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

TEST(AutonomySitl, ForceLandWaitsForForceTakeoff) {
  const Outcome o = Fly("forceland", Sets({"master.sorties=2"}, {"faults.scenario=tests/data/scenarios/cmd_force_land_then_takeoff.yaml"}), 900);
  ASSERT_EQ(o.sorties.size(), 2u);
  EXPECT_TRUE(Entered(o, MasterState::kLandingPause));
  EXPECT_TRUE(Entered(o, MasterState::kPaused));
  // Paused on the pad (fully charged long before) until the command at 400 s.
  EXPECT_GT(o.sorties[1].takeoff_s, 400.0);
  EXPECT_LT(o.sorties[1].takeoff_s, 415.0);  // estimator initialisation (10 s) and spin-up first
  EXPECT_EQ(o.status.commands, 2);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

TEST(AutonomySitl, EmergencyLandCommandDescendsInPlace) {
  const Outcome o = Fly("emergency", Sets({}, {"faults.scenario=tests/data/scenarios/cmd_emergency_land.yaml"}), 300);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(o.sorties[0].emergency);
  EXPECT_FALSE(o.sorties[0].on_pad);                 // where it was, not home
  EXPECT_GT(o.sorties[0].touchdown_W_m.norm(), 3.0);
  EXPECT_EQ(o.status.state, static_cast<int32_t>(MasterState::kAlert));
  EXPECT_FALSE(o.crashed);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// The operator's kill switch at 50 s, in the mission: the motors stop on the tick the command
// arrives (at 1 kHz, ahead of the mixer), the vehicle falls, the alert is raised.
TEST(AutonomySitl, TheKillSwitchStopsTheMotorsInFlight) {
  const Outcome o = Fly("kill", Sets({}, {"faults.scenario=tests/data/scenarios/cmd_kill.yaml"}), 70);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_EQ(o.status.state, static_cast<int32_t>(MasterState::kAlert));
  EXPECT_EQ(o.status.failure_reason, static_cast<int32_t>(autonomy::FailureReason::kKill));
  EXPECT_TRUE(o.crashed);  // from mission height, without rotors
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

TEST(AutonomySitl, EndMissionFromTheAirLandsAndStops) {
  const Outcome o = Fly("end", Sets({}, {"faults.scenario=tests/data/scenarios/cmd_end_mission.yaml"}), 400);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(Entered(o, MasterState::kLandingFinal));
  EXPECT_EQ(o.status.state, static_cast<int32_t>(MasterState::kDone));
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// A continuous survey ends when the sag-compensated state of charge reaches the return level.
TEST(AutonomySitl, LowBatteryReturnsHome) {
  app::SimOverrides ov = Sets({"master.sorties=1", "health.return_soc=0.85"});
  ov.mission_file = "config/missions/survey.yaml";
  const Outcome o = Fly("lowbat", ov, 900);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_NE(o.sorties[0].events.find("battery_return"), std::string::npos) << o.sorties[0].events;
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_LT(o.sorties[0].soc_landing, 0.86);
  EXPECT_GT(o.sorties[0].soc_landing, 0.75);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// A cell fails in the mission: the sag-compensated voltage falls below 3.2 V per cell, which is
// critical whatever the charge count says.
TEST(AutonomySitl, CriticalBatteryLandsInPlace) {
  const Outcome o = Fly("critical", Sets({}, {"faults.scenario=tests/data/scenarios/cell_failure_in_mission.yaml"}), 400);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(o.sorties[0].emergency);
  EXPECT_NE(o.sorties[0].events.find("battery_critical"), std::string::npos) << o.sorties[0].events;
  EXPECT_EQ(o.status.state, static_cast<int32_t>(MasterState::kAlert));
  EXPECT_FALSE(o.crashed);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// Tags hidden a second into the descent: stop, climb back to the approach height, acquire
// again and land.
TEST(AutonomySitl, TagOcclusionInTheDescentRetries) {
  // Find when the descent starts (deterministic for the seed), then hide the tags from 1.5 s
  // after it for 4 s.
  double descent_s = 0;
  {
    app::SimSystem s = app::BuildSimSystem("schedules/roost_stack.yaml", "", 1, Sets({"master.sorties=1"}));
    const auto* ps = s.stack->FindValue<autonomy::AutopilotStatus>("pilots.status");
    for (int64_t t = 0; t < 200'000; ++t) {
      s.system->Step(t);
      if (ps->pilot == static_cast<int32_t>(autonomy::Pilot::kLanding) &&
          ps->phase == static_cast<int32_t>(autonomy::LandingPhase::kDescend)) {
        descent_s = t * 1e-3;
        break;
      }
    }
  }
  ASSERT_GT(descent_s, 0);
  const std::string scen = (fs::temp_directory_path() / ("roost_occlusion_" + std::to_string(::getpid()) + ".yaml")).string();
  {
    std::ofstream f(scen);
    f << "scenario: tags-hidden-in-descent\nfaults:\n  - {type: tag_occlusion, start_s: " << descent_s + 1.5
      << ", duration_s: 4, fraction: 1.0}\n";
  }
  const Outcome o = Fly("occlusion", Sets({"master.sorties=1"}, {"faults.scenario=" + scen}), 400);
  fs::remove(scen);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_EQ(o.sorties[0].tag_retries, 1);
  EXPECT_TRUE(o.sorties[0].vision);
  EXPECT_FALSE(o.sorties[0].fallback);
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_LT(o.sorties[0].touchdown_W_m.norm(), 0.1);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

TEST(AutonomySitl, ChargerWithoutCurrentRelandsThenAlerts) {
  const Outcome o = Fly("nocurrent", Sets({}, {"faults.scenario=tests/data/scenarios/charger_no_current.yaml"}), 600);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_EQ(o.sorties[0].relands, 2);
  EXPECT_EQ(o.status.state, static_cast<int32_t>(MasterState::kAlert));
  EXPECT_EQ(o.status.alert_reason, static_cast<int32_t>(autonomy::Reason::kNoChargeCurrent));
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_FALSE(o.crashed);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// A GPS outage at 60–70 s, in the mission, under each policy.
TEST(AutonomySitl, GpsOutagePolicyHoldThenResume) {
  const Outcome o = Fly("gps_hold", Sets({"master.sorties=1", "health.gps.policy=hold"},
                                         {"faults.scenario=config/scenarios/gps_outage.yaml"}), 400);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(Entered(o, MasterState::kHold));
  // Held, then back to the mission, which it finished.
  bool resumed = false;
  for (size_t i = 1; i < o.states.size(); ++i) resumed |= o.states[i - 1] == MasterState::kHold && o.states[i] == MasterState::kMission;
  EXPECT_TRUE(resumed);
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// The default: GPS lost for health.gps.timeout_s (3 s) in the mission ends it and comes home.
TEST(AutonomySitl, GpsOutagePolicyLand) {
  const Outcome o = Fly("gps_land", Sets({"master.sorties=1"},
                                         {"faults.scenario=config/scenarios/gps_outage.yaml"}), 400);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_NE(o.sorties[0].events.find("policy_land"), std::string::npos) << o.sorties[0].events;
  // Lands at once rather than finishing the mission: the landing starts at 63.1 s and touches
  // down at 90.05 s (89.95 s before the rotors' lag settled onto its command, 87.8 s before
  // that). Flying on, the mission ends at 84.5 s and it touches down at 110.05 s; the bound is
  // between the two.
  EXPECT_LT(o.sorties[0].touchdown_s, 100.0);
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

TEST(AutonomySitl, GpsOutagePolicyContinueFliesOn) {
  const Outcome o = Fly("gps_continue", Sets({"master.sorties=1", "health.gps.policy=continue"},
                                             {"faults.scenario=config/scenarios/gps_outage.yaml"}), 400);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(o.sorties[0].events.empty()) << o.sorties[0].events;
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

// The take-off point goes to the home store through the `home` sink; the next start reads it
// through the input boundary (and its replay needs no database).
TEST(AutonomySitl, HomeStoreKeepsTheTakeoffPointAcrossRestarts) {
  const std::string db = (fs::temp_directory_path() / ("roost_home_" + std::to_string(::getpid()) + ".sqlite")).string();
  fs::remove(db);
  const Outcome first =
      Fly("home1", Sets({"master.sorties=1"}, {}, {"home_store.path=" + db}), 300);
  ASSERT_EQ(first.sorties.size(), 1u);
  EXPECT_FALSE(first.pilots.home_from_store);
  {
    io::HomeStore store(db);
    EXPECT_EQ(store.Count(), 1);
    const io::HomeRecord h = store.Load();
    EXPECT_TRUE(h.valid);
    EXPECT_NEAR(h.lat_e7 * 1e-7, 47.3769, 1e-5);  // the pad, within a metre
    EXPECT_NEAR(h.lon_e7 * 1e-7, 8.5417, 1.5e-5);
  }
  const Outcome second =
      Fly("home2", Sets({"master.sorties=1"}, {}, {"home_store.path=" + db}), 300);
  ASSERT_EQ(second.sorties.size(), 1u);
  EXPECT_TRUE(second.pilots.home_from_store);
  EXPECT_LT((second.pilots.home_W_m.head<2>()).norm(), 1.0);
  EXPECT_TRUE(second.sorties[0].on_pad);
  EXPECT_TRUE(second.replay_bit_exact) << second.replay_report;
  fs::remove(db);
  fs::remove(db + "-wal");
  fs::remove(db + "-shm");
}

// The payload link in a campaign (issue 10): captures at every waypoint go to the onboard
// store, are downlinked while landed to a base station (served here in a thread), and a
// mission end queued at the base after the second sortie arrives through the link and the
// input boundary: the vehicle stays landed, done. The flight replays bit-exactly without the
// base station.
TEST(AutonomySitl, PayloadCapturesReachTheBaseOnceAndMissionEndComesByLink) {
  const std::string dir = (fs::temp_directory_path() / ("roost_link_campaign_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  link::WriteNewKeyFile(dir + "/link.key");
  const link::Key key = link::LoadKeyFile(dir + "/link.key");
  int port = 0;
  const int fd = link::OpenListener(0, &port);
  std::atomic<bool> stop{false};
  link::LinkCounters base_counters;
  std::thread base([&] {
    link::BaseStore b(dir + "/base.db");
    base_counters = link::RunBaseServer(&b, key, 1, fd, &stop, &UnixTimeS);
  });
  bool queued = false;
  const Outcome o =
      Fly("link",
          Sets({}, {},
               {"link.path=" + dir + "/payload.sqlite", "link.port=" + std::to_string(port),
                "link.key_file=" + dir + "/link.key", "link.downlink_period_s=20"}),
          4000, 1, [&](const Outcome&, const app::SortieReport& r) {
            if (!queued && r.sorties().size() >= 2 && r.sorties()[1].touchdown_s > 0) {
              link::BaseStore b(dir + "/base.db");
              b.QueueCommand(link::FrameType::kMissionEnd, "");
              queued = true;
            }
            return false;
          });
  stop = true;
  base.join();
  ::close(fd);
  EXPECT_TRUE(queued);
  EXPECT_FALSE(o.crashed);
  EXPECT_EQ(o.sorties.size(), 2u);
  EXPECT_EQ(static_cast<MasterState>(o.status.state), MasterState::kDone);
  EXPECT_GT(o.captures, 0);
  link::BaseStore b(dir + "/base.db");
  link::VehicleStore v(dir + "/payload.sqlite");
  std::printf("captures %d, at the base %lld (new %lld, duplicate %lld), pending onboard %lld\n", o.captures,
              static_cast<long long>(b.Count()), static_cast<long long>(base_counters.records_new),
              static_cast<long long>(base_counters.records_duplicate), static_cast<long long>(v.PendingCount()));
  EXPECT_EQ(b.Count(), o.captures);  // every capture, once
  EXPECT_EQ(base_counters.records_new, o.captures);
  EXPECT_EQ(v.PendingCount(), 0);
  EXPECT_TRUE(b.Undelivered().empty());
  int sortie1 = 0;
  for (const link::StoredRecord& s : b.All()) {
    EXPECT_EQ(s.record.width * s.record.height * 2, s.record.pixels.bytes.size());
    EXPECT_GE(s.record.waypoint, 0);
    sortie1 += s.record.sortie == 1;
  }
  EXPECT_EQ(sortie1 * 2, o.captures);  // the same waypoints in both sorties
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
  fs::remove_all(dir);
}


// Mission updates by link (issue 10): after the first sortie the base sends a malformed plan
// (rejected, the current mission stays) and then a valid two-waypoint plan, which the vehicle
// takes up at the next take-off, not before; then mission end.
TEST(AutonomySitl, NewMissionFromTheBaseIsValidatedAndAppliedBetweenSorties) {
  const std::string dir = (fs::temp_directory_path() / ("roost_link_mission_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  link::WriteNewKeyFile(dir + "/link.key");
  const link::Key key = link::LoadKeyFile(dir + "/link.key");
  int port = 0;
  const int fd = link::OpenListener(0, &port);
  std::atomic<bool> stop{false};
  std::thread base([&] {
    link::BaseStore b(dir + "/base.db");
    link::RunBaseServer(&b, key, 1, fd, &stop, &UnixTimeS);
  });
  const std::string bad = "mission: broken\nwaypoints: []\n";
  const std::string good =
      "mission: two-point\nmode: single\ngeofence: {radius_m: 60, min_altitude_m: 1, max_altitude_m: 30}\n"
      "waypoints:\n  - {x: 6, y: 0, z: 5}\n  - {x: 6, y: 6, z: 5, hover_s: 1}\n";
  int step = 0;
  // Charging to 95 % takes minutes: the plan arrives while the vehicle is on the pad.
  const Outcome o =
      Fly("link_mission",
          Sets({"health.takeoff_soc=0.95"}, {},
               {"link.path=" + dir + "/payload.sqlite", "link.port=" + std::to_string(port),
                "link.key_file=" + dir + "/link.key", "link.downlink_period_s=5"}),
          4000, 1, [&](const Outcome&, const app::SortieReport& r) {
            if (step == 0 && r.sorties().size() >= 1 && r.sorties()[0].touchdown_s > 0) {
              link::BaseStore b(dir + "/base.db");
              b.QueueCommand(link::FrameType::kMissionPlan, bad);
              b.QueueCommand(link::FrameType::kMissionPlan, good);
              step = 1;
            } else if (step == 1 && r.sorties().size() >= 2 && r.sorties()[1].touchdown_s > 0) {
              link::BaseStore b(dir + "/base.db");
              b.QueueCommand(link::FrameType::kMissionEnd, "");
              step = 2;
            }
            return false;
          });
  stop = true;
  base.join();
  ::close(fd);
  EXPECT_EQ(step, 2);
  ASSERT_EQ(o.sorties.size(), 2u);
  EXPECT_EQ(static_cast<MasterState>(o.status.state), MasterState::kDone);
  EXPECT_EQ(o.pilots.missions_received, 2);
  EXPECT_EQ(o.pilots.missions_rejected, 1);
  EXPECT_EQ(o.pilots.missions_applied, 1);
  EXPECT_FALSE(o.pilots.mission_pending);
  EXPECT_FLOAT_EQ(o.pilots.fence_radius_m, 60.0);  // the new mission's geofence is the one in force
  // The default mission has four waypoints, the new one two: 4 + 2 captures.
  EXPECT_EQ(o.captures, 6);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
  fs::remove_all(dir);
}

// A rotor lost in the mission: the vehicle flips. The failure detector must cut every motor
// within 100 ms of the true tilt passing 100°, and the master must go to alert with the crash
// as its reason; the flight before the loss must not trigger it.
TEST(AutonomySitl, MotorLossFlipCutsTheMotorsWithinATenthOfASecond) {
  const std::string scen = (fs::temp_directory_path() / ("roost_motor_loss_" + std::to_string(::getpid()) + ".yaml")).string();
  {
    std::ofstream f(scen);
    f << "scenario: motor-loss\nfaults:\n  - {type: motor_failure, start_s: 45, motor: 1}\n";
  }
  app::SimSystem s = app::BuildSimSystem("schedules/roost_stack.yaml", "", 3,
                                         Sets({"master.sorties=1"}, {"faults.scenario=" + scen}));
  const auto* truth = s.world->FindValue<sim::Truth>("vehicle.truth");
  const auto* motors = s.stack->FindValue<io::MotorCommand>("attitude.motors");
  const auto* status = s.stack->FindValue<autonomy::AutonomyStatus>("master.status");
  const auto* failure = s.stack->FindValue<autonomy::FailureReport>("failure.report");
  ASSERT_TRUE(truth && motors && status && failure);
  int64_t flipped = -1, cut = -1, detected_before_fault = 0;
  for (int64_t t = 0; t < 60'000; ++t) {
    s.system->Step(t);
    if (t < 45'000 && failure->reason != 0) ++detected_before_fault;
    const Eigen::Vector3d z = truth->q_WB * Eigen::Vector3d::UnitZ();
    if (flipped < 0 && std::acos(std::clamp(z.z(), -1.0, 1.0)) > 100.0 * M_PI / 180.0) flipped = t;
    const bool off = motors->throttle[0] == 0 && motors->throttle[1] == 0 && motors->throttle[2] == 0 &&
                     motors->throttle[3] == 0;
    if (cut < 0 && t > 45'000 && off) cut = t;
    if (cut >= 0 && t > cut + 500) break;
  }
  fs::remove(scen);
  EXPECT_EQ(detected_before_fault, 0);
  ASSERT_GE(flipped, 0) << "the vehicle did not flip";
  ASSERT_GE(cut, 0) << "the motors were never cut";
  std::printf("flip (truth tilt > 100 deg) at %.3f s, motors cut at %.3f s (%+lld ms), master failure_reason %d\n",
              flipped * 1e-3, cut * 1e-3, static_cast<long long>(cut - flipped), status->failure_reason);
  EXPECT_LE(cut - flipped, 100);
  EXPECT_EQ(static_cast<MasterState>(status->state), MasterState::kAlert);
  EXPECT_EQ(status->alert_reason, static_cast<int32_t>(autonomy::Reason::kCrashDetected));
  EXPECT_NE(status->failure_reason, 0);
}

// GPS lost on the pad at the first take-off: the estimator cannot initialise; the take-off is
// deferred (back to the pad, the same sortie), retried, and flown once GPS is back. No alert.
TEST(AutonomySitl, GpsOutageOnThePadDefersTheTakeoffInsteadOfAnAlert) {
  const std::string scen = (fs::temp_directory_path() / ("roost_pad_outage_" + std::to_string(::getpid()) + ".yaml")).string();
  {
    std::ofstream f(scen);
    f << "scenario: gps-lost-on-the-pad\nfaults:\n  - {type: gps_outage, start_s: 0, duration_s: 45}\n";
  }
  const Outcome o = Fly("pad_outage", Sets({"master.sorties=1"}, {"faults.scenario=" + scen}), 400);
  fs::remove(scen);
  ASSERT_EQ(o.sorties.size(), 1u);
  EXPECT_TRUE(o.sorties[0].on_pad);
  EXPECT_GT(o.sorties[0].takeoff_s, 45.0);  // flown after GPS came back
  EXPECT_EQ(static_cast<MasterState>(o.status.state), MasterState::kDone);
  EXPECT_FALSE(Entered(o, MasterState::kAlert));
  EXPECT_EQ(o.status.sortie, 1);
  EXPECT_EQ(o.status.charge_cycles, 0);
  int takeoffs = 0;
  for (MasterState x : o.states) takeoffs += x == MasterState::kTakeoff;
  EXPECT_GE(takeoffs, 2);
  EXPECT_TRUE(o.replay_bit_exact) << o.replay_report;
}

}  // namespace
}  // namespace roost
