// The filter on a kinematic flight through the simulator's sensor models: initialisation,
// accuracy, consistency (NEES over seeded runs), GPS outage, resets, bad samples, latency.
#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "modules/estimator/core/eskf.h"
#include "modules/estimator/tests/synthetic.h"

namespace roost::estimator {
namespace {

using testing::FlightProfile;
using testing::SensorWorld;

constexpr double kDeg = M_PI / 180.0;

struct Flight {
  EskfParams p;
  EskfState s;
  SensorWorld w;
  FlightProfile f;
  int64_t tick = 0;
  explicit Flight(uint64_t seed) {
    w.seed = seed;
    p.calibration = w.TrueCalibration();
    // The kinematic profile's accelerations are not a multirotor's (no rotor drag behind the
    // horizontal specific force): drag fusion is tested in the 6-DoF world (flight_sitl_test).
    p.drag_fusion = false;
    RequestInit(p, 0, InitHint{}, &s);
  }
  void Until(double t_s) {
    for (; tick <= static_cast<int64_t>(t_s * 1000); ++tick) w.Tick(f, tick, p, &s);
  }
};

TEST(EskfFilter, InitialisesAtRestAsThePaperDoes) {
  Flight r(1);
  r.Until(9.9);
  EXPECT_EQ(r.s.status, Status::kInitialising);
  r.Until(10.5);
  ASSERT_EQ(r.s.status, Status::kOk) << "imu " << r.s.init_n << " gps " << r.s.init_gps_n << " baro "
                                     << r.s.init_baro_n << " mag " << r.s.init_mag_n << " restarts "
                                     << r.s.init_restarts << " yaw source " << r.s.init_yaw_source;
  EXPECT_EQ(r.s.init_yaw_source, 1);  // magnetometer
  // Every navigation error inside 3σ of the filter's own covariance; tilt at rest shares the
  // horizontal accelerometer bias with the level prior, so it is bounded, not exact.
  const Eigen::Matrix<double, 9, 1> e = testing::NavError(r.f, r.s);
  for (int i = 0; i < 9; ++i) EXPECT_LT(std::abs(e(i)), 3 * std::sqrt(r.s.P(i, i))) << i;
  EXPECT_LT(e.segment<2>(6).norm(), 1.5 * kDeg) << e.transpose();
  EXPECT_LT(std::abs(e(8)), 3.0 * kDeg);
  EXPECT_LT((r.s.x.b_g_radps - r.w.imu_s.gyro_bias).norm(), 1e-3);
  // Only the bias along gravity is separable from tilt at rest.
  EXPECT_LT(std::abs(r.s.x.b_a_mps2.z() - r.w.imu_s.accel_bias.z()), 3 * std::sqrt(r.s.P(kBa + 2, kBa + 2)));
  EXPECT_LT(e.segment<3>(3).norm(), 0.05);
}

// One non-finite covariance entry anywhere, off the diagonal too, or a negative variance, is a
// filter failure.
TEST(EskfFilter, ANonFiniteCovarianceEntryOrNegativeVarianceFailsTheFilter) {
  Flight r(1);
  r.Until(10.5);
  ASSERT_EQ(r.s.status, Status::kOk);
  const int64_t now = r.s.last_imu_t_ns;
  const double bad[] = {std::nan(""), INFINITY, -INFINITY};
  for (double v : bad) {
    for (const auto& [i, j] : {std::pair{3, 17}, std::pair{30, 0}, std::pair{12, 12}}) {
      EskfState s = r.s;
      s.P(i, j) = v;
      UpdateHealth(r.p, now, &s);
      EXPECT_EQ(s.status, Status::kFailed) << v << " at " << i << "," << j;
    }
  }
  EskfState s = r.s;
  s.P(20, 20) = -1e-9;
  UpdateHealth(r.p, now, &s);
  EXPECT_EQ(s.status, Status::kFailed);
  s = r.s;
  UpdateHealth(r.p, now, &s);
  EXPECT_NE(s.status, Status::kFailed);
}

// Standby (landed, motors off): the filter stops, keeps what it learnt of the biases, takes no
// sample; the next initialisation brings it back to kOk from rest.
TEST(EskfFilter, StandbyStopsTheFilterAndTheNextInitialisationRestartsIt) {
  Flight r(1);
  r.f.rest_s = 1000.0;  // on the pad throughout
  r.Until(10.5);
  ASSERT_EQ(r.s.status, Status::kOk);
  const Eigen::Vector3d b_g = r.s.x.b_g_radps;
  Standby(&r.s);
  EXPECT_EQ(r.s.status, Status::kUninitialised);
  EXPECT_EQ(r.s.ring_count, 0);
  EXPECT_EQ(r.s.pending_count, 0);
  const Nominal x = r.s.x;
  const int64_t overflow = r.s.imu_overflow;
  r.Until(20.0);
  EXPECT_EQ(r.s.status, Status::kUninitialised);
  EXPECT_EQ(r.s.x.p_WI_m, x.p_WI_m);  // nothing propagated
  EXPECT_EQ(r.s.x.b_g_radps, b_g);
  RequestInit(r.p, r.tick * 1'000'000, InitHint{}, &r.s);
  r.Until(31.0);
  EXPECT_EQ(r.s.status, Status::kOk);
  EXPECT_LT((r.s.x.b_g_radps - r.w.imu_s.gyro_bias).norm(), 1e-3);
  EXPECT_EQ(r.s.imu_overflow, overflow);  // a stopped filter buffers nothing
}

TEST(EskfFilter, MovingDuringInitialisationRestartsTheAverage) {
  Flight r(2);
  r.f.rest_s = 3.0;  // moves at 3 s: ten still seconds never happen before
  r.Until(12.0);
  EXPECT_EQ(r.s.status, Status::kInitialising);
  EXPECT_GT(r.s.init_restarts, 0);
}

TEST(EskfFilter, DisturbedMagnetometerNeedsAYawSource) {
  Flight r(3);
  r.w.mag.pad_disturbance_t = Eigen::Vector3d(8e-6, -5e-6, 15e-6);  // vehicle on the metal pad
  r.Until(10.5);
  EXPECT_EQ(r.s.status, Status::kInitialising) << "a disturbed field must not initialise yaw";
  Flight h(3);
  h.w.mag.pad_disturbance_t = Eigen::Vector3d(8e-6, -5e-6, 15e-6);
  InitHint hint;
  hint.yaw_valid = true;
  hint.yaw_rad = 0.4;  // the pad heading the vehicle landed on
  RequestInit(h.p, 0, hint, &h.s);
  h.Until(10.5);
  ASSERT_EQ(h.s.status, Status::kOk);
  EXPECT_EQ(h.s.init_yaw_source, 2);
}

// A vehicle that turned on the pad at the motor cut (campaign 1400000 run 939: 32°) sits off
// the pad's heading: at the next initialisation the hint disagrees with the estimate the filter
// carried in, and the estimate wins; a hint that agrees is still taken.
TEST(EskfFilter, APadHeadingHintThatDisagreesWithThePreviousYawGivesWay) {
  auto reinit_with_hint = [](double hint_yaw) {
    Flight r(3);
    r.f.rest_s = 40.0;  // on the pad throughout
    r.w.mag.pad_disturbance_t = Eigen::Vector3d(8e-6, -5e-6, 15e-6);
    InitHint first;
    first.yaw_valid = true;
    first.yaw_rad = Yaw(Truth(r.f, 0.0).q_WB);
    RequestInit(r.p, 0, first, &r.s);
    r.Until(12.0);
    EXPECT_NE(r.s.status, Status::kInitialising);
    InitHint again;
    again.yaw_valid = true;
    again.yaw_rad = Yaw(Truth(r.f, 12.0).q_WB) + hint_yaw;  // off the heading the vehicle sits at
    RequestInit(r.p, r.tick * 1'000'000, again, &r.s);
    r.Until(24.0);
    EXPECT_NE(r.s.status, Status::kInitialising);  // degraded: the pad's field is not fused
    return std::make_pair(r.s.init_yaw_source,
                          std::abs(std::remainder(Yaw(r.s.x.q_WI) - Yaw(Truth(r.f, 24.0).q_WB), 2 * M_PI)));
  };
  const auto [far_source, far_err] = reinit_with_hint(0.6);
  EXPECT_EQ(far_source, 3);  // the previous estimate
  EXPECT_LT(far_err, 0.02);
  const auto [near_source, near_err] = reinit_with_hint(0.02);
  EXPECT_EQ(near_source, 2);  // the hint
  EXPECT_LT(near_err, 0.05);
}

// On the legs the drag cadence fuses zero velocity (airframes campaign run 305: a tilt error ran
// the estimate 1.2 m over the pad in 6 s while the vehicle sat still). A velocity error set into
// a resting filter without GPS is taken out within a second; without the ground flag it stays.
TEST(EskfFilter, OnTheLegsZeroVelocityIsFused) {
  auto residual_speed = [](bool on_ground) {
    Flight r(4);
    r.f.rest_s = 40.0;
    r.p.drag_fusion = true;  // the zero-velocity update rides the drag cadence
    r.Until(12.0);
    EXPECT_EQ(r.s.status, Status::kOk);
    r.s.on_ground = on_ground;
    r.w.gps_outage = true;  // nothing else knows the velocity (the fixes in flight drain first)
    r.Until(13.0);
    r.s.x.v_W_mps += Eigen::Vector3d(0.4, -0.3, 0.0);
    r.s.P.block<3, 3>(kV, kV) += Eigen::Matrix3d::Identity() * 0.25;
    r.Until(14.0);
    return r.s.x.v_W_mps.head<2>().norm();
  };
  EXPECT_LT(residual_speed(true), 0.05);
  EXPECT_GT(residual_speed(false), 0.3);
}

// The camera's ground velocity (vision.pad's flow) pulls a wrong velocity back while GPS is
// lost, and is left out while GPS aids.
TEST(EskfFilter, FlowVelocityIsFusedOnlyWithoutGps) {
  auto residual = [](bool gps_lost, bool with_flow, int64_t* excluded) {
    Flight r(6);
    r.Until(20.0);
    EXPECT_EQ(r.s.status, Status::kOk);
    r.w.gps_outage = gps_lost;
    r.Until(22.0);  // the fixes in flight drain, GPS stops aiding
    r.s.x.v_W_mps += Eigen::Vector3d(0.6, -0.5, 0.0);
    r.s.P.block<3, 3>(kV, kV) += Eigen::Matrix3d::Identity() * 0.5;
    for (int i = 0; i < 40; ++i) {  // 20 Hz for 2 s, each 60 ms old when it arrives
      const double t = 22.0 + 0.05 * (i + 1);
      r.Until(t);
      if (with_flow) {
        const int64_t t_meas = static_cast<int64_t>((t - 0.06) * 1e9);
        const Eigen::Vector3d v = testing::Truth(r.f, t - 0.06).v_W_mps;
        AddFlow(r.p, {t_meas, v.head<2>(), 0.2}, &r.s);
      }
    }
    r.Until(24.5);
    *excluded = r.s.flow.excluded;
    return (r.s.x.v_W_mps - testing::Truth(r.f, 24.5).v_W_mps).head<2>().norm();
  };
  int64_t excluded = 0;
  const double with = residual(true, true, &excluded);
  EXPECT_EQ(excluded, 0);
  const double without = residual(true, false, &excluded);
  EXPECT_LT(with, 0.15);
  EXPECT_GT(without, 0.4);
  residual(false, true, &excluded);
  EXPECT_EQ(excluded, 40);  // GPS aids: every one left out
  // Bad samples are counted, never fused.
  Flight r(7);
  r.Until(12.0);
  AddFlow(r.p, {r.s.t_ns, Eigen::Vector2d(std::nan(""), 0.0), 0.2}, &r.s);
  AddFlow(r.p, {r.s.t_ns, Eigen::Vector2d(0.1, 0.0), 0.0}, &r.s);
  EXPECT_EQ(r.s.flow.invalid, 2);
}

// An airframe with installed hard iron of tens of µT and 6 % soft iron: with its calibration
// the field is fused all flight; with the hard iron alone the soft iron's error (≈ 3 µT) is left
// in every sample and the consistency gate or the filter refuses the field.
TEST(EskfFilter, SoftIronCalibrationIsRemovedBeforeFusion) {
  auto fly = [](bool with_soft_iron) {
    Flight r(5);
    r.w.mag.hard_iron_t = Eigen::Vector3d(-40e-6, 55e-6, -70e-6);
    r.w.mag.soft_iron << 1.06, 0.04, -0.03, 0.04, 0.95, 0.02, -0.03, 0.02, 1.01;
    r.p.calibration = r.w.TrueCalibration();
    if (!with_soft_iron) r.p.calibration.soft_iron_M = Eigen::Matrix3d::Identity();
    r.Until(60.0);
    return std::make_pair(r.s.health[static_cast<int>(Sensor::kMag)].accepted,
                          r.s.health[static_cast<int>(Sensor::kMag)].rejected);
  };
  const auto [ok_accepted, ok_rejected] = fly(true);
  const auto [bad_accepted, bad_rejected] = fly(false);
  EXPECT_GT(ok_accepted, 2500);  // 60 Hz for the 49 s after initialisation
  EXPECT_LT(ok_rejected, 50);
  EXPECT_GT(bad_rejected, 10 * std::max<int64_t>(ok_rejected, 1)) << bad_accepted;
}

// An IMU whose readings are 2 % (gyro) and 1.5 % (accelerometer) too large: told its scale
// factors (roost calibrate extrinsics's gyro_scale, accel_scale), the filter divides them out and
// tracks attitude and velocity as on an ideal IMU; not told, it carries the error.
TEST(EskfFilter, TheImuScaleFactorsAreDividedOutOfEverySample) {
  auto fly = [](bool told) {
    Flight r(9);
    r.f.yaw_rate_radps = 1.0;  // yaw swings of ±3 rad: a scale error there is degrees
    r.w.imu.gyro_scale_error = Eigen::Vector3d(0.02, -0.02, 0.02);
    r.w.imu.accel_scale_error = Eigen::Vector3d(0.015, -0.015, 0.015);
    r.p.mag_sigma_ut = 100;  // no magnetometer: heading from the gyro and the GPS only
    if (told) {
      r.p.calibration.gyro_scale = r.w.imu.gyro_scale_error;
      r.p.calibration.accel_scale = r.w.imu.accel_scale_error;
    }
    double sq_th = 0, sq_v = 0;
    int n = 0;
    for (double t = 20.0; t <= 60.0; t += 0.5) {
      r.Until(t);
      const Eigen::Matrix<double, 9, 1> e = testing::NavError(r.f, r.s);
      sq_th += e.segment<3>(6).squaredNorm();
      sq_v += e.segment<3>(3).squaredNorm();
      ++n;
    }
    return std::make_pair(std::sqrt(sq_th / n), std::sqrt(sq_v / n));
  };
  const auto [th_told, v_told] = fly(true);
  const auto [th_not, v_not] = fly(false);
  std::printf("attitude RMS %.3f deg told, %.3f deg not; velocity %.3f m/s told, %.3f m/s not\n", th_told / kDeg,
              th_not / kDeg, v_told, v_not);
  EXPECT_LT(th_told, 0.5 * th_not);
  EXPECT_LT(v_told, v_not);
}

TEST(EskfFilter, ASingularSoftIronIsRefusedAtLoad) {
  Calibration c;
  c.soft_iron_M.setZero();
  EXPECT_NE(c.Validate().find("soft_iron_M: determinant"), std::string::npos);
  EXPECT_EQ(Calibration{}.Validate(), "");
}

// Accuracy and consistency over 20 seeded flights (60 s of motion each).
TEST(EskfFilter, NeesOverTwentyRunsIsInsideTheChiSquareBand) {
  constexpr int kRuns = 20;
  constexpr int kSamples = 56;  // one per second of flight from 15 s
  std::array<double, kSamples> anees{};
  std::array<double, 3> block_nees{};  // p, v, θ (3 dof each)
  double sq_h = 0, sq_v = 0, sq_rp = 0, sq_yaw = 0;
  int n = 0;
  for (int run = 0; run < kRuns; ++run) {
    Flight r(100 + run);
    r.Until(15.0);
    ASSERT_EQ(r.s.status, Status::kOk);
    for (int k = 0; k < kSamples; ++k) {
      r.Until(15.0 + k + 1);
      anees[k] += testing::NavNees(r.f, r.s) / kRuns;
      const Eigen::Matrix<double, 9, 1> e9 = testing::NavError(r.f, r.s);
      for (int b = 0; b < 3; ++b) {
        const Eigen::Matrix3d Pb = r.s.P.block<3, 3>(3 * b, 3 * b);
        block_nees[b] += e9.segment<3>(3 * b).dot(Pb.ldlt().solve(e9.segment<3>(3 * b))) / (kRuns * kSamples);
      }
      const Eigen::Matrix<double, 9, 1> e = testing::NavError(r.f, r.s);
      sq_h += e.head<2>().squaredNorm();
      sq_v += e.segment<3>(3).squaredNorm();
      sq_rp += e.segment<2>(6).squaredNorm();
      sq_yaw += e(8) * e(8);
      ++n;
    }
  }
  // 9 dof × 20 runs: the average is χ²(180)/20; its two-sided 95 % band is [7.24, 10.98].
  int inside = 0;
  double mean = 0;
  for (double a : anees) {
    inside += (a >= 7.24 && a <= 10.98);
    mean += a / kSamples;
  }
  std::printf("ANEES mean %.2f, %d/%d seconds inside [7.24, 10.98]\n", mean, inside, kSamples);
  std::printf("NEES by block (3 dof each): p %.2f v %.2f theta %.2f\n", block_nees[0], block_nees[1],
              block_nees[2]);
  std::printf("RMSE horizontal %.3f m, velocity %.3f m/s, roll/pitch %.3f deg, yaw %.3f deg\n",
              std::sqrt(sq_h / n), std::sqrt(sq_v / n), std::sqrt(sq_rp / n) / kDeg,
              std::sqrt(sq_yaw / n) / kDeg);
  EXPECT_GT(mean, 7.24);
  EXPECT_LT(mean, 10.98);
  // Seconds of one run are not independent (the GPS error is correlated over a minute), so the
  // per-second fraction is looser than 95 %; the band above is the criterion.
  EXPECT_GE(inside, kSamples * 2 / 3);
  EXPECT_LT(std::sqrt(sq_v / n), 0.1);
  EXPECT_LT(std::sqrt(sq_rp / n), 0.5 * kDeg);
  EXPECT_LT(std::sqrt(sq_yaw / n), 2.0 * kDeg);
}

// A 10 s outage: the covariance grows; when GPS comes back the horizontal state is reset to it
// (gps_resume_reset_ns) with the step reported, and the step is within the outage's 3σ.
TEST(EskfFilter, GpsOutageGrowsTheCovarianceAndRejoinsWithinThreeSigma) {
  for (const bool reset_on_resume : {true, false}) {
    Flight r(5);
    if (!reset_on_resume) r.p.gps_resume_reset_ns = 60'000'000'000;  // longer than the outage: fused
    r.Until(30.0);
    const double sigma_before = std::sqrt(r.s.P(kP, kP));
    r.w.gps_outage = true;
    r.Until(40.0);
    r.w.gps_outage = false;
    // The horizon (150 ms behind) has consumed every outage sample; the first fix after it is
    // measured now and reaches the horizon within 0.3 s.
    const double sigma_after = std::sqrt(r.s.P(kP, kP));
    const Eigen::Vector3d drift = testing::NavError(r.f, r.s).head<3>();
    const Eigen::Vector3d p_before = r.s.x.p_WI_m;
    const int32_t counter_before = r.s.reset.counter;
    const Eigen::Vector3d sig(std::sqrt(r.s.P(kP, kP)), std::sqrt(r.s.P(kP + 1, kP + 1)),
                              std::sqrt(r.s.P(kP + 2, kP + 2)));
    r.Until(40.4);
    const Eigen::Vector3d step = r.s.x.p_WI_m - p_before;
    std::printf("outage (reset on resume %d): σx %.3f → %.3f m, drift %.2f m, rejoin step %.3f m\n",
                reset_on_resume, sigma_before, sigma_after, drift.norm(), step.norm());
    EXPECT_GT(sigma_after, sigma_before);
    EXPECT_LT(drift.head<2>().norm(), 5.0);
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(step[i]), 3 * sig[i] + 0.05) << i;
    // After the rejoin the estimate is back within the receiver's accuracy of the truth (its
    // correlated error alone is 0.8 m per axis).
    EXPECT_LT(testing::NavError(r.f, r.s).head<2>().norm(), 2.0);
    if (reset_on_resume) {
      EXPECT_EQ(r.s.health[0].resets, 1);
      EXPECT_EQ(r.s.health[1].resets, 1);
      ASSERT_EQ(r.s.reset.counter, counter_before + 1);  // one report carrying both steps
      // The reset takes the outage's drift out, to within the receiver's own error, and is
      // inside the outage's 3σ.
      EXPECT_LT((r.s.reset.dp_W_m.head<2>() - drift.head<2>()).norm(), 2.0);  // drift = truth − estimate
      for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(r.s.reset.dp_W_m[i]), 3 * sig[i]) << i;
      EXPECT_EQ(r.s.reset.dp_W_m.z(), 0.0);  // the height stays the baro's
    } else {
      EXPECT_EQ(r.s.health[0].resets, 0);
      EXPECT_EQ(r.s.reset.counter, counter_before);
    }
  }
}

