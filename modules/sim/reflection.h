// Field lists of the sim core structs (the cores stay free of runtime includes).
#pragma once

#include "modules/sim/core/battery.h"
#include "modules/sim/core/random.h"
#include "modules/sim/core/sensors.h"
#include "modules/sim/core/vehicle.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<sim::RngState> {
  static constexpr std::string_view kTypeName = "roost.sim.RngState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "s", s.s, {.doc = "xoshiro256** state"});
    v(2, "has_spare", s.has_spare);
    v(3, "spare", s.spare, {.doc = "cached second normal of the polar pair"});
  }
};

template <>
struct Reflection<sim::VehicleParams> {
  static constexpr std::string_view kTypeName = "roost.sim.VehicleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "mass_kg", s.mass_kg, {.unit = "kg", .min = 0.1, .max = 50});
    v(2, "inertia_kgm2", s.inertia_kgm2, {.unit = "kg m^2", .min = 1e-5, .max = 10, .doc = "principal, body x y z"});
    v(3, "arm_m", s.arm_m, {.unit = "m", .min = 0.05, .max = 2});
    v(4, "k_thrust", s.k_thrust, {.unit = "N/(rad/s)^2", .min = 1e-8, .max = 1e-3});
    v(5, "k_moment", s.k_moment, {.unit = "m", .min = 0, .max = 0.1});
    v(6, "rotor_max_radps", s.rotor_max_radps, {.unit = "rad/s", .min = 10, .max = 5000});
    v(7, "rotor_tau_up_s", s.rotor_tau_up_s, {.unit = "s", .min = 0.001, .max = 1});
    v(8, "rotor_tau_down_s", s.rotor_tau_down_s, {.unit = "s", .min = 0.001, .max = 1});
    v(9, "rotor_drag", s.rotor_drag, {.unit = "N s/m/(rad/s)", .min = 0, .max = 0.01});
    v(10, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(11, "leg_half_span_m", s.leg_half_span_m, {.unit = "m", .min = 0.02, .max = 1});
    v(12, "leg_height_m", s.leg_height_m, {.unit = "m", .min = 0.01, .max = 1});
    v(13, "ground_stiffness_npm", s.ground_stiffness_npm, {.unit = "N/m", .min = 100, .max = 1e5});
    v(14, "ground_damping_nspm", s.ground_damping_nspm, {.unit = "N s/m", .min = 0, .max = 1e4});
    v(15, "friction_mu", s.friction_mu, {.min = 0, .max = 2});
    v(16, "static_speed_mps", s.static_speed_mps, {.unit = "m/s", .min = 0, .max = 0.01,
        .doc = "static friction holds a vehicle on its legs, rotors stopped, slower than this (0: never)"});
    v(17, "static_rate_radps", s.static_rate_radps, {.unit = "rad/s", .min = 0, .max = 0.01,
        .doc = "... and turning slower than this"});
    v(18, "static_hold_s", s.static_hold_s, {.unit = "s", .min = 0, .max = 10,
        .doc = "... for this long"});
  }
};

template <>
struct Reflection<sim::RigidState> {
  static constexpr std::string_view kTypeName = "roost.sim.RigidState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "p_WB_m", s.p_WB_m, {.unit = "m"});
    v(2, "v_W_mps", s.v_W_mps, {.unit = "m/s"});
    v(3, "q_WB", s.q_WB);
    v(4, "omega_B_radps", s.omega_B_radps, {.unit = "rad/s"});
  }
};

template <>
struct Reflection<sim::VehicleState> {
  static constexpr std::string_view kTypeName = "roost.sim.VehicleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "body", s.body);
    v(2, "rotor_radps", s.rotor_radps, {.unit = "rad/s"});
    v(3, "leg_contact", s.leg_contact);
    v(4, "specific_force_B_mps2", s.specific_force_B_mps2, {.unit = "m/s^2"});
    v(5, "held", s.held, {.doc = "held still by static friction"});
    v(6, "still_s", s.still_s, {.unit = "s"});
  }
};

