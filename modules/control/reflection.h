// Field lists of the control core's structs: parameters with units and ranges, and state.
#pragma once

#include "modules/control/core/control.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<control::VehicleModel> {
  static constexpr std::string_view kTypeName = "roost.control.VehicleModel";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "mass_kg", s.mass_kg, {.unit = "kg", .min = 0.1, .max = 50});
    v(2, "inertia_kgm2", s.inertia_kgm2, {.unit = "kg m^2", .min = 1e-5, .max = 10});
    v(3, "arm_m", s.arm_m, {.unit = "m", .min = 0.02, .max = 2});
    v(4, "k_thrust", s.k_thrust, {.unit = "N/(rad/s)^2", .min = 1e-9, .max = 1e-2});
    v(5, "k_moment", s.k_moment, {.unit = "m", .min = 1e-4, .max = 1});
    v(6, "rotor_max_radps", s.rotor_max_radps, {.unit = "rad/s", .min = 10, .max = 10000});
    v(7, "rotor_idle_radps", s.rotor_idle_radps, {.unit = "rad/s", .min = 0, .max = 5000});
    v(8, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
  }
};

template <>
struct Reflection<control::PositionGains> {
  static constexpr std::string_view kTypeName = "roost.control.PositionGains";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "kp", s.kp, {.unit = "1/s^2", .min = 0, .max = 100});
    v(2, "kd", s.kd, {.unit = "1/s", .min = 0, .max = 100});
    v(3, "ki", s.ki, {.unit = "1/s^3", .min = 0, .max = 100});
    v(4, "integral_limit_mps2", s.integral_limit_mps2, {.unit = "m/s^2", .min = 0, .max = 20});
    v(5, "prefilter_omega_radps", s.prefilter_omega_radps, {.unit = "rad/s", .min = 0.1, .max = 50});
    v(6, "prefilter_zeta", s.prefilter_zeta, {.min = 0.3, .max = 3});
    v(7, "max_tilt_rad", s.max_tilt_rad, {.unit = "rad", .min = 0.05, .max = 1.2});
    v(8, "max_accel_up_mps2", s.max_accel_up_mps2, {.unit = "m/s^2", .min = 0.1, .max = 30});
    v(9, "max_accel_down_mps2", s.max_accel_down_mps2, {.unit = "m/s^2", .min = 0.1, .max = 9.8});
    v(10, "drag_per_mass_hz", s.drag_per_mass_hz, {.unit = "1/s", .min = 0, .max = 10,
                                                   .doc = "rotor drag feed-forward on the reference velocity"});
    v(11, "max_catchup_speed_mps", s.max_catchup_speed_mps,
      {.unit = "m/s", .min = 0.1, .max = 50, .doc = "reference model's horizontal speed beyond the trajectory's"});
    v(12, "max_position_error_m", s.max_position_error_m,
      {.unit = "m", .min = 0.05, .max = 1000, .doc = "horizontal position error the loop acts on, clipped to this"});
  }
};

template <>
struct Reflection<control::AttitudeGains> {
  static constexpr std::string_view kTypeName = "roost.control.AttitudeGains";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "k_xy", s.k_xy, {.unit = "1/s", .min = 0.1, .max = 100});
    v(2, "k_z", s.k_z, {.unit = "1/s", .min = 0.1, .max = 100});
    v(3, "k_rate", s.k_rate, {.unit = "1/s", .min = 0.1, .max = 500});
    v(4, "max_rate_xy_radps", s.max_rate_xy_radps, {.unit = "rad/s", .min = 0.1, .max = 30});
    v(5, "max_rate_z_radps", s.max_rate_z_radps, {.unit = "rad/s", .min = 0.1, .max = 20});
    v(6, "min_thrust_ratio", s.min_thrust_ratio, {.min = 0, .max = 1});
  }
};

template <>
struct Reflection<control::PositionState> {
  static constexpr std::string_view kTypeName = "roost.control.PositionState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "initialised", s.initialised);
    v(2, "p_f_W_m", s.p_f_W_m, {.unit = "m"});
    v(3, "v_f_W_mps", s.v_f_W_mps, {.unit = "m/s"});
    v(4, "integral_mps2", s.integral_mps2, {.unit = "m/s^2"});
    v(5, "saturated", s.saturated);
  }
};

template <>
struct Reflection<control::OffboardLossParams> {
  static constexpr std::string_view kTypeName = "roost.control.OffboardLossParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "timeout_ns", s.timeout_ns, {.unit = "ns", .min = 2e7, .max = 1e10, .doc = "setpoints older than this start the failsafe"});
    v(2, "landed_speed_mps", s.landed_speed_mps, {.unit = "m/s", .min = 0.01, .max = 1});
    v(3, "landed_ns", s.landed_ns, {.unit = "ns", .min = 1e8, .max = 1e10, .doc = "that long below the speed: landed, disarmed"});
  }
};

template <>
struct Reflection<control::OffboardLossState> {
  static constexpr std::string_view kTypeName = "roost.control.OffboardLossState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "failsafe", s.failsafe, {.doc = "0 none, 1 landing, 2 landed"});
    v(2, "still_since_ns", s.still_since_ns, {.unit = "ns"});
  }
};

}  // namespace roost
