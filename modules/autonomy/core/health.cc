#include "modules/autonomy/core/health.h"

#include <cmath>

namespace roost::autonomy {

const char* SensorName(Sensor s) {
  switch (s) {
    case Sensor::kImu: return "imu";
    case Sensor::kGps: return "gps";
    case Sensor::kBaro: return "baro";
    case Sensor::kMag: return "mag";
    case Sensor::kPower: return "power";
    case Sensor::kCamera: return "camera";
  }
  return "?";
}

void StepHealth(const HealthParams& p, const HealthInputs& in, HealthState* s) {
  if (in.power_t_ns >= 0 && in.power_t_ns != s->last_power_t_ns) {
    s->last_power_t_ns = in.power_t_ns;
    if (!StepBatteryMonitor(p.battery, in.power_t_ns, in.voltage_v, in.current_a, &s->battery)) {
      ++s->power_rejected;
    }
  }
  uint32_t f = 0;
  const BatteryEstimate& b = s->battery;
  if (b.initialised) {
    if (b.soc < p.return_soc) f |= kBatteryReturn;
    if (b.soc < p.low_soc) f |= kBatteryLow;
    if (b.soc < p.critical_soc) f |= kBatteryCritical;
    if (b.v_oc < p.critical_cell_v * p.battery.cells) {
      if (s->undervoltage_since_ns < 0) s->undervoltage_since_ns = in.t_ns;
      if (static_cast<double>(in.t_ns - s->undervoltage_since_ns) * 1e-9 >= p.critical_cell_s) f |= kBatteryCritical;
    } else {
      s->undervoltage_since_ns = -1;
    }
    if (b.soc >= p.preflight_min_soc && b.voltage_v >= p.preflight_min_cell_v * p.battery.cells) f |= kBatteryTakeoffOk;
  }
  if (in.estimator_status == 4) f |= kEstimatorFailed;
  if (in.airborne) {
    const Eigen::Vector3d d = in.p_W_m - in.home_W_m;
    if (!d.allFinite() || d.head<2>().norm() > in.fence_radius_m || d.z() > in.fence_max_alt_m) f |= kGeofence;
    if (p.fence_sigmas > 0.0 && (in.estimator_status == 2 || in.estimator_status == 3) &&
        d.head<2>().norm() + p.fence_sigmas * in.sigma_h_m > in.fence_radius_m) {
      f |= kPositionUncertain;
    }
  }
  if (in.pad_needed && !in.pad_valid) f |= kTagLost;
  const bool charging = in.contact && in.charge_current_a > p.charge_current_a;
  if (charging) f |= kCharging;
  // Charged: at the level, or the charger has terminated (an aged pack may not reach it).
  if (in.contact && b.initialised && (b.soc >= p.takeoff_soc || in.charger_state == 4)) f |= kChargeReached;
  // Sensor timeouts, each with its policy. On the ground only the pre-flight matters: the
  // take-off pilot checks readiness itself, so timeouts act only in the air.
  uint32_t timed_out = 0;
  for (int i = 0; i < kSensors; ++i) {
    if (static_cast<Sensor>(i) == Sensor::kCamera && !in.camera_streaming) continue;
    const int64_t last = in.last_sample_ns[i];
    const bool out = last < 0 || static_cast<double>(in.t_ns - last) * 1e-9 > p.timeout_s[i];
    if (!out) continue;
    timed_out |= 1u << i;
    if (!in.airborne) continue;
    switch (p.policy[i]) {
      case Policy::kContinue: break;
      case Policy::kHold: f |= kPolicyHold; break;
      case Policy::kLand: f |= kPolicyLand; break;
      case Policy::kFailure: f |= kPolicyFailure; break;
    }
  }
  s->timed_out = timed_out;
  s->flags = f;
}

}  // namespace roost::autonomy
