#include "modules/sim/core/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace roost::sim {
namespace {

// Non-overlapping Allan deviation at cluster length m samples.
double AllanDeviation(const std::vector<double>& y, size_t m) {
  std::vector<double> means;
  for (size_t i = 0; i + m <= y.size(); i += m) {
    double s = 0;
    for (size_t k = 0; k < m; ++k) s += y[i + k];
    means.push_back(s / m);
  }
  double acc = 0;
  for (size_t i = 0; i + 1 < means.size(); ++i) acc += (means[i + 1] - means[i]) * (means[i + 1] - means[i]);
  return std::sqrt(0.5 * acc / (means.size() - 1));
}

TEST(ImuTest, AllanDeviationAtOneSecondMatchesNoiseDensities) {
  ImuParams p;
  p.gyro_bias_walk = 0;  // white noise alone: ADEV(τ) = N / √τ
  p.accel_bias_walk = 0;
  ImuState s;
  std::vector<double> gx, az;
  const int n = 400'000;  // 400 s at 1 kHz: 400 clusters of 1 s
  for (int i = 0; i < n; ++i) {
    const ImuCounts c = SampleImu(p, 1e-3, {0, 0, 9.80665}, {0.1, 0, 0}, 11, &s);
    gx.push_back(c.gyro[0] * c.gyro_scale);
    az.push_back(c.accel[2] * c.accel_scale);
  }
  EXPECT_NEAR(AllanDeviation(gx, 1000), p.gyro_noise_density, 0.1 * p.gyro_noise_density);
  EXPECT_NEAR(AllanDeviation(az, 1000), p.accel_noise_density, 0.1 * p.accel_noise_density);
}

TEST(ImuTest, BiasWalksAndTurnOnBiasDiffersPerSeed) {
  ImuParams p;
  ImuState a, b;
  SampleImu(p, 1e-3, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1, &a);
  SampleImu(p, 1e-3, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 2, &b);
  EXPECT_GT((a.gyro_bias - b.gyro_bias).norm(), 1e-5);
  const Eigen::Vector3d b0 = a.accel_bias;
  for (int i = 0; i < 100'000; ++i) SampleImu(p, 1e-3, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1, &a);
  // After 100 s the bias has wandered by about σ_b √t ≈ 0.06 m/s² per axis.
  const double moved = (a.accel_bias - b0).norm();
  EXPECT_GT(moved, 0.005);
  EXPECT_LT(moved, 0.5);
}

TEST(ImuTest, SaturatesAtTheRange) {
  ImuParams p;
  ImuState s;
  const ImuCounts c = SampleImu(p, 1e-3, {1000, -1000, 0}, {100, 0, 0}, 3, &s);
  EXPECT_EQ(c.accel[0], 32767);
  EXPECT_EQ(c.accel[1], -32768);
  EXPECT_EQ(c.gyro[0], 32767);
}

TEST(ImuTest, MountingAndScaleErrorsAreWhatTheSensorReads) {
  // Noise and biases off: what is left is the axes' rotation and the scale factors.
  ImuParams p;
  p.gyro_noise_density = p.accel_noise_density = p.gyro_bias_walk = p.accel_bias_walk = 0;
  p.gyro_turn_on_sigma = p.accel_turn_on_sigma = 0;
  p.misalignment_rpy_rad = {1.0 * M_PI / 180, 0, 0};  // IMU rolled 1° on its mount
  p.accel_scale_error = {0, 0, 0.01};
  p.gyro_scale_error = {0.005, 0, 0};
  ImuState s;
  const ImuCounts c = SampleImu(p, 1e-3, {0, 0, 9.80665}, {1.0, 0, 0}, 1, &s);
  const double g = 9.80665;
  EXPECT_NEAR(c.accel[1] * c.accel_scale, g * std::sin(M_PI / 180), 2 * c.accel_scale);  // gravity leaks into y
  EXPECT_NEAR(c.accel[2] * c.accel_scale, 1.01 * g * std::cos(M_PI / 180), 2 * c.accel_scale);
  EXPECT_NEAR(c.gyro[0] * c.gyro_scale, 1.005, 2 * c.gyro_scale);  // the roll axis is the mount's axis
}

TEST(BaroTest, StandardAtmosphereAndNoise) {
  EXPECT_NEAR(StandardPressure(0), 101325.0, 1e-9);
  EXPECT_NEAR(StandardPressure(1000), 89874.6, 1.0);  // ISA table
  // ~12 Pa per metre near sea level.
  EXPECT_NEAR(StandardPressure(0) - StandardPressure(1), 12.0, 0.2);
  BaroParams p;
  p.drift_sigma_pa = 0;
  BaroState s;
  double sum = 0, sum2 = 0;
  const int n = 20'000;
  for (int i = 0; i < n; ++i) {
    const double pa = SampleBaro(p, 0.05, 0.0, 5, &s) * p.scale_pa;
    sum += pa;
    sum2 += pa * pa;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, p.ground_pressure_pa, 0.05);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), p.white_sigma_pa, 0.05);
}

