#include "modules/sim/core/battery.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roost::sim {
namespace {

TEST(BatteryTest, OcvTableMatchesFacts) {
  EXPECT_DOUBLE_EQ(CellOcv(1.0), 4.173);
  EXPECT_DOUBLE_EQ(CellOcv(0.5), 3.742);
  EXPECT_DOUBLE_EQ(CellOcv(0.0385), 3.091);
  EXPECT_NEAR(CellOcv(0.923), (4.039 + 4.173) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(CellOcv(2.0), 4.20);
}

TEST(BatteryTest, ConstantCurrentDischargeFollowsOcvMinusIR) {
  BatteryParams p;
  p.fade_per_cycle = 0.0;  // capacity constant within the test
  p.r_growth_per_cycle = 0.0;
  BatteryState s;
  InitBattery(p, &s);
  const double i = 12.0, dt = 1e-3;
  for (int k = 0; k < 60'000; ++k) StepBattery(p, dt, i, &s);  // 60 s >> tau
  const double soc = 1.0 - i * 60.0 / (p.capacity_ah * 3600.0);
  EXPECT_NEAR(s.soc, soc, 1e-9);
  EXPECT_NEAR(s.voltage_v, p.cells * CellOcv(soc) - i * (p.r0_ohm + p.r1_ohm), 1e-6);
}

TEST(BatteryTest, SagRecoversWithTheRcTimeConstant) {
  BatteryParams p;
  p.r_growth_per_cycle = 0.0;  // a fresh pack's R1: the 20 s discharge ages it measurably at 1e-9
  BatteryState s;
  InitBattery(p, &s);
  p.initial_soc = 0.6;
  InitBattery(p, &s);
  for (int k = 0; k < 20'000; ++k) StepBattery(p, 1e-3, 20.0, &s);
  const double ocv = p.cells * CellOcv(s.soc);
  const double sag_rc = s.v_rc;
  EXPECT_NEAR(sag_rc, 20.0 * p.r1_ohm * (1 - std::exp(-20.0 / p.tau_s)), 1e-9);
  const int tau_ms = static_cast<int>(p.tau_s * 1000);
  for (int k = 0; k < tau_ms; ++k) StepBattery(p, 1e-3, 0.0, &s);
  // After one time constant at rest: e^-1 of the RC sag remains (no R0 drop without current).
  EXPECT_NEAR(ocv - s.voltage_v, sag_rc * std::exp(-tau_ms * 1e-3 / p.tau_s), 1e-6);
}

TEST(BatteryTest, CapacityFadesPerEquivalentCycle) {
  BatteryParams p;
  BatteryState s;
  InitBattery(p, &s);
  s.discharged_ah = 100 * p.capacity_ah;
  EXPECT_NEAR(CapacityAh(p, s), p.capacity_ah * (1 - 100 * p.fade_per_cycle), 1e-12);
}

TEST(BatteryTest, ResistanceGrowsWithAgeAndDeepensTheSag) {
  BatteryParams p;
  BatteryState fresh, aged;
  InitBattery(p, &fresh);
  InitBattery(p, &aged);
  aged.discharged_ah = 300 * p.capacity_ah;  // 300 equivalent cycles
  EXPECT_NEAR(ResistanceScale(p, aged), 1.0 + 300 * p.r_growth_per_cycle, 1e-12);
  EXPECT_NEAR(CapacityAh(p, aged) / p.capacity_ah, 1.0 - 300 * p.fade_per_cycle, 1e-12);
  // 20 A for 10 ms from the same charge: the aged pack sags deeper, by the grown R0 (and R1).
  aged.soc = fresh.soc = 0.8;
  for (int k = 0; k < 10; ++k) {
    StepBattery(p, 1e-3, 20.0, &fresh);
    StepBattery(p, 1e-3, 20.0, &aged);
  }
  EXPECT_GT(fresh.voltage_v - aged.voltage_v, 20.0 * p.r0_ohm * 300 * p.r_growth_per_cycle * 0.95);
}

// Analytic CC-CV time for the model with R1 = 0: CC until cells*OCV + I*R0 = V_cv, then
// I = (V_cv - cells*OCV(soc))/R0 decays exponentially inside each linear OCV segment with
// tau = R0 * Q / (cells * dOCV/dsoc).
double AnalyticChargeSeconds(const BatteryParams& p, const ChargerParams& c, double soc0) {
  const double q = p.capacity_ah * 3600.0;
  const double seg[][3] = {{0.846, 1.0, (4.173 - 4.039) / 0.154}, {1.0, 1.02, (4.20 - 4.173) / 0.02}};
  const double v_cv = c.cv_volts_per_cell;
  // CV entry: OCV_cell = v_cv - I R0 / cells, inside the first segment.
  const double ocv_entry = v_cv - c.cc_current_a * p.r0_ohm / p.cells;
  const double soc_cv = 0.846 + (ocv_entry - 4.039) / seg[0][2];
  double t = (soc_cv - soc0) * q / c.cc_current_a;
  double i = c.cc_current_a;
  for (const auto& sg : seg) {
    const double tau = p.r0_ohm * q / (p.cells * sg[2]);
    const double i_end = std::max(c.termination_a, p.cells * (v_cv - CellOcv(sg[1])) / p.r0_ohm);
    if (i <= i_end) continue;
    t += tau * std::log(i / i_end);
    i = i_end;
    if (i <= c.termination_a) break;
  }
  return t;
}

TEST(BatteryTest, CcCvChargeTimeMatchesTheAnalyticValue) {
  BatteryParams p;
  p.r1_ohm = 0.0;
  p.initial_soc = 0.9;
  ChargerParams c;
  BatteryState s;
  InitBattery(p, &s);
  ChargerState cs;
  const double dt = 1e-3;
  int64_t steps = 0;
  bool saw_cv = false;
  while (cs.phase != ChargerPhase::kDone && steps < 10'000'000) {
    StepCharger(c, p, dt, true, false, &cs, &s);
    saw_cv |= cs.phase == ChargerPhase::kConstantVoltage;
    ++steps;
  }
  ASSERT_EQ(cs.phase, ChargerPhase::kDone);
  EXPECT_TRUE(saw_cv);
  const double analytic = AnalyticChargeSeconds(p, c, 0.9);
  EXPECT_NEAR(steps * dt, analytic, 0.01 * analytic) << "analytic " << analytic << " s";
  EXPECT_GT(s.soc, 1.0);
  EXPECT_LE(s.voltage_v, c.cv_volts_per_cell * p.cells + 1e-6);
}

TEST(BatteryTest, ChargerNeedsContactAndReportsContactWithoutCurrent) {
  BatteryParams p;
  p.initial_soc = 0.5;
  ChargerParams c;
  BatteryState s;
  InitBattery(p, &s);
  ChargerState cs;
  StepCharger(c, p, 1e-3, false, false, &cs, &s);
  EXPECT_EQ(cs.phase, ChargerPhase::kIdle);
  EXPECT_EQ(cs.current_a, 0.0);
  StepCharger(c, p, 1e-3, true, true, &cs, &s);
  EXPECT_EQ(cs.phase, ChargerPhase::kContactNoCurrent);
  EXPECT_EQ(cs.current_a, 0.0);
  const double soc = s.soc;
  for (int k = 0; k < 1000; ++k) StepCharger(c, p, 1e-3, true, false, &cs, &s);
  EXPECT_EQ(cs.phase, ChargerPhase::kConstantCurrent);
  EXPECT_NEAR(s.soc - soc, c.cc_current_a * 1.0 / (p.capacity_ah * 3600), 1e-9);
}

}  // namespace
}  // namespace roost::sim