template <>
struct Reflection<sim::ImuParams> {
  static constexpr std::string_view kTypeName = "roost.sim.ImuParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gyro_noise_density", s.gyro_noise_density, {.unit = "rad/s/sqrt(Hz)", .min = 0, .max = 1});
    v(2, "gyro_bias_walk", s.gyro_bias_walk, {.unit = "rad/s^2/sqrt(Hz)", .min = 0, .max = 1});
    v(3, "gyro_bias_tau_s", s.gyro_bias_tau_s, {.unit = "s", .min = 1, .max = 1e6});
    v(4, "gyro_turn_on_sigma", s.gyro_turn_on_sigma, {.unit = "rad/s", .min = 0, .max = 1});
    v(5, "accel_noise_density", s.accel_noise_density, {.unit = "m/s^2/sqrt(Hz)", .min = 0, .max = 1});
    v(6, "accel_bias_walk", s.accel_bias_walk, {.unit = "m/s^3/sqrt(Hz)", .min = 0, .max = 1});
    v(7, "accel_bias_tau_s", s.accel_bias_tau_s, {.unit = "s", .min = 1, .max = 1e6});
    v(8, "accel_turn_on_sigma", s.accel_turn_on_sigma, {.unit = "m/s^2", .min = 0, .max = 5});
    v(9, "gyro_range_radps", s.gyro_range_radps, {.unit = "rad/s", .min = 1, .max = 100});
    v(10, "accel_range_mps2", s.accel_range_mps2, {.unit = "m/s^2", .min = 10, .max = 2000});
    v(11, "bits", s.bits, {.min = 8, .max = 24});
    v(12, "gyro_scale_error", s.gyro_scale_error, {.min = -0.1, .max = 0.1, .doc = "per axis, fraction"});
    v(13, "accel_scale_error", s.accel_scale_error, {.min = -0.1, .max = 0.1, .doc = "per axis, fraction"});
    v(14, "misalignment_rpy_rad", s.misalignment_rpy_rad, {.unit = "rad", .min = -0.2, .max = 0.2,
                                                           .doc = "IMU axes from the body, z-y-x"});
  }
};

template <>
struct Reflection<sim::ImuState> {
  static constexpr std::string_view kTypeName = "roost.sim.ImuState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gyro_bias", s.gyro_bias, {.unit = "rad/s"});
    v(2, "accel_bias", s.accel_bias, {.unit = "m/s^2"});
    v(3, "initialised", s.initialised);
    v(4, "rng", s.rng);
  }
};

template <>
struct Reflection<sim::BaroParams> {
  static constexpr std::string_view kTypeName = "roost.sim.BaroParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "ground_pressure_pa", s.ground_pressure_pa, {.unit = "Pa", .min = 50000, .max = 110000});
    v(2, "site_altitude_m", s.site_altitude_m, {.unit = "m", .min = -500, .max = 5000});
    v(3, "white_sigma_pa", s.white_sigma_pa, {.unit = "Pa", .min = 0, .max = 100});
    v(4, "drift_sigma_pa", s.drift_sigma_pa, {.unit = "Pa", .min = 0, .max = 1000});
    v(5, "drift_tau_s", s.drift_tau_s, {.unit = "s", .min = 1, .max = 1e6});
    v(6, "scale_pa", s.scale_pa, {.unit = "Pa/count", .min = 1e-4, .max = 100});
    v(7, "port_B_m", s.port_B_m, {.unit = "m", .min = -2, .max = 2,
                                  .doc = "static pressure port in the body frame (truth of p_ip)"});
  }
};

template <>
struct Reflection<sim::BaroState> {
  static constexpr std::string_view kTypeName = "roost.sim.BaroState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "drift_pa", s.drift_pa, {.unit = "Pa"});
    v(2, "initialised", s.initialised);
    v(3, "rng", s.rng);
  }
};

template <>
struct Reflection<sim::MagParams> {
  static constexpr std::string_view kTypeName = "roost.sim.MagParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "field_W_t", s.field_W_t, {.unit = "T", .min = -1e-4, .max = 1e-4, .doc = "site field, ENU"});
    v(2, "hard_iron_t", s.hard_iron_t, {.unit = "T", .min = -1e-4, .max = 1e-4});
    v(3, "soft_iron", s.soft_iron, {.min = -2, .max = 2, .doc = "3x3, column-major"});
    v(4, "misalignment_rpy_rad", s.misalignment_rpy_rad, {.unit = "rad", .min = -0.5, .max = 0.5});
    v(5, "noise_sigma_t", s.noise_sigma_t, {.unit = "T", .min = 0, .max = 1e-5});
    v(6, "scale_t", s.scale_t, {.unit = "T/count", .min = 1e-9, .max = 1e-5});
    v(7, "pad_W_m", s.pad_W_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(8, "pad_disturbance_t", s.pad_disturbance_t, {.unit = "T", .min = -1e-3, .max = 1e-3});
    v(9, "pad_reference_m", s.pad_reference_m, {.unit = "m", .min = 0.05, .max = 10});
  }
};

template <>
struct Reflection<sim::MagState> {
  static constexpr std::string_view kTypeName = "roost.sim.MagState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "initialised", s.initialised);
    v(2, "rng", s.rng);
  }
};

