// Field lists of the estimator core's structs (the core stays free of runtime includes):
// parameters with units and ranges, and the whole filter state for snapshots and digests.
#pragma once

#include "modules/estimator/core/eskf.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<estimator::Calibration> {
  static constexpr std::string_view kTypeName = "roost.estimator.Calibration";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "p_IG_m", s.p_IG_m, {.unit = "m", .min = -2, .max = 2, .doc = "GPS antenna in the IMU frame"});
    v(2, "rpy_IM_rad", s.rpy_IM_rad, {.unit = "rad", .min = -3.2, .max = 3.2,
                                      .doc = "magnetometer orientation, z-y-x Euler (q_IM)"});
    v(3, "m_W_ut", s.m_W_ut, {.unit = "uT", .min = -100, .max = 100, .doc = "world field, ENU"});
    v(4, "hard_iron_M_ut", s.hard_iron_M_ut, {.unit = "uT", .min = -100, .max = 100});
    v(5, "p_IP_m", s.p_IP_m, {.unit = "m", .min = -2, .max = 2, .doc = "pressure port in the IMU frame"});
    v(6, "soft_iron_M", s.soft_iron_M, {.min = -1.5, .max = 1.5,
                                        .doc = "3x3 column-major; a sample is S m + h; identity: none"});
    v(7, "accel_scale", s.accel_scale, {.min = -0.1, .max = 0.1,
                                        .doc = "accelerometer scale factor per axis: a reading is (1 + s) times the truth"});
    v(8, "gyro_scale", s.gyro_scale, {.min = -0.1, .max = 0.1,
                                      .doc = "gyro scale factor per axis: a reading is (1 + s) times the truth"});
  }
};

