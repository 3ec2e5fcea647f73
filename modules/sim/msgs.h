// Ground truth of the simulated world: on its own channels, recorded for evaluation, never
// connected to the stack (its schedule binds only io:: messages across the boundary).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "runtime/reflect.h"

namespace roost::sim {

struct Truth {
  int64_t t_ns = 0;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_B_mps2 = Eigen::Vector3d::Zero();
  std::array<double, 4> rotor_radps{};
  std::array<bool, 4> leg_contact{};
  Eigen::Vector3d wind_W_mps = Eigen::Vector3d::Zero();
  double shaft_power_w = 0.0;       // rotors' mechanical power (the power module's load)
  double leg_half_span_m = 0.0;     // for the pad contact test
  bool crashed = false;             // latched at the first crash
  double crash_impact_mps = 0.0;    // vertical speed when the legs hit
  double crash_tilt_rad = 0.0;      // tilt at the crash
  static constexpr std::string_view kTypeName = "roost.sim.Truth";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "p_WB_m", s.p_WB_m, {.unit = "m", .doc = "position, site ENU"});
    v(3, "v_W_mps", s.v_W_mps, {.unit = "m/s", .doc = "velocity, ENU"});
    v(4, "q_WB", s.q_WB, {.doc = "attitude, body FLU to ENU (x, y, z, w)"});
    v(5, "omega_B_radps", s.omega_B_radps, {.unit = "rad/s"});
    v(6, "specific_force_B_mps2", s.specific_force_B_mps2, {.unit = "m/s^2"});
    v(7, "rotor_radps", s.rotor_radps, {.unit = "rad/s"});
    v(8, "leg_contact", s.leg_contact);
    v(9, "wind_W_mps", s.wind_W_mps, {.unit = "m/s"});
    v(13, "shaft_power_w", s.shaft_power_w, {.unit = "W"});
    v(14, "leg_half_span_m", s.leg_half_span_m, {.unit = "m"});
    v(10, "crashed", s.crashed, {.doc = "hard landing or tip-over (latched)"});
    v(11, "crash_impact_mps", s.crash_impact_mps, {.unit = "m/s"});
    v(12, "crash_tilt_rad", s.crash_tilt_rad, {.unit = "rad"});
  }
};

struct PowerTruth {
  int64_t t_ns = 0;
  double soc = 0.0;
  double voltage_v = 0.0;
  double current_a = 0.0;
  double capacity_ah = 0.0;
  int32_t charger_phase = 0;
  bool on_pad = false;
  static constexpr std::string_view kTypeName = "roost.sim.PowerTruth";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "soc", s.soc, {.doc = "state of charge of the faded capacity"});
    v(3, "voltage_v", s.voltage_v, {.unit = "V"});
    v(4, "current_a", s.current_a, {.unit = "A", .doc = "+ discharging"});
    v(5, "capacity_ah", s.capacity_ah, {.unit = "Ah"});
    v(6, "charger_phase", s.charger_phase, {.doc = "sim::ChargerPhase"});
    v(7, "on_pad", s.on_pad, {.doc = "all legs on the pad area, rotors stopped"});
  }
};

}  // namespace roost::sim
