// Field lists of the autonomy core's structs: parameters (loaded from the schedule) and the
// pilots' and monitor's states (snapshots, digests, replay comparison).
#pragma once

#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/failure_detector.h"
#include "modules/autonomy/core/health.h"
#include "modules/autonomy/core/mission_manager.h"
#include "modules/autonomy/core/supervisors.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<autonomy::BatteryMonitorParams> {
  static constexpr std::string_view kTypeName = "roost.autonomy.BatteryMonitorParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "cells", s.cells, {.min = 1, .max = 14});
    v(2, "capacity_ah", s.capacity_ah, {.unit = "Ah", .min = 0.05, .max = 100});
    v(3, "r0_ohm", s.r0_ohm, {.unit = "ohm", .min = 0, .max = 2});
    v(4, "r1_ohm", s.r1_ohm, {.unit = "ohm", .min = 0, .max = 2});
    v(5, "tau_s", s.tau_s, {.unit = "s", .min = 0.01, .max = 600});
    v(6, "ocv_soc", s.ocv_soc, {.min = 0, .max = 1.1, .doc = "OCV curve: state of charge, ascending"});
    v(7, "ocv_v", s.ocv_v, {.unit = "V", .min = 1, .max = 5, .doc = "OCV curve: volts per cell"});
    v(8, "fuse_tau_rest_s", s.fuse_tau_rest_s, {.unit = "s", .min = 0.1, .max = 1e6});
    v(9, "fuse_tau_load_s", s.fuse_tau_load_s, {.unit = "s", .min = 0.1, .max = 1e6});
    v(10, "rest_current_a", s.rest_current_a, {.unit = "A", .min = 0, .max = 100});
  }
};

template <>
struct Reflection<autonomy::BatteryEstimate> {
  static constexpr std::string_view kTypeName = "roost.autonomy.BatteryEstimate";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "initialised", s.initialised);
    v(2, "soc", s.soc);
    v(3, "soc_voltage", s.soc_voltage);
    v(4, "v_oc", s.v_oc, {.unit = "V"});
    v(5, "v_rc", s.v_rc, {.unit = "V"});
    v(6, "voltage_v", s.voltage_v, {.unit = "V"});
    v(7, "current_a", s.current_a, {.unit = "A"});
    v(8, "charged_ah", s.charged_ah, {.unit = "Ah"});
    v(9, "last_t_ns", s.last_t_ns, {.unit = "ns"});
  }
};

template <>
struct Reflection<autonomy::FailureDetectorState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.FailureDetectorState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "reason", s.reason);
    v(2, "detected_t_ns", s.detected_t_ns, {.unit = "ns"});
    v(3, "flip_since_ns", s.flip_since_ns, {.unit = "ns"});
    v(4, "tip_since_ns", s.tip_since_ns, {.unit = "ns"});
    v(5, "impact_t_ns", s.impact_t_ns, {.unit = "ns"});
    v(6, "tilt_rad", s.tilt_rad, {.unit = "rad"});
    v(7, "peak_force_mps2", s.peak_force_mps2, {.unit = "m/s^2"});
    v(8, "detections", s.detections);
    v(9, "raw_flip_since_ns", s.raw_flip_since_ns, {.unit = "ns"});
    v(10, "raw_tip_since_ns", s.raw_tip_since_ns, {.unit = "ns"});
    v(11, "ground_tip_since_ns", s.ground_tip_since_ns, {.unit = "ns"});
    v(12, "kill_counter", s.kill_counter);
    v(13, "kills", s.kills);
    v(14, "kills_refused", s.kills_refused);
  }
};

template <>
struct Reflection<autonomy::HealthState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.HealthState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "battery", s.battery);
    v(2, "last_power_t_ns", s.last_power_t_ns, {.unit = "ns"});
    v(3, "flags", s.flags);
    v(4, "timed_out", s.timed_out);
    v(5, "power_rejected", s.power_rejected);
    v(6, "undervoltage_since_ns", s.undervoltage_since_ns, {.unit = "ns"});
  }
};

