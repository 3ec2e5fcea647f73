// Sensor models of the simulated world, emitting what the hardware emits: integer counts plus
// scale at the sensor's own rate (DESIGN.md §6; noise numbers from facts.md). Each model keeps its
// own seeded RNG state so it can be snapshotted and replayed.
//
// Noise conventions (RotorS, Kalibr): a white-noise density σ_n (unit/√Hz) gives a per-sample σ of
// σ_n/√Δt; a bias is first-order Gauss–Markov with correlation time τ and driving density σ_b, so
// over a step b ← φ b + σ_d w, φ = e^(−Δt/τ), σ_d = σ_b √(τ/2 (1 − φ²)); biases start at a
// turn-on value drawn once per power-up.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "modules/sim/core/random.h"

namespace roost::sim {

// ---- IMU (1 kHz) --------------------------------------------------------------------------------

struct ImuParams {
  double gyro_noise_density = 3.39e-4;   // rad/s/√Hz
  double gyro_bias_walk = 3.88e-5;       // rad/s²/√Hz
  double gyro_bias_tau_s = 1000.0;
  double gyro_turn_on_sigma = 0.0087;    // rad/s
  double accel_noise_density = 4.0e-3;   // m/s²/√Hz
  double accel_bias_walk = 6.0e-3;       // m/s³/√Hz
  double accel_bias_tau_s = 300.0;
  double accel_turn_on_sigma = 0.196;    // m/s²
  double gyro_range_radps = 34.906585;   // ±2000 deg/s
  double accel_range_mps2 = 156.9064;    // ±16 g
  int32_t bits = 16;
  // This airframe's IMU against its nominal mounting (drawn by modules/sim/airframe.h; zero:
  // ideal): per-axis scale errors and the IMU axes' rotation from the body, z-y-x.
  Eigen::Vector3d gyro_scale_error = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_scale_error = Eigen::Vector3d::Zero();
  Eigen::Vector3d misalignment_rpy_rad = Eigen::Vector3d::Zero();
};

struct ImuState {
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  bool initialised = false;
  RngState rng;
};

struct ImuCounts {
  std::array<int32_t, 3> accel{};
  std::array<int32_t, 3> gyro{};
  double accel_scale = 0.0;  // m/s² per count
  double gyro_scale = 0.0;   // rad/s per count
};

// What SampleImu derives from its parameters and the sample interval: computed once by a caller
// that samples at a fixed rate (the trigonometry and exponentials cost more than the sample).
struct ImuConstants {
  double dt_s = 0.0;
  double gyro_bias_phi = 1.0, gyro_bias_sd = 0.0;    // the biases' Gauss-Markov step
  double accel_bias_phi = 1.0, accel_bias_sd = 0.0;
  double gyro_noise_sd = 0.0, accel_noise_sd = 0.0;  // per sample
  bool mounted = false;                              // axes or scale factors not ideal
  Eigen::Matrix3d R_BI = Eigen::Matrix3d::Identity();
};
ImuConstants ImuConstantsFor(const ImuParams& p, double dt_s);

// One sample of the true specific force and angular rate (IMU frame = B here).
ImuCounts SampleImu(const ImuParams& p, const ImuConstants& k, const Eigen::Vector3d& specific_force_B,
                    const Eigen::Vector3d& omega_B, uint64_t seed, ImuState* s);
inline ImuCounts SampleImu(const ImuParams& p, double dt_s, const Eigen::Vector3d& specific_force_B,
                           const Eigen::Vector3d& omega_B, uint64_t seed, ImuState* s) {
  return SampleImu(p, ImuConstantsFor(p, dt_s), specific_force_B, omega_B, seed, s);
}

// ---- Barometer (20 Hz) --------------------------------------------------------------------------

struct BaroParams {
  double ground_pressure_pa = 101325.0;  // at the site's altitude_m
  double site_altitude_m = 0.0;          // WGS84-ish height of the launch site
  double white_sigma_pa = 1.0;           // PX4 SITL: 1 Pa RMS
  double drift_sigma_pa = 8.0;           // slow weather / thermal drift, steady-state σ
  double drift_tau_s = 600.0;
  double scale_pa = 0.01;                // output LSB
  // Static port in B (the estimator's p_ip): the sensor measures the pressure at this point.
  Eigen::Vector3d port_B_m{0.03, 0.05, 0.04};
};

struct BaroState {
  double drift_pa = 0.0;
  bool initialised = false;
  RngState rng;
};

// ISA troposphere: pressure at geometric height h above mean sea level.
double StandardPressure(double h_m);

// The rotation of z-y-x Euler angles (roll, pitch, yaw about x, y, z): the mounting errors of the
// sensors and the camera.
Eigen::Matrix3d RotationZYX(const Eigen::Vector3d& rpy_rad);
int32_t SampleBaro(const BaroParams& p, double dt_s, double height_above_site_m, uint64_t seed,
                   BaroState* s);

// ---- Magnetometer (60 Hz) -----------------------------------------------------------------------

struct MagParams {
  Eigen::Vector3d field_W_t{0.8e-6, 21.5e-6, -42.8e-6};  // ENU: E, N, U (central Europe)
  Eigen::Vector3d hard_iron_t{3e-6, -2e-6, 1e-6};
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
  Eigen::Vector3d misalignment_rpy_rad{0.01, -0.005, 0.02};
  double noise_sigma_t = 0.08e-6;        // 0.8 mG per axis
  double scale_t = 0.15e-6;              // output LSB
  // Metal charging pad: a disturbance decaying with the cube of the distance from the pad.
  Eigen::Vector3d pad_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d pad_disturbance_t{8e-6, -5e-6, 15e-6};  // at pad_reference_m
  double pad_reference_m = 0.3;
};

struct MagState {
  bool initialised = false;
  RngState rng;
};

Eigen::Vector3d MagFieldAt(const MagParams& p, const Eigen::Vector3d& p_W_m);
std::array<int32_t, 3> SampleMag(const MagParams& p, const Eigen::Quaterniond& q_WB,
                                 const Eigen::Vector3d& p_W_m, uint64_t seed, MagState* s);

// ---- GPS (20 Hz, with latency) ------------------------------------------------------------------

struct GpsParams {
  double origin_lat_deg = 47.3769;   // site (landing station) position
  double origin_lon_deg = 8.5417;
  double origin_alt_m = 408.0;       // WGS84 ellipsoidal height
  double gm_sigma_h_m = 0.8;         // Gauss–Markov horizontal, steady-state σ
  double gm_sigma_v_m = 1.5;
  double gm_tau_s = 60.0;
  double white_sigma_h_m = 0.2;
  double white_sigma_v_m = 0.3;
  double vel_sigma_mps = 0.1;
  int64_t latency_ns = 120'000'000;  // PX4 SITL
  uint32_t satellites = 12;
  // Antenna phase centre in B (the estimator's p_ig): the receiver measures this point, not the CoM.
  Eigen::Vector3d antenna_B_m{0.04, -0.03, 0.18};
};

struct GpsFixOut {
  int64_t fix_t_ns = 0;
  int32_t lat_e7 = 0, lon_e7 = 0, alt_mm = 0;
  std::array<int32_t, 3> vel_ned_mm_s{};
  uint32_t h_acc_mm = 0, v_acc_mm = 0, s_acc_mm_s = 0;
  uint32_t fix_type = 3;
  uint32_t satellites = 0;
};

struct GpsState {
  Eigen::Vector3d gm_error_m = Eigen::Vector3d::Zero();  // ENU
  bool initialised = false;
  RngState rng;
  // Fixes computed but not yet delivered (latency). A small ring: latency / period + 1.
  std::array<GpsFixOut, 16> pending{};
  int32_t head = 0, count = 0;
};

// Measures the true position/velocity at t_ns (20 Hz) and queues the fix.
void MeasureGps(const GpsParams& p, double dt_s, int64_t t_ns, const Eigen::Vector3d& p_W_m,
                const Eigen::Vector3d& v_W_mps, bool outage, uint64_t seed, GpsState* s);
// Pops the next fix due at or before now_ns (validity time + latency); false if none.
bool DeliverGps(const GpsParams& p, int64_t now_ns, GpsState* s, GpsFixOut* out);

// ENU metres of the site frame → WGS84 (for tests and the truth channel).
void EnuToGeodetic(const GpsParams& p, const Eigen::Vector3d& enu_m, double* lat_deg,
                   double* lon_deg, double* alt_m);

}  // namespace roost::sim
