#include "modules/sim/core/battery.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::sim {
namespace {

// (soc, V per cell), ascending soc. ArduPilot SITL table, plus the CV-full point (see header).
constexpr double kOcv[][2] = {
    {0.0, 2.80},    {0.015, 2.80},  {0.020, 2.977}, {0.0385, 3.091}, {0.115, 3.218},
    {0.192, 3.379}, {0.269, 3.503}, {0.385, 3.636}, {0.500, 3.742},  {0.692, 3.887},
    {0.846, 4.039}, {1.000, 4.173}, {1.020, 4.200},
};
constexpr int kOcvPoints = sizeof(kOcv) / sizeof(kOcv[0]);
constexpr double kMaxSoc = 1.02;

}  // namespace

double CellOcv(double soc) {
  if (soc <= kOcv[0][0]) return kOcv[0][1];
  for (int i = 1; i < kOcvPoints; ++i) {
    if (soc <= kOcv[i][0]) {
      const double f = (soc - kOcv[i - 1][0]) / (kOcv[i][0] - kOcv[i - 1][0]);
      return kOcv[i - 1][1] + f * (kOcv[i][1] - kOcv[i - 1][1]);
    }
  }
  return kOcv[kOcvPoints - 1][1];
}

double CapacityAh(const BatteryParams& p, const BatteryState& s) {
  const double cycles = s.discharged_ah / p.capacity_ah;
  return p.capacity_ah * std::max(0.5, 1.0 - p.fade_per_cycle * cycles);
}

double ResistanceScale(const BatteryParams& p, const BatteryState& s) {
  return 1.0 + p.r_growth_per_cycle * s.discharged_ah / p.capacity_ah;
}

void InitBattery(const BatteryParams& p, BatteryState* s) {
  *s = BatteryState{};
  s->soc = p.initial_soc;
  s->voltage_v = p.cells * CellOcv(s->soc);
}

double StepBattery(const BatteryParams& p, double dt, double current_a, BatteryState* s) {
  const double cap_as = CapacityAh(p, *s) * 3600.0;
  s->soc = std::clamp(s->soc - current_a * dt / cap_as, 0.0, kMaxSoc);
  if (current_a > 0) s->discharged_ah += current_a * dt / 3600.0;
  // Exact update of the RC branch for a current held constant over the step.
  const double a = dmath::Exp(-dt / p.tau_s);
  const double age = ResistanceScale(p, *s);
  s->v_rc = s->v_rc * a + current_a * p.r1_ohm * age * (1.0 - a);
  s->current_a = current_a;
  s->voltage_v = p.cells * CellOcv(s->soc) - current_a * p.r0_ohm * age - s->v_rc;
  return s->voltage_v;
}

double StepCharger(const ChargerParams& cp, const BatteryParams& bp, double dt, bool contact,
                   bool fault_no_current, ChargerState* cs, BatteryState* bs) {
  if (!contact) {
    cs->phase = ChargerPhase::kIdle;
    cs->current_a = 0.0;
    return StepBattery(bp, dt, 0.0, bs);
  }
  if (fault_no_current) {
    cs->phase = ChargerPhase::kContactNoCurrent;
    cs->current_a = 0.0;
    return StepBattery(bp, dt, 0.0, bs);
  }
  if (cs->phase == ChargerPhase::kIdle || cs->phase == ChargerPhase::kContactNoCurrent) {
    cs->phase = ChargerPhase::kConstantCurrent;
  }
  const double v_target = cp.cv_volts_per_cell * bp.cells;
  const double ocv = bp.cells * CellOcv(bs->soc);
  double i = 0.0;  // into the pack
  switch (cs->phase) {
    case ChargerPhase::kConstantCurrent:
      i = cp.cc_current_a;
      // Terminal voltage while charging: OCV + I R0 + |v_rc| (v_rc < 0 when charging).
      if (ocv + i * bp.r0_ohm * ResistanceScale(bp, *bs) - bs->v_rc >= v_target) cs->phase = ChargerPhase::kConstantVoltage;
      break;
    case ChargerPhase::kConstantVoltage:
      i = std::clamp((v_target - ocv + bs->v_rc) / (bp.r0_ohm * ResistanceScale(bp, *bs)), 0.0, cp.cc_current_a);
      if (i < cp.termination_a) {
        cs->phase = ChargerPhase::kDone;
        i = 0.0;
      }
      break;
    case ChargerPhase::kDone:
    case ChargerPhase::kFault:
    default:
      i = 0.0;
      break;
  }
  cs->current_a = i;
  return StepBattery(bp, dt, -i, bs);
}

}  // namespace roost::sim