template <>
struct Reflection<autonomy::PilotParams> {
  static constexpr std::string_view kTypeName = "roost.autonomy.PilotParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "estimator_init_timeout_s", s.estimator_init_timeout_s, {.unit = "s", .min = 1, .max = 600});
    v(2, "spinup_s", s.spinup_s, {.unit = "s", .min = 0.2, .max = 30});
    v(3, "spinup_tolerance", s.spinup_tolerance, {.min = 0.01, .max = 1});
    v(4, "climb_speed_mps", s.climb_speed_mps, {.unit = "m/s", .min = 0.1, .max = 5});
    v(5, "max_flight_s", s.max_flight_s, {.unit = "s", .min = 10, .max = 1e5});
    v(6, "hold_timeout_s", s.hold_timeout_s, {.unit = "s", .min = 1, .max = 3600});
    v(7, "vision_landing", s.vision_landing, {.doc = "false: descend on GPS alone"});
    v(8, "approach_timeout_s", s.approach_timeout_s, {.unit = "s", .min = 1, .max = 600});
    v(9, "blind_height_m", s.blind_height_m, {.unit = "m", .min = 0, .max = 10});
    v(10, "tag_loss_s", s.tag_loss_s, {.unit = "s", .min = 0.1, .max = 60});
    v(11, "max_tag_retries", s.max_tag_retries, {.min = 0, .max = 20});
    v(12, "charge_wait_s", s.charge_wait_s, {.unit = "s", .min = 1, .max = 600});
    v(13, "max_relands", s.max_relands, {.min = 0, .max = 20});
    v(14, "reland_height_m", s.reland_height_m, {.unit = "m", .min = 0.5, .max = 10});
    v(15, "touchdown_speed_mps", s.touchdown_speed_mps, {.unit = "m/s", .min = 0.01, .max = 1});
    v(16, "touchdown_ref_below_m", s.touchdown_ref_below_m, {.unit = "m", .min = 0.05, .max = 2});
    v(17, "touchdown_thrust_ratio", s.touchdown_thrust_ratio, {.min = 0.1, .max = 1});
    v(18, "touchdown_hold_s", s.touchdown_hold_s, {.unit = "s", .min = 0.05, .max = 10});
    v(19, "emergency_descent_mps", s.emergency_descent_mps, {.unit = "m/s", .min = 0.1, .max = 3});
    v(20, "emergency_touchdown_speed_mps", s.emergency_touchdown_speed_mps, {.unit = "m/s", .min = 0.01, .max = 1});
    v(21, "emergency_touchdown_hold_s", s.emergency_touchdown_hold_s, {.unit = "s", .min = 0.05, .max = 10});
    v(40, "emergency_blind_max_s", s.emergency_blind_max_s, {.unit = "s", .min = 5, .max = 3600,
                                                            .doc = "blind emergency descent: motors off after this"});
    v(22, "timeout_s", s.timeout_s, {.unit = "s", .min = 10, .max = 1e5});
    v(23, "camera_off_height_m", s.camera_off_height_m,
      {.unit = "m", .min = 0, .max = 10, .doc = "descent below this: camera off, on the last pad estimate"});
    v(41, "approach_gps_wait_s", s.approach_gps_wait_s,
      {.unit = "s", .min = 0, .max = 600, .doc = "GPS lost, no pad: wait this much longer before the blind descent"});
    v(42, "descent_max_lateral_mps", s.descent_max_lateral_mps,
      {.unit = "m/s", .min = 0.05, .max = 10, .doc = "descent pauses above this estimated lateral speed"});
    v(43, "descent_max_error_m", s.descent_max_error_m,
      {.unit = "m", .min = 0.05, .max = 100, .doc = "descent pauses this far from its target"});
    v(44, "descent_resume_lateral_mps", s.descent_resume_lateral_mps, {.unit = "m/s", .min = 0.01, .max = 10});
    v(45, "descent_resume_error_m", s.descent_resume_error_m, {.unit = "m", .min = 0.01, .max = 100});
    v(46, "descent_resume_s", s.descent_resume_s, {.unit = "s", .min = 0, .max = 60});
    v(47, "descent_pause_floor_m", s.descent_pause_floor_m,
      {.unit = "m", .min = 0, .max = 10, .doc = "a pause holds at least this high over home"});
    v(48, "descent_pause_max_s", s.descent_pause_max_s, {.unit = "s", .min = 1, .max = 600});
    v(49, "max_descent_pauses", s.max_descent_pauses, {.min = 0, .max = 100});
    v(50, "search_height_m", s.search_height_m,
      {.unit = "m", .min = 0, .max = 50, .doc = "GPS lost, no pad: search from this height over home (PX4 PLD_SRCH_ALT); 0: no climb"});
    v(51, "search_after_s", s.search_after_s, {.unit = "s", .min = 0, .max = 600});
    v(52, "touchdown_level_height_m", s.touchdown_level_height_m,
      {.unit = "m", .min = 0, .max = 2, .doc = "descent on vision: fly level below this height over the pad (0: never)"});
    v(53, "touchdown_level_max_s", s.touchdown_level_max_s,
      {.unit = "s", .min = 0.05, .max = 5, .doc = "... for at most this long unless the legs are down (then until the motors stop)"});
  }
};