// GPS back after an outage while the vehicle is below gps_reset_min_height_m (a touch-down): the
// fix is neither reset to nor fused (a 0.8 m step in a touch-down tipped a campaign run over);
// once higher, the next fix resets as usual.
TEST(EskfFilter, GpsResumeBelowTheMinimumHeightWaits) {
  Flight r(5);
  r.p.gps_reset_min_height_m = 10.0;  // the profile flies at 6.5-9.5 m: "below" throughout
  r.Until(30.0);
  r.w.gps_outage = true;
  r.Until(40.0);
  r.w.gps_outage = false;
  const int64_t accepted = r.s.health[0].accepted;
  const int32_t counter = r.s.reset.counter;
  r.Until(42.0);
  EXPECT_EQ(r.s.health[0].resets, 0);
  EXPECT_EQ(r.s.health[0].accepted, accepted);  // not fused either
  EXPECT_EQ(r.s.reset.counter, counter);
  r.p.gps_reset_min_height_m = 1.0;  // higher than the limit again
  r.Until(42.4);
  EXPECT_EQ(r.s.health[0].resets, 1);
  EXPECT_EQ(r.s.reset.counter, counter + 1);
  EXPECT_LT(testing::NavError(r.f, r.s).head<2>().norm(), 2.0);
}

