// Field lists of the hover1d core structs (the core itself stays free of runtime includes).
#pragma once

#include "modules/hover1d/core/hover1d.h"
#include "modules/sim/reflection.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<hover1d::PlantParams> {
  static constexpr std::string_view kTypeName = "roost.hover1d.PlantParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "mass_kg", s.mass_kg, {.unit = "kg", .min = 0.05, .max = 50});
    v(2, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(3, "motor_tau_s", s.motor_tau_s, {.unit = "s", .min = 0.001, .max = 1});
    v(4, "max_thrust_n", s.max_thrust_n, {.unit = "N", .min = 0, .max = 1000});
    v(5, "drag_ns_per_m", s.drag_ns_per_m, {.unit = "N s/m", .min = 0, .max = 100});
    v(6, "accel_noise_density", s.accel_noise_density, {.unit = "m/s^2/sqrt(Hz)", .min = 0, .max = 1});
    v(7, "accel_bias_walk", s.accel_bias_walk, {.unit = "m/s^3/sqrt(Hz)", .min = 0, .max = 1});
    v(8, "accel_turn_on_bias_sigma", s.accel_turn_on_bias_sigma, {.unit = "m/s^2", .min = 0, .max = 5});
    v(9, "accel_range_mps2", s.accel_range_mps2, {.unit = "m/s^2", .min = 10, .max = 2000});
  }
};

template <>
struct Reflection<hover1d::PlantState> {
  static constexpr std::string_view kTypeName = "roost.hover1d.PlantState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "z_m", s.z_m, {.unit = "m"});
    v(2, "vz_mps", s.vz_mps, {.unit = "m/s"});
    v(3, "thrust_n", s.thrust_n, {.unit = "N"});
    v(4, "accel_bias_mps2", s.accel_bias_mps2, {.unit = "m/s^2"});
    v(5, "on_ground", s.on_ground);
    v(6, "initialised", s.initialised);
    v(7, "rng", s.rng);
  }
};

template <>
struct Reflection<hover1d::AltimeterParams> {
  static constexpr std::string_view kTypeName = "roost.hover1d.AltimeterParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "white_sigma_m", s.white_sigma_m, {.unit = "m", .min = 0, .max = 10});
    v(2, "drift_sigma_m", s.drift_sigma_m, {.unit = "m", .min = 0, .max = 10});
    v(3, "drift_tau_s", s.drift_tau_s, {.unit = "s", .min = 1, .max = 1e6});
    v(4, "resolution_m", s.resolution_m, {.unit = "m", .min = 1e-6, .max = 1});
  }
};

template <>
struct Reflection<hover1d::AltimeterState> {
  static constexpr std::string_view kTypeName = "roost.hover1d.AltimeterState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "drift_m", s.drift_m, {.unit = "m"});
    v(2, "initialised", s.initialised);
    v(3, "rng", s.rng);
  }
};

template <>
struct Reflection<hover1d::EstimatorParams> {
  static constexpr std::string_view kTypeName = "roost.hover1d.EstimatorParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(2, "accel_noise_density", s.accel_noise_density, {.unit = "m/s^2/sqrt(Hz)", .min = 1e-6, .max = 1});
    v(3, "accel_bias_walk", s.accel_bias_walk, {.unit = "m/s^3/sqrt(Hz)", .min = 0, .max = 1});
    v(4, "altimeter_sigma_m", s.altimeter_sigma_m, {.unit = "m", .min = 1e-4, .max = 10});
    v(5, "gate_chi2", s.gate_chi2, {.unit = "", .min = 1, .max = 1000, .doc = "1-dof NIS gate"});
    v(6, "init_samples", s.init_samples, {.unit = "count", .min = 1, .max = 100000});
  }
};

template <>
struct Reflection<hover1d::EstimatorState> {
  static constexpr std::string_view kTypeName = "roost.hover1d.EstimatorState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "x", s.x, {.doc = "z m, vz m/s, accel bias m/s^2"});
    v(2, "P", s.P, {.doc = "covariance, row-major"});
    v(3, "accel_sum", s.accel_sum, {.unit = "m/s^2"});
    v(4, "init_count", s.init_count);
    v(5, "initialised", s.initialised);
    v(6, "rejected", s.rejected);
    v(7, "accepted", s.accepted);
    v(8, "last_nis", s.last_nis);
  }
};

template <>
struct Reflection<hover1d::ControllerParams> {
  static constexpr std::string_view kTypeName = "roost.hover1d.ControllerParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "mass_kg", s.mass_kg, {.unit = "kg", .min = 0.05, .max = 50});
    v(2, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(3, "kp", s.kp, {.unit = "1/s^2", .min = 0, .max = 100});
    v(4, "kd", s.kd, {.unit = "1/s", .min = 0, .max = 100});
    v(5, "ki", s.ki, {.unit = "1/s^3", .min = 0, .max = 100});
    v(6, "i_limit_mps2", s.i_limit_mps2, {.unit = "m/s^2", .min = 0, .max = 10});
    v(7, "max_thrust_n", s.max_thrust_n, {.unit = "N", .min = 0, .max = 1000});
  }
};

template <>
struct Reflection<hover1d::ControllerState> {
  static constexpr std::string_view kTypeName = "roost.hover1d.ControllerState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "integral_mps2", s.integral_mps2, {.unit = "m/s^2"});
  }
};

template <>
struct Reflection<hover1d::SequencerParams> {
  static constexpr std::string_view kTypeName = "roost.hover1d.SequencerParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "sorties", s.sorties, {.unit = "count", .min = 0, .max = 100000});
    v(2, "ground_wait_s", s.ground_wait_s, {.unit = "s", .min = 0, .max = 86400});
    v(3, "hover_altitude_m", s.hover_altitude_m, {.unit = "m", .min = 0.2, .max = 100});
    v(4, "hover_s", s.hover_s, {.unit = "s", .min = 0, .max = 86400});
    v(5, "climb_mps", s.climb_mps, {.unit = "m/s", .min = 0.05, .max = 5});
    v(6, "descend_mps", s.descend_mps, {.unit = "m/s", .min = 0.05, .max = 3});
    v(7, "touchdown_margin_m", s.touchdown_margin_m, {.unit = "m", .min = 0.05, .max = 5});
    v(8, "touchdown_speed_mps", s.touchdown_speed_mps, {.unit = "m/s", .min = 0.01, .max = 1});
    v(9, "touchdown_time_s", s.touchdown_time_s, {.unit = "s", .min = 0.1, .max = 10});
  }
};

template <>
struct Reflection<hover1d::SequencerState> {
  static constexpr std::string_view kTypeName = "roost.hover1d.SequencerState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase", s.phase);
    v(2, "sortie", s.sortie);
    v(3, "phase_time_s", s.phase_time_s, {.unit = "s"});
    v(4, "still_time_s", s.still_time_s, {.unit = "s"});
    v(5, "z_ref_m", s.z_ref_m, {.unit = "m"});
    v(6, "vz_ref_mps", s.vz_ref_mps, {.unit = "m/s"});
    v(7, "motors_on", s.motors_on);
  }
};

}  // namespace roost
