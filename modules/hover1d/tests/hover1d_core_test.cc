#include "modules/hover1d/core/hover1d.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roost::hover1d {
namespace {

TEST(RngTest, SameSeedSameStreamAndNormalMoments) {
  sim::Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.NextU64(), b.NextU64());
  EXPECT_NE(a.NextU64(), c.NextU64());
  sim::Rng r(1);
  double sum = 0, sum2 = 0, sum4 = 0;
  const int n = 200'000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NEAR(sum4 / n, 3.0, 0.05);  // kurtosis of a normal
}

TEST(RngTest, GoldenFirstValues) {
  // Change indicator: these bits are what every recorded simulation was drawn from.
  sim::Rng r(0);
  EXPECT_EQ(r.NextU64(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(r.NextU64(), 0xbf6e1f784956452aULL);
}

TEST(PlantTest, RestsOnGroundThenHoversAtWeightThrust) {
  PlantParams p;
  p.accel_noise_density = 0;
  p.accel_bias_walk = 0;
  p.accel_turn_on_bias_sigma = 0;
  PlantState s;
  AccelReading r{};
  for (int i = 0; i < 1000; ++i) r = StepPlant(p, 1e-3, 0.0, 1, &s);
  EXPECT_TRUE(s.on_ground);
  EXPECT_EQ(s.z_m, 0.0);
  EXPECT_NEAR(r.specific_force_mps2, p.gravity_mps2, 1e-12);  // resting reads +g
  const double w = p.mass_kg * p.gravity_mps2;
  for (int i = 0; i < 2000; ++i) r = StepPlant(p, 1e-3, w + 1.6, 1, &s);  // 1 m/s² up
  EXPECT_FALSE(s.on_ground);
  EXPECT_GT(s.z_m, 0.5);
  // Free flight: the accelerometer reads thrust minus drag over mass (drag at the velocity the
  // step started with, so within one step's velocity change).
  EXPECT_NEAR(r.specific_force_mps2, (s.thrust_n - p.drag_ns_per_m * s.vz_mps) / p.mass_kg, 1e-3);
  for (int i = 0; i < 5000; ++i) StepPlant(p, 1e-3, 0.0, 1, &s);
  EXPECT_TRUE(s.on_ground);
}

TEST(PlantTest, AccelerometerNoiseMatchesDensityAndQuantisation) {
  PlantParams p;
  p.accel_bias_walk = 0;
  p.accel_turn_on_bias_sigma = 0;
  PlantState s;
  double sum = 0, sum2 = 0;
  const int n = 20'000;
  for (int i = 0; i < n; ++i) {
    const AccelReading r = StepPlant(p, 1e-3, 0.0, 9, &s);
    const double e = r.counts * r.scale_mps2 - r.specific_force_mps2;
    sum += e;
    sum2 += e * e;
  }
  const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sigma, 4.0e-3 / std::sqrt(1e-3), 0.01);  // 0.126 m/s² per sample at 1 kHz
}

TEST(EstimatorTest, InitialisesBiasAtRestAndTracksAClimb) {
  EstimatorParams ep;
  EstimatorState es;
  const double bias = 0.15;
  for (int i = 0; i < ep.init_samples; ++i) PropagateEstimator(ep, 1e-3, ep.gravity_mps2 + bias, &es);
  ASSERT_TRUE(es.initialised);
  EXPECT_NEAR(es.x[2], bias, 1e-12);
  // Constant 1 m/s² climb for 2 s, altimeter every 50 ms.
  for (int i = 1; i <= 2000; ++i) {
    PropagateEstimator(ep, 1e-3, ep.gravity_mps2 + bias + 1.0, &es);
    const double t = i * 1e-3;
    if (i % 50 == 0) {
      EXPECT_TRUE(UpdateAltimeter(ep, 0.5 * t * t, &es));
    }
  }
  EXPECT_NEAR(es.x[0], 2.0, 1e-6);
  EXPECT_NEAR(es.x[1], 2.0, 1e-6);
  EXPECT_GT(es.P[0], 0.0);
  EXPECT_LT(es.P[0], 0.01);
}

TEST(EstimatorTest, GateRejectsAnOutlierAndCountsIt) {
  EstimatorParams ep;
  ep.init_samples = 1;
  EstimatorState es;
  PropagateEstimator(ep, 1e-3, ep.gravity_mps2, &es);
  for (int i = 0; i < 200; ++i) {
    PropagateEstimator(ep, 1e-3, ep.gravity_mps2, &es);
    if (i % 50 == 0) UpdateAltimeter(ep, 0.0, &es);
  }
  EXPECT_FALSE(UpdateAltimeter(ep, 50.0, &es));
  EXPECT_EQ(es.rejected, 1);
  EXPECT_NEAR(es.x[0], 0.0, 1e-3);
}

TEST(ControllerTest, HoverThrustIsWeightAndSaturationHoldsIntegrator) {
  ControllerParams cp;
  ControllerState cs;
  EXPECT_NEAR(ControlThrust(cp, 5e-3, 1.0, 0.0, 1.0, 0.0, &cs), cp.mass_kg * cp.gravity_mps2,
              1e-12);
  ControllerState sat;
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(ControlThrust(cp, 5e-3, 100.0, 0.0, 0.0, 0.0, &sat), cp.max_thrust_n);
  }
  EXPECT_EQ(sat.integral_mps2, 0.0);  // no windup while saturated upward
}

TEST(SequencerTest, RunsSortiesAndTouchdownNeedsStillness) {
  SequencerParams sp;
  sp.sorties = 1;
  SequencerState s;
  double z = 0.0;
  for (int i = 0; i < 100; ++i) StepSequencer(sp, 0.05, z, 0.0, false, &s);
  ASSERT_EQ(s.phase, Phase::kClimb);
  while (s.phase == Phase::kClimb) StepSequencer(sp, 0.05, s.z_ref_m, sp.climb_mps, false, &s);
  EXPECT_EQ(s.phase, Phase::kHover);
  while (s.phase == Phase::kHover) StepSequencer(sp, 0.05, sp.hover_altitude_m, 0.0, false, &s);
  EXPECT_EQ(s.phase, Phase::kDescend);
  // Descending in the air (moving): never touch-down, even with a low height estimate.
  for (int i = 0; i < 200; ++i) StepSequencer(sp, 0.05, 0.0, -sp.descend_mps, false, &s);
  EXPECT_EQ(s.phase, Phase::kDescend);
  // Still, with the reference well below: touch-down after touchdown_time_s.
  for (int i = 0; i < 25; ++i) StepSequencer(sp, 0.05, 0.0, 0.0, false, &s);
  EXPECT_EQ(s.sortie, 1);
  EXPECT_FALSE(s.motors_on);
  StepSequencer(sp, 0.05, 0.0, 0.0, false, &s);
  EXPECT_EQ(s.phase, Phase::kDone);
}

TEST(SequencerTest, FailsafeForcesDescent) {
  SequencerParams sp;
  SequencerState s;
  s.phase = Phase::kHover;
  s.z_ref_m = 2.0;
  StepSequencer(sp, 0.05, 2.0, 0.0, true, &s);
  EXPECT_EQ(s.phase, Phase::kDescend);
}

}  // namespace
}  // namespace roost::hover1d
