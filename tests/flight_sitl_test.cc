// The 6-DoF stack flying in the simulated world (software in the loop): a GPS-only sortie from
// the pad and back, in calm air and in gusty wind; a five-minute survey against truth; a GPS
// outage in flight; the pad's magnetic disturbance at take-off; and record → replay bit-exact.
// Controllers fly on the estimator's output only; truth is read here, never by the stack.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "apps/roost/sortie_report.h"
#include "apps/roost/system_setup.h"
#include "logs/recorder.h"
#include "modules/estimator/msgs.h"
#include "modules/autonomy/core/master.h"
#include "modules/autonomy/msgs.h"
#include "modules/registry.h"
#include "modules/sim/msgs.h"
#include "modules/vision/msgs.h"
#include "replay/replay.h"
#include "runtime/testing/alloc_counter.h"

namespace roost {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

template <class T>
const T& Value(const Graph& g, const std::string& channel) {
  const T* v = g.FindValue<T>(channel);
  EXPECT_NE(v, nullptr) << channel;
  return *v;
}

// Calls `f` after every tick (observation only).
class Probe final : public TickObserver {
 public:
  explicit Probe(std::function<void(int64_t)> f) : f_(std::move(f)) {}
  void OnTickEnd(int64_t tick, const Graph&) override { f_(tick); }

