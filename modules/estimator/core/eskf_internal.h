// What the filter's files share and the API does not show: the EKF update with its χ² gate,
// the covariance edits of resets, and the hooks between the delayed horizon, the aid sources
// and initialisation. The layout follows PX4 EKF2: propagation, each aid source
// (aid_sources/), initialisation and health in files of their own.
#pragma once

#include <cmath>

#include <Eigen/Cholesky>

#include "modules/estimator/core/eskf.h"
#include "modules/math/core/dmath.h"

namespace roost::estimator {

// Kinds of queued measurements (Pending::kind).
inline constexpr int kKindGps = 0, kKindBaro = 1, kKindMag = 2, kKindPad = 3, kKindFlow = 4;

// e^(−x) for the small x of one filter step (dt/τ ≈ 1e-5): the series to x³ differs from exp
// by under x⁴/24, far below double precision there.
inline double Decay(double x) {
  if (x >= 0.0 && x < 1e-4) return 1.0 - x * (1.0 - x * (0.5 - x * (1.0 / 6)));
  return dmath::Exp(-x);
}

inline Eigen::Vector3d GravityW(const EskfParams& p) { return {0.0, 0.0, -p.gravity_mps2}; }
inline bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }
inline SensorHealth& H(EskfState* s, Sensor k) { return s->health[static_cast<int>(k)]; }
inline const ImuMeas& RingAt(const EskfState& s, int i) {
  return s.ring[(s.ring_head + i) % kImuRing];
}
inline bool Running(const EskfState& s) {
  return s.status == Status::kOk || s.status == Status::kDegraded;
}
inline bool SustainedRejection(const EskfParams& p, const SensorHealth& h, int64_t t_ns) {
  return h.rejecting_since_ns >= 0 && t_ns - h.rejecting_since_ns >= p.reset_after_ns;
}

// ---- algebra and covariance edits (eskf_math.cc) ----------------------------------------------
Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi);
// Covariance after injecting a rotation correction: P ← G P G^T with G = I − ½[δ]× on the block.
void ResetRotationBlock(int idx, const Eigen::Vector3d& delta, Cov* P);
void ZeroCrossCovariance(int idx, int n, Cov* P);
void SetBlockVariance(int idx, int n, double var, Cov* P);
Eigen::Quaterniond FromRpy(const Eigen::Vector3d& rpy);
Eigen::Quaterniond RollPitchOnly(const Eigen::Quaterniond& q);
void ReportReset(EskfState* s, const Eigen::Vector3d& dp, const Eigen::Vector3d& dv, double dyaw,
                 double dbp);

// One EKF update; gating on the normalised innovation squared. Returns true if fused.
template <int M>
bool Fuse(const Eigen::Matrix<double, M, 1>& r, const Eigen::Matrix<double, M, kN>& Hm,
          const Eigen::Matrix<double, M, M>& R, double gate, SensorHealth* h, int64_t t_ns,
          EskfState* s) {
  const Eigen::Matrix<double, kN, M> PHt = s->P * Hm.transpose();
  const Eigen::Matrix<double, M, M> S = Hm * PHt + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) {
    ++h->invalid;
    return false;
  }
  const double nis = r.dot(llt.solve(r));
  h->last_nis = nis;
  if (!std::isfinite(nis)) {
    ++h->invalid;
    return false;
  }
  if (nis > gate) {
    ++h->rejected;
    if (h->rejecting_since_ns < 0) h->rejecting_since_ns = t_ns;
    return false;
  }
  const Eigen::Matrix<double, kN, M> K = llt.solve(PHt.transpose()).transpose();
  // An update may never take more variance from a state than it has: if rounding (or a badly
  // conditioned model) says otherwise, the update is refused instead of leaving P indefinite
  // (PX4 EKF2 does the same check).
  if (((K.array() * PHt.array()).rowwise().sum() > s->P.diagonal().array()).any()) {
    ++h->invalid;
    return false;
  }
  const ErrVec dx = K * r;
  s->P.noalias() -= K * PHt.transpose();
  s->P = 0.5 * (s->P + s->P.transpose()).eval();
  s->x = BoxPlus(s->x, dx);
  ResetRotationBlock(kTh, dx.segment<3>(kTh), &s->P);
  ResetRotationBlock(kPhi, dx.segment<3>(kPhi), &s->P);
  ++h->accepted;
  h->rejecting_since_ns = -1;
  return true;
}

// ---- propagation (propagation.cc) -------------------------------------------------------------
// Propagates the covariance over the IMU samples accumulated since the last propagation.
void FlushCovariance(const EskfParams& p, EskfState* s);

// ---- aid sources (aid_sources/*.cc): one queued measurement fused at the horizon ---------------
void FuseGps(const EskfParams& p, const Pending& m, EskfState* s);
void FuseBaro(const EskfParams& p, const Pending& m, EskfState* s);
void FuseMag(const EskfParams& p, const Pending& m, EskfState* s);
void FusePad(const EskfParams& p, const Pending& m, EskfState* s);
void FuseFlow(const EskfParams& p, const Pending& m, EskfState* s);
// Drag: fuses the mean of the IMU samples accumulated at the horizon (not queued: the samples
// are the horizon's own). Returns true if the state changed.
bool FuseDrag(const EskfParams& p, const Eigen::Vector3d& accel_mean_mps2,
              const Eigen::Vector3d& gyro_mean_radps, EskfState* s);
// The field in a level, yaw-free frame → the yaw that aligns it with m_W horizontally.
double YawFromMag(const Nominal& x, const Eigen::Quaterniond& q_rp,
                  const Eigen::Vector3d& mag_M_ut);
// Whether a field reading looks like the earth's field (magnitude and inclination).
bool MagConsistent(const EskfParams& p, const Nominal& x, const Eigen::Quaterniond& q_rp,
                   const Eigen::Vector3d& mag_M_ut);

// ---- initialisation (init.cc) -----------------------------------------------------------------
bool Stationary(const EskfParams& p, const Eigen::Vector3d& accel_mean,
                const Eigen::Vector3d& gyro_mean);
void RestartAveraging(int64_t t_ns, EskfState* s);
// The paper's initialisation from the averages; false if a required source is missing.
bool CompleteInit(const EskfParams& p, int64_t t_ns, EskfState* s);

// ---- the delayed horizon and the output predictor (eskf_horizon.cc) ----------------------------
void Repropagate(const EskfParams& p, EskfState* s);
void QueueMeasurement(const Pending& m, Sensor sensor, EskfState* s);
void QueueMeasurement(const Pending& m, SensorHealth* h, EskfState* s);

}  // namespace roost::estimator
