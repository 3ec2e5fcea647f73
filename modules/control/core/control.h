// Three-stage cascaded flight control (paper §V): translation → attitude → body rates → rotor
// thrusts → rotor speeds. Pure library (Eigen only).
//
// Frames: W site ENU, B body FLU; q_WB Hamilton (Eigen), rotates B into W. Rotors in +
// configuration: 0 front (+x), 1 left (+y), 2 back (−x), 3 right (−y); 0 and 2 react +z.
//
// Position (200 Hz): a reference model with feed-forward smooths steps but passes a smooth
//   trajectory unchanged,  p̈_f = a_r + ω_n²(p_r − p_f) + 2ζω_n(v_r − v_f);
//   a_cmd = a_f + d v_f,xy + K_p (p_f − p̂) + K_d (v_f − v̂) + K_i ∫(p_f − p̂) (d: rotor drag
//   feed-forward, Faessler 2018), clamped to the tilt and
//   vertical limits; the integrator stops while the output saturates towards its error.
// Attitude (1 kHz, tilt-prioritised, Brescianini & D'Andrea 2013/2018, Faessler 2015): q_des from
//   z_des = (a_cmd + g e_z)/‖·‖ and the yaw reference; the error q_e = q̂⁻¹ ⊗ q_des = q_xy ⊗ q_z
//   is split into tilt and yaw, ω_ref = 2 k_xy sgn(w)(q_xy,x, q_xy,y, 0) + 2 k_z sgn(w)(0, 0, q_z,z)
//   + ω_ff; collective thrust T = m (a_cmd + g e_z)·z_B.
// Body rates (1 kHz, feedback linearisation, Faessler 2016): τ = J K_ω (ω_ref − ω̂) + ω̂ × J ω̂.
// Mixer: f = A⁻¹ (T, τ); saturation keeps roll and pitch first (collective shifted, then the
//   roll/pitch torques scaled only if they alone exceed the range), yaw gets what is left.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::control {

struct VehicleModel {
  double mass_kg = 1.6;
  Eigen::Vector3d inertia_kgm2{0.016, 0.016, 0.030};
  double arm_m = 0.21;
  double k_thrust = 9.9865e-6;   // N/(rad/s)² (motor calibration map f = k ω²)
  double k_moment = 1.6e-2;      // m
  double rotor_max_radps = 838.0;
  double rotor_idle_radps = 100.0;  // minimum while armed
  double gravity_mps2 = 9.80665;
};

struct PositionGains {
  // Horizontal ω_n ≈ 3.5 rad/s, ζ ≈ 0.87: stiff enough that 5 m/s gusty wind moves a landing
  // by < 0.1 m (kp 6 let it drift 0.2 m), still 2.3× below the tilt loop (k_xy).
  Eigen::Vector3d kp{12.0, 12.0, 10.0};  // 1/s²
  Eigen::Vector3d kd{6.0, 6.0, 6.0};     // 1/s
  Eigen::Vector3d ki{3.0, 3.0, 2.0};     // 1/s³
  double integral_limit_mps2 = 2.0;      // |K_i ∫e| per axis
  double prefilter_omega_radps = 3.0;    // reference model natural frequency
  double prefilter_zeta = 1.0;
  double max_tilt_rad = 0.6;
  double max_accel_up_mps2 = 6.0;
  double max_accel_down_mps2 = 5.0;
  // Rotor drag per unit mass at hover (Faessler 2018): a_drag ≈ −d v_horizontal; fed forward
  // on the reference velocity. The simulated Pelican: c_d Σω_hover / m = 2.6e-4·2504/1.6.
  double drag_per_mass_hz = 0.41;
  // The reference model's horizontal velocity stays within this of the trajectory's: a step of
  // the setpoint relative to the estimate (an estimator reset of 15 m when GPS came back after an
  // outage) is flown at this speed, not at what the tilt limit allows (9.7 m/s, issue 17).
  double max_catchup_speed_mps = 2.0;
  // The horizontal position error the PD loop acts on is clipped to this length (PX4 limits the
  // velocity its position loop may ask for the same way). With GPS lost the scheduled gains let
  // an error of metres build up; when GPS came back and the gains returned, kp 12 on 2.7 m
  // dashed the vehicle at 6.6 m/s through an emergency touch-down (issue 17, campaign 1400000
  // run 782). Clipped at 1 m, a large error is closed at about kp/kd × 1 m = 2 m/s. Normal
  // tracking errors are centimetres: unchanged.
  double max_position_error_m = 1.0;
};

struct AttitudeGains {
  double k_xy = 8.0;                     // 1/s (tilt time constant 0.125 s)
  double k_z = 3.0;                      // 1/s
  Eigen::Vector3d k_rate{25.0, 25.0, 10.0};  // 1/s
  double max_rate_xy_radps = 6.0;
  double max_rate_z_radps = 2.0;
  double min_thrust_ratio = 0.1;         // of hover thrust, keeps the rotors spinning
};

struct Reference {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  Eigen::Vector3d omega_ff_B_radps = Eigen::Vector3d::Zero();
};