// While GPS is lost, pad fixes (a position of the IMU at the camera frame's time, 20 Hz, 5 cm
// plus an anchor offset common to all of them) hold the drift to the fixes' error; the same
// outage without them drifts metres (the same seed, side by side).
TEST(EskfFilter, PadFixesDuringAGpsOutageBoundTheDrift) {
  double drift[2];
  for (int with_fixes = 0; with_fixes < 2; ++with_fixes) {
    Flight r(8);
    r.Until(30.0);
    r.w.gps_outage = true;
    const Eigen::Vector3d anchor_error(0.08, -0.05, 0.02);
    uint64_t k = 0;
    for (; r.tick <= 70'000; ++r.tick) {
      r.w.Tick(r.f, r.tick, r.p, &r.s);
      if (with_fixes && r.tick % 50 == 20) {
        // The frame was taken 40 ms ago; its fix arrives now.
        const int64_t t_frame = (r.tick - 40) * 1'000'000;
        const Eigen::Vector3d noise(0.05 * std::sin(0.7 * k), 0.05 * std::cos(1.3 * k), 0.05 * std::sin(2.1 * k));
        ++k;
        AddPadFix(r.p, {t_frame, testing::Truth(r.f, t_frame * 1e-9).p_W_m + anchor_error + noise,
                        Eigen::Vector3d::Constant(0.1)}, &r.s);
      }
    }
    drift[with_fixes] = testing::NavError(r.f, r.s).head<2>().norm();
    EXPECT_FALSE(GpsAiding(r.p, r.s, r.tick * 1'000'000));
    if (with_fixes) {
      EXPECT_GT(r.s.health[static_cast<int>(Sensor::kPad)].accepted, 700);
      EXPECT_EQ(r.s.health[static_cast<int>(Sensor::kPad)].resets, 0);
    }
  }
  std::printf("40 s GPS outage: horizontal error %.2f m without pad fixes, %.3f m with\n", drift[0], drift[1]);
  EXPECT_LT(drift[1], 0.3);
  EXPECT_GT(drift[0], 3 * drift[1]);
}

