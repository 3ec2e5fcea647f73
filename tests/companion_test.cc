// The companion role (issue 21) in one process: schedules/roost_companion.yaml flies in
// schedules/world_6dof_fc.yaml, whose flight controller (control.fc_attitude on its own
// estimator.ekf) closes the attitude loop on the stack's setpoints. One sortie must land on the
// pad by vision and replay bit-exactly; with the companion's setpoints cut in flight (the
// companion process killed), the controller must land the vehicle on its own and disarm.
// Truth is read here, never by either stack.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "apps/roost/sortie_report.h"
#include "apps/roost/system_setup.h"
#include "logs/recorder.h"
#include "modules/autonomy/msgs.h"
#include "modules/io/msgs.h"
#include "modules/registry.h"
#include "modules/sim/msgs.h"
#include "replay/replay.h"

namespace roost {
namespace {

namespace fs = std::filesystem;

// Forwards the stack's outputs to the world until `cut_tick`, then nothing: the link to the
// companion gone, the companion itself still running (its outputs go nowhere).
class CutLink final : public OutputSink {
 public:
  CutLink(OutputSink* to, int64_t cut_tick) : to_(to), cut_tick_(cut_tick) {}
  void OnOutput(int64_t tick, int sink, const Channel& value) override {
    if (tick < cut_tick_) to_->OnOutput(tick, sink, value);
  }

 private:
  OutputSink* to_;
  int64_t cut_tick_;
};

app::SimOverrides OneSortie() {
  app::SimOverrides o;
  o.stack_sets = {"master.sorties=1"};
  return o;
}

TEST(Companion, OneSortieLandsOnThePadAndReplaysBitExactly) {
  const std::string dir = (fs::temp_directory_path() / ("roost_companion_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  {
    app::SimSystem s = app::BuildSimSystem("schedules/roost_companion.yaml", "", 3, OneSortie());
    EXPECT_EQ(s.world->schedule().file, "schedules/world_6dof_fc.yaml");
    app::SortieReport report(*s.world, *s.stack, s.drivers.get());
    s.system->AddTickObserver(&report);
    logs::RecorderOptions ro;
    ro.dir = dir;
    ro.world = s.world.get();
    ro.lossless = true;
    logs::Recorder rec(*s.system, app::MakeLogMeta(s, 3, "companion"), ro);
    std::string err;
    ASSERT_TRUE(rec.Start(0, &err)) << err;
    int64_t t = 0;
    for (; t < 300'000 && !report.finished(); ++t) s.system->Step(t);
    EXPECT_EQ(rec.Finish().dropped, 0);
    std::printf("%s%s", report.SortieTable().c_str(), report.Summary().c_str());
    ASSERT_EQ(report.sorties().size(), 1u);
    EXPECT_TRUE(report.sorties()[0].on_pad);
    EXPECT_TRUE(report.sorties()[0].vision);
    EXPECT_LT(report.sorties()[0].touchdown_W_m.norm(), 0.1);
    EXPECT_FALSE(report.crashed());
    // The controller flew it: armed for the flight, no failsafe, disarmed at the end.
    const auto* fc = s.world->FindValue<io::FcStatus>("fc.status");
    ASSERT_NE(fc, nullptr);
    EXPECT_FALSE(fc->armed);
    EXPECT_EQ(fc->failsafe, 0);
  }
  std::string err;
  const auto files = replay::LogFilesOf(dir, &err);
  ASSERT_FALSE(files.empty()) << err;
  const replay::ReplayResult r = replay::Replay(files, AllModules(), {});
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.bit_exact) << r.Format();
  fs::remove_all(dir);
}

TEST(Companion, ControllerLandsOnItsOwnWhenTheCompanionGoesSilent) {
  // A drawn airframe (its true mass and rotor constants off the controller's model), as flown.
  app::SimOverrides ov = OneSortie();
  ov.airframe_seed = 2;
  app::SimSystem s = app::BuildSimSystem("schedules/roost_companion.yaml", "", 4, ov);
  const auto* truth = s.world->FindValue<sim::Truth>("vehicle.truth");
  const auto* fc = s.world->FindValue<io::FcStatus>("fc.status");
  ASSERT_NE(truth, nullptr);
  ASSERT_NE(fc, nullptr);
  // Fly until into the mission (above 3.5 m, faster than 1.5 m/s), then cut the link.
  int64_t t = 0;
  for (; t < 200'000 && !(truth->p_WB_m.z() > 3.5 && truth->v_W_mps.head<2>().norm() > 1.5); ++t) s.system->Step(t);
  ASSERT_LT(t, 200'000) << "never airborne";
  const double cut_alt_m = truth->p_WB_m.z();
  const double cut_speed_mps = truth->v_W_mps.head<2>().norm();
  const int64_t cut_tick = t;
  const Eigen::Vector2d cut_xy = truth->p_WB_m.head<2>();
  Eigen::Vector2d touchdown_xy = cut_xy;
  System cut(s.stack.get(), s.source.get());
  CutLink link(s.source.get(), t);
  cut.AddSink(&link);
  double min_vz = 0.0, touchdown_vz = 0.0;
  int64_t landed_tick = -1, failsafe_tick = -1;
  bool was_airborne = true;
  for (int64_t end = t + 120'000; t < end; ++t) {
    cut.Step(t);
    if (failsafe_tick < 0 && fc->failsafe == 1) failsafe_tick = t;
    min_vz = std::min(min_vz, truth->v_W_mps.z());
    int legs = 0;
    for (bool c : truth->leg_contact) legs += c;
    if (was_airborne && legs >= 3) {
      touchdown_vz = truth->v_W_mps.z();
      touchdown_xy = truth->p_WB_m.head<2>();
      was_airborne = false;
    }
    if (fc->failsafe == 2 && !fc->armed) {
      landed_tick = t;
      break;
    }
  }
  std::printf("cut at %.1f m, %.1f m/s; failsafe after %.3f s; landed, disarmed after %.1f s; fastest sink %.2f m/s, "
              "%.2f m/s at touch-down, %.2f m from where it was cut\n",
              cut_alt_m, cut_speed_mps, (failsafe_tick - cut_tick) * 1e-3, (landed_tick - cut_tick) * 1e-3, min_vz,
              touchdown_vz, (touchdown_xy - cut_xy).norm());
  // It brakes on its own estimate: down near where it was, not carried on by its speed.
  EXPECT_LT((touchdown_xy - cut_xy).norm(), 4.0);
  EXPECT_NEAR((failsafe_tick - cut_tick) * 1e-3, 0.5, 0.03);
  ASSERT_GT(failsafe_tick, 0) << "no failsafe";
  ASSERT_GT(landed_tick, 0) << "never landed and disarmed";
  // The offboard-loss timeout, 0.5 s (and a tick), then a descent at 0.5 m/s to the ground.
  // At about the 0.5 m/s it holds (on the model's hover thrust alone it sank at 0.9 m/s).
  EXPECT_LT(min_vz, -0.3);
  EXPECT_GT(min_vz, -0.7);
  EXPECT_GT(touchdown_vz, -1.0);
  // Disarmed: the rotors run down and stay stopped while the companion is still silent.
  for (int64_t end = t + 3000; t < end; ++t) cut.Step(t);
  double rotors = 0;
  for (double w : truth->rotor_radps) rotors = std::max(rotors, std::abs(w));
  EXPECT_LT(rotors, 1.0);
  EXPECT_FALSE(fc->armed);
  EXPECT_LT(truth->p_WB_m.z(), 0.5);
}

}  // namespace
}  // namespace roost