template <>
struct Reflection<estimator::EskfParams> {
  static constexpr std::string_view kTypeName = "roost.estimator.EskfParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "calibration", s.calibration);
    v(2, "gyro_noise_density", s.gyro_noise_density, {.unit = "rad/s/sqrt(Hz)", .min = 1e-6, .max = 1});
    v(3, "gyro_bias_walk", s.gyro_bias_walk, {.unit = "rad/s^2/sqrt(Hz)", .min = 0, .max = 1});
    v(4, "accel_noise_density", s.accel_noise_density, {.unit = "m/s^2/sqrt(Hz)", .min = 1e-6, .max = 10});
    v(5, "accel_bias_walk", s.accel_bias_walk, {.unit = "m/s^3/sqrt(Hz)", .min = 0, .max = 10});
    v(6, "mag_field_walk", s.mag_field_walk, {.unit = "uT/sqrt(s)", .min = 0, .max = 10});
    v(7, "baro_bias_walk", s.baro_bias_walk, {.unit = "m/sqrt(s)", .min = 0, .max = 10});
    v(8, "calibration_walk", s.calibration_walk, {.unit = "m/sqrt(s) or rad/sqrt(s)", .min = 0, .max = 1});
    v(9, "gps_bias_sigma_h_m", s.gps_bias_sigma_h_m, {.unit = "m", .min = 0.001, .max = 100});
    v(10, "gps_bias_sigma_v_m", s.gps_bias_sigma_v_m, {.unit = "m", .min = 0.001, .max = 100});
    v(11, "gps_bias_tau_s", s.gps_bias_tau_s, {.unit = "s", .min = 1, .max = 1e5});
    v(12, "gps_pos_sigma_h_m", s.gps_pos_sigma_h_m, {.unit = "m", .min = 0.001, .max = 100});
    v(13, "gps_pos_sigma_v_m", s.gps_pos_sigma_v_m, {.unit = "m", .min = 0.001, .max = 100});
    v(14, "gps_vel_sigma_mps", s.gps_vel_sigma_mps, {.unit = "m/s", .min = 0.001, .max = 10});
    v(15, "baro_sigma_m", s.baro_sigma_m, {.unit = "m", .min = 0.001, .max = 100});
    v(16, "mag_sigma_ut", s.mag_sigma_ut, {.unit = "uT", .min = 0.001, .max = 100});
    v(17, "gate_gps_pos", s.gate_gps_pos, {.min = 1, .max = 1e6, .doc = "chi-square threshold, 3 dof"});
    v(18, "gate_gps_vel", s.gate_gps_vel, {.min = 1, .max = 1e6});
    v(19, "gate_baro", s.gate_baro, {.min = 1, .max = 1e6});
    v(20, "gate_mag", s.gate_mag, {.min = 1, .max = 1e6});
    v(48, "gate_pad", s.gate_pad, {.min = 1, .max = 1e6, .doc = "pad fixes (vision while GPS is lost or landing), 3 dof"});
    v(21, "reset_after_ns", s.reset_after_ns, {.unit = "ns", .min = 1e8, .max = 1e11});
    v(64, "gps_reset_min_height_m", s.gps_reset_min_height_m, {.unit = "m", .min = -1e4, .max = 1e4,
        .doc = "no GPS position reset below this height: the touch-down would chase its step"});
    v(67, "gps_resume_reset_ns", s.gps_resume_reset_ns, {.unit = "ns", .min = 5e8, .max = 1e12,
        .doc = "GPS back after an outage this long: reset horizontal position and velocity to it, reported"});
    v(22, "mag_magnitude_tolerance", s.mag_magnitude_tolerance, {.min = 0.001, .max = 1});
    v(23, "mag_inclination_tolerance_rad", s.mag_inclination_tolerance_rad, {.unit = "rad", .min = 0.001, .max = 1.6});
    v(24, "fusion_delay_ns", s.fusion_delay_ns, {.unit = "ns", .min = 0, .max = 2.5e8,
                                                 .doc = "delayed horizon, ≥ the GPS latency"});
    v(25, "init_duration_ns", s.init_duration_ns, {.unit = "ns", .min = 1e8, .max = 1e11});
    v(26, "init_max_gyro_radps", s.init_max_gyro_radps, {.unit = "rad/s", .min = 0.001, .max = 1});
    v(27, "init_max_accel_dev_mps2", s.init_max_accel_dev_mps2, {.unit = "m/s^2", .min = 0.01, .max = 5});
    v(28, "init_level_sigma_rad", s.init_level_sigma_rad, {.unit = "rad", .min = 1e-4, .max = 1});
    v(29, "init_yaw_hint_sigma_rad", s.init_yaw_hint_sigma_rad, {.unit = "rad", .min = 1e-4, .max = 3.2});
    v(68, "init_previous_yaw_max_sigma_rad", s.init_previous_yaw_max_sigma_rad, {.unit = "rad", .min = 0, .max = 3.2,
        .doc = "the previous yaw estimate overrides a disagreeing pad heading hint when its 1 sigma is below this"});
    v(30, "init_sigma_v_mps", s.init_sigma_v_mps, {.unit = "m/s", .min = 1e-4, .max = 10});
    v(31, "init_sigma_bg_radps", s.init_sigma_bg_radps, {.unit = "rad/s", .min = 1e-6, .max = 1});
    v(32, "init_sigma_ba_mps2", s.init_sigma_ba_mps2, {.unit = "m/s^2", .min = 1e-4, .max = 5});
    v(33, "init_sigma_yaw_rad", s.init_sigma_yaw_rad, {.unit = "rad", .min = 1e-4, .max = 3.2});
    v(34, "init_sigma_p_IG_m", s.init_sigma_p_IG_m, {.unit = "m", .min = 1e-5, .max = 1});
    v(35, "init_sigma_phi_rad", s.init_sigma_phi_rad, {.unit = "rad", .min = 1e-5, .max = 1});
    v(36, "init_sigma_m_W_ut", s.init_sigma_m_W_ut, {.unit = "uT", .min = 1e-3, .max = 50});
    v(37, "init_sigma_p_IP_m", s.init_sigma_p_IP_m, {.unit = "m", .min = 1e-5, .max = 1});
    v(38, "init_gyro_bias_from_average", s.init_gyro_bias_from_average);
    v(65, "init_keep_calibration", s.init_keep_calibration,
      {.doc = "carry the learnt calibration states and their covariance across re-initialisations (paper)"});
    v(39, "imu_timeout_ns", s.imu_timeout_ns, {.unit = "ns", .min = 2e6, .max = 1e9});
    v(40, "gps_timeout_ns", s.gps_timeout_ns, {.unit = "ns", .min = 5e7, .max = 1e11});
    v(41, "baro_timeout_ns", s.baro_timeout_ns, {.unit = "ns", .min = 5e7, .max = 1e11});
    v(42, "mag_timeout_ns", s.mag_timeout_ns, {.unit = "ns", .min = 5e7, .max = 1e11});
    v(43, "fail_position_sigma_m", s.fail_position_sigma_m, {.unit = "m", .min = 1, .max = 1e4});
    v(44, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(45, "mag_pad_W_m", s.mag_pad_W_m, {.unit = "m", .min = -1e4, .max = 1e4,
                                         .doc = "the charging pad, a known magnetic source"});
    v(47, "output_resync_ns", s.output_resync_ns, {.unit = "ns", .min = 0, .max = 1e9,
                                                   .doc = "exact output re-integration period"});
    v(46, "mag_pad_exclusion_m", s.mag_pad_exclusion_m, {.unit = "m", .min = 0, .max = 50,
                                                         .doc = "no magnetometer fusion closer than this"});
    v(49, "drag_fusion", s.drag_fusion, {.doc = "the accelerometer as a rotor-drag measurement"});
    v(50, "drag_coef_per_s", s.drag_coef_per_s, {.unit = "1/s", .min = 0.01, .max = 5,
                                                 .doc = "nominal rotor drag per velocity at hover thrust; learnt in flight"});
    v(51, "drag_sigma_mps2", s.drag_sigma_mps2, {.unit = "m/s^2", .min = 1e-3, .max = 10});
    v(52, "drag_samples", s.drag_samples, {.min = 1, .max = 200, .doc = "IMU samples averaged per fusion"});
    v(53, "drag_min_height_m", s.drag_min_height_m, {.unit = "m", .min = 0, .max = 100});
    v(54, "drag_max_rate_radps", s.drag_max_rate_radps, {.unit = "rad/s", .min = 0.1, .max = 50});
    v(55, "wind_walk_mps", s.wind_walk_mps, {.unit = "m/s/sqrt(s)", .min = 0, .max = 10});
    v(56, "drag_coef_walk", s.drag_coef_walk, {.unit = "1/s/sqrt(s)", .min = 0, .max = 1});
    v(57, "init_sigma_wind_mps", s.init_sigma_wind_mps, {.unit = "m/s", .min = 0.01, .max = 50});
    v(58, "init_sigma_drag_coef", s.init_sigma_drag_coef, {.unit = "1/s", .min = 1e-4, .max = 5});
    v(59, "gate_drag", s.gate_drag, {.min = 1, .max = 1e6, .doc = "2 dof"});
    v(70, "gate_flow", s.gate_flow, {.min = 1, .max = 1e6, .doc = "camera ground velocity (while GPS is lost), 2 dof"});
    v(69, "ground_zero_velocity_sigma_mps", s.ground_zero_velocity_sigma_mps, {.unit = "m/s", .min = 0, .max = 10,
        .doc = "on the legs: zero-velocity update at the drag cadence with this sigma; 0: off"});
    v(66, "drag_reset_sigma_v_mps", s.drag_reset_sigma_v_mps, {.unit = "m/s", .min = 0, .max = 50,
        .doc = "velocity sigma after 3 s of rejected drag samples without GPS; 0: no reset"});
    v(60, "gust_sigma_mps", s.gust_sigma_mps, {.unit = "m/s", .min = 0.01, .max = 20,
                                               .doc = "largest steady-state gust per horizontal axis (Gauss-Markov); the prior"});
    v(61, "gust_tau_s", s.gust_tau_s, {.unit = "s", .min = 0.1, .max = 600});
    v(62, "gust_sigma_min_mps", s.gust_sigma_min_mps, {.unit = "m/s", .min = 0.01, .max = 20});
    v(63, "gust_learn_tau_s", s.gust_learn_tau_s, {.unit = "s", .min = 1, .max = 1e4,
                                                   .doc = "gust strength learnt over this while GPS aids"});
  }
};

