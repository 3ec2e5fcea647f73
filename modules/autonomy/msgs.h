// Autonomy channels (commands enter as io::Command, the home goes out as io::HomeRecord): the
// health report, the master's requests to the autopilots and their status back, and the
// master's status.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "modules/trajectory/msgs.h"
#include "runtime/reflect.h"

namespace roost::autonomy {

// The failure detector's verdict (1 kHz): a latched crash or flip cuts the motors.
struct FailureReport {
  int64_t t_ns = 0;
  int32_t reason = 0;            // FailureReason latched: 0 none, 1 flip, 2 tip-over, 3 impact
  int64_t detected_t_ns = -1;
  double tilt_rad = 0;
  double peak_force_mps2 = 0;    // largest specific force seen while armed
  int32_t detections = 0;
  int32_t kills_refused = 0;     // kill commands refused: not authenticated
  static constexpr std::string_view kTypeName = "roost.autonomy.FailureReport";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "reason", s.reason, {.doc = "0 none, 1 flip, 2 tip-over, 3 impact, 4 operator kill (latched until motors off)"});
    v(3, "detected_t_ns", s.detected_t_ns, {.unit = "ns"});
    v(4, "tilt_rad", s.tilt_rad, {.unit = "rad"});
    v(5, "peak_force_mps2", s.peak_force_mps2, {.unit = "m/s^2"});
    v(6, "detections", s.detections);
    v(7, "kills_refused", s.kills_refused);
  }
};

struct HealthReport {
  int64_t t_ns = 0;
  uint32_t flags = 0;       // HealthFlag bits
  uint32_t timed_out = 0;   // bit per Sensor (imu, gps, baro, mag, power, camera)
  double soc = 0, soc_voltage = 0, v_oc = 0, voltage_v = 0, current_a = 0, charged_ah = 0;
  int32_t power_rejected = 0;
  bool contact = false;          // the charger sees the legs (io.ChargerStatus, passed on)
  double charge_current_a = 0;   // into the battery
  static constexpr std::string_view kTypeName = "roost.autonomy.HealthReport";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "flags", s.flags, {.doc = "bits: 0 return, 1 low, 2 critical, 3 estimator failed, 4 geofence, 5 tag lost, 6 charging, 7 charge reached, 8 hold, 9 land, 10 failure (sensor policies), 11 pre-flight battery ok"});
    v(3, "timed_out", s.timed_out, {.doc = "bits: imu, gps, baro, mag, power, camera"});
    v(4, "soc", s.soc, {.doc = "fused state of charge"});
    v(5, "soc_voltage", s.soc_voltage, {.doc = "from the sag-compensated voltage alone"});
    v(6, "v_oc", s.v_oc, {.unit = "V", .doc = "sag-compensated pack voltage"});
    v(7, "voltage_v", s.voltage_v, {.unit = "V"});
    v(8, "current_a", s.current_a, {.unit = "A", .doc = "+ discharging"});
    v(9, "charged_ah", s.charged_ah, {.unit = "Ah", .doc = "lifetime charge put in"});
    v(10, "power_rejected", s.power_rejected, {.doc = "power samples refused (non-finite)"});
    v(11, "contact", s.contact, {.doc = "the charger sees the legs"});
    v(12, "charge_current_a", s.charge_current_a, {.unit = "A", .doc = "charger current into the battery"});
  }
};

// Master → pilots: a new seq wakes `pilot` (and aborts the previous one).
struct AutopilotRequest {
  int64_t t_ns = 0;
  int32_t seq = 0;
  int32_t pilot = 0;   // autonomy::Pilot
  bool hold = false;   // mission pilot: hover in place
  int32_t sortie = 0;  // of the campaign, 1-based (payload metadata)
  static constexpr std::string_view kTypeName = "roost.autonomy.AutopilotRequest";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "seq", s.seq);
    v(3, "pilot", s.pilot, {.doc = "0 none, 1 take-off, 2 mission, 3 landing, 4 emergency"});
    v(4, "hold", s.hold);
    v(5, "sortie", s.sortie);
  }
};