// A 25 m GPS jump from 25 s to 32 s; *resets_before: the reset counter when it began.
std::unique_ptr<Flight> GpsJumpFlight(double reset_min_height_m, int32_t* resets_before) {
  auto r = std::make_unique<Flight>(6);
  r->p.gps_reset_min_height_m = reset_min_height_m;
  r->Until(25.0);
  *resets_before = r->s.reset.counter;
  r->w.gps_offset_m = Eigen::Vector3d(25.0, 0, 0);
  r->Until(32.0);
  return r;
}

TEST(EskfFilter, SustainedGpsJumpResetsPositionAndReportsTheStep) {
  int32_t resets = 0;
  const std::unique_ptr<Flight> f = GpsJumpFlight(EskfParams{}.gps_reset_min_height_m, &resets);
  Flight& r = *f;
  ASSERT_GT(r.s.reset.counter, resets);
  EXPECT_GE(r.s.health[0].resets, 1);
  EXPECT_NEAR(r.s.reset.dp_W_m.x(), 25.0, 3.0);
  EXPECT_NE(r.s.status, Status::kFailed);
}

// The same jump with the vehicle below gps_reset_min_height_m (touching down): the reset waits,
// and comes once it is higher again. A campaign run tipped over chasing a 3 m step in its
// touch-down (issue 17, seed base 300000 run 200).
TEST(EskfFilter, NoGpsPositionResetBelowTheMinimumHeight) {
  int32_t resets = 0;
  // The profile flies at 6.5-9.5 m: below a 10 m limit throughout.
  const std::unique_ptr<Flight> f = GpsJumpFlight(10.0, &resets);
  Flight& r = *f;
  EXPECT_EQ(r.s.reset.counter, resets);
  EXPECT_EQ(r.s.health[0].resets, 0);
  EXPECT_GT(r.s.health[0].rejected, 50);
  r.p.gps_reset_min_height_m = 1.0;   // higher than the limit again
  r.Until(33.0);
  EXPECT_GT(r.s.reset.counter, resets);
  EXPECT_NEAR(r.s.reset.dp_W_m.x(), 25.0, 3.0);
}