template <>
struct Reflection<estimator::Nominal> {
  static constexpr std::string_view kTypeName = "roost.estimator.Nominal";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "p_WI_m", s.p_WI_m, {.unit = "m"});
    v(2, "v_W_mps", s.v_W_mps, {.unit = "m/s"});
    v(3, "q_WI", s.q_WI);
    v(4, "b_g_radps", s.b_g_radps, {.unit = "rad/s"});
    v(5, "b_a_mps2", s.b_a_mps2, {.unit = "m/s^2"});
    v(6, "p_IG_m", s.p_IG_m, {.unit = "m"});
    v(7, "q_IM", s.q_IM);
    v(8, "m_W_ut", s.m_W_ut, {.unit = "uT"});
    v(9, "b_p_m", s.b_p_m, {.unit = "m"});
    v(10, "p_IP_m", s.p_IP_m, {.unit = "m"});
    v(11, "b_gps_W_m", s.b_gps_W_m, {.unit = "m"});
    v(12, "w_W_mps", s.w_W_mps, {.unit = "m/s", .doc = "horizontal wind, E and N"});
    v(13, "k_drag_per_s", s.k_drag_per_s, {.unit = "1/s"});
    v(14, "g_W_mps", s.g_W_mps, {.unit = "m/s", .doc = "horizontal gust, E and N"});
  }
};

