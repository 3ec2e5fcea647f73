// GPS antenna lever arm p_IG and pressure-port offset p_IP from a calibration flight (issue 9,
// item 2, the GPS and barometer part), by batch least squares over the raw recorded IMU, GPS
// velocity and pressure (Ceres, autodiff). Models, paper Eq. 2b and 2c:
//   v_gps(t) = v_WI(t) + C(q_WI(t)) (ω_I(t) × p_IG)            (W, m/s)
//   h_press(t) = e_z^T (p_WI(t) + C(q_WI(t)) p_IP) + b_p        (m, ISA pressure height)
//
// Trajectory representation: IMU pre-integration over short windows (default 6 s). The flight is
// cut into windows; each window has its own unknown start velocity v_w and start height z_w,
// and its start attitude C_w is the logged estimator attitude corrected by its own small tilt
// δθ_x, δθ_y (the logged tilt is off by ≈ 0.3°, which drifts the increments by g δθ Δt, as much
// as the GPS noise over a window). Inside the window the
// velocity, position and rotation relative to the start come from integrating the recorded
// gyro and accelerometer samples (bias-corrected, with the bias Jacobians kept so corrections δb_a
// and δb_g are estimated jointly). Why this and not the smoothed estimator poses: the
// logged velocity already fused GPS with an assumed lever arm, so it would return the assumption;
// the IMU increments do not depend on it. Why short windows and not one spline: the increments'
// errors (attitude, bias) grow with the window, and fresh unknowns per window keep them bounded
// without a continuous-time model. What the windows cannot separate:
//   - p_IP's z component is a height offset inside every window, the same as z_w (and b_p), so
//     it is held at its nominal value and reported as not observable;
//   - p_IG and p_IP's horizontal components need rotation (yaw rate for p_IG x/y, roll and pitch
//     rates for p_IG z, tilt for p_IP x/y). Every parameter whose 1σ exceeds its limit comes back
//     with a warning naming it; the caller keeps the nominal value for it.
// The baro bias b_p is the mean difference between the pressure height and the GPS height of the
// port. It drifts with the weather, so it is reported, never written: the estimator re-aligns it
// at every initialisation (paper §III-A).
// Uncertainty: ceres::Covariance scaled by the residual variance times the residuals' integrated
// autocorrelation time, as for the magnetometer.
// Given magnetometer samples and a first magnetometer solve (LeverArmInput::mag, mag_init), the
// batch is GPS-inertial-magnetic: the magnetometer's model (paper Eq. 2d, mag_calibration.h) is
// fitted on the windows' attitude, each window's start attitude gets a heading correction too,
// and the magnetometer's σ is also measured by a delete-a-group jackknife.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/rotation.h>

#include "modules/calibration/core/imu_preintegration.h"
#include "modules/calibration/core/mag_calibration.h"

