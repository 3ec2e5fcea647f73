// Raw IMU pre-integration from the start of a window (Forster et al., "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", 2017; first order in the biases): the
// rotation, velocity and position increments in the start frame, with their Jacobians in the
// accelerometer and gyro bias corrections, so a batch solve corrects the biases without
// integrating again. Used by the lever-arm (GPS, baro) and camera-mount (tags) calibrations.
// Not in the paper, which takes both from CAD. Pure library: Eigen.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost::calibration {

// One raw IMU sample in SI units, in the IMU's axes: the average over the interval ending at t_ns.
struct ImuSampleSi {
  int64_t t_ns = 0;
  Eigen::Vector3d a_I_mps2 = Eigen::Vector3d::Zero();  // specific force
  Eigen::Vector3d omega_I_radps = Eigen::Vector3d::Zero();
};

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

inline Eigen::Quaterniond ExpQ(const Eigen::Vector3d& th) {
  const double a = th.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * th.x(), 0.5 * th.y(), 0.5 * th.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, th / a));
}

struct ImuPreintegration {
  Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();  // start frame → now
  Eigen::Vector3d dv = Eigen::Vector3d::Zero();      // ∫ ΔR a dt, in the start frame (m/s)
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();      // ∫∫ ΔR a dt², in the start frame (m)
  Eigen::Matrix3d Jv = Eigen::Matrix3d::Zero(), Jp = Eigen::Matrix3d::Zero();    // ∂/∂δb_a
  Eigen::Matrix3d JR = Eigen::Matrix3d::Zero();                                  // ∂Log(dR)/∂δb_g (right)
  Eigen::Matrix3d Jvg = Eigen::Matrix3d::Zero(), Jpg = Eigen::Matrix3d::Zero();  // ∂/∂δb_g
  // Scale-factor corrections (a sensor reading (1 + s) times the truth, per axis: the true value
  // is the reading times 1 − δs to first order), as the bias ones with diag(reading) as input.
  Eigen::Matrix3d Jv_sa = Eigen::Matrix3d::Zero(), Jp_sa = Eigen::Matrix3d::Zero();  // ∂/∂δs_a
  Eigen::Matrix3d JR_sg = Eigen::Matrix3d::Zero();                                   // ∂Log(dR)/∂δs_g
  Eigen::Matrix3d Jv_sg = Eigen::Matrix3d::Zero(), Jp_sg = Eigen::Matrix3d::Zero();  // ∂/∂δs_g

  // One sample's interval of dt, with the bias-corrected specific force a and rate w_I (the IMU's
  // average over the interval), the rotation taken at the interval's middle.
  void Step(const Eigen::Vector3d& a, const Eigen::Vector3d& w_I, double dt) {
    const Eigen::Matrix3d Rm = dR * ExpQ(0.5 * w_I * dt).toRotationMatrix();
    const Eigen::Matrix3d dRa = Rm * Skew(a) * JR;
    const Eigen::Matrix3d Rma = Rm * a.asDiagonal(), dRa_s = Rm * Skew(a) * JR_sg;
    dp += dv * dt + 0.5 * Rm * a * dt * dt;
    Jp += Jv * dt - 0.5 * Rm * dt * dt;
    Jpg += Jvg * dt - 0.5 * dRa * dt * dt;
    Jp_sa += Jv_sa * dt - 0.5 * Rma * dt * dt;
    Jp_sg += Jv_sg * dt - 0.5 * dRa_s * dt * dt;
    dv += Rm * a * dt;
    Jv -= Rm * dt;
    Jvg -= dRa * dt;
    Jv_sa -= Rma * dt;
    Jv_sg -= dRa_s * dt;
    const Eigen::Matrix3d step = ExpQ(w_I * dt).toRotationMatrix();
    JR = step.transpose() * JR - Eigen::Matrix3d::Identity() * dt;
    JR_sg = step.transpose() * JR_sg - Eigen::Matrix3d(w_I.asDiagonal()) * dt;
    dR = dR * step;
  }
};

// A bias's random walk between two windows, as a residual: b1 − b0 in units of the walk's σ
// over the time between them (Ceres functor, plain or autodiff scalars).
struct BiasWalkResidual {
  explicit BiasWalkResidual(double sigma) : w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* b0, const T* b1, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (b1[i] - b0[i]) * T(w_);
    return true;
  }
  double w_;
};

}  // namespace roost::calibration