// Rotor monitor → pilots (20 Hz): the collective thrust against hover, and how well the
// measured rotor speeds follow the commands (the take-off's spin-up check reads it).
struct RotorReport {
  int64_t t_ns = 0;
  double thrust_n = 0;
  double hover_thrust_n = 0;      // the controller's hover estimate (0: not known yet)
  bool rotors_commanded = false;  // every rotor commanded to turn
  double worst_rotor_error = 0;   // largest |measured − commanded| / commanded
  static constexpr std::string_view kTypeName = "roost.autonomy.RotorReport";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "thrust_n", s.thrust_n, {.unit = "N", .doc = "collective thrust commanded"});
    v(3, "hover_thrust_n", s.hover_thrust_n, {.unit = "N", .doc = "the controller's hover thrust (0: not known)"});
    v(4, "rotors_commanded", s.rotors_commanded, {.doc = "every rotor commanded to turn"});
    v(5, "worst_rotor_error", s.worst_rotor_error, {.doc = "largest |measured - commanded| / commanded"});
  }
};

// Pilots → master: the awake pilot's phase and result for request `seq`.
struct AutopilotStatus {
  int64_t t_ns = 0;
  int32_t seq = 0;
  int32_t pilot = 0;
  int32_t phase = 0;
  int32_t result = 0;   // PilotResult: 0 running, 1 done, 2 failed
  int32_t reason = 0;   // Reason
  bool airborne = false;
  int32_t invalid_transitions = 0;  // lifetime, every pilot
  // landing
  Eigen::Vector3d touchdown_W_m = Eigen::Vector3d::Zero();
  bool vision_landing = false;
  bool fallback = false;
  int32_t tag_retries = 0, relands = 0;
  int32_t landing_reason = 0;  // Reason of the last landing's fallback or failure
  int32_t descent_pauses = 0;  // the last landing's descent held height for lateral motion
  bool descent_paused = false;
  bool precision_landing = false;  // the landing's descent on vision runs (the estimator is told)
  // Events for the modules downstream, each a counter that steps when it happens (a module acts
  // when the counter differs from the last it saw):
  int32_t waypoint_events = 0;  // a waypoint reached (autonomy.payload captures if the route says)
  int32_t event_waypoint = -1;  // ... which one (route index)
  int32_t estimator_inits = 0;  // the estimator must (re)initialise (autonomy.estimator_control)
  bool init_on_pad = false;     // ... resting on the pad: position and heading hints apply
  // On the legs: the motors are off, or a touch-down is being confirmed. The estimator then
  // fuses no rotor drag (the legs, not the air, hold the vehicle).
  bool on_ground = false;
  int32_t home_events = 0;      // a take-off point for the home store (autonomy.mission)
  Eigen::Vector3d takeoff_W_m = Eigen::Vector3d::Zero();  // ... the estimate there
  int32_t sortie = 0;           // of the campaign, from the master's request
  // mission
  int32_t passes = 0;
  bool camera_on = false;  // the pilot needs the pad camera (the health monitor watches it)
  // from the mission file, for the health monitor's geofence
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();
  double fence_radius_m = 150.0, fence_max_alt_m = 50.0;
  bool home_from_store = false;  // home is the home store's last take-off point
  // mission updates from the base station (issue 10), applied between sorties
  int32_t missions_received = 0, missions_applied = 0, missions_rejected = 0;
  bool mission_pending = false;
  static constexpr std::string_view kTypeName = "roost.autonomy.AutopilotStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "seq", s.seq);
    v(3, "pilot", s.pilot);
    v(4, "phase", s.phase, {.doc = "the pilot's own phase enum"});
    v(5, "result", s.result, {.doc = "0 running, 1 done, 2 failed"});
    v(6, "reason", s.reason);
    v(7, "airborne", s.airborne);
    v(8, "invalid_transitions", s.invalid_transitions);
    v(9, "touchdown_W_m", s.touchdown_W_m, {.unit = "m", .doc = "estimate at touch-down"});
    v(10, "vision_landing", s.vision_landing);
    v(11, "fallback", s.fallback);
    v(12, "tag_retries", s.tag_retries);
    v(13, "relands", s.relands);
    v(14, "passes", s.passes);
    // 15 (captures) is retired, not to be reused: autonomy.payload's trigger ids count them.
    v(16, "camera_on", s.camera_on);
    v(17, "home_W_m", s.home_W_m, {.unit = "m"});
    v(18, "fence_radius_m", s.fence_radius_m, {.unit = "m"});
    v(19, "fence_max_alt_m", s.fence_max_alt_m, {.unit = "m"});
    v(20, "landing_reason", s.landing_reason);
    v(21, "home_from_store", s.home_from_store);
    v(22, "missions_received", s.missions_received, {.doc = "authenticated NewMission commands"});
    v(23, "missions_applied", s.missions_applied, {.doc = "taken up at a take-off"});
    v(24, "missions_rejected", s.missions_rejected, {.doc = "failed validation (not flown)"});
    v(25, "mission_pending", s.mission_pending, {.doc = "a valid new mission waits for the next take-off"});
    v(26, "descent_pauses", s.descent_pauses, {.doc = "the landing's descent held height for lateral motion"});
    v(27, "descent_paused", s.descent_paused, {.doc = "holding height now"});
    v(28, "waypoint_events", s.waypoint_events, {.doc = "steps at each waypoint reached"});
    v(29, "event_waypoint", s.event_waypoint, {.doc = "route index of the last waypoint reached"});
    v(30, "estimator_inits", s.estimator_inits, {.doc = "steps when the estimator must re-initialise"});
    v(31, "init_on_pad", s.init_on_pad, {.doc = "that initialisation is on the pad (hints apply)"});
    v(32, "home_events", s.home_events, {.doc = "steps at each take-off point for the home store"});
    v(33, "takeoff_W_m", s.takeoff_W_m, {.unit = "m", .doc = "estimate at that take-off"});
    v(34, "sortie", s.sortie);
    v(35, "on_ground", s.on_ground, {.doc = "motors off, or a touch-down being confirmed"});
    v(36, "precision_landing", s.precision_landing, {.doc = "the landing's descent on vision runs"});
  }
};

