#include "modules/autonomy/core/battery_monitor.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::autonomy {

double SocFromCellVoltage(const BatteryMonitorParams& p, double v) {
  const std::vector<double>& xs = p.ocv_v;
  const std::vector<double>& ys = p.ocv_soc;
  const size_t n = xs.size();
  if (v <= xs[0]) return ys[0];
  for (size_t i = 1; i < n; ++i) {
    if (v <= xs[i]) return ys[i - 1] + (v - xs[i - 1]) / (xs[i] - xs[i - 1]) * (ys[i] - ys[i - 1]);
  }
  // Above the rested-full point (a CV charge to 4.20 V): the last slope, capped.
  const double slope = (ys[n - 1] - ys[n - 2]) / (xs[n - 1] - xs[n - 2]);
  return std::min(ys[n - 1] + (v - xs[n - 1]) * slope, 1.05);
}

const char* CheckBatteryMonitorParams(const BatteryMonitorParams& p) {
  if (p.ocv_soc.size() != p.ocv_v.size() || p.ocv_v.size() < 2) return "ocv_soc and ocv_v need the same length, at least 2";
  for (size_t i = 1; i < p.ocv_v.size(); ++i) {
    if (!(p.ocv_v[i] > p.ocv_v[i - 1]) || !(p.ocv_soc[i] > p.ocv_soc[i - 1])) return "ocv curve must ascend";
  }
  return "";
}

bool StepBatteryMonitor(const BatteryMonitorParams& p, int64_t t_ns, double voltage_v, double current_a,
                        BatteryEstimate* e) {
  if (!std::isfinite(voltage_v) || !std::isfinite(current_a) || voltage_v <= 0) return false;
  const double dt = e->last_t_ns < 0 ? 0.0 : std::clamp(static_cast<double>(t_ns - e->last_t_ns) * 1e-9, 0.0, 1.0);
  e->last_t_ns = t_ns;
  // The RC branch, integrated exactly for a current held over the step.
  const double a = dt > 0 ? dmath::Exp(-dt / p.tau_s) : 1.0;
  e->v_rc = a * e->v_rc + (1.0 - a) * current_a * p.r1_ohm;
  e->v_oc = voltage_v + current_a * p.r0_ohm + e->v_rc;
  e->soc_voltage = SocFromCellVoltage(p, e->v_oc / p.cells);
  e->voltage_v = voltage_v;
  e->current_a = current_a;
  if (current_a < 0) e->charged_ah += -current_a * dt / 3600.0;
  if (!e->initialised) {
    e->soc = e->soc_voltage;
    e->initialised = true;
    return true;
  }
  e->soc -= current_a * dt / 3600.0 / p.capacity_ah;
  const double tau = std::abs(current_a) < p.rest_current_a ? p.fuse_tau_rest_s : p.fuse_tau_load_s;
  e->soc += std::min(1.0, dt / tau) * (e->soc_voltage - e->soc);
  return true;
}

}  // namespace roost::autonomy