template <>
struct Reflection<estimator::ImuMeas> {
  static constexpr std::string_view kTypeName = "roost.estimator.ImuMeas";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "accel_mps2", s.accel_mps2, {.unit = "m/s^2"});
    v(3, "gyro_radps", s.gyro_radps, {.unit = "rad/s"});
  }
};

template <>
struct Reflection<estimator::Pending> {
  static constexpr std::string_view kTypeName = "roost.estimator.Pending";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "kind", s.kind);
    v(2, "t_ns", s.t_ns, {.unit = "ns"});
    v(3, "a", s.a);
    v(4, "b", s.b);
    v(5, "c", s.c);
  }
};

template <>
struct Reflection<estimator::SensorHealth> {
  static constexpr std::string_view kTypeName = "roost.estimator.SensorHealth";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "accepted", s.accepted);
    v(2, "rejected", s.rejected);
    v(3, "invalid", s.invalid);
    v(4, "late", s.late);
    v(5, "resets", s.resets);
    v(6, "last_nis", s.last_nis);
    v(7, "last_t_ns", s.last_t_ns, {.unit = "ns"});
    v(8, "rejecting_since_ns", s.rejecting_since_ns, {.unit = "ns"});
    v(9, "excluded", s.excluded);
    v(10, "last_horizon_t_ns", s.last_horizon_t_ns, {.unit = "ns"});
  }
};

template <>
struct Reflection<estimator::ResetEvent> {
  static constexpr std::string_view kTypeName = "roost.estimator.ResetEvent";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "counter", s.counter);
    v(2, "dp_W_m", s.dp_W_m, {.unit = "m"});
    v(3, "dv_W_mps", s.dv_W_mps, {.unit = "m/s"});
    v(4, "dyaw_rad", s.dyaw_rad, {.unit = "rad"});
    v(5, "db_p_m", s.db_p_m, {.unit = "m"});
    v(6, "onto_pad", s.onto_pad);
  }
};

