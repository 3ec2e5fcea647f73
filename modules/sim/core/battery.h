// LiPo pack and CC-CV contact charger (DESIGN.md §6; numbers from facts.md).
//
// Pack: open-circuit voltage per cell from the ArduPilot SITL table (state of charge → OCV),
// series resistance R0 and one RC branch (R1, tau) for the sag that recovers in ~2 s:
//   v_term = cells * OCV(soc) - I * R0 - v_rc,   dv_rc/dt = -v_rc/tau + I * R1/tau
// (I > 0 discharging), integrated exactly over each step, so the result does not depend on dt.
// Ageing is linear in equivalent full cycles (discharged charge / nominal capacity): capacity
// fades and both resistances grow. The rates are typical of LiPo datasheets and cycle tests
// (about 80 % capacity and 1.4× resistance after 300 cycles at 1C; facts.md has no ageing
// figures): 0.07 % capacity and 0.15 % resistance per cycle. A week of sorties is 200–300.
//
// The table's 100 % point (4.173 V) is a rested full cell. A CV charge to 4.20 V stores a little
// more, so the table is extended to soc 1.02 at 4.20 V; a charge therefore ends near soc 1.02 and
// rests back towards 4.17 V as the RC branch relaxes.
//
// Charger: constant current until the terminal voltage reaches cv_volts_per_cell * cells, then
// constant voltage until the current falls below the termination current; it charges only while
// the pad reports contact, and a scheduled fault can make it "contact without current".
#pragma once

#include <cstdint>

namespace roost::sim {

struct BatteryParams {
  int32_t cells = 3;
  double capacity_ah = 6.0;        // nominal (Pelican-class 3S 6 Ah)
  double r0_ohm = 0.02;            // series resistance, pack
  double r1_ohm = 0.01;            // RC branch resistance, pack
  double tau_s = 1.95;             // RC time constant (facts.md: 3S pack identification)
  double fade_per_cycle = 0.0007;      // capacity lost per equivalent full cycle (fraction)
  double r_growth_per_cycle = 0.0015;  // R0 and R1 growth per equivalent full cycle (fraction)
  double initial_soc = 1.0;
};

struct BatteryState {
  double soc = 1.0;             // fraction of the (faded) capacity; up to 1.02 after CV charge
  double v_rc = 0.0;            // V across the RC branch
  double discharged_ah = 0.0;   // lifetime discharge, for ageing
  double current_a = 0.0;       // last current, + discharging
  double voltage_v = 0.0;       // last terminal voltage
};

// Open-circuit voltage of one cell at a state of charge (clamped to the table).
double CellOcv(double soc);

double CapacityAh(const BatteryParams& p, const BatteryState& s);
// R0 and R1 grow by this factor with age.
double ResistanceScale(const BatteryParams& p, const BatteryState& s);
void InitBattery(const BatteryParams& p, BatteryState* s);
// Advances by dt with current I (+ discharge, - charge); returns the terminal voltage.
double StepBattery(const BatteryParams& p, double dt_s, double current_a, BatteryState* s);

enum class ChargerPhase : int32_t {
  kIdle = 0,            // no contact
  kContactNoCurrent = 1,
  kConstantCurrent = 2,
  kConstantVoltage = 3,
  kDone = 4,
  kFault = 5,
};

struct ChargerParams {
  double cc_current_a = 6.0;        // ≈ 1C
  double cv_volts_per_cell = 4.20;
  double termination_a = 0.3;       // ≈ C/20
};

struct ChargerState {
  ChargerPhase phase = ChargerPhase::kIdle;
  double current_a = 0.0;   // into the pack (>= 0)
};

// One charger step: decides the charge current from the pack's state, then advances the pack
// with it. `contact` is true while all legs rest on the pad with motors stopped; `fault_no_current`
// is a scheduled fault. Returns the pack's terminal voltage.
double StepCharger(const ChargerParams& cp, const BatteryParams& bp, double dt_s, bool contact,
                   bool fault_no_current, ChargerState* cs, BatteryState* bs);

}  // namespace roost::sim
