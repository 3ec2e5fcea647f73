// State of charge of the flight pack from its terminal voltage and current (paper §II: the
// battery decides when a sortie ends). Pure library.
//
// Voltage alone misleads under load: at 15 A a 3S pack sags ≈ 0.45 V, which a voltage-mapped
// percentage reads as ≈ 25 points too low, and it rebounds as soon as the load drops (facts.md,
// PX4 #19273). So the monitor
//   1. compensates the sag with the pack's equivalent circuit, v_oc = v + I R0 + v_rc, where the
//      RC branch follows dv_rc/dt = (I R1 − v_rc)/τ (the same model the pack identification in
//      facts.md gives: R, τ ≈ 2 s);
//   2. maps v_oc per cell through the pack's OCV curve to a voltage state of charge soc_v;
//   3. counts charge, soc_c ← soc_c − I Δt / C, and pulls it towards soc_v with a gain that is
//      large at rest and small under load, where the compensation is least certain:
//      soc ← soc_c + Δt/τ_fuse(I) (soc_v − soc_c).
// Initialised from soc_v on the first sample (the pack has rested on the pad).
#pragma once

#include <cstdint>
#include <vector>

namespace roost::autonomy {

struct BatteryMonitorParams {
  int32_t cells = 3;
  double capacity_ah = 6.0;
  double r0_ohm = 0.02;     // series resistance (pack)
  double r1_ohm = 0.01;     // RC branch resistance (pack)
  double tau_s = 1.95;      // RC time constant
  // OCV curve per cell, ascending: state of charge and volts (facts.md, ArduPilot SITL table).
  std::vector<double> ocv_soc = {0.0, 0.015, 0.02, 0.0385, 0.115, 0.192, 0.269, 0.385, 0.5, 0.692, 0.846, 1.0};
  std::vector<double> ocv_v = {2.7, 2.8, 2.977, 3.091, 3.218, 3.379, 3.503, 3.636, 3.742, 3.887, 4.039, 4.173};
  double fuse_tau_rest_s = 20.0;    // |I| below rest_current_a
  double fuse_tau_load_s = 600.0;   // under load
  double rest_current_a = 1.0;
};

struct BatteryEstimate {
  bool initialised = false;
  double soc = 0.0;          // fused, 0..1 (≈ 1.02 just after a CV charge)
  double soc_voltage = 0.0;  // from the sag-compensated voltage alone
  double v_oc = 0.0;         // sag-compensated pack voltage, V
  double v_rc = 0.0;
  double voltage_v = 0.0;    // last terminal voltage
  double current_a = 0.0;    // last current, + discharging
  double charged_ah = 0.0;   // lifetime charge put in (cycle counting)
  int64_t last_t_ns = -1;
};

// Voltage state of charge of one cell (clamped to the curve; above its top, extrapolated by the
// last segment's slope so a CV-full pack reads a little above 1).
double SocFromCellVoltage(const BatteryMonitorParams& p, double v_cell);
// Returns false (and leaves the estimate) on a non-finite or non-positive voltage sample.
bool StepBatteryMonitor(const BatteryMonitorParams& p, int64_t t_ns, double voltage_v, double current_a,
                        BatteryEstimate* e);
// Checks the curve (same length ≥ 2, ascending); returns an empty string or the problem.
const char* CheckBatteryMonitorParams(const BatteryMonitorParams& p);

}  // namespace roost::autonomy
