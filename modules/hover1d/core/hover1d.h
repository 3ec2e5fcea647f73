// hover1d: the vertical axis of a multirotor, world and stack, as pure libraries.
//
// It is the smallest closed loop that exercises every part of the tick runtime: a 1 kHz plant
// and accelerometer, a 20 Hz altimeter, a 1 kHz Kalman filter, a 200 Hz altitude controller, a
// 60 Hz supervisor and a 20 Hz sortie sequencer, crossing the input boundary and output sinks
// as the 6-DoF stack will. Numbers follow facts.md (Pelican-class mass, RotorS accelerometer
// noise, 16-bit ±16 g quantisation, baro-class altimeter noise).
//
// Frames and units: z_m is height above ground, up positive; accelerations m/s²; thrust N.
#pragma once

#include <array>
#include <cstdint>

#include "modules/sim/core/random.h"

namespace roost::hover1d {

// ---- world ----------------------------------------------------------------------------------

struct PlantParams {
  double mass_kg = 1.6;
  double gravity_mps2 = 9.80665;
  double motor_tau_s = 0.03;        // first-order thrust response
  double max_thrust_n = 40.0;       // four Pelican-class rotors
  double drag_ns_per_m = 0.35;      // linear vertical drag
  double accel_noise_density = 4.0e-3;   // m/s²/√Hz (RotorS)
  double accel_bias_walk = 6.0e-3;       // m/s³/√Hz (RotorS)
  double accel_turn_on_bias_sigma = 0.196;  // m/s² (RotorS)
  double accel_range_mps2 = 16.0 * 9.80665;  // ±16 g, 16-bit
};

struct PlantState {
  double z_m = 0.0;
  double vz_mps = 0.0;
  double thrust_n = 0.0;       // actual, after motor lag
  double accel_bias_mps2 = 0.0;
  bool on_ground = true;
  bool initialised = false;
  sim::RngState rng;
};

struct AccelReading {
  int32_t counts;          // signed 16-bit range
  double scale_mps2;       // m/s² per count
  double specific_force_mps2;  // truth, for tests
};

// Advances the plant by dt with the commanded thrust; returns the accelerometer reading of
// the specific force (along body z, up) at the end of the step.
AccelReading StepPlant(const PlantParams& p, double dt_s, double thrust_cmd_n, uint64_t seed,
                       PlantState* s);

struct AltimeterParams {
  double white_sigma_m = 0.08;      // 1 Pa RMS baro noise
  double drift_sigma_m = 0.3;       // Gauss–Markov drift, steady-state σ
  double drift_tau_s = 300.0;
  double resolution_m = 0.001;      // output LSB
};

struct AltimeterState {
  double drift_m = 0.0;
  bool initialised = false;
  sim::RngState rng;
};

// One altimeter sample of the true height; returns millimetre counts.
int32_t SampleAltimeter(const AltimeterParams& p, double dt_s, double z_true_m, uint64_t seed,
                        AltimeterState* s);

// ---- stack ----------------------------------------------------------------------------------

struct EstimatorParams {
  double gravity_mps2 = 9.80665;
  double accel_noise_density = 4.0e-3;  // m/s²/√Hz
  double accel_bias_walk = 6.0e-3;      // m/s³/√Hz
  double altimeter_sigma_m = 0.1;
  double gate_chi2 = 9.0;               // 1-dof, 3σ
  int32_t init_samples = 500;           // accelerometer samples averaged at rest
};

// Linear Kalman filter over x = [z, vz, accel bias]; propagation at the accelerometer rate.
struct EstimatorState {
  std::array<double, 3> x = {0, 0, 0};
  std::array<double, 9> P = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.04};
  double accel_sum = 0.0;
  int32_t init_count = 0;
  bool initialised = false;
  int64_t rejected = 0;
  int64_t accepted = 0;
  double last_nis = 0.0;
};

void PropagateEstimator(const EstimatorParams& p, double dt_s, double specific_force_mps2,
                        EstimatorState* s);
// Returns true if the measurement passed the chi-square gate and was fused.
bool UpdateAltimeter(const EstimatorParams& p, double z_meas_m, EstimatorState* s);

struct ControllerParams {
  double mass_kg = 1.6;
  double gravity_mps2 = 9.80665;
  double kp = 6.0;          // 1/s²
  double kd = 4.0;          // 1/s
  double ki = 1.5;          // 1/s³
  double i_limit_mps2 = 2.0;
  double max_thrust_n = 40.0;
};

struct ControllerState {
  double integral_mps2 = 0.0;
};

// Collective thrust for the reference (z_ref, vz_ref) and the estimate; anti-windup holds the
// integrator while the output saturates.
double ControlThrust(const ControllerParams& p, double dt_s, double z_ref_m, double vz_ref_mps,
                     double z_m, double vz_mps, ControllerState* s);

// The sortie sequencer: wait on ground, climb, hover, descend, touch down, repeat.
enum class Phase : int32_t { kGround = 0, kClimb = 1, kHover = 2, kDescend = 3, kDone = 4 };

struct SequencerParams {
  int32_t sorties = 3;
  double ground_wait_s = 3.0;
  double hover_altitude_m = 2.0;
  double hover_s = 5.0;
  double climb_mps = 0.8;
  double descend_mps = 0.4;
  double touchdown_margin_m = 0.3;  // reference this far below the estimate ...
  double touchdown_speed_mps = 0.1;  // ... while the estimate is this still ...
  double touchdown_time_s = 1.0;     // ... for this long means we are on the ground
};

struct SequencerState {
  Phase phase = Phase::kGround;
  int32_t sortie = 0;         // sorties completed
  double phase_time_s = 0.0;
  double still_time_s = 0.0;
  double z_ref_m = 0.0;
  double vz_ref_mps = 0.0;
  bool motors_on = false;
};

// Advances the sequencer; `failsafe` forces a descent from any airborne phase.
void StepSequencer(const SequencerParams& p, double dt_s, double z_est_m, double vz_est_mps,
                   bool failsafe, SequencerState* s);

}  // namespace roost::hover1d