template <>
struct Reflection<sim::GpsParams> {
  static constexpr std::string_view kTypeName = "roost.sim.GpsParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "origin_lat_deg", s.origin_lat_deg, {.unit = "deg", .min = -90, .max = 90});
    v(2, "origin_lon_deg", s.origin_lon_deg, {.unit = "deg", .min = -180, .max = 180});
    v(3, "origin_alt_m", s.origin_alt_m, {.unit = "m", .min = -500, .max = 9000});
    v(4, "gm_sigma_h_m", s.gm_sigma_h_m, {.unit = "m", .min = 0, .max = 100});
    v(5, "gm_sigma_v_m", s.gm_sigma_v_m, {.unit = "m", .min = 0, .max = 100});
    v(6, "gm_tau_s", s.gm_tau_s, {.unit = "s", .min = 1, .max = 1e5});
    v(7, "white_sigma_h_m", s.white_sigma_h_m, {.unit = "m", .min = 0, .max = 100});
    v(8, "white_sigma_v_m", s.white_sigma_v_m, {.unit = "m", .min = 0, .max = 100});
    v(9, "vel_sigma_mps", s.vel_sigma_mps, {.unit = "m/s", .min = 0, .max = 10});
    v(10, "latency_ns", s.latency_ns, {.unit = "ns", .min = 0, .max = 2e9});
    v(11, "satellites", s.satellites, {.min = 0, .max = 64});
    v(12, "antenna_B_m", s.antenna_B_m, {.unit = "m", .min = -2, .max = 2,
                                         .doc = "antenna phase centre in the body frame (truth of p_ig)"});
  }
};

template <>
struct Reflection<sim::GpsFixOut> {
  static constexpr std::string_view kTypeName = "roost.sim.GpsFixOut";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "fix_t_ns", s.fix_t_ns);
    v(2, "lat_e7", s.lat_e7);
    v(3, "lon_e7", s.lon_e7);
    v(4, "alt_mm", s.alt_mm);
    v(5, "vel_ned_mm_s", s.vel_ned_mm_s);
    v(6, "h_acc_mm", s.h_acc_mm);
    v(7, "v_acc_mm", s.v_acc_mm);
    v(8, "s_acc_mm_s", s.s_acc_mm_s);
    v(9, "fix_type", s.fix_type);
    v(10, "satellites", s.satellites);
  }
};

template <>
struct Reflection<sim::GpsState> {
  static constexpr std::string_view kTypeName = "roost.sim.GpsState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gm_error_m", s.gm_error_m, {.unit = "m"});
    v(2, "initialised", s.initialised);
    v(3, "rng", s.rng);
    v(4, "pending", s.pending);
    v(5, "head", s.head);
    v(6, "count", s.count);
  }
};

template <>
struct Reflection<sim::BatteryParams> {
  static constexpr std::string_view kTypeName = "roost.sim.BatteryParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "cells", s.cells, {.min = 1, .max = 12});
    v(2, "capacity_ah", s.capacity_ah, {.unit = "Ah", .min = 0.1, .max = 100});
    v(3, "r0_ohm", s.r0_ohm, {.unit = "ohm", .min = 0, .max = 1});
    v(4, "r1_ohm", s.r1_ohm, {.unit = "ohm", .min = 0, .max = 1});
    v(5, "tau_s", s.tau_s, {.unit = "s", .min = 0.01, .max = 100});
    v(6, "fade_per_cycle", s.fade_per_cycle, {.min = 0, .max = 0.1});
    v(7, "initial_soc", s.initial_soc, {.min = 0, .max = 1.02});
    v(8, "r_growth_per_cycle", s.r_growth_per_cycle, {.min = 0, .max = 0.1, .doc = "R0, R1 growth per equivalent cycle"});
  }
};

template <>
struct Reflection<sim::BatteryState> {
  static constexpr std::string_view kTypeName = "roost.sim.BatteryState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "soc", s.soc);
    v(2, "v_rc", s.v_rc, {.unit = "V"});
    v(3, "discharged_ah", s.discharged_ah, {.unit = "Ah"});
    v(4, "current_a", s.current_a, {.unit = "A"});
    v(5, "voltage_v", s.voltage_v, {.unit = "V"});
  }
};

template <>
struct Reflection<sim::ChargerParams> {
  static constexpr std::string_view kTypeName = "roost.sim.ChargerParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "cc_current_a", s.cc_current_a, {.unit = "A", .min = 0.1, .max = 100});
    v(2, "cv_volts_per_cell", s.cv_volts_per_cell, {.unit = "V", .min = 3.5, .max = 4.35});
    v(3, "termination_a", s.termination_a, {.unit = "A", .min = 0.01, .max = 10});
  }
};

template <>
struct Reflection<sim::ChargerState> {
  static constexpr std::string_view kTypeName = "roost.sim.ChargerState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "phase", s.phase);
    v(2, "current_a", s.current_a, {.unit = "A"});
  }
};

}  // namespace roost
