// Channels of the cascaded controller: the motor mode chosen by the sequencer (or the
// autopilots), the 200 Hz attitude target of the position loop, and the controller's status.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "runtime/reflect.h"

namespace roost::control {

// kDescend: the emergency descent without a position estimate - level attitude, thrust on the
// vertical velocity only.
enum class Motors : int32_t { kOff = 0, kIdle = 1, kFly = 2, kDescend = 3 };

struct ControlMode {
  int64_t t_ns = 0;
  Motors motors = Motors::kOff;
  bool level = false;  // the last centimetres of a landing: no horizontal command, the vehicle level
  static constexpr std::string_view kTypeName = "roost.control.ControlMode";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "motors", s.motors, {.doc = "0 off, 1 armed at idle, 2 fly (track the setpoint), 3 emergency descent (level, vertical speed only)"});
    v(3, "level", s.level, {.doc = "kFly: the horizontal command zeroed (a landing's last centimetres)"});
  }
};

struct AttitudeTarget {
  int64_t t_ns = 0;
  bool active = false;
  Eigen::Vector3d a_cmd_W_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector3d omega_ff_B_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_ref_W_m = Eigen::Vector3d::Zero();  // the reference model's position
  Eigen::Vector3d v_ref_W_mps = Eigen::Vector3d::Zero();
  static constexpr std::string_view kTypeName = "roost.control.AttitudeTarget";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "active", s.active);
    v(3, "a_cmd_W_mps2", s.a_cmd_W_mps2, {.unit = "m/s^2", .doc = "commanded kinematic acceleration"});
    v(4, "yaw_rad", s.yaw_rad, {.unit = "rad"});
    v(5, "omega_ff_B_radps", s.omega_ff_B_radps, {.unit = "rad/s"});
    v(6, "p_ref_W_m", s.p_ref_W_m, {.unit = "m"});
    v(7, "v_ref_W_mps", s.v_ref_W_mps, {.unit = "m/s"});
  }
};

struct ControlStatus {
  int64_t t_ns = 0;
  Motors motors = Motors::kOff;
  double thrust_n = 0.0;
  double hover_thrust_n = 0.0;
  Eigen::Vector3d torque_B_nm = Eigen::Vector3d::Zero();
  std::array<double, 4> rotor_cmd_radps{};
  bool saturated_rp = false;
  bool saturated_yaw = false;
  bool saturated_thrust = false;
  bool target_stale = false;
  static constexpr std::string_view kTypeName = "roost.control.ControlStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "motors", s.motors);
    v(3, "thrust_n", s.thrust_n, {.unit = "N", .doc = "applied collective thrust"});
    v(4, "hover_thrust_n", s.hover_thrust_n, {.unit = "N"});
    v(5, "torque_B_nm", s.torque_B_nm, {.unit = "N m"});
    v(6, "rotor_cmd_radps", s.rotor_cmd_radps, {.unit = "rad/s"});
    v(7, "saturated_rp", s.saturated_rp);
    v(8, "saturated_yaw", s.saturated_yaw);
    v(9, "saturated_thrust", s.saturated_thrust);
    v(10, "target_stale", s.target_stale, {.doc = "no fresh attitude target: levelling at hover"});
  }
};

}  // namespace roost::control
