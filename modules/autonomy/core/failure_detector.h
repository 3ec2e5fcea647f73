// Crash and flip detection (the stack's failure detector; PX4's FailureDetector and land
// detector are the reference). Runs at 1 kHz on the estimator's attitude and the raw specific
// force, and latches the first failure it sees while the motors are armed:
//   - flip: tilt beyond `flip_tilt_rad` (upside down) for `persist_s`, at any height — no
//     attitude controller recovers from that close to the ground, and at height a vehicle that
//     flips is one that lost a rotor (motors off is then the only safe state);
//   - tip-over: tilt beyond `tip_tilt_rad` for `persist_s` while below `near_ground_m` above the
//     landing point (legs caught, dragged on touch-down);
//   - impact: a specific-force peak above `impact_mps2` followed within `impact_window_s` by a
//     tilt beyond `impact_tilt_rad` below `near_ground_m` (a 2 ms IMU spike in level flight is
//     not a crash).
// Two more need no estimate at all (a failed filter freezes its attitude), from the raw
// specific force in the IMU frame, which in flight points along the body z axis (thrust):
//   - flip (raw): the specific force's body-z component below -`raw_flip_g` g for `persist_s`
//     (resting or falling upside down);
//   - tip-over (raw): at rest (|f| within `rest_band_g` of 1 g) with f more than `tip_tilt_rad`
//     off the body z axis for `raw_tip_persist_s`.
// The latch forces the rotors off in the attitude controller (within one tick of detection) and
// raises a health flag on which the master goes to alert. It clears only once the pilots have
// commanded the motors off, so a vehicle that was put back on its legs can be re-armed.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::autonomy {

// kKill: the operator's kill switch (an authenticated io::CommandKind::kKill), not a detection.
enum class FailureReason : int32_t { kNone = 0, kFlip = 1, kTipOver = 2, kImpact = 3, kKill = 4 };
const char* FailureReasonName(FailureReason r);

struct FailureDetectorParams {
  double flip_tilt_rad = 1.745;    // 100°
  double tip_tilt_rad = 1.047;     // 60° (PX4 FD_FAIL_R / FD_FAIL_P default)
  double near_ground_m = 2.0;      // height above the landing point counted as near the ground
  double persist_s = 0.05;         // a tilt condition must hold this long
  double impact_mps2 = 50.0;       // ≈ 5 g; hover is 1 g, the Pelican's thrust tops out near 2 g
  double impact_tilt_rad = 0.61;   // 35°
  double impact_window_s = 0.3;
  double raw_flip_g = 0.5;
  double rest_band_g = 0.2;
  double raw_tip_persist_s = 0.2;
  // Tipping on the ground: on the legs (estimated height below ground_height_m) and tilted past
  // ground_tilt_rad for ground_persist_s. A touch-down with lateral speed the estimate did not
  // see tilted to 46° and was dragged 25 m for 8 s before it flipped (campaign seed base 300000,
  // run 657); nothing this vehicle does that low is tilted that far.
  double ground_height_m = 0.5;
  double ground_tilt_rad = 0.61;   // 35°
  double ground_persist_s = 0.2;
};
// "" when the parameters are consistent, else the problem.
const char* CheckFailureDetectorParams(const FailureDetectorParams& p);

struct FailureInputs {
  int64_t t_ns = 0;
  bool armed = false;              // the pilots command the motors (idle, fly or descend)
  bool attitude_valid = false;     // the estimator's attitude is usable
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  double height_m = 0;             // estimated height above the landing point
  Eigen::Vector3d f_B_mps2 = Eigen::Vector3d::Zero();  // the IMU's specific force, body axes
  bool kill = false;               // the operator's kill switch, this tick (authenticated)
};

struct FailureDetectorState {
  int32_t reason = 0;              // FailureReason latched; 0 none
  int64_t detected_t_ns = -1;
  int64_t flip_since_ns = -1, tip_since_ns = -1, ground_tip_since_ns = -1;
  int64_t impact_t_ns = -1;        // last specific-force peak
  int64_t raw_flip_since_ns = -1, raw_tip_since_ns = -1;
  double tilt_rad = 0;             // last evaluated tilt
  double peak_force_mps2 = 0;      // largest specific force while armed (information)
  int32_t detections = 0;          // failures latched since start
  uint64_t kill_counter = 0;       // the last kill command's counter (the adapter's)
  int32_t kills = 0, kills_refused = 0;  // kill commands obeyed, and refused unauthenticated
};

// One step; returns true on the tick a failure is latched.
bool StepFailureDetector(const FailureDetectorParams& p, const FailureInputs& in, FailureDetectorState* s);

}  // namespace roost::autonomy