TEST(MagTest, ReadsTheSiteFieldRotatedAndTheDisturbanceNearThePad) {
  MagParams p;
  p.hard_iron_t.setZero();
  p.misalignment_rpy_rad.setZero();
  p.noise_sigma_t = 0;
  MagState s;
  const Eigen::Quaterniond yaw90(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const auto far = SampleMag(p, yaw90, {0, 0, 50}, 1, &s);
  // Body x points north after a 90° yaw from east: it reads the north component.
  EXPECT_NEAR(far[0] * p.scale_t, 21.5e-6, 0.2e-6);
  EXPECT_NEAR(far[2] * p.scale_t, -42.8e-6, 0.2e-6);
  const Eigen::Vector3d near = MagFieldAt(p, {0, 0, 0.3}) - p.field_W_t;
  EXPECT_NEAR((near - p.pad_disturbance_t).norm(), 0.0, 1e-12);
  EXPECT_LT((MagFieldAt(p, {0, 0, 3.0}) - p.field_W_t).norm(), 0.002 * p.pad_disturbance_t.norm());
}

TEST(GpsTest, FixesArriveAfterTheConfiguredLatencyAtTheRightPlace) {
  GpsParams p;
  p.gm_sigma_h_m = p.gm_sigma_v_m = 0;
  p.white_sigma_h_m = p.white_sigma_v_m = 0;
  p.vel_sigma_mps = 0;
  GpsState s;
  const Eigen::Vector3d x(100.0, 200.0, 10.0);  // 100 m east, 200 m north, 10 m up
  MeasureGps(p, 0.05, 1'000'000'000, x, {1.0, 2.0, -0.5}, false, 1, &s);
  GpsFixOut f;
  EXPECT_FALSE(DeliverGps(p, 1'000'000'000 + p.latency_ns - 1'000'000, &s, &f));
  ASSERT_TRUE(DeliverGps(p, 1'000'000'000 + p.latency_ns, &s, &f));
  EXPECT_EQ(f.fix_t_ns, 1'000'000'000);
  double lat, lon, alt;
  EnuToGeodetic(p, x, &lat, &lon, &alt);
  EXPECT_EQ(f.lat_e7, static_cast<int32_t>(std::nearbyint(lat * 1e7)));
  // 200 m north is ~1.8e-3 degrees of latitude.
  EXPECT_NEAR((f.lat_e7 * 1e-7 - p.origin_lat_deg) * 111'195, 200.0, 1.0);
  EXPECT_NEAR(f.alt_mm, (p.origin_alt_m + 10.0) * 1e3, 20);  // curvature: a few mm at 224 m
  EXPECT_EQ(f.vel_ned_mm_s[0], 2000);   // north
  EXPECT_EQ(f.vel_ned_mm_s[1], 1000);   // east
  EXPECT_EQ(f.vel_ned_mm_s[2], 500);    // down
  EXPECT_FALSE(DeliverGps(p, 9'000'000'000, &s, &f));
}

TEST(GpsTest, ErrorIsGaussMarkovWithTheConfiguredSigma) {
  GpsParams p;
  GpsState s;
  double sum2 = 0;
  int n = 0;
  for (int i = 0; i < 200'000; ++i) {  // ~2.8 h at 20 Hz: ~170 correlation times
    MeasureGps(p, 0.05, i * 50'000'000LL, {0, 0, 0}, {0, 0, 0}, false, 9, &s);
    GpsFixOut f;
    while (DeliverGps(p, i * 50'000'000LL, &s, &f)) {}
    sum2 += s.gm_error_m.x() * s.gm_error_m.x();
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), p.gm_sigma_h_m, 0.15 * p.gm_sigma_h_m);
}

}  // namespace
}  // namespace roost::sim
