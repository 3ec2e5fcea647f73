// Magnetometer aiding: the full 3-D field with sensor orientation and world field (Eq. 2d); the
// disturbance checks and the pad's exclusion radius; yaw from the field at initialisation.
#include "modules/estimator/core/eskf_internal.h"

#include <cmath>
#include <limits>

#include "modules/math/core/rotation.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// The field in a level, yaw-free frame → the yaw that aligns it with m_W horizontally.
double YawFromMag(const Nominal& x, const Quaterniond& q_rp, const Vector3d& mag_M_ut) {
  const Vector3d m_level = q_rp * (x.q_IM * mag_M_ut);
  return dmath::Atan2(x.m_W_ut.y(), x.m_W_ut.x()) - dmath::Atan2(m_level.y(), m_level.x());
}

// Whether a field reading looks like the earth's field (magnitude and inclination), given the
// vehicle's current roll and pitch.
// The reference is the calibrated field, not the estimated m_W: a state corrupted by one
// disturbed sample must not become the yardstick for the next.
bool MagConsistent(const EskfParams& p, const Nominal& x, const Quaterniond& q_rp,
                   const Vector3d& mag_M_ut) {
  const Vector3d& m_ref = p.calibration.m_W_ut;
  const double expected = m_ref.norm();
  if (expected <= 0.0) return false;
  if (std::abs(mag_M_ut.norm() - expected) > p.mag_magnitude_tolerance * expected) return false;
  const Vector3d m_level = q_rp * (x.q_IM * mag_M_ut);
  const double incl = dmath::Atan2(-m_level.z(), m_level.head<2>().norm());
  const double incl_w = dmath::Atan2(-m_ref.z(), m_ref.head<2>().norm());
  return std::abs(incl - incl_w) <= p.mag_inclination_tolerance_rad;
}

void FuseMag(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kMag);
  if ((s->x.p_WI_m - p.mag_pad_W_m).norm() < p.mag_pad_exclusion_m) {
    ++h.excluded;
    return;
  }
  const Quaterniond q_rp = RollPitchOnly(s->x.q_WI);
  if (!MagConsistent(p, s->x, q_rp, m.a)) {
    // A disturbed field (the metal pad, a motor): never fused, never a reason to reset yaw.
    ++h.rejected;
    h.last_nis = std::numeric_limits<double>::infinity();
    if (h.rejecting_since_ns < 0) h.rejecting_since_ns = m.t_ns;
    return;
  }
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * (p.mag_sigma_ut * p.mag_sigma_ut);
  if (!Fuse<3>(Vector3d(m.a - PredictMag(s->x)), JacobianMag(s->x), R, p.gate_mag, &h, m.t_ns,
               s) &&
      SustainedRejection(p, h, m.t_ns)) {
    // The field looks like the earth's but disagrees with the state: heading and world field
    // are reset together (the field state may have absorbed a disturbance), from the
    // calibrated field.
    const double yaw_old = Yaw(s->x.q_WI);
    s->x.m_W_ut = p.calibration.m_W_ut;
    SetBlockVariance(kMw, 3, p.init_sigma_m_W_ut * p.init_sigma_m_W_ut, &s->P);
    const double yaw_new = YawFromMag(s->x, q_rp, m.a);
    s->x.q_WI = dmath::QuatYaw(yaw_new) * q_rp;
    s->x.q_WI.normalize();
    ZeroCrossCovariance(kTh, 3, &s->P);
    s->P(kTh + 2, kTh + 2) = p.init_sigma_yaw_rad * p.init_sigma_yaw_rad;
    // The wind was learnt in the wrong heading's frame (drag is measured in the body): it is
    // learnt again (run 939 kept 2.6 m/s of wind error through a 59 s GPS outage after one).
    ZeroCrossCovariance(kW, 2, &s->P);
    SetBlockVariance(kW, 2, p.init_sigma_wind_mps * p.init_sigma_wind_mps, &s->P);
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, Vector3d::Zero(), Vector3d::Zero(),
                std::remainder(yaw_new - yaw_old, 2 * M_PI), 0.0);
  }
}

Vector3d PredictMag(const Nominal& x) { return x.q_IM.conjugate() * (x.q_WI.conjugate() * x.m_W_ut); }

Eigen::Matrix<double, 3, kN> JacobianMag(const Nominal& x) {
  Eigen::Matrix<double, 3, kN> Hm = Eigen::Matrix<double, 3, kN>::Zero();
  const Matrix3d R = x.q_WI.toRotationMatrix();
  const Matrix3d Rim = x.q_IM.toRotationMatrix();
  const Vector3d m_I = R.transpose() * x.m_W_ut;
  const Vector3d m_M = Rim.transpose() * m_I;
  Hm.block<3, 3>(0, kTh) = Rim.transpose() * Skew(m_I);
  Hm.block<3, 3>(0, kPhi) = Skew(m_M);
  Hm.block<3, 3>(0, kMw) = Rim.transpose() * R.transpose();
  return Hm;
}

void AddMag(const EskfParams& p, const MagMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kMag);
  if (!Finite(m.field_M_ut) || m.field_M_ut.norm() > 5000.0) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  // S is validated invertible at load (CheckEskfParams); its inverse is cheap at 60 Hz.
  const Vector3d field = p.calibration.soft_iron_M.inverse() * (m.field_M_ut - p.calibration.hard_iron_M_ut);
  if (s->status == Status::kInitialising) {
    s->init_mag_sum += field;
    ++s->init_mag_n;
    return;
  }
  if (Running(*s)) QueueMeasurement({kKindMag, m.t_ns, field, Vector3d::Zero()}, Sensor::kMag, s);
}
}  // namespace roost::estimator
