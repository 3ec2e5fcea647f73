// The estimator's channels: the 1 kHz navigation state the controllers fly on, its 20 Hz
// health and covariance, and the (re-)initialisation command. Schemas: logs/proto (generated).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "runtime/reflect.h"

namespace roost::estimator {

// A new init_counter value asks for (re-)initialisation: the vehicle must then rest 10 s.
struct EstimatorCommand {
  int64_t t_ns = 0;
  int32_t init_counter = 0;
  bool yaw_hint_valid = false;
  double yaw_hint_rad = 0.0;
  bool position_hint_valid = false;
  Eigen::Vector3d p_hint_W_m = Eigen::Vector3d::Zero();
  bool standby = false;
  bool on_ground = false;  // on the legs (the autopilot's touch-down or motors off): no drag fusion
  bool precision_landing = false;  // the landing's descent on vision: vision fixes the vehicle on the pad
  static constexpr std::string_view kTypeName = "roost.estimator.EstimatorCommand";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "init_counter", s.init_counter, {.doc = "a new value requests initialisation"});
    v(3, "yaw_hint_valid", s.yaw_hint_valid);
    v(4, "yaw_hint_rad", s.yaw_hint_rad, {.unit = "rad", .doc = "e.g. pad heading, ENU"});
    v(5, "position_hint_valid", s.position_hint_valid, {.doc = "true when resting on the pad"});
    v(6, "p_hint_W_m", s.p_hint_W_m, {.unit = "m", .doc = "IMU position on the pad, site ENU"});
    v(7, "standby", s.standby, {.doc = "true: stop filtering until the next initialisation (landed, motors off)"});
    v(8, "on_ground", s.on_ground, {.doc = "true: the vehicle rests on its legs; rotor drag is not fused"});
    v(9, "precision_landing", s.precision_landing,
      {.doc = "true: the landing's descent on vision; passed on in NavState, for vision to fix the vehicle against the held pad"});
  }
};

// The state at the newest IMU sample (output predictor), for control. Resets are reported so a
// consumer can shift its references instead of twitching.
struct NavState {
  int64_t t_ns = 0;
  int32_t status = 0;  // estimator::Status
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_W_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_p_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_v_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_theta_rad = Eigen::Vector3d::Zero();
  int32_t reset_counter = 0;
  Eigen::Vector3d reset_dp_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d reset_dv_W_mps = Eigen::Vector3d::Zero();
  double reset_dyaw_rad = 0.0;
  bool gps_aiding = false;  // GPS position fused recently (vision anchors on the pad without it)
  bool precision_landing = false;  // the command's flag, for vision (it anchors on the pad then too)
  bool reset_onto_pad = false;     // the last reset was onto a pad fix: the pad and the plan stay
  static constexpr std::string_view kTypeName = "roost.estimator.NavState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "status", s.status, {.doc = "0 uninitialised, 1 initialising, 2 ok, 3 degraded, 4 failed"});
    v(3, "p_WB_m", s.p_WB_m, {.unit = "m", .doc = "IMU (= body) position, site ENU"});
    v(4, "v_W_mps", s.v_W_mps, {.unit = "m/s"});
    v(5, "q_WB", s.q_WB, {.doc = "body FLU to ENU (x, y, z, w)"});
    v(6, "omega_B_radps", s.omega_B_radps, {.unit = "rad/s", .doc = "bias-corrected rate"});
    v(7, "accel_W_mps2", s.accel_W_mps2, {.unit = "m/s^2", .doc = "kinematic acceleration"});
    v(8, "sigma_p_m", s.sigma_p_m, {.unit = "m", .doc = "1σ, at the delayed horizon"});
    v(9, "sigma_v_mps", s.sigma_v_mps, {.unit = "m/s"});
    v(10, "sigma_theta_rad", s.sigma_theta_rad, {.unit = "rad"});
    v(11, "reset_counter", s.reset_counter, {.doc = "increments at every deliberate state reset"});
    v(12, "reset_dp_W_m", s.reset_dp_W_m, {.unit = "m", .doc = "step of the last reset"});
    v(13, "reset_dv_W_mps", s.reset_dv_W_mps, {.unit = "m/s"});
    v(14, "reset_dyaw_rad", s.reset_dyaw_rad, {.unit = "rad"});
    v(15, "gps_aiding", s.gps_aiding, {.doc = "GPS position fused recently"});
    v(16, "precision_landing", s.precision_landing, {.doc = "a landing's descent on vision (EstimatorCommand)"});
    v(17, "reset_onto_pad", s.reset_onto_pad,
      {.doc = "the last reset moved the vehicle onto the held pad's fix: the estimate was wrong, not the frame; the pad and the plan stay"});
  }
};

// A position fix of the vehicle from the pad's tags while GPS is lost (vision.pad → estimator):
// the pad's position held from the last GPS-aided sighting, minus the tags' measured offset.
struct PadFix {
  int64_t t_ns = 0;        // the camera frame's time (the fix's validity)
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();
  static constexpr std::string_view kTypeName = "roost.estimator.PadFix";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "camera frame time"});
    v(2, "p_WB_m", s.p_WB_m, {.unit = "m", .doc = "body position, site ENU"});
    v(3, "sigma_m", s.sigma_m, {.unit = "m", .doc = "1σ per axis"});
  }
};