template <>
struct Reflection<autonomy::TakeoffState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.TakeoffState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase", s.phase);
    v(2, "since_ns", s.since_ns, {.unit = "ns"});
    v(3, "init_started", s.init_started);
    v(4, "spinup_ok", s.spinup_ok);
    v(5, "reason", s.reason);
    v(6, "invalid_transitions", s.invalid_transitions);
  }
};

template <>
struct Reflection<autonomy::MissionState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.MissionState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase", s.phase);
    v(2, "since_ns", s.since_ns, {.unit = "ns"});
    v(3, "started_ns", s.started_ns, {.unit = "ns"});
    v(4, "passes", s.passes);
    v(5, "next_waypoint", s.next_waypoint);
    v(6, "first_waypoint", s.first_waypoint);
    v(7, "reason", s.reason);
    v(8, "invalid_transitions", s.invalid_transitions);
  }
};

template <>
struct Reflection<autonomy::LandingState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.LandingState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase", s.phase);
    v(2, "since_ns", s.since_ns, {.unit = "ns"});
    v(3, "touchdown_since_ns", s.touchdown_since_ns, {.unit = "ns"});
    v(4, "charge_since_ns", s.charge_since_ns, {.unit = "ns"});
    v(5, "tag_retries", s.tag_retries);
    v(6, "relands", s.relands);
    v(7, "on_vision", s.on_vision);
    v(8, "fallback", s.fallback);
    v(9, "climb_sent", s.climb_sent);
    v(10, "target_W_m", s.target_W_m, {.unit = "m"});
    v(11, "target_yaw_rad", s.target_yaw_rad, {.unit = "rad"});
    v(12, "touchdown_W_m", s.touchdown_W_m, {.unit = "m"});
    v(13, "reason", s.reason);
    v(14, "invalid_transitions", s.invalid_transitions);
    v(15, "gps_lost", s.gps_lost);
    v(16, "paused", s.paused);
    v(17, "pause_since_ns", s.pause_since_ns, {.unit = "ns"});
    v(18, "settled_since_ns", s.settled_since_ns, {.unit = "ns"});
    v(19, "descent_pauses", s.descent_pauses);
    v(20, "search_climb", s.search_climb);
    v(21, "level_since_ns", s.level_since_ns, {.unit = "ns"});
    v(22, "level_on_legs", s.level_on_legs);
  }
};

template <>
struct Reflection<autonomy::EmergencyState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.EmergencyState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase", s.phase);
    v(2, "since_ns", s.since_ns, {.unit = "ns"});
    v(3, "touchdown_since_ns", s.touchdown_since_ns, {.unit = "ns"});
    v(4, "on_nav", s.on_nav);
    v(5, "invalid_transitions", s.invalid_transitions);
  }
};

template <>
struct Reflection<autonomy::MissionManagerState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.MissionManagerState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "mission_yaml", s.mission_yaml, {.doc = "the flown mission's text; empty: the parameters'"});
    v(2, "pending_yaml", s.pending_yaml, {.doc = "validated, waiting for the next take-off"});
    v(3, "generation", s.generation);
    v(4, "command_counter", s.command_counter);
    v(5, "received", s.received);
    v(6, "applied", s.applied);
    v(7, "rejected", s.rejected);
    v(8, "request_seq", s.request_seq);
    v(9, "home_resolved", s.home_resolved);
    v(10, "home_from_store", s.home_from_store);
    v(11, "home_W_m", s.home_W_m, {.unit = "m"});
    v(12, "home_yaw_rad", s.home_yaw_rad, {.unit = "rad"});
    v(13, "home_events", s.home_events);
  }
};

template <>
struct Reflection<autonomy::EstimatorSupervisorState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.EstimatorSupervisorState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "init_counter", s.init_counter);
    v(2, "inits_seen", s.inits_seen);
    v(3, "standby", s.standby);
    v(4, "on_ground", s.on_ground);
    v(5, "precision_landing", s.precision_landing);
  }
};

template <>
struct Reflection<autonomy::PayloadState> {
  static constexpr std::string_view kTypeName = "roost.autonomy.PayloadState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "captures", s.captures);
    v(2, "events_seen", s.events_seen);
  }
};

}  // namespace roost
