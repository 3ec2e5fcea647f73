// Magnetometer extrinsics from a calibration flight (issue 9, item 2, the magnetometer part):
// the orientation q_IM of the magnetometer in the IMU frame, the world field m_W, the hard iron
// h and the soft iron S (symmetric, within ±20 % of identity, its trace held at 3: its scale is
// the field's magnitude), by batch least squares over every recorded sample (Ceres, autodiff):
// S held at identity first, then free, then free again without the samples whose residual passes
// 5× the second solve's median:
//   m_M(t) = S C(q_IM)^T C(q_WI(t))^T m_W + h        (paper Eq. 2d with hard and soft iron)
// Trajectory representation: the estimator's attitude q_WI(t) as logged (20 Hz, interpolated by
// slerp to each 60 Hz sample). The flight must be flown with magnetometer fusion off, so that
// heading comes from the GPS-aided dynamics and tilt from gravity, not from the calibration being
// estimated (`roost sim --scenario calibration-flight` does so). Samples near the pad (its metal)
// are left out. Uncertainty from ceres::Covariance scaled by the residual variance times the
// residuals' integrated autocorrelation time (the attitude's errors are slow); a parameter
// whose 1σ exceeds its limit is reported as not observable with this motion.
// `roost calibrate extrinsics` starts the GPS-inertial-magnetic batch (lever_arm_calibration.h)
// from this solve and writes that batch's result: the logged attitude's errors (heading 10-22°
// off in the spins) left this one 0.4-1.1° off on drawn airframes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/rotation.h>

namespace roost::calibration {

struct MagSampleWithAttitude {
  int64_t t_ns = 0;  // the sample's time (the GPS-inertial-magnetic solve places it by the IMU)
  Eigen::Vector3d m_M_ut = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
};

// One sample's residual: rot = angle-axis of C(q_IM), m_W (µT), h (µT), s = soft iron
// (S00 S11 S22 S01 S02 S12). Public for the GradientChecker test.
struct MagResidual {
  MagResidual(const Eigen::Vector3d& m, const Eigen::Quaterniond& q);
  template <class T>
  bool operator()(const T* rot, const T* m_W, const T* h, const T* s, T* r) const;
  Eigen::Vector3d m_;
  Eigen::Matrix3d R_IW_;
};

template <class T>
Eigen::Matrix<T, 3, 3> SoftIronMatrix(const T* s) {
  Eigen::Matrix<T, 3, 3> S;
  S << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
  return S;
}

// The soft-iron scale is not observable apart from the field's magnitude (k S with m_W / k
// predicts the same samples): its trace is held at 3, firmly.
struct SoftIronTrace {
  template <class T>
  bool operator()(const T* s, T* r) const {
    r[0] = T(1e3) * (s[0] + s[1] + s[2] - T(3));
    return true;
  }
};

struct MagCalibrationResult {
  bool ok = false;
  std::string error;
  Eigen::Vector3d rpy_IM_rad = Eigen::Vector3d::Zero();  // z-y-x, as config/calibration/*.yaml
  Eigen::Vector3d m_W_ut = Eigen::Vector3d::Zero();
  Eigen::Vector3d hard_iron_ut = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rpy_rad = Eigen::Vector3d::Zero();  // 1σ of the small rotation about I's axes
  Eigen::Vector3d sigma_m_W_ut = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_hard_iron_ut = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 6, 1> sigma_soft_iron = Eigen::Matrix<double, 6, 1>::Zero();  // S00 S11 S22 S01 S02 S12
  int32_t rejected = 0;  // samples the second pass left out
  double rms_ut = 0;
  int32_t samples = 0;
  double correlation_samples = 1;  // integrated autocorrelation time of the residuals (σ scaled by its root)
  std::vector<std::string> warnings;  // parameters the motion leaves unobservable
};

template <class T>
bool MagResidual::operator()(const T* rot, const T* m_W, const T* h, const T* s, T* r) const {
  T m_I[3];
  for (int i = 0; i < 3; ++i) m_I[i] = T(R_IW_(i, 0)) * m_W[0] + T(R_IW_(i, 1)) * m_W[1] + T(R_IW_(i, 2)) * m_W[2];
  // C(q_IM)^T m_I: rotate by the inverse angle-axis.
  const T inv[3] = {-rot[0], -rot[1], -rot[2]};
  T m_M[3];
  ceres::AngleAxisRotatePoint(inv, m_I, m_M);
  const Eigen::Matrix<T, 3, 3> S = SoftIronMatrix(s);
  for (int i = 0; i < 3; ++i) r[i] = S(i, 0) * m_M[0] + S(i, 1) * m_M[1] + S(i, 2) * m_M[2] + h[i] - T(m_(i));
  return true;
}

// Fills the result's estimates from the solved blocks (rot, m_W, h, si as MagResidual takes them)
// and its warnings from its 1σ (already set): a parameter whose 1σ exceeds its limit.
void FinishMagResult(const double* rot, const double* m_W, const double* h, const double* si, double max_sigma_rot_rad,
                     double max_sigma_ut, MagCalibrationResult* res);

MagCalibrationResult CalibrateMagnetometer(const std::vector<MagSampleWithAttitude>& samples,
                                           double max_sigma_rot_rad = 0.026, double max_sigma_ut = 1.5);

}  // namespace roost::calibration