// The downward camera's ground velocity while GPS is lost (vision.pad → estimator; core/flow.h).
struct FlowVelocity {
  int64_t t_ns = 0;  // midway between the two exposures (the velocity's validity)
  Eigen::Vector2d v_W_mps = Eigen::Vector2d::Zero();
  double sigma_mps = 0.0;
  double height_m = 0.0;  // the camera above the ground
  static constexpr std::string_view kTypeName = "roost.estimator.FlowVelocity";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "between the two exposures"});
    v(2, "v_W_mps", s.v_W_mps, {.unit = "m/s", .doc = "camera ground velocity, site ENU (x, y)"});
    v(3, "sigma_mps", s.sigma_mps, {.unit = "m/s", .doc = "1σ per axis"});
    v(4, "height_m", s.height_m, {.unit = "m", .doc = "camera above the ground"});
  }
};

struct EstimatorHealth {
  int64_t t_ns = 0;
  int32_t status = 0;
  double init_progress = 0.0;
  int32_t init_restarts = 0;
  int32_t init_yaw_source = 0;
  // Per sensor: GPS position, GPS velocity, baro, magnetometer.
  std::array<int64_t, 6> accepted{};
  std::array<int64_t, 6> rejected{};
  std::array<int64_t, 6> invalid{};
  std::array<int64_t, 6> late{};
  int64_t mag_excluded = 0;  // magnetometer samples inside the pad's exclusion radius
  std::array<int64_t, 6> resets{};
  std::array<double, 6> nis{};
  int64_t imu_invalid = 0;
  int64_t imu_out_of_order = 0;
  int64_t imu_overflow = 0;
  int64_t pending_overflow = 0;
  int64_t input_invalid = 0;  // samples the adapter refused (non-finite scale, no fix, range)
  Eigen::Vector3d b_g_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_IG_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_IM = Eigen::Quaterniond::Identity();
  Eigen::Vector3d m_W_ut = Eigen::Vector3d::Zero();
  double b_p_m = 0.0;
  Eigen::Vector3d b_gps_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d wind_W_mps = Eigen::Vector2d::Zero();
  double k_drag_per_s = 0.0;
  int64_t drag_excluded = 0;
  double gust_sigma_mps = 0.0;
  int64_t flow_accepted = 0, flow_rejected = 0, flow_excluded = 0, flow_late = 0;
  static constexpr std::string_view kTypeName = "roost.estimator.EstimatorHealth";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "status", s.status);
    v(3, "init_progress", s.init_progress, {.doc = "0..1 of the averaging window"});
    v(4, "init_restarts", s.init_restarts);
    v(5, "init_yaw_source", s.init_yaw_source, {.doc = "0 none, 1 magnetometer, 2 hint, 3 previous"});
    v(6, "accepted", s.accepted, {.doc = "gps_pos, gps_vel, baro, mag, pad fix, drag"});
    v(7, "rejected", s.rejected, {.doc = "failed the chi-square gate"});
    v(8, "invalid", s.invalid);
    v(9, "late", s.late, {.doc = "older than the delayed horizon"});
    v(10, "resets", s.resets, {.doc = "sustained rejection resets"});
    v(11, "nis", s.nis, {.doc = "last normalised innovation squared"});
    v(12, "imu_invalid", s.imu_invalid);
    v(13, "imu_out_of_order", s.imu_out_of_order);
    v(14, "imu_overflow", s.imu_overflow);
    v(15, "pending_overflow", s.pending_overflow);
    v(16, "input_invalid", s.input_invalid);
    v(17, "b_g_radps", s.b_g_radps, {.unit = "rad/s"});
    v(18, "b_a_mps2", s.b_a_mps2, {.unit = "m/s^2"});
    v(19, "p_IG_m", s.p_IG_m, {.unit = "m"});
    v(20, "q_IM", s.q_IM);
    v(21, "m_W_ut", s.m_W_ut, {.unit = "uT"});
    v(22, "b_p_m", s.b_p_m, {.unit = "m"});
    v(23, "b_gps_W_m", s.b_gps_W_m, {.unit = "m"});
    v(24, "mag_excluded", s.mag_excluded, {.doc = "near the pad: not fused"});
    v(25, "wind_W_mps", s.wind_W_mps, {.unit = "m/s", .doc = "horizontal wind estimate, E and N"});
    v(26, "k_drag_per_s", s.k_drag_per_s, {.unit = "1/s", .doc = "rotor drag coefficient at hover thrust"});
    v(27, "drag_excluded", s.drag_excluded, {.doc = "drag samples outside free flight: not fused"});
    v(28, "gust_sigma_mps", s.gust_sigma_mps, {.unit = "m/s", .doc = "gust strength the filter assumes (learnt)"});
    v(29, "flow_accepted", s.flow_accepted, {.doc = "camera ground velocities fused"});
    v(30, "flow_rejected", s.flow_rejected, {.doc = "... failed the chi-square gate"});
    v(31, "flow_excluded", s.flow_excluded, {.doc = "... not fused: GPS aiding, or on the legs"});
    v(32, "flow_late", s.flow_late, {.doc = "... older than the delayed horizon"});
  }
};

// The full error-state covariance at the delayed horizon (layout in core/eskf.h), 20 Hz.
struct EstimatorCovariance {
  int64_t t_ns = 0;
  std::array<double, 36 * 36> P{};
  static constexpr std::string_view kTypeName = "roost.estimator.EstimatorCovariance";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "horizon time"});
    v(2, "P", s.P, {.doc = "row-major 36×36; order p v θ b_g b_a p_IG φ m_W b_p p_IP b_gps w g k_d"});
  }
};

}  // namespace roost::estimator
