// The autopilots (paper §III-C): take-off, mission, landing and emergency landing. Each is a
// pure state machine, (state, inputs, time) → (state, outputs), stepped at 20 Hz only while the
// master has woken it; waking resets it. None of them reads the others or the master: they see
// the vehicle through PilotInputs and act through PilotOutputs (motor mode, a trajectory request,
// the camera, estimator commands). Every transition taken is checked against the pilot's table
// (kTakeoffSpec …), from which the diagram is drawn; a transition outside it is counted as a
// defect in `invalid_transitions` and not taken.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "modules/autonomy/core/machine.h"
#include "modules/estimator/core/eskf.h"
#include "modules/trajectory/core/trajectory.h"

namespace roost::autonomy {

// ---- shared ------------------------------------------------------------------------------------

// A pilot's phase clock before its first step after being woken.
constexpr int64_t kNotStepped = INT64_MIN;

enum class MotorMode : int32_t { kOff = 0, kIdle = 1, kFly = 2, kDescend = 3 };
enum class PilotResult : int32_t { kRunning = 0, kDone = 1, kFailed = 2 };

// Why a pilot failed, or what it fell back to (reported to the master and logged).
enum class Reason : int32_t {
  kNone = 0, kBatteryPreflight = 1, kEstimatorInitTimeout = 2, kSpinUpFailed = 3, kTrajectoryRejected = 4,
  kHoldExpired = 5, kNoChargeCurrent = 6, kPadNotFound = 7, kTagLossRetriesExhausted = 8, kTimeout = 9,
  kCrashDetected = 10,  // the failure detector cut the motors (AutonomyStatus.failure_reason says why)
};
const char* ReasonName(Reason r);

struct PilotInputs {
  int64_t t_ns = 0;
  estimator::Status nav_status = estimator::Status::kUninitialised;
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
  // The trajectory generator on the last request a pilot issued (the adapter matches the id).
  bool traj_done = false, traj_rejected = false;
  int32_t traj_waypoint = -1;  // last waypoint of that request reached
  double z_ref_m = 0;       // the generator's current reference height
  double thrust_n = 0, hover_thrust_n = 1;
  // The rotor monitor: every rotor commanded to turn, and the worst one's speed error as a
  // fraction of its command (supervisors.h, CompareRotors).
  bool rotors_commanded = false;
  double worst_rotor_error = 0;
  bool contact = false;     // the charger sees the legs
  double charge_current_a = 0;
  bool pad_valid = false, pad_initialised = false;
  double pad_age_s = 1e9;   // since the last accepted tag measurement
  bool airborne = false;    // the motors were flying on the last tick
  bool gps_aiding = true;   // the estimator fuses GPS position (estimator::NavState.gps_aiding)
  Eigen::Vector3d p_WP_m = Eigen::Vector3d::Zero();
  double pad_yaw_rad = 0;
  double soc = 0, voltage_v = 0;
};

// A trajectory request in the pilots' terms; the adapter gives each new one an id.
struct Motion {
  enum Kind : int32_t { kHold = 0, kWaypoints = 1, kVertical = 2 };
  Kind kind = kHold;
  std::vector<trajectory::Waypoint> waypoints;
  double v_z_mps = 0, z_stop_m = 0;
  bool track_xy = false;
  bool from_estimate = false;  // start at the estimate (leaving the ground), not the last reference
  Eigen::Vector3d hold_p_W_m = Eigen::Vector3d::Zero();
  double hold_yaw_rad = 0;
};

struct PilotOutputs {
  MotorMode motors = MotorMode::kOff;
  bool camera_on = false;
  bool level = false;          // the landing's last centimetres: fly level (control::ControlMode.level)
  bool new_motion = false;     // start `motion` under a new id
  bool update_motion = false;  // move the running request's hold point (same id)
  Motion motion;
  bool estimator_init = false; // (re)initialise the estimator now
  bool init_on_pad = false;    // ... resting on the pad: position and heading hints apply
  bool store_home = false;     // the take-off point, for the home store
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();
  bool capture = false;        // a waypoint reached: payload capture if the route asks (issue 10)
  int32_t capture_waypoint = -1;
};

// The parts of the mission and the site every pilot may need.
struct Route {
  std::vector<trajectory::Waypoint> waypoints;
  std::vector<bool> capture;  // per waypoint (empty: none)
  std::vector<bool> camera;   // per waypoint: stream on the leg to it and at it (empty: none)
  bool continuous = false;
  double takeoff_altitude_m = 5.0, approach_altitude_m = 4.0;
  double descent_speed_mps = 0.7;
  double planned_duration_s = 0;
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();  // the landing point (pad centre)
  double home_yaw_rad = 0;
};

struct PilotParams {
  // take-off
  double estimator_init_timeout_s = 30.0;
  double spinup_s = 2.0;
  double spinup_tolerance = 0.15;     // measured rotor speed within this fraction of the command
  double climb_speed_mps = 1.0;
  // mission
  double max_flight_s = 1800.0;       // a continuous mission returns by this at the latest
  double hold_timeout_s = 30.0;       // a policy hold that does not clear ends the mission
  // landing
  bool vision_landing = true;
  double approach_timeout_s = 20.0;   // no pad estimate by then: land on GPS, report it
  // GPS lost over home with no pad in view: the search goes on this much longer for GPS to come
  // back before the blind descent (a GPS outage on the return, issue 17 run 747). When it comes
  // back the search starts again with a full approach_timeout_s.
  double approach_gps_wait_s = 40.0;
  // ... and after search_after_s of it the search climbs to search_height_m above home, where
  // the camera sees about 2.3× the ground it sees from 4 m (PX4's precision landing climbs to
  // PLD_SRCH_ALT the same way); it goes back to the approach height over the pad when it finds
  // it, or over home when GPS returns. 0: no climb.
  double search_height_m = 7.0;
  double search_after_s = 5.0;
  // The descent pauses (holds its height, at least descent_pause_floor_m over home) while the
  // estimated lateral speed exceeds descent_max_lateral_mps or the vehicle is more than
  // descent_max_error_m from its target, and goes on once both are under the resume limits for
  // descent_resume_s. A touch-down drifting at 0.65 m/s tips this airframe over (issue 17); PX4's
  // land detector asks for the same stillness before it calls a landing.
  double descent_max_lateral_mps = 0.5;
  double descent_max_error_m = 1.5;
  double descent_resume_lateral_mps = 0.25;
  double descent_resume_error_m = 0.5;
  double descent_resume_s = 1.0;
  double descent_pause_floor_m = 0.5;
  double descent_pause_max_s = 30.0;  // a pause that does not settle ends here ...
  int32_t max_descent_pauses = 5;     // ... and after this many the descent no longer pauses
  double blind_height_m = 0.8;        // below this the bundle leaves the view by design
  // Below this the camera sees no whole tag of the bundle (one sortie of `roost sim`: the last
  // detection at 0.47 m above the pad, none below 0.44 m): the descent ends on the last pad
  // estimate with the camera off, rather than streaming frames nobody can use.
  double camera_off_height_m = 0.4;
  double tag_loss_s = 1.0;            // pad invalid this long above the blind height: climb, retry
  int32_t max_tag_retries = 2;        // then land on the last estimate (GPS fallback)
  double charge_wait_s = 5.0;         // after touch-down, for charge current to flow
  int32_t max_relands = 2;            // no current: lift off and land again, this often, then alert
  double reland_height_m = 1.5;
  // touch-down: still, reference below, thrust backed off, for a while (cannot fire in the air)
  double touchdown_speed_mps = 0.15;
  double touchdown_ref_below_m = 0.25;
  double touchdown_thrust_ratio = 0.8;
  double touchdown_hold_s = 0.5;
  // The descent on vision flies level below this height over the pad (0: never), with GPS
  // aiding, for at most touchdown_level_max_s unless the legs are down, then until the motors stop
  // (FlyLevelAtTheEnd in autopilots.cc says why). The legs touch at 0.12-0.14 m over the pad;
  // 0.26 m is 0.17 s before that at 0.7 m/s.
  double touchdown_level_height_m = 0.26;
  double touchdown_level_max_s = 2.0;
  // emergency
  double emergency_descent_mps = 0.5;
  double emergency_touchdown_speed_mps = 0.1;  // |v| near zero ...
  double emergency_touchdown_hold_s = 1.0;     // ... for this long, with thrust backed off
  // Without a usable estimate the touch-down cannot be sensed from the velocity: the motors stop
  // after this long in the blind descent, which covers the geofence's ceiling at the sink rate.
  double emergency_blind_max_s = 120.0;
  double timeout_s = 600.0;                     // any airborne pilot phase
};

// ---- take-off ------------------------------------------------------------------------------------
enum class TakeoffPhase : int32_t { kPreflight = 0, kInitEstimator = 1, kSpinUp = 2, kClimb = 3, kDone = 4, kFailed = 5 };
struct TakeoffState {
  TakeoffPhase phase = TakeoffPhase::kPreflight;
  int64_t since_ns = kNotStepped;
  bool init_started = false;  // the estimator has left its previous state
  bool spinup_ok = false;
  Reason reason = Reason::kNone;
  int32_t invalid_transitions = 0;
};
extern const MachineSpec kTakeoffSpec;
// `battery_ok` is the health monitor's pre-flight verdict (voltage and state of charge).
PilotResult StepTakeoff(const PilotParams& p, const Route& r, const PilotInputs& in, bool battery_ok,
                        TakeoffState* s, PilotOutputs* out);

// ---- mission -------------------------------------------------------------------------------------
enum class MissionPhase : int32_t { kStart = 0, kFlying = 1, kHolding = 2, kDone = 3, kFailed = 4 };
struct MissionState {
  MissionPhase phase = MissionPhase::kStart;
  int64_t since_ns = kNotStepped, started_ns = 0;
  int32_t passes = 0;          // completed passes of the pattern
  int32_t next_waypoint = 0;   // first waypoint not yet reached in this pass
  int32_t first_waypoint = 0;  // route index of the current request's first waypoint
  Reason reason = Reason::kNone;
  int32_t invalid_transitions = 0;
};
extern const MachineSpec kMissionSpec;
// `hold`: the master asks to hover in place (a sensor policy); clearing it resumes the pattern
// from the waypoint not yet reached.
PilotResult StepMission(const PilotParams& p, const Route& r, const PilotInputs& in, bool hold,
                        MissionState* s, PilotOutputs* out);

// ---- landing -------------------------------------------------------------------------------------
enum class LandingPhase : int32_t {
  kStart = 0, kReturn = 1, kApproach = 2, kAlign = 3, kDescend = 4, kRetryClimb = 5, kWaitCharge = 6,
  kLiftOff = 7, kDone = 8, kFailed = 9
};
struct LandingState {
  LandingPhase phase = LandingPhase::kStart;
  int64_t since_ns = kNotStepped;
  int64_t touchdown_since_ns = -1;
  int64_t charge_since_ns = -1;
  int32_t tag_retries = 0, relands = 0;
  bool on_vision = false;        // this descent follows the pad estimate
  bool fallback = false;         // landing on GPS (pad not found or retries used up)
  bool climb_sent = false;       // lift-off: the climb request is out
  bool gps_lost = false;         // approach: GPS was not aiding at the last step
  bool search_climb = false;     // approach: climbed to search_height_m for a wider view
  bool paused = false;           // descent: holding height until the lateral motion settles
  int64_t pause_since_ns = -1, settled_since_ns = -1;
  int32_t descent_pauses = 0;
  int64_t level_since_ns = -1;   // descent: flying level since (the last centimetres)
  bool level_on_legs = false;    // ... and the legs are down: level until the motors stop
  Eigen::Vector2d target_W_m = Eigen::Vector2d::Zero();
  double target_yaw_rad = 0;
  Eigen::Vector3d touchdown_W_m = Eigen::Vector3d::Zero();  // estimate at touch-down
  Reason reason = Reason::kNone;
  int32_t invalid_transitions = 0;
};
extern const MachineSpec kLandingSpec;
PilotResult StepLanding(const PilotParams& p, const Route& r, const PilotInputs& in, LandingState* s,
                        PilotOutputs* out);

// ---- emergency landing ------------------------------------------------------------------------------
enum class EmergencyPhase : int32_t { kStart = 0, kDescend = 1, kDone = 2 };
struct EmergencyState {
  EmergencyPhase phase = EmergencyPhase::kStart;
  int64_t since_ns = kNotStepped;
  int64_t touchdown_since_ns = -1;
  bool on_nav = false;  // descending on the position controller (else: attitude-level descent)
  int32_t invalid_transitions = 0;
};
extern const MachineSpec kEmergencySpec;
PilotResult StepEmergency(const PilotParams& p, const PilotInputs& in, EmergencyState* s, PilotOutputs* out);

// A touch-down being confirmed now (the legs on the ground, motors still on): only in the
// descent. The time of a confirmed touch-down stays in the state through the wait for charge
// current and the lift-off of a re-landing, when the vehicle is in the air again (campaign run
// 753 @ 3100000: the estimator, told the vehicle was on its legs, clamped its velocity to zero
// through the climb and the vehicle climbed to 90 m).
bool TouchdownBeingConfirmed(const LandingState& s);
bool TouchdownBeingConfirmed(const EmergencyState& s);

// Touch-down: the vehicle has stopped sinking although its reference keeps descending, and the
// controller has backed off its thrust, for touchdown_hold_s. Exposed for the tests.
bool TouchdownNow(double speed_mps, double ref_below_m, double thrust_ratio, const PilotInputs& in);
// Its first two conditions: the vehicle has stopped sinking although its reference descends.
bool SinkStopped(double speed_mps, double ref_below_m, const PilotInputs& in);

}  // namespace roost::autonomy