// autonomy.mission → the pilots and the payload: the mission being flown and where home is. Written
// when it changes (a new mission taken up at a take-off, home resolved), so its seq is the
// generation the readers rebuild on.
struct ActiveRoute {
  int64_t t_ns = 0;
  int32_t generation = 0;           // steps with each mission taken up
  std::vector<trajectory::WaypointMsg> waypoints;
  std::vector<int32_t> capture;     // per waypoint: 1 capture there (empty: none)
  std::vector<int32_t> camera;      // per waypoint: 1 camera on the leg to it and at it (empty: none)
  bool continuous = false;
  double takeoff_altitude_m = 5.0, approach_altitude_m = 4.0;
  double descent_speed_mps = 0.7;
  double planned_duration_s = 0;
  double max_speed_mps = 3.0, max_accel_mps2 = 2.0, max_vertical_speed_mps = 1.5;
  double fence_radius_m = 150.0, fence_max_alt_m = 50.0;
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();  // the landing point (pad centre)
  double home_yaw_rad = 0;
  bool home_from_store = false;
  double rest_height_m = 0.1187;    // IMU above the pad when resting on the legs
  int32_t missions_received = 0, missions_applied = 0, missions_rejected = 0;
  bool mission_pending = false;
  static constexpr std::string_view kTypeName = "roost.autonomy.ActiveRoute";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "generation", s.generation, {.doc = "steps with each mission taken up"});
    v(3, "waypoints", s.waypoints);
    v(4, "capture", s.capture, {.doc = "per waypoint: 1 capture there"});
    v(5, "continuous", s.continuous);
    v(6, "takeoff_altitude_m", s.takeoff_altitude_m, {.unit = "m"});
    v(7, "approach_altitude_m", s.approach_altitude_m, {.unit = "m"});
    v(8, "descent_speed_mps", s.descent_speed_mps, {.unit = "m/s"});
    v(9, "planned_duration_s", s.planned_duration_s, {.unit = "s"});
    v(10, "max_speed_mps", s.max_speed_mps, {.unit = "m/s"});
    v(11, "max_accel_mps2", s.max_accel_mps2, {.unit = "m/s^2"});
    v(12, "max_vertical_speed_mps", s.max_vertical_speed_mps, {.unit = "m/s"});
    v(13, "fence_radius_m", s.fence_radius_m, {.unit = "m"});
    v(14, "fence_max_alt_m", s.fence_max_alt_m, {.unit = "m"});
    v(15, "home_W_m", s.home_W_m, {.unit = "m"});
    v(16, "home_yaw_rad", s.home_yaw_rad, {.unit = "rad"});
    v(17, "home_from_store", s.home_from_store);
    v(18, "rest_height_m", s.rest_height_m, {.unit = "m"});
    v(19, "missions_received", s.missions_received);
    v(20, "missions_applied", s.missions_applied);
    v(21, "missions_rejected", s.missions_rejected);
    v(22, "mission_pending", s.mission_pending);
    v(23, "camera", s.camera, {.doc = "per waypoint: 1 camera streams on the leg to it and at it"});
  }
};