struct PositionState {
  bool initialised = false;
  Eigen::Vector3d p_f_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_f_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d integral_mps2 = Eigen::Vector3d::Zero();  // K_i ∫e, already scaled
  bool saturated = false;
};

// Starts the reference model at the vehicle's current state (take-off, mode switch).
void ResetPosition(const Eigen::Vector3d& p_W_m, const Eigen::Vector3d& v_W_mps, PositionState* s);
// Shifts the reference model by an estimator reset step, so the error does not jump.
void ShiftPosition(const Eigen::Vector3d& dp_W_m, PositionState* s);
// The horizontal position and integral gains for an estimate whose horizontal position σ is
// sigma_xy_m: unchanged up to sigma_full_m, then falling as (sigma_full_m / σ)². With GPS lost the
// drag-aided estimate's position wanders by metres within a second (its corrections reach the
// position through the dead-reckoning correlation); at kp 12 that commanded ±6 m/s² and flung
// the vehicle at 5 m/s (issue 17, run 747). The velocity damping stays, so the vehicle holds
// still on the estimated velocity and returns to the setpoint slowly.
PositionGains GainsForUncertainty(const PositionGains& g, double sigma_xy_m, double sigma_full_m);
// Commanded kinematic acceleration in W.
Eigen::Vector3d PositionControl(const PositionGains& g, double gravity, double dt_s,
                                const Reference& ref, const Eigen::Vector3d& p_W_m,
                                const Eigen::Vector3d& v_W_mps, PositionState* s);

struct AttitudeCommand {
  Eigen::Vector3d omega_ref_B_radps = Eigen::Vector3d::Zero();
  double thrust_n = 0.0;
  Eigen::Quaterniond q_des_WB = Eigen::Quaterniond::Identity();
};
// Desired attitude from a thrust direction and yaw (Mellinger's construction).
Eigen::Quaterniond DesiredAttitude(const Eigen::Vector3d& z_des_W, double yaw_rad);
AttitudeCommand AttitudeControl(const VehicleModel& m, const AttitudeGains& g,
                                const Eigen::Vector3d& a_cmd_W, double yaw_ref_rad,
                                const Eigen::Vector3d& omega_ff_B, const Eigen::Quaterniond& q_WB);
// Collective thrust and desired attitude given directly (e.g. the emergency descent).
AttitudeCommand AttitudeControlQ(const VehicleModel& m, const AttitudeGains& g,
                                 const Eigen::Quaterniond& q_des_WB, double thrust_n,
                                 const Eigen::Vector3d& omega_ff_B, const Eigen::Quaterniond& q_WB);
Eigen::Vector3d RateControl(const VehicleModel& m, const AttitudeGains& g,
                            const Eigen::Vector3d& omega_ref_B, const Eigen::Vector3d& omega_B);

struct MixerOutput {
  std::array<double, 4> thrust_n{};
  std::array<double, 4> rotor_radps{};
  Eigen::Vector3d torque_applied_B = Eigen::Vector3d::Zero();
  double thrust_applied_n = 0.0;
  bool saturated_rp = false;   // roll/pitch had to be scaled
  bool saturated_yaw = false;  // yaw torque reduced
  bool saturated_thrust = false;
};
// Rotor thrust bounds from the speed range, then mixing with roll/pitch priority.
MixerOutput Mix(const VehicleModel& m, double thrust_n, const Eigen::Vector3d& torque_B);
// The emergency descent's collective thrust: holds a sink rate of speed_mps on the estimated
// vertical velocity with a proportional gain about hover_thrust_n (the model's m g, or what
// flight has shown it to be), bounded to 0.3..1.5 of it. Flown level at the current heading
// (Motors::kDescend, and a flight controller whose companion went silent).
double DescendThrust(const VehicleModel& m, double hover_thrust_n, double speed_mps, double gain_hz, double v_z_mps);

// A flight controller's watch over its companion's setpoints (companion role, issue 21; PX4's
// offboard-loss failsafe, COM_OF_LOSS_T, with its land detector): setpoints older than
// timeout_ns while armed start a landing on the controller's own estimate, unless the vehicle
// was at idle (on the ground), which disarms at once; the landing ends, disarmed, once the
// vertical speed has stayed under landed_speed_mps for landed_ns. The failsafe holds until the
// companion disarms, so a companion that comes back does not snatch a landing vehicle.
enum class OffboardFailsafe : int32_t { kNone = 0, kLanding = 1, kLanded = 2 };
struct OffboardLossParams {
  int64_t timeout_ns = 500'000'000;
  double landed_speed_mps = 0.1;
  int64_t landed_ns = 1'000'000'000;
};
struct OffboardLossState {
  OffboardFailsafe failsafe = OffboardFailsafe::kNone;
  int64_t still_since_ns = -1;  // the landing's first tick below the landed speed
};
OffboardFailsafe SuperviseOffboard(const OffboardLossParams& p, bool armed_cmd, bool idle, int64_t setpoint_age_ns,
                                   double v_z_mps, int64_t t_ns, OffboardLossState* s);

// The motor map: rotor speed (rad/s) → throttle (0..65535) as the ESC takes it.
uint16_t ThrottleForSpeed(const VehicleModel& m, double radps);

}  // namespace roost::control
