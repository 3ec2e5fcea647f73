// Magnetometer extrinsics from a calibration flight (issue 9, item 2, the magnetometer part):
// the orientation q_IM of the magnetometer in the IMU frame, the world field m_W and the hard iron
// h, by batch least squares over every recorded sample (Ceres, autodiff):
//   m_M(t) = C(q_IM)^T C(q_WI(t))^T m_W + h        (paper Eq. 2d with the hard iron)
// Trajectory representation: the estimator's attitude q_WI(t) as logged (20 Hz, interpolated by
// slerp to each 60 Hz sample). The flight must be flown with magnetometer fusion off, so that
// heading comes from the GPS-aided dynamics and tilt from gravity, not from the calibration being
// estimated (`roost sim --scenario calibration-flight` does so). Samples near the pad (its metal)
// are left out. Uncertainty from ceres::Covariance scaled by the residual variance times the
// residuals' integrated autocorrelation time (the attitude's errors are slow); a parameter
// whose 1σ exceeds its limit is reported as not observable with this motion.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::calibration {

struct MagSampleWithAttitude {
  Eigen::Vector3d m_M_ut = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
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
  double rms_ut = 0;
  int32_t samples = 0;
  double correlation_samples = 1;  // integrated autocorrelation time of the residuals (σ scaled by its root)
  std::vector<std::string> warnings;  // parameters the motion leaves unobservable
};

MagCalibrationResult CalibrateMagnetometer(const std::vector<MagSampleWithAttitude>& samples,
                                           double max_sigma_rot_rad = 0.026, double max_sigma_ut = 1.5);

}  // namespace roost::calibration