namespace roost::calibration {

struct GpsSampleW {
  int64_t t_ns = 0;  // validity time (not arrival)
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  double h_W_m = 0;  // antenna height above the site origin
};

struct BaroHeightSample {
  int64_t t_ns = 0;
  double h_m = 0;  // ISA pressure height
};

struct AttitudeSample {
  int64_t t_ns = 0;
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
};

// One span of flight: the caller cuts the log into airborne spans; windows never cross a span.
struct LeverArmInput {
  std::vector<ImuSampleSi> imu;          // time-ordered, 1 kHz
  std::vector<GpsSampleW> gps;           // time-ordered
  std::vector<BaroHeightSample> baro;    // time-ordered
  std::vector<AttitudeSample> attitude;  // time-ordered (the estimator's, 20 Hz)
  std::vector<std::pair<int64_t, int64_t>> spans_ns;  // airborne [begin, end)
  Eigen::Vector3d b_g_radps = Eigen::Vector3d::Zero();  // the estimator's biases at the time
  Eigen::Vector3d b_a_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_IP_nominal_m = Eigen::Vector3d::Zero();  // its z is kept
  Eigen::Vector3d p_IG_nominal_m = Eigen::Vector3d::Zero();  // the caller's fallback, unused here
  double gravity_mps2 = 9.80665;
  // The IMU's scale factors (a reading (1 + s) times the truth per axis; ±1 % before calibration,
  // facts.md) solved with the lever arms: in the spins (3.5 rad/s) a 0.6 % gyro error turns a
  // window's increments by degrees. false: held at 0.
  bool solve_imu_scale = true;
  double prior_sigma_scale = 0.01;
  double window_s = 6.0;
  double gps_vel_sigma_mps = 0.1;  // for the robust loss scale only
  double baro_sigma_m = 0.1;
  double accel_bias_walk = 6.0e-3;  // m/s³/√Hz, the IMU's bias random walks (facts.md)
  double gyro_bias_walk = 3.88e-5;  // rad/s²/√Hz
  double max_sigma_p_IG_m = 0.01;   // 1σ above this: not observable (a taped lever arm is this good)
  // The port's horizontal offset is accepted only far below the 1 cm limit: over 8 seeds of the
  // calibration flight its errors ran 1.5× its reported 1σ (≈ 1 cm: errors −15 to +24 mm), so
  // at 1σ ≈ 1 cm it would be written worse than a measured nominal.
  double max_sigma_p_IP_m = 0.004;
  // A scale factor is written only when the flight saw it to a quarter of its tolerance (1σ ≤
  // 0.25 %); otherwise the prior's 0 is kept. On the calibration flight the gyro's are seen to
  // 0.01-0.1 % (errors ≤ 0.26 % on 17 flights, against truths of up to 1 %); the accelerometer's
  // only to 0.3-0.7 %, with errors up to 1.5 % (written, one would have doubled a 0.6 % error).
  double max_sigma_scale = 0.0025;
  // The magnetometer in the same batch (GPS-inertial-magnetic), when both are given: its samples
  // (time-ordered, t_ns; the attitude in them unused) and a first solve on the estimator's
  // attitude (CalibrateMagnetometer), the starting point. Each window's start attitude then also
  // gets a heading correction, and the magnetometer model of mag_calibration.h is fitted on the
  // windows' pre-integrated attitude instead of the logged one. Why: with its magnetometer off,
  // the filter's heading runs 10-22° off in the spins (a gyro z scale error of 0.9 % at
  // 3.5 rad/s) and its tilt 0.5° off in the dashes, and those errors were the whole of the
  // magnetometer's orientation error (0.4-1.1°; 0.01° on the simulator's true attitude). In the
  // spins the heading comes from the magnetometer, which also makes the gyro's z scale seen.
  std::vector<MagSampleWithAttitude> mag;
  const MagCalibrationResult* mag_init = nullptr;
  double mag_sigma_ut = 0.15;              // first pass only: then the residuals' RMS and correlation
  double prior_sigma_heading_rad = 0.5;    // a window's heading correction (keeps a window without either regular)
  double max_sigma_mag_rot_rad = 0.026;    // as CalibrateMagnetometer's limits
  double max_sigma_mag_ut = 1.5;
  int jackknife_groups = 8;
  int jackknife_iterations = 2;  // each from the whole solve's estimate: the problem is nearly linear there  // with the magnetometer: the σ's second estimate (0: the covariance's only)
};

struct LeverArmResult {
  bool ok = false;
  std::string error;
  Eigen::Vector3d p_IG_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_p_IG_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_IP_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_p_IP_m = Eigen::Vector3d::Zero();  // z: 0, held at nominal
  Eigen::Vector3d b_a_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_g_radps = Eigen::Vector3d::Zero();
  // The IMU's scale factors (the estimator's calibration.accel_scale, gyro_scale).
  Eigen::Vector3d s_a = Eigen::Vector3d::Zero(), s_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_s_a = Eigen::Vector3d::Zero(), sigma_s_g = Eigen::Vector3d::Zero();
  double rms_tilt_correction_rad = 0;  // of the windows' start attitudes
  double rms_heading_correction_rad = 0;  // with the magnetometer: of their headings
  // The magnetometer solved with the windows (ok false when not asked for, or when it failed:
  // error says why; the caller keeps mag_init's then).
  MagCalibrationResult mag;
  int32_t mag_used = 0;
  // How far the magnetometer's samples lag their stamps on the IMU's time line (s), reported.
  double mag_delay_s = 0, sigma_mag_delay_s = 0;
  // With the magnetometer: the delete-a-group jackknife's 1σ (each reported σ of the magnetometer
  // and the IMU scale factors is the larger of it and the covariance's); for the lever arm,
  // reported only.
  Eigen::Vector3d jackknife_sigma_mag_rot_rad = Eigen::Vector3d::Zero(), jackknife_sigma_p_IG_m = Eigen::Vector3d::Zero();
  double b_p_m = 0, sigma_b_p_m = 0;
  std::array<bool, 3> p_IG_observable{}, p_IP_observable{};
  std::array<bool, 3> s_a_observable{}, s_g_observable{};  // to be written (max_sigma_scale)
  int32_t windows = 0, gps_used = 0, baro_used = 0;
  double rms_vel_mps = 0, rms_baro_m = 0;
  Eigen::Vector3d rms_rate_radps = Eigen::Vector3d::Zero();  // how much the flight rotated, per axis
  double correlation_samples = 1;
  double solve_s = 0;
  std::vector<std::string> warnings;
};

// Paper Eq. 2d with hard and soft iron (mag_calibration.h's model) on the window's attitude d
// seconds before the sample's stamp (the sensor's delay against the IMU's time line):
// m_M = S C(q_IM)^T (Exp(δθ) C_w ΔR Exp(JR δb_g + JR_sg δs_g) Exp(−ω d))^T m_W + h.
// Blocks: x_w (7: v_w, z_w, δθ), δb_g, δs_g (3 each), then the magnetometer's rot, m_W, h (3
// each), si (6) as MagResidual takes them, and d (1, s). Public for the derivative test.
struct MagFlightResidual {
  // R_WI: the window's pre-integrated attitude at the sample (the logged start attitude times
  // ΔR); JR, JR_sg: ΔR's right Jacobians in the gyro bias and scale corrections; omega_I: the
  // rate there (rad/s); m: the sample (µT); sigma: its weight (µT).
  MagFlightResidual(const Eigen::Matrix3d& R_WI, const Eigen::Matrix3d& JR, const Eigen::Matrix3d& JR_sg,
                    const Eigen::Vector3d& omega_I, const Eigen::Vector3d& m, double sigma)
      : R_IW_(R_WI.transpose()), JR_(JR), JR_sg_(JR_sg), omega_(omega_I), m_(m), w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* x_w, const T* db_g, const T* ds_g, const T* rot, const T* m_W, const T* h, const T* si,
                  const T* d, T* r) const {
    const T th_inv[3] = {-x_w[4], -x_w[5], -x_w[6]};
    T a[3];
    ceres::AngleAxisRotatePoint(th_inv, m_W, a);
    T b[3], phi[3];
    for (int i = 0; i < 3; ++i) {
      b[i] = T(R_IW_(i, 0)) * a[0] + T(R_IW_(i, 1)) * a[1] + T(R_IW_(i, 2)) * a[2];
      phi[i] = T(0);
      for (int j = 0; j < 3; ++j) phi[i] += T(JR_(i, j)) * db_g[j] + T(JR_sg_(i, j)) * ds_g[j];
    }
    // Exp(φ − ω d)^T b to first order (φ is a bias or scale correction over one window, ω d a
    // rotation over milliseconds: both small).
    for (int i = 0; i < 3; ++i) phi[i] -= T(omega_(i)) * d[0];
    const T m_I[3] = {b[0] - (phi[1] * b[2] - phi[2] * b[1]), b[1] - (phi[2] * b[0] - phi[0] * b[2]),
                      b[2] - (phi[0] * b[1] - phi[1] * b[0])};
    const T inv[3] = {-rot[0], -rot[1], -rot[2]};
    T m_M[3];
    ceres::AngleAxisRotatePoint(inv, m_I, m_M);
    const Eigen::Matrix<T, 3, 3> S = SoftIronMatrix(si);
    for (int i = 0; i < 3; ++i) {
      r[i] = (S(i, 0) * m_M[0] + S(i, 1) * m_M[1] + S(i, 2) * m_M[2] + h[i] - T(m_(i))) * T(w_);
    }
    return true;
  }
  Eigen::Matrix3d R_IW_, JR_, JR_sg_;
  Eigen::Vector3d omega_, m_;
  double w_;
};

LeverArmResult CalibrateLeverArms(const LeverArmInput& in);

}  // namespace roost::calibration