// The calibration states are the deployment's (paper §III-A): a re-initialisation at the next
// take-off keeps what the filter learnt and its covariance, instead of the calibration file's.
TEST(EskfFilter, ReinitialisationKeepsTheLearntCalibrationAndItsCovariance) {
  Flight r(8);
  r.f.rest_s = 60.0;  // at rest throughout
  r.Until(10.5);
  ASSERT_EQ(r.s.status, Status::kOk);
  const Eigen::Vector3d p_IG_learnt = r.s.x.p_IG_m + Eigen::Vector3d(0.01, -0.02, 0.005);
  r.s.x.p_IG_m = p_IG_learnt;
  r.s.P(kPig, kPig) = 1e-6;
  r.s.P(kPig, kPip) = r.s.P(kPip, kPig) = 2e-7;
  const double var_mw = r.s.P(kMw + 1, kMw + 1);
  RequestInit(r.p, r.tick * 1'000'000, InitHint{}, &r.s);
  // Up to the tick the initialisation completes, before any measurement moves the states.
  while (r.s.status != Status::kOk && r.tick < 30'000) r.Until((r.tick + 0.5) / 1000.0);
  ASSERT_EQ(r.s.status, Status::kOk);
  EXPECT_TRUE(r.s.init_calibration_carried);
  EXPECT_EQ(r.s.x.p_IG_m, p_IG_learnt);
  EXPECT_EQ(r.s.P(kPig, kPig), 1e-6);
  EXPECT_EQ(r.s.P(kPig, kPip), 2e-7);
  EXPECT_LE(r.s.P(kMw + 1, kMw + 1), var_mw * 1.01);
  // Turned off, the calibration file's values and priors come back.
  r.p.init_keep_calibration = false;
  RequestInit(r.p, r.tick * 1'000'000, InitHint{}, &r.s);
  r.Until(31.5);
  ASSERT_EQ(r.s.status, Status::kOk);
  EXPECT_FALSE(r.s.init_calibration_carried);
  EXPECT_GT(r.s.P(kPig, kPig), 1e-4);
}

// A receiver that reports itself degraded (white noise ten times larger, as the campaigns'
// gps_degraded fault) is weighted by what it reports. Taken at the configured 0.3 m, a 3 m
// vertical noise pulled the height 8 m off and the landing hit the pad at 4.5 m/s (issue 17,
// seed base 300000 run 299).
TEST(EskfFilter, ADegradedReceiverIsWeightedByItsReportedAccuracy) {
  // Height error at each second of the minute after the degradation; the same seed draws the
  // same receiver errors, so the nominal run is the reference for what the degradation adds.
  auto heights = [](bool report, double scale) {
    Flight r(9);
    r.w.report_accuracy = report;
    r.Until(30.0);
    r.w.gps.white_sigma_h_m *= scale;
    r.w.gps.white_sigma_v_m *= scale;
    std::vector<double> e;
    for (int k = 1; k <= 60; ++k) {
      r.Until(30.0 + k);
      e.push_back(testing::NavError(r.f, r.s)(2));
    }
    return e;
  };
  const std::vector<double> nominal = heights(true, 1.0);
  auto worst_added = [&](const std::vector<double>& e) {
    double w = 0.0;
    for (size_t k = 0; k < e.size(); ++k) w = std::max(w, std::abs(e[k] - nominal[k]));
    return w;
  };
  const double with = worst_added(heights(true, 10.0)), without = worst_added(heights(false, 10.0));
  std::printf("degraded GPS for 60 s: worst added height error %.2f m with its reported accuracy, "
              "%.2f m without\n", with, without);
  EXPECT_LT(with, 0.5 * without);
}

// Drag samples rejected for reset_after_ns while GPS is lost open the velocity covariance (never
// the wind's); with GPS they do not. The kinematic profile's specific force is no multirotor's,
// so its drag samples disagree with the model all the time: a convenient way to provoke it.
TEST(EskfFilter, SustainedDragRejectionWithoutGpsOpensTheVelocity) {
  Flight r(10);
  r.p.drag_fusion = true;
  r.p.drag_min_height_m = 0.0;
  r.p.drag_sigma_mps2 = 0.01;  // so that every sample is rejected
  r.Until(30.0);
  const SensorHealth& h = r.s.health[static_cast<int>(Sensor::kDrag)];
  EXPECT_GT(h.rejected, 100);
  EXPECT_EQ(h.resets, 0);  // GPS aids: no reset
  r.w.gps_outage = true;
  r.Until(36.0);
  EXPECT_GE(h.resets, 1);
  EXPECT_GT(r.s.P(kV, kV), 0.1);  // opened to (2 m/s)^2, less what the next samples took
}

TEST(EskfFilter, NonFiniteAndOutOfRangeSamplesAreCountedNeverFused) {
  Flight r(7);
  r.Until(12.0);
  ImuMeas bad;
  bad.t_ns = r.tick * 1'000'000 - 500'000;
  bad.accel_mps2 = Eigen::Vector3d(NAN, 0, 9.8);
  AddImu(r.p, bad, &r.s);
  bad.accel_mps2 = Eigen::Vector3d(0, 0, 1e6);
  AddImu(r.p, bad, &r.s);
  AddGps(r.p, {r.tick * 1'000'000, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero()}, &r.s);
  AddBaro(r.p, {r.tick * 1'000'000, INFINITY}, &r.s);
  AddMag(r.p, {r.tick * 1'000'000, Eigen::Vector3d(0, NAN, 0)}, &r.s);
  EXPECT_EQ(r.s.imu_invalid, 2);
  EXPECT_EQ(r.s.health[0].invalid, 1);
  EXPECT_EQ(r.s.health[2].invalid, 1);
  EXPECT_EQ(r.s.health[3].invalid, 1);
  r.Until(14.0);
  EXPECT_TRUE(r.s.P.allFinite());
  EXPECT_TRUE(r.s.x.p_WI_m.allFinite());
  EXPECT_EQ(r.s.status, Status::kOk);
}

TEST(EskfFilter, LateAndOutOfOrderMeasurements) {
  Flight r(8);
  r.Until(12.0);
  const int64_t now = r.tick * 1'000'000;
  const int64_t late0 = r.s.health[2].late;
  AddBaro(r.p, {now - 400'000'000, r.s.x.b_p_m + r.s.x.p_WI_m.z()}, &r.s);  // older than the horizon
  EXPECT_EQ(r.s.health[2].late, late0 + 1);
  // Two samples inside the window, newest first: fused in time order.
  const int64_t accepted0 = r.s.health[2].accepted;
  AddBaro(r.p, {now - 20'000'000, r.s.x.b_p_m + r.s.x.p_WI_m.z()}, &r.s);
  AddBaro(r.p, {now - 60'000'000, r.s.x.b_p_m + r.s.x.p_WI_m.z()}, &r.s);
  ASSERT_GE(r.s.pending_count, 2);
  for (int i = 1; i < r.s.pending_count; ++i) {
    EXPECT_LE(r.s.pending[i - 1].t_ns, r.s.pending[i].t_ns);
  }
  r.Until(12.3);
  EXPECT_GE(r.s.health[2].accepted, accepted0 + 2);
}

TEST(EskfFilter, CalibrationStatesConvergeWhenTheMotionExcitesThem) {
  Flight r(9);
  Calibration c = r.w.TrueCalibration();
  c.p_IG_m += Eigen::Vector3d(0.03, -0.03, 0.03);
  c.rpy_IM_rad += Eigen::Vector3d(0.0, 0.0, 1.5 * kDeg);
  r.p.calibration = c;
  r.p.init_sigma_p_IG_m = 0.05;
  r.p.init_sigma_phi_rad = 0.05;
  RequestInit(r.p, 0, InitHint{}, &r.s);
  r.Until(100.0);
  const Eigen::Vector3d lever_err = r.s.x.p_IG_m - r.w.gps.antenna_B_m;
  const Eigen::Quaterniond q_true(Eigen::AngleAxisd(r.w.mag.misalignment_rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(r.w.mag.misalignment_rpy_rad.y(), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(r.w.mag.misalignment_rpy_rad.x(), Eigen::Vector3d::UnitX()));
  const double phi_err = LogQ(r.s.x.q_IM.conjugate() * q_true).norm();
  std::printf("lever arm error %.3f m (start 0.052), q_IM error %.2f deg (start 1.50)\n",
              lever_err.norm(), phi_err / kDeg);
  EXPECT_LT(lever_err.norm(), 0.8 * 0.052);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(lever_err[i]), 3 * std::sqrt(r.s.P(kPig + i, kPig + i)));
  EXPECT_LT(phi_err, 0.5 * kDeg);
}

}  // namespace
}  // namespace roost::estimator