template <>
struct Reflection<estimator::InitHint> {
  static constexpr std::string_view kTypeName = "roost.estimator.InitHint";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "yaw_valid", s.yaw_valid);
    v(2, "yaw_rad", s.yaw_rad, {.unit = "rad"});
    v(3, "position_valid", s.position_valid);
    v(4, "p_W_m", s.p_W_m, {.unit = "m"});
    v(5, "position_sigma_m", s.position_sigma_m, {.unit = "m"});
  }
};

template <>
struct Reflection<estimator::EskfState> {
  static constexpr std::string_view kTypeName = "roost.estimator.EskfState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "status", s.status);
    v(2, "init_restarts", s.init_restarts);
    v(3, "init_yaw_source", s.init_yaw_source);
    v(4, "t_ns", s.t_ns, {.unit = "ns"});
    v(5, "x", s.x);
    v(6, "P", s.P);
    v(7, "out_t_ns", s.out_t_ns, {.unit = "ns"});
    v(8, "out", s.out);
    v(9, "out_omega_I_radps", s.out_omega_I_radps, {.unit = "rad/s"});
    v(10, "out_accel_W_mps2", s.out_accel_W_mps2, {.unit = "m/s^2"});
    v(11, "ring", s.ring);
    v(12, "ring_head", s.ring_head);
    v(13, "ring_count", s.ring_count);
    v(14, "imu_overflow", s.imu_overflow);
    v(15, "imu_out_of_order", s.imu_out_of_order);
    v(16, "imu_invalid", s.imu_invalid);
    v(17, "last_imu_t_ns", s.last_imu_t_ns, {.unit = "ns"});
    v(18, "horizon_gyro_radps", s.horizon_gyro_radps, {.unit = "rad/s"});
    v(19, "cov_acc_sum", s.cov_acc_sum);
    v(20, "cov_gyro_sum", s.cov_gyro_sum);
    v(21, "cov_n", s.cov_n);
    v(22, "cov_t_ns", s.cov_t_ns, {.unit = "ns"});
    v(23, "pending", s.pending);
    v(24, "pending_count", s.pending_count);
    v(25, "pending_overflow", s.pending_overflow);
    v(26, "health", s.health);
    v(27, "reset", s.reset);
    v(28, "init_start_ns", s.init_start_ns, {.unit = "ns"});
    v(29, "init_n", s.init_n);
    v(30, "win_n", s.win_n);
    v(31, "win_acc_sum", s.win_acc_sum);
    v(32, "win_gyro_sum", s.win_gyro_sum);
    v(33, "init_acc_sum", s.init_acc_sum);
    v(34, "init_gyro_sum", s.init_gyro_sum);
    v(35, "init_mag_sum", s.init_mag_sum);
    v(36, "init_mag_n", s.init_mag_n);
    v(37, "init_gps_sum", s.init_gps_sum);
    v(38, "init_gps_n", s.init_gps_n);
    v(39, "init_baro_sum", s.init_baro_sum);
    v(40, "init_baro_n", s.init_baro_n);
    v(41, "hint", s.hint);
    v(42, "had_estimate", s.had_estimate);
    v(43, "previous_yaw_rad", s.previous_yaw_rad, {.unit = "rad"});
    v(44, "out_resync_t_ns", s.out_resync_t_ns, {.unit = "ns"});
    v(45, "drag_acc_sum", s.drag_acc_sum);
    v(46, "drag_gyro_sum", s.drag_gyro_sum);
    v(47, "drag_n", s.drag_n);
    v(48, "gust_var_m2ps2", s.gust_var_m2ps2, {.unit = "m^2/s^2"});
    v(49, "init_calibration_carried", s.init_calibration_carried);
    v(50, "previous_yaw_sigma_rad", s.previous_yaw_sigma_rad, {.unit = "rad"});
    v(51, "on_ground", s.on_ground);
    v(52, "zero_velocity", s.zero_velocity);
    v(53, "flow", s.flow);
  }
};

}  // namespace roost