 private:
  std::function<void(int64_t)> f_;
};

// The shipped schedule flies until told to stop (the main job); these tests fly one sortie.
app::SimOverrides OneSortie(app::SimOverrides o) {
  o.stack_sets.insert(o.stack_sets.begin(), "master.sorties=1");
  return o;
}

struct Flight {
  app::SimSystem s;
  std::unique_ptr<app::SortieReport> report;
  explicit Flight(const app::SimOverrides& o = {}, uint64_t seed = 1, int threads = 0)
      : s(app::BuildSimSystem("schedules/roost_stack.yaml", "", seed, OneSortie(o), IoFacility::Mode::kInline,
                              threads)) {
    if (threads > 0) s.let->set_inline_below_ns(0);  // every LET job on a worker, cheap or not
    report = std::make_unique<app::SortieReport>(*s.world, *s.stack, s.drivers.get());
    EXPECT_TRUE(report->enabled());
    s.system->AddTickObserver(report.get());
  }
  // Runs until the sequencer is done (or the time runs out); returns the ticks run.
  int64_t RunUntilDone(double max_s) {
    int64_t t = 0;
    for (; t < static_cast<int64_t>(max_s * 1000); ++t) {
      s.system->Step(t);
      if (report->finished()) break;
    }
    return t;
  }
  void Print(const char* name) const {
    std::printf("[%s]\n%s", name, report->Summary().c_str());
  }
};

// The GPS error model (Gauss–Markov σ 0.8 m per horizontal axis): no filter can beat it
// without another absolute reference, so the horizontal bound is its two-axis RMS.
constexpr double kGpsHorizontalBound_m = 1.13;

TEST(FlightSitl, GpsOnlySortieInCalmAirLandsNearHome) {
  app::SimOverrides o;
  o.stack_sets = {"pilots.pilot.vision_landing=false"};
  Flight f(o);
  f.RunUntilDone(200);
  f.Print("calm");
  ASSERT_EQ(f.report->sorties().size(), 1u);
  EXPECT_FALSE(f.report->crashed());
  EXPECT_LT(f.report->sorties()[0].touchdown_W_m.norm(), 1.5);
  EXPECT_LT(f.report->tracking_rmse_m(), 0.1);
  EXPECT_LT(f.report->est_horizontal_rmse_m(), kGpsHorizontalBound_m);
  EXPECT_LT(f.report->est_velocity_rmse_mps(), 0.1);
  EXPECT_LT(f.report->est_tilt_rmse_rad(), 0.5 * kDeg);
  EXPECT_LT(f.report->est_yaw_rmse_rad(), 2.0 * kDeg);
}

// Vision landing (issue 7): approach, pad acquired, align, descend following the pad estimate;
// the pad charges only with every leg on it (0.29 m of margin from its centre).
TEST(FlightSitl, VisionLandingTouchesDownOnThePadAndCharges) {
  Flight f;
  bool charging = false;
  Probe probe([&](int64_t) {
    const auto* p = f.s.world->FindValue<sim::PowerTruth>("power.power_truth");
    if (p && p->on_pad && p->current_a < -0.1) charging = true;  // current into the pack
  });
  f.s.system->AddTickObserver(&probe);
  f.RunUntilDone(200);
  f.Print("vision landing");
  const auto& pad = Value<vision::PadEstimate>(*f.s.stack, "vision.pad");
  std::printf("pad estimate: accepted %d, rejected %d, last σ %.3f m\n", pad.accepted, pad.rejected, pad.sigma_p_m.x());
  ASSERT_EQ(f.report->sorties().size(), 1u);
  EXPECT_TRUE(f.report->sorties()[0].vision);
  EXPECT_FALSE(f.report->sorties()[0].fallback);
  EXPECT_TRUE(f.report->sorties()[0].on_pad);
  EXPECT_LT(f.report->sorties()[0].touchdown_W_m.norm(), 0.1);
  EXPECT_FALSE(f.report->crashed());
  EXPECT_TRUE(charging);
}

TEST(FlightSitl, GustyFiveMetrePerSecondWind) {
  app::SimOverrides o;
  o.world_sets = {"vehicle.wind_mean_W_mps=[5,0,0]", "vehicle.gust_sigma_mps=1.5"};
  Flight f(o, 2);
  f.RunUntilDone(200);
  f.Print("gusty");
  ASSERT_EQ(f.report->sorties().size(), 1u);
  EXPECT_FALSE(f.report->crashed());
  EXPECT_LT(f.report->tracking_rmse_m(), 0.3);
  EXPECT_LT(f.report->sorties()[0].touchdown_W_m.norm(), 1.5);
}

// The estimator issue's SITL accuracy test: five minutes of a continuous survey.
TEST(FlightSitl, FiveMinuteSurveyEstimatorAgainstTruth) {
  app::SimOverrides o;
  o.mission_file = "config/missions/survey.yaml";
  o.stack_sets = {"pilots.pilot.max_flight_s=360"};  // passes while one more fits in 6 min, then home
  Flight f(o, 3);
  f.RunUntilDone(480);
  f.Print("survey");
  ASSERT_EQ(f.report->sorties().size(), 1u);
  EXPECT_GT(f.report->sorties()[0].touchdown_s - f.report->sorties()[0].takeoff_s, 280.0);
  EXPECT_LT(f.report->est_horizontal_rmse_m(), kGpsHorizontalBound_m);
  EXPECT_LT(f.report->est_velocity_rmse_mps(), 0.1);
  EXPECT_LT(f.report->est_tilt_rmse_rad(), 0.5 * kDeg);
  EXPECT_LT(f.report->est_yaw_rmse_rad(), 2.0 * kDeg);
  EXPECT_LT(f.report->tracking_rmse_m(), 0.1);
}

TEST(FlightSitl, GpsOutageInFlightDriftsBoundedAndRejoinsWithinThreeSigma) {
  app::SimOverrides o;
  o.world_sets = {"faults.scenario=config/scenarios/gps_outage.yaml"};  // 60–70 s outage
  Flight f(o, 4);
  double sigma_before = 0, sigma_end = 0, err_end = 0, step = 0, sigma_at_rejoin = 0;
  Eigen::Vector3d p_prev = Eigen::Vector3d::Zero();
  Probe probe([&](int64_t tick) {
    const auto& nav = Value<estimator::NavState>(*f.s.stack, "estimator.nav");
    const auto& truth = Value<sim::Truth>(*f.s.world, "vehicle.truth");
    const double sig = nav.sigma_p_m.head<2>().norm();
    if (tick == 59'900) sigma_before = sig;
    if (tick == 70'200) {  // outage over and the 150 ms horizon past it
      sigma_end = sig;
      err_end = (nav.p_WB_m - truth.p_WB_m).head<2>().norm();
      sigma_at_rejoin = sig;
    }
    // Largest one-tick jump of the estimate after the rejoin, beyond the motion itself.
    if (tick > 70'150 && tick < 72'000) {
      const Eigen::Vector3d jump = nav.p_WB_m - p_prev - nav.v_W_mps * 1e-3;
      step = std::max(step, jump.head<2>().norm());
    }
    p_prev = nav.p_WB_m;
  });
  f.s.system->AddTickObserver(&probe);
  f.RunUntilDone(80);
  std::printf("outage: horizontal σ %.3f → %.3f m, error after 10 s %.3f m, largest rejoin step %.3f m\n",
              sigma_before, sigma_end, err_end, step);
  EXPECT_GT(sigma_end, sigma_before);
  EXPECT_LT(err_end, 3.0);
  EXPECT_LT(step, 3.0 * sigma_at_rejoin);
  EXPECT_FALSE(f.report->crashed());
}

// Drag fusion (issue 17): a 40 s GPS outage in the mission leg in a 4 m/s wind. The IMU alone
// drifted 20-45 m over seeds 11-18; the rotor drag with the wind learnt while GPS was good
// keeps it to a few metres. The same seed with drag fusion off is the baseline.
TEST(FlightSitl, DragFusionBoundsTheDriftOfAFortySecondGpsOutageInWind) {
  auto drift = [](bool drag) {
    app::SimOverrides o;
    o.world_sets = {"faults.scenario=tests/data/scenarios/gps_outage_40s_in_mission.yaml",
                    "vehicle.wind_mean_W_mps=[4,0,0]"};
    // Flown on through the outage (the default policy comes home), so the drift is the filter's.
    o.stack_sets = {std::string("estimator.filter.drag_fusion=") + (drag ? "true" : "false"), "health.gps.policy=continue"};
    Flight f(o, 5);
    double err = -1, wind_e = 0;
    Probe probe([&](int64_t tick) {
      if (tick != 79'900) return;  // GPS returns at 80 s
      const auto& nav = Value<estimator::NavState>(*f.s.stack, "estimator.nav");
      const auto& truth = Value<sim::Truth>(*f.s.world, "vehicle.truth");
      err = (nav.p_WB_m - truth.p_WB_m).head<2>().norm();
      wind_e = Value<estimator::EstimatorHealth>(*f.s.stack, "estimator.health").wind_W_mps.x();
    });
    f.s.system->AddTickObserver(&probe);
    f.RunUntilDone(80);
    EXPECT_FALSE(f.report->crashed());
    return std::make_pair(err, wind_e);
  };
  const auto [with, wind] = drift(true);
  const auto [without, unused] = drift(false);
  std::printf("40 s outage in 4 m/s wind: drift %.2f m with drag fusion, %.2f m without; wind east %.2f m/s\n",
              with, without, wind);
  ASSERT_GE(with, 0.0);
  EXPECT_LT(with, 8.0);
  EXPECT_LT(with, 0.5 * without);
  EXPECT_NEAR(wind, 4.0, 0.5);
}

TEST(FlightSitl, PadMagneticDisturbanceDoesNotJumpTheHeading) {
  Flight f;
  double worst_yaw = 0;
  Probe probe([&](int64_t tick) {
    const auto& st = Value<autonomy::AutonomyStatus>(*f.s.stack, "master.status");
    if (st.state != static_cast<int32_t>(autonomy::MasterState::kTakeoff)) return;
    const auto& nav = Value<estimator::NavState>(*f.s.stack, "estimator.nav");
    const auto& truth = Value<sim::Truth>(*f.s.world, "vehicle.truth");
    const Eigen::Matrix3d Re = nav.q_WB.toRotationMatrix(), Rt = truth.q_WB.toRotationMatrix();
    const double dyaw = std::remainder(std::atan2(Re(1, 0), Re(0, 0)) - std::atan2(Rt(1, 0), Rt(0, 0)), 2 * M_PI);
    worst_yaw = std::max(worst_yaw, std::abs(dyaw));
    (void)tick;
  });
  f.s.system->AddTickObserver(&probe);
  f.RunUntilDone(20);
  std::printf("worst yaw error climbing out of the pad's field: %.2f deg\n", worst_yaw / kDeg);
  EXPECT_GT(worst_yaw, 0.0);
  EXPECT_LT(worst_yaw, 2.0 * kDeg);
}

TEST(FlightSitl, NonFiniteImuSamplesInFlightAreCountedAndTheFlightGoesOn) {
  app::SimOverrides o;
  o.world_sets = {"faults.scenario=tests/data/scenarios/imu_faults_in_flight.yaml"};
  Flight f(o, 6);
  f.RunUntilDone(200);
  const auto& h = Value<estimator::EstimatorHealth>(*f.s.stack, "estimator.health");
  std::printf("IMU samples refused: %lld; boundary report: %s", static_cast<long long>(h.imu_invalid),
              f.s.system->boundary().InvalidSummary().c_str());
  EXPECT_EQ(h.imu_invalid, 20);
  ASSERT_EQ(f.report->sorties().size(), 1u);
  EXPECT_FALSE(f.report->crashed());
  EXPECT_LT(f.report->est_horizontal_rmse_m(), kGpsHorizontalBound_m);
}

// The 1 kHz path (estimator, attitude and rate control, mixer, the world) allocates nothing:
// only ticks where the 20 Hz group runs (trajectory planning) may.
TEST(FlightSitl, NoAllocationOutsideTheTwentyHertzTicks) {
  Flight f;
  int64_t t = 0;
  for (; t < 25'000; ++t) f.s.system->Step(t);  // initialised, airborne, flying the mission
  int64_t worst = 0, ticks = 0;
  for (; t < 35'000; ++t) {
    const bool twenty_hz = t % 50 == 4;
    testing::ScopedAllocCounter c;
    f.s.system->Step(t);
    if (!twenty_hz) {
      worst = std::max(worst, c.count());
      ++ticks;
    }
  }
  EXPECT_EQ(f.report->state(), static_cast<int32_t>(autonomy::MasterState::kMission));
  EXPECT_EQ(worst, 0) << "over " << ticks << " ticks";
}

// The camera rendering and vision as LET jobs on two worker threads: a whole sortie, landing
// included, gives the output digest chain and module states of the inline run.
TEST(FlightSitl, LetJobsOnWorkerThreadsFlyTheInlineSortieBitForBit) {
  uint64_t chain[2] = {0, 0}, stack_state[2] = {0, 0}, world_state[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    Flight f({}, 1, k == 0 ? 0 : 2);
    app::DigestChain c;
    f.s.system->AddTickObserver(&c);
    f.RunUntilDone(200);
    ASSERT_EQ(f.report->sorties().size(), 1u);
    EXPECT_TRUE(f.report->sorties()[0].vision);
    chain[k] = c.value();
    stack_state[k] = f.s.stack->StateDigest();
    world_state[k] = f.s.world->StateDigest();
    if (k == 1) {
      const LetExecutor::Stats st = f.s.let->stats();
      EXPECT_GT(st.released - st.inline_runs, 1000) << "jobs must have run on the workers";
    }
  }
  EXPECT_EQ(chain[0], chain[1]);
  EXPECT_EQ(stack_state[0], stack_state[1]);
  EXPECT_EQ(world_state[0], world_state[1]);
}

TEST(FlightSitl, RecordedSortieReplaysBitExactly) {
  const std::string dir = (fs::temp_directory_path() / ("roost_sitl_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  {
    Flight f;
    logs::RecorderOptions ro;
    ro.dir = dir;
    ro.world = f.s.world.get();
    ro.lossless = true;  // lockstep: wait for the writer rather than drop frames on a busy machine
    logs::Recorder rec(*f.s.system, app::MakeLogMeta(f.s, 1, "sitl"), ro);
    std::string err;
    ASSERT_TRUE(rec.Start(0, &err)) << err;
    f.RunUntilDone(200);  // a whole sortie: initialisation to touch-down and rest
    EXPECT_EQ(f.report->sorties().size(), 1u);
    EXPECT_EQ(rec.Finish().dropped, 0);
  }
  std::string err;
  const auto files = replay::LogFilesOf(dir, &err);
  ASSERT_FALSE(files.empty()) << err;
  const replay::ReplayResult r = replay::Replay(files, AllModules(), {});
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.bit_exact) << r.Format();
  EXPECT_GT(r.values_compared, 10'000);
  // A changed controller gain diverges, and the report names the module.
  replay::ReplayOptions changed;
  changed.sets = {"position.gains.kp=[5,5,10]"};
  const replay::ReplayResult d = replay::Replay(files, AllModules(), changed);
  EXPECT_FALSE(d.bit_exact);
  EXPECT_NE(d.Format().find("position"), std::string::npos) << d.Format();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roost
