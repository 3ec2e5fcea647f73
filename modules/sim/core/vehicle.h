// 6-DoF multirotor rigid body with first-order rotors, rotor drag, wind and leg contact
// (DESIGN.md §6). Pelican class: 1.6 kg, + configuration, 0.21 m arms, RotorS rotor constants.
//
// Frames: W is ENU (x east, y north, z up), B is FLU (x forward, y left, z up). Attitude q_WB is a
// Hamilton unit quaternion (Eigen), rotating B vectors into W. State x = (p_WB_m, v_W_mps, q_WB,
// omega_B_radps); rotor speeds separately.
//   ṗ = v,   m v̇ = R_WB (f_rotors_B + f_drag_B) + f_legs_W + m g_W,
//   q̇ = ½ q ⊗ (0, ω),   J ω̇ = τ_B − ω × J ω
// integrated with classical RK4 at the 1 kHz tick (quaternion renormalised after each step);
// rotor speeds follow their commands through an exact first-order response (separate up and
// down time constants) and are held over the step.
// Rotor i sits at r_i in B; thrust T_i = k_T ω_i² along +z_B, reaction torque s_i k_M T_i about
// z_B. Rotor drag (Faessler 2018): f_drag_B = −c_d (Σ ω_i) (v_rel_B,x, v_rel_B,y, 0), v_rel = v − wind.
// Legs: four contact points; each penetrating the ground (z < 0) gets a spring-damper normal
// force and regularised Coulomb friction. A vehicle come to rest on its legs with the rotors
// stopped is held by static friction: its state stands still until a rotor or a push moves it.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::sim {

struct VehicleParams {
  double mass_kg = 1.6;
  Eigen::Vector3d inertia_kgm2{0.016, 0.016, 0.030};   // principal, B axes
  double arm_m = 0.21;
  double k_thrust = 9.9865e-6;      // N / (rad/s)^2 (RotorS Pelican)
  double k_moment = 1.6e-2;         // m: yaw torque per newton of thrust
  double rotor_max_radps = 838.0;
  double rotor_tau_up_s = 0.0125;
  double rotor_tau_down_s = 0.025;
  double rotor_drag = 2.6e-4;       // N s/m per rad/s of summed rotor speed: d = c Σω/m ≈ 0.4 1/s
                                    // at hover (Faessler 2018 measured 0.3–0.5 1/s)
  double gravity_mps2 = 9.80665;
  // Legs: contact points in B, below the centre of mass.
  double leg_half_span_m = 0.16;
  double leg_height_m = 0.12;
  double ground_stiffness_npm = 3000.0;
  double ground_damping_nspm = 60.0;
  double friction_mu = 0.6;
  // Static friction: a vehicle on all four legs with its rotors stopped, slower than
  // static_speed_mps and static_rate_radps for static_hold_s, is held still until a rotor is
  // commanded or a force pushes it (the regularised friction alone let it creep on at under
  // 1e-9 m/s, the slip its regularisation leaves unresisted).
  double static_speed_mps = 1e-4;
  double static_rate_radps = 1e-4;
  double static_hold_s = 0.2;
};

struct RigidState {
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();
};

struct VehicleState {
  RigidState body;
  std::array<double, 4> rotor_radps{};
  std::array<bool, 4> leg_contact{};
  Eigen::Vector3d specific_force_B_mps2 = Eigen::Vector3d::Zero();  // what an IMU at the CoM feels
  bool held = false;    // static friction holds it (VehicleParams::static_*)
  double still_s = 0.0;  // how long it has met the holding conditions
};

struct VehicleInputs {
  std::array<double, 4> rotor_cmd_radps{};
  Eigen::Vector3d wind_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_ext_W_n = Eigen::Vector3d::Zero();    // e.g. a scheduled push
  std::array<double, 4> rotor_efficiency{1.0, 1.0, 1.0, 1.0};  // motor faults: thrust scale
};

// Rotor positions (+ configuration: front, left, back, right) and yaw reaction signs.
Eigen::Vector3d RotorPosition(const VehicleParams& p, int i);
double RotorSpin(int i);
Eigen::Vector3d LegPosition(const VehicleParams& p, int i);

// The legs' ground contact: force in W (normal spring-damper plus regularised Coulomb friction)
// and its torque about the CoM in B; `contact` (may be null) says which legs touch.
void LegWrench(const VehicleParams& p, const RigidState& s, Eigen::Vector3d* f_W,
               Eigen::Vector3d* tau_B, std::array<bool, 4>* contact);

// Total force (B, rotors only) and torque (B) of the given rotor speeds.
void RotorWrench(const VehicleParams& p, const std::array<double, 4>& radps,
                 const std::array<double, 4>& efficiency, Eigen::Vector3d* f_B,
                 Eigen::Vector3d* tau_B);

// Rotor speed that makes thrust t_n, clamped to the speed range.
double RotorSpeedForThrust(const VehicleParams& p, double t_n);

// A rotor this close to its commanded speed is at it (the first-order lag alone only
// approaches it).
inline constexpr double kRotorSettledRadps = 1e-3;

void StepVehicle(const VehicleParams& p, double dt_s, const VehicleInputs& in, VehicleState* s);

// Kinetic plus potential energy (J) and angular momentum in W, for the conservation tests.
double MechanicalEnergy(const VehicleParams& p, const RigidState& s);
Eigen::Vector3d AngularMomentumW(const VehicleParams& p, const RigidState& s);

}  // namespace roost::sim
