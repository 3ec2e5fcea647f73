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
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "modules/calibration/core/imu_preintegration.h"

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
  // The IMU's scale factors, reported (the estimator does not take them yet).
  Eigen::Vector3d s_a = Eigen::Vector3d::Zero(), s_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_s_a = Eigen::Vector3d::Zero(), sigma_s_g = Eigen::Vector3d::Zero();
  double rms_tilt_correction_rad = 0;  // of the windows' start attitudes
  double b_p_m = 0, sigma_b_p_m = 0;
  std::array<bool, 3> p_IG_observable{}, p_IP_observable{};
  int32_t windows = 0, gps_used = 0, baro_used = 0;
  double rms_vel_mps = 0, rms_baro_m = 0;
  Eigen::Vector3d rms_rate_radps = Eigen::Vector3d::Zero();  // how much the flight rotated, per axis
  double correlation_samples = 1;
  double solve_s = 0;
  std::vector<std::string> warnings;
};

LeverArmResult CalibrateLeverArms(const LeverArmInput& in);

}  // namespace roost::calibration
