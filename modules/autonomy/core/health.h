// Health monitor (paper §III-C): turns what the sensors, the estimator, the vision and the
// charger report into events the master state machine reacts to. It decides nothing about
// flight itself; each sensor's timeout maps to the action configured for it (the Klagenfurt CNS
// flight stack's per-sensor policy: failure / land / hold / continue).
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "modules/autonomy/core/battery_monitor.h"

namespace roost::autonomy {

enum class Policy : int32_t { kContinue = 0, kHold = 1, kLand = 2, kFailure = 3 };

enum class Sensor : int32_t { kImu = 0, kGps = 1, kBaro = 2, kMag = 3, kPower = 4, kCamera = 5 };
constexpr int kSensors = 6;
const char* SensorName(Sensor s);

// Health flags, one bit each (HealthReport.flags).
enum HealthFlag : uint32_t {
  kBatteryReturn = 1u << 0,     // state of charge below the return threshold
  kBatteryLow = 1u << 1,        // below the low threshold: land now (at home if reachable)
  kBatteryCritical = 1u << 2,   // below critical: emergency landing in place
  kEstimatorFailed = 1u << 3,
  kGeofence = 1u << 4,          // outside the fence (horizontal radius or altitude band)
  kTagLost = 1u << 5,           // pad estimate invalid while the landing needs it (information)
  kCharging = 1u << 6,          // charge current flowing
  kChargeReached = 1u << 7,     // pack at the take-off level (or the charger finished)
  kPolicyHold = 1u << 8,        // a sensor timed out whose policy is hold
  kPolicyLand = 1u << 9,        // ... land
  kPolicyFailure = 1u << 10,    // ... failure (emergency landing)
  kBatteryTakeoffOk = 1u << 11, // terminal voltage and state of charge allow a take-off
  // The estimate cannot keep the vehicle inside the fence: its distance from home plus
  // fence_sigmas × its horizontal σ is past the fence (PX4's COM_POS_FS_EPH idea). An
  // emergency landing in place, since flying home on such an estimate is flying blind.
  kPositionUncertain = 1u << 12,
};

struct HealthParams {
  BatteryMonitorParams battery;
  double return_soc = 0.30;     // continuous missions end, the vehicle returns (≈ landing reserve)
  double low_soc = 0.15;        // PX4 BAT_LOW_THR
  double critical_soc = 0.07;   // PX4 BAT_CRIT_THR
  // Also critical, whatever the state of charge says: the sag-compensated voltage per cell
  // below this for critical_cell_s (a failed cell, or a charge count gone wrong).
  double critical_cell_v = 3.2;
  double critical_cell_s = 1.0;
  double takeoff_soc = 0.90;    // the next sortie starts at this level
  double preflight_min_soc = 0.5;      // the pre-flight check (a forced take-off included)
  double preflight_min_cell_v = 3.7;   // terminal voltage per cell at the pre-flight check
  double charge_current_a = 0.3;    // |I| above this on the pad counts as charging
  // kPositionUncertain; 0: off (the default). On 21 paired campaign runs with a GPS outage in
  // strong gusts it turned safe returns into emergency landings in place that touched down with
  // unseen lateral speed: 3 failures and 7 off-pad landings, against 1 and 2 with it off.
  double fence_sigmas = 0.0;
  // A sensor is timed out after this long without a sample (IMU, GPS, baro, mag, power, camera;
  // the camera only while it is streaming).
  std::array<double, kSensors> timeout_s = {0.05, 1.0, 1.0, 1.0, 2.0, 1.0};
  std::array<Policy, kSensors> policy = {Policy::kFailure, Policy::kContinue, Policy::kLand,
                                         Policy::kContinue, Policy::kLand, Policy::kContinue};
};

struct HealthInputs {
  int64_t t_ns = 0;
  bool airborne = false;          // from the master: checks that only matter in flight
  bool camera_streaming = false;
  std::array<int64_t, kSensors> last_sample_ns{};  // -1: never
  double voltage_v = 0, current_a = 0;
  int64_t power_t_ns = -1;        // the power sample's own stamp (a new value is a new sample)
  int32_t estimator_status = 0;   // estimator::Status
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  double sigma_h_m = 0.0;         // the estimate's horizontal 1σ (root of the two variances' sum)
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();
  double fence_radius_m = 150.0;   // about home (the mission file's geofence)
  double fence_max_alt_m = 50.0;   // above home
  bool pad_needed = false, pad_valid = false;
  bool contact = false;
  double charge_current_a = 0;    // into the pack
  int32_t charger_state = 0;      // 4: done
};

struct HealthState {
  BatteryEstimate battery;
  int64_t last_power_t_ns = -1;
  uint32_t flags = 0;
  uint32_t timed_out = 0;         // bit per Sensor
  int32_t power_rejected = 0;     // non-finite or non-positive voltage samples
  int64_t undervoltage_since_ns = -1;
};

// One 20 Hz step: updates the battery estimate and recomputes the flags.
void StepHealth(const HealthParams& p, const HealthInputs& in, HealthState* s);

}  // namespace roost::autonomy