struct AutonomyStatus {
  int64_t t_ns = 0;
  int32_t state = 0;           // MasterState
  int64_t state_since_ns = 0;
  int32_t last_event = -1;     // MasterEvent that caused the last transition
  int64_t last_event_t_ns = 0;
  int32_t transitions = 0;
  int32_t sortie = 0;          // the one in progress or last flown, 1-based
  int32_t sorties_done = 0;    // landed on the pad and charging
  int64_t takeoff_t_ns = -1;   // motors to flight, this sortie
  double flight_time_s = 0, last_flight_s = 0;
  double last_charge_s = 0;    // last stay on the charger
  int32_t charge_cycles = 0;   // charges that reached the take-off level
  int32_t alert_reason = 0;    // Reason of the failure that led to kAlert
  int32_t commands = 0;        // authenticated commands received
  int32_t commands_rejected = 0;  // unauthenticated or unknown
  int32_t failure_reason = 0;  // FailureReason of a crash that led to kAlert
  bool window_closed = false;  // outside the daily flight window: no take-off
  static constexpr std::string_view kTypeName = "roost.autonomy.AutonomyStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "state", s.state, {.doc = "0 boot, 1 charging, 2 take-off, 3 mission, 4 hold, 5 landing, 6 landing (pause), 7 landing (final), 8 emergency, 9 paused, 10 alert, 11 done"});
    v(3, "state_since_ns", s.state_since_ns, {.unit = "ns"});
    v(4, "last_event", s.last_event);
    v(5, "last_event_t_ns", s.last_event_t_ns, {.unit = "ns"});
    v(6, "transitions", s.transitions);
    v(7, "sortie", s.sortie);
    v(8, "sorties_done", s.sorties_done);
    v(9, "takeoff_t_ns", s.takeoff_t_ns, {.unit = "ns"});
    v(10, "flight_time_s", s.flight_time_s, {.unit = "s"});
    v(11, "last_flight_s", s.last_flight_s, {.unit = "s"});
    v(12, "last_charge_s", s.last_charge_s, {.unit = "s"});
    v(13, "charge_cycles", s.charge_cycles);
    v(14, "alert_reason", s.alert_reason);
    v(15, "commands", s.commands);
    v(16, "commands_rejected", s.commands_rejected);
    v(17, "failure_reason", s.failure_reason, {.doc = "crash that led to alert: 1 flip, 2 tip-over, 3 impact"});
    v(18, "window_closed", s.window_closed, {.doc = "outside the daily flight window: no take-off"});
  }
};

}  // namespace roost::autonomy
