#include "modules/estimator/core/eskf.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roost::estimator {
namespace {

// e^(−x) for the small x of one filter step (dt/τ ≈ 1e-5): the series to x³ differs from exp
// by under x⁴/24, far below double precision there.
double Decay(double x) {
  if (x >= 0.0 && x < 1e-4) return 1.0 - x * (1.0 - x * (0.5 - x * (1.0 / 6)));
  return std::exp(-x);
}

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr int kKindGps = 0, kKindBaro = 1, kKindMag = 2, kKindPad = 3;

Vector3d GravityW(const EskfParams& p) { return {0.0, 0.0, -p.gravity_mps2}; }

Matrix3d RightJacobian(const Vector3d& phi) {
  const double a = phi.norm();
  const Matrix3d K = Skew(phi);
  if (a < 1e-6) return Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  return Matrix3d::Identity() - (1.0 - std::cos(a)) / (a * a) * K +
         (a - std::sin(a)) / (a * a * a) * K * K;
}

bool Finite(const Vector3d& v) { return v.allFinite(); }

SensorHealth& H(EskfState* s, Sensor k) { return s->health[static_cast<int>(k)]; }

// Covariance after injecting a rotation correction: P ← G P G^T with G = I − ½[δ]× on the block.
void ResetRotationBlock(int idx, const Vector3d& delta, Cov* P) {
  const Matrix3d G = Matrix3d::Identity() - 0.5 * Skew(delta);
  P->middleRows<3>(idx) = G * P->middleRows<3>(idx);
  P->middleCols<3>(idx) = P->middleCols<3>(idx) * G.transpose();
}

void ZeroCrossCovariance(int idx, int n, Cov* P) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;  // no heap
  const Small block = P->block(idx, idx, n, n);
  P->middleRows(idx, n).setZero();
  P->middleCols(idx, n).setZero();
  P->block(idx, idx, n, n) = block;
}

Quaterniond FromRpy(const Vector3d& rpy) {
  return Quaterniond(Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
                     Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()));
}

// The field in a level, yaw-free frame → the yaw that aligns it with m_W horizontally.
double YawFromMag(const Nominal& x, const Quaterniond& q_rp, const Vector3d& mag_M_ut) {
  const Vector3d m_level = q_rp * (x.q_IM * mag_M_ut);
  return std::atan2(x.m_W_ut.y(), x.m_W_ut.x()) - std::atan2(m_level.y(), m_level.x());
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
  const double incl = std::atan2(-m_level.z(), m_level.head<2>().norm());
  const double incl_w = std::atan2(-m_ref.z(), m_ref.head<2>().norm());
  return std::abs(incl - incl_w) <= p.mag_inclination_tolerance_rad;
}

Quaterniond RollPitchOnly(const Quaterniond& q) {
  return Quaterniond(Eigen::AngleAxisd(-Yaw(q), Vector3d::UnitZ())) * q;
}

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

bool SustainedRejection(const EskfParams& p, const SensorHealth& h, int64_t t_ns) {
  return h.rejecting_since_ns >= 0 && t_ns - h.rejecting_since_ns >= p.reset_after_ns;
}

void ReportReset(EskfState* s, const Vector3d& dp, const Vector3d& dv, double dyaw, double dbp) {
  ++s->reset.counter;
  s->reset.dp_W_m = dp;
  s->reset.dv_W_mps = dv;
  s->reset.dyaw_rad = dyaw;
  s->reset.db_p_m = dbp;
}

void SetBlockVariance(int idx, int n, double var, Cov* P) {
  ZeroCrossCovariance(idx, n, P);
  for (int i = 0; i < n; ++i) (*P)(idx + i, idx + i) = var;
}

void FuseGps(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& hp = H(s, Sensor::kGpsPos);
  const Vector3d rp = m.a - PredictGpsPos(s->x);
  const Eigen::Matrix3d Rp = Eigen::Vector3d(p.gps_pos_sigma_h_m * p.gps_pos_sigma_h_m,
                                             p.gps_pos_sigma_h_m * p.gps_pos_sigma_h_m,
                                             p.gps_pos_sigma_v_m * p.gps_pos_sigma_v_m)
                                 .asDiagonal();
  if (!Fuse<3>(rp, JacobianGpsPos(s->x), Rp, p.gate_gps_pos, &hp, m.t_ns, s) &&
      SustainedRejection(p, hp, m.t_ns)) {
    // The receiver and the filter disagree for too long: believe the receiver.
    const Vector3d p_old = s->x.p_WI_m;
    s->x.b_gps_W_m.setZero();
    s->x.p_WI_m = m.a - s->x.q_WI * s->x.p_IG_m;
    ZeroCrossCovariance(kP, 3, &s->P);
    ZeroCrossCovariance(kBgps, 3, &s->P);
    const Vector3d gm(p.gps_bias_sigma_h_m, p.gps_bias_sigma_h_m, p.gps_bias_sigma_v_m);
    const Vector3d w(p.gps_pos_sigma_h_m, p.gps_pos_sigma_h_m, p.gps_pos_sigma_v_m);
    for (int i = 0; i < 3; ++i) {
      s->P(kP + i, kP + i) = gm[i] * gm[i] + w[i] * w[i];
      s->P(kBgps + i, kBgps + i) = gm[i] * gm[i];
      s->P(kP + i, kBgps + i) = s->P(kBgps + i, kP + i) = -gm[i] * gm[i];
    }
    ++hp.resets;
    hp.rejecting_since_ns = -1;
    ReportReset(s, s->x.p_WI_m - p_old, Vector3d::Zero(), 0.0, 0.0);
  }
  SensorHealth& hv = H(s, Sensor::kGpsVel);
  const Vector3d rv = m.b - PredictGpsVel(s->x, s->horizon_gyro_radps);
  const Eigen::Matrix3d Rv =
      Eigen::Matrix3d::Identity() * (p.gps_vel_sigma_mps * p.gps_vel_sigma_mps);
  if (!Fuse<3>(rv, JacobianGpsVel(s->x, s->horizon_gyro_radps), Rv, p.gate_gps_vel, &hv, m.t_ns,
               s) &&
      SustainedRejection(p, hv, m.t_ns)) {
    const Vector3d v_old = s->x.v_W_mps;
    s->x.v_W_mps = m.b - s->x.q_WI * (s->horizon_gyro_radps - s->x.b_g_radps).cross(s->x.p_IG_m);
    SetBlockVariance(kV, 3, p.gps_vel_sigma_mps * p.gps_vel_sigma_mps, &s->P);
    ++hv.resets;
    hv.rejecting_since_ns = -1;
    ReportReset(s, Vector3d::Zero(), s->x.v_W_mps - v_old, 0.0, 0.0);
  }
}

void FusePad(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kPad);
  const Vector3d r = m.a - PredictPadFix(s->x);
  const Eigen::Matrix3d R = m.b.cwiseProduct(m.b).asDiagonal();
  if (!Fuse<3>(r, JacobianPadFix(s->x), R, p.gate_pad, &h, m.t_ns, s) && SustainedRejection(p, h, m.t_ns)) {
    // The tags keep disagreeing with a drifted estimate: the pad is where it was, the vehicle
    // is not where the filter thinks.
    const Vector3d p_old = s->x.p_WI_m;
    s->x.p_WI_m = m.a;
    ZeroCrossCovariance(kP, 3, &s->P);
    for (int i = 0; i < 3; ++i) s->P(kP + i, kP + i) = m.b[i] * m.b[i];
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, s->x.p_WI_m - p_old, Vector3d::Zero(), 0.0, 0.0);
  }
}

void FuseBaro(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kBaro);
  const Eigen::Matrix<double, 1, 1> r(m.a.x() - PredictBaro(s->x));
  const Eigen::Matrix<double, 1, 1> R(p.baro_sigma_m * p.baro_sigma_m);
  if (!Fuse<1>(r, JacobianBaro(s->x), R, p.gate_baro, &h, m.t_ns, s) &&
      SustainedRejection(p, h, m.t_ns)) {
    const double old = s->x.b_p_m;
    s->x.b_p_m += r(0);
    SetBlockVariance(kBp, 1, p.baro_sigma_m * p.baro_sigma_m + s->P(kP + 2, kP + 2), &s->P);
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, Vector3d::Zero(), Vector3d::Zero(), 0.0, s->x.b_p_m - old);
  }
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
    s->x.q_WI = Quaterniond(Eigen::AngleAxisd(yaw_new, Vector3d::UnitZ())) * q_rp;
    s->x.q_WI.normalize();
    ZeroCrossCovariance(kTh, 3, &s->P);
    s->P(kTh + 2, kTh + 2) = p.init_sigma_yaw_rad * p.init_sigma_yaw_rad;
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, Vector3d::Zero(), Vector3d::Zero(),
                std::remainder(yaw_new - yaw_old, 2 * M_PI), 0.0);
  }
}

void FlushCovariance(const EskfParams& p, EskfState* s) {
  if (s->cov_n == 0) return;
  const double dt = static_cast<double>(s->t_ns - s->cov_t_ns) * 1e-9;
  if (dt > 0.0) {
    const Transition t =
        MakeTransition(p, s->x, s->cov_acc_sum / s->cov_n, s->cov_gyro_sum / s->cov_n, dt);
    PropagateCovariance(t, ProcessNoiseDiagonal(p, dt), &s->P);
  }
  s->cov_acc_sum.setZero();
  s->cov_gyro_sum.setZero();
  s->cov_n = 0;
  s->cov_t_ns = s->t_ns;
}

// Fuses every pending measurement whose time the horizon has reached, oldest first; the
// corrections made (updates and resets) are accumulated in *dx for the output predictor.
bool FuseDue(const EskfParams& p, EskfState* s, ErrVec* dx) {
  bool fused_any = false;
  while (s->pending_count > 0 && s->pending[0].t_ns <= s->t_ns) {
    FlushCovariance(p, s);
    const Pending m = s->pending[0];
    std::copy(s->pending.begin() + 1, s->pending.begin() + s->pending_count, s->pending.begin());
    --s->pending_count;
    const Nominal before = s->x;
    if (m.kind == kKindGps) FuseGps(p, m, s);
    if (m.kind == kKindBaro) FuseBaro(p, m, s);
    if (m.kind == kKindMag) FuseMag(p, m, s);
    if (m.kind == kKindPad) FusePad(p, m, s);
    *dx += BoxMinus(s->x, before);
    fused_any = true;
  }
  return fused_any;
}

const ImuMeas& RingAt(const EskfState& s, int i) {
  return s.ring[(s.ring_head + i) % kImuRing];
}

// Consumes the oldest buffered IMU sample at the delayed horizon.
bool ConsumeOldest(const EskfParams& p, EskfState* s, ErrVec* dx) {
  const ImuMeas m = RingAt(*s, 0);
  s->ring_head = (s->ring_head + 1) % kImuRing;
  --s->ring_count;
  const double dt = static_cast<double>(m.t_ns - s->t_ns) * 1e-9;
  if (dt > 0.0) {
    PropagateNominal(p, m, dt, &s->x);
    s->t_ns = m.t_ns;
    s->horizon_gyro_radps = m.gyro_radps;
    s->cov_acc_sum += m.accel_mps2;
    s->cov_gyro_sum += m.gyro_radps;
    if (++s->cov_n >= 5) FlushCovariance(p, s);
  }
  return FuseDue(p, s, dx);
}

void SetOutputRates(const EskfParams& p, const ImuMeas& m, EskfState* s) {
  s->out_omega_I_radps = m.gyro_radps - s->out.b_g_radps;
  s->out_accel_W_mps2 = s->out.q_WI * (m.accel_mps2 - s->out.b_a_mps2) + GravityW(p);
}

// Carries a correction made at the horizon to the output predictor's "now": through the
// error-state transition over the delay (to first order what re-integrating the buffered
// samples would give, at a fraction of the cost); the other states are the filter's.
void TransferCorrection(const EskfParams& p, const ErrVec& dx, const ImuMeas& newest, EskfState* s) {
  const double D = static_cast<double>(s->out_t_ns - s->t_ns) * 1e-9;
  const Transition t = MakeTransition(p, s->x, newest.accel_mps2, newest.gyro_radps, D);
  const Vector3d dth = dx.segment<3>(kTh), dba = dx.segment<3>(kBa), dbg = dx.segment<3>(kBg);
  Nominal out = s->x;  // biases, calibrations, b_gps: as the filter has them now
  out.p_WI_m = s->out.p_WI_m + dx.segment<3>(kP) + D * dx.segment<3>(kV) + t.p_th * dth + t.p_ba * dba;
  out.v_W_mps = s->out.v_W_mps + dx.segment<3>(kV) + t.v_th * dth + t.v_ba * dba;
  out.q_WI = (s->out.q_WI * ExpQ(t.th_th * dth + t.th_bg * dbg)).normalized();
  s->out = out;
}

void Repropagate(const EskfParams& p, EskfState* s) {
  s->out = s->x;
  s->out_t_ns = s->t_ns;
  for (int i = 0; i < s->ring_count; ++i) {
    const ImuMeas& m = RingAt(*s, i);
    PropagateNominal(p, m, static_cast<double>(m.t_ns - s->out_t_ns) * 1e-9, &s->out);
    s->out_t_ns = m.t_ns;
  }
}

void PushRing(const ImuMeas& m, EskfState* s) {
  if (s->ring_count == kImuRing) {
    ++s->imu_overflow;  // the oldest sample is lost; the horizon skips it
    s->ring_head = (s->ring_head + 1) % kImuRing;
    --s->ring_count;
  }
  s->ring[(s->ring_head + s->ring_count) % kImuRing] = m;
  ++s->ring_count;
}

bool Running(const EskfState& s) {
  return s.status == Status::kOk || s.status == Status::kDegraded;
}

void QueueMeasurement(const Pending& m, Sensor sensor, EskfState* s) {
  if (m.t_ns < s->t_ns) {
    ++H(s, sensor).late;  // the horizon already passed it: counted, never fused out of order
    return;
  }
  if (s->pending_count == kPendingCap) {
    ++s->pending_overflow;
    return;
  }
  // Sorted insertion: out-of-order arrivals within the delay window are fused in time order.
  int i = s->pending_count;
  while (i > 0 && s->pending[i - 1].t_ns > m.t_ns) {
    s->pending[i] = s->pending[i - 1];
    --i;
  }
  s->pending[i] = m;
  ++s->pending_count;
}

bool Stationary(const EskfParams& p, const Vector3d& accel_mean, const Vector3d& gyro_mean) {
  return gyro_mean.norm() <= p.init_max_gyro_radps &&
         std::abs(accel_mean.norm() - p.gravity_mps2) <= p.init_max_accel_dev_mps2;
}

void RestartAveraging(int64_t t_ns, EskfState* s) {
  s->init_start_ns = t_ns;
  s->init_n = 0;
  s->win_n = 0;
  s->win_acc_sum.setZero();
  s->win_gyro_sum.setZero();
  s->init_acc_sum.setZero();
  s->init_gyro_sum.setZero();
  s->init_mag_sum.setZero();
  s->init_mag_n = 0;
  s->init_gps_sum.setZero();
  s->init_gps_n = 0;
  s->init_baro_sum = 0.0;
  s->init_baro_n = 0;
}

// The paper's initialisation from the averages; false if a required source is missing.
bool CompleteInit(const EskfParams& p, int64_t t_ns, EskfState* s) {
  if (s->init_gps_n < 10 || s->init_baro_n < 10 || s->init_n < 100) return false;
  const double T = static_cast<double>(t_ns - s->init_start_ns) * 1e-9;
  const Calibration& c = p.calibration;
  Nominal x;
  x.p_IG_m = c.p_IG_m;
  x.q_IM = FromRpy(c.rpy_IM_rad);
  x.m_W_ut = c.m_W_ut;
  x.p_IP_m = c.p_IP_m;
  const Vector3d a_avg = s->init_acc_sum / static_cast<double>(s->init_n);
  const Vector3d w_avg = s->init_gyro_sum / static_cast<double>(s->init_n);
  if (p.init_gyro_bias_from_average) x.b_g_radps = w_avg;

  // Roll, pitch and accelerometer bias: a level prior (the pad) fused with the averaged
  // specific force z = C(q)^T (0, 0, g) + b_a. Only the bias along gravity is separable from
  // tilt; the rest is split by the priors and the posterior keeps their correlation.
  Eigen::Matrix<double, 6, 6> P6 = Eigen::Matrix<double, 6, 6>::Zero();
  P6.diagonal() << p.init_level_sigma_rad * p.init_level_sigma_rad,
      p.init_level_sigma_rad * p.init_level_sigma_rad, 1.0,
      p.init_sigma_ba_mps2 * p.init_sigma_ba_mps2, p.init_sigma_ba_mps2 * p.init_sigma_ba_mps2,
      p.init_sigma_ba_mps2 * p.init_sigma_ba_mps2;
  const Vector3d g_up(0, 0, p.gravity_mps2);
  Quaterniond q_rp = Quaterniond::Identity();
  Eigen::Matrix<double, 6, 1> d6 = Eigen::Matrix<double, 6, 1>::Zero();
  {
    const Vector3d m = q_rp.conjugate() * g_up;
    Eigen::Matrix<double, 3, 6> H6;
    H6 << Skew(m), Matrix3d::Identity();
    // The average's noise, plus how far a walking bias moves from its window mean to now.
    const double var =
        std::max(p.accel_noise_density * p.accel_noise_density / std::max(T, 1e-3) +
                     p.accel_bias_walk * p.accel_bias_walk * T / 3.0,
                 1e-8);
    const Matrix3d S = H6 * P6 * H6.transpose() + var * Matrix3d::Identity();
    const Eigen::Matrix<double, 6, 3> K = P6 * H6.transpose() * S.inverse();
    d6 = K * (a_avg - m);
    P6 = (Eigen::Matrix<double, 6, 6>::Identity() - K * H6) * P6;
  }
  const Vector3d tilt = d6.head<3>();
  if (tilt.head<2>().norm() > 3.0 * p.init_level_sigma_rad) {
    // Not on a level surface: gravity's direction alone, horizontal bias left at its prior.
    q_rp = Quaterniond::FromTwoVectors(a_avg.normalized(), Vector3d::UnitZ());
    q_rp = RollPitchOnly(q_rp);
    x.b_a_mps2 = a_avg.normalized() * (a_avg.norm() - p.gravity_mps2);
    P6.setZero();
    P6.diagonal() << 1e-4, 1e-4, 1.0, p.init_sigma_ba_mps2 * p.init_sigma_ba_mps2,
        p.init_sigma_ba_mps2 * p.init_sigma_ba_mps2, 1e-4;
  } else {
    q_rp = RollPitchOnly(q_rp * ExpQ(Vector3d(tilt.x(), tilt.y(), 0.0)));
    x.b_a_mps2 = d6.tail<3>();
  }

  // Yaw: the averaged magnetometer if it sees the earth's field, else the hint, else the
  // previous estimate; with none the filter cannot start.
  double yaw = 0.0;
  double yaw_sigma = p.init_sigma_yaw_rad;
  const Vector3d mag_avg = s->init_mag_n > 0
                               ? Vector3d(s->init_mag_sum / static_cast<double>(s->init_mag_n))
                               : Vector3d::Zero();
  if (s->init_mag_n >= 10 && MagConsistent(p, x, q_rp, mag_avg)) {
    yaw = YawFromMag(x, q_rp, mag_avg);
    s->init_yaw_source = 1;
  } else if (s->hint.yaw_valid) {
    yaw = s->hint.yaw_rad;
    yaw_sigma = p.init_yaw_hint_sigma_rad;
    s->init_yaw_source = 2;
  } else if (s->had_estimate) {
    yaw = s->previous_yaw_rad;
    yaw_sigma = p.init_yaw_hint_sigma_rad;
    s->init_yaw_source = 3;
  } else {
    s->init_yaw_source = 0;
    return false;
  }
  x.q_WI = Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ())) * q_rp;
  x.q_WI.normalize();

  Cov P = Cov::Zero();
  P.block<2, 2>(kTh, kTh) = P6.block<2, 2>(0, 0);
  P(kTh + 2, kTh + 2) = yaw_sigma * yaw_sigma;
  P.block<2, 3>(kTh, kBa) = P6.block<2, 3>(0, 3);
  P.block<3, 2>(kBa, kTh) = P6.block<3, 2>(3, 0);
  P.block<3, 3>(kBa, kBa) = P6.block<3, 3>(3, 3);
  const double bg_var = p.init_gyro_bias_from_average
                            ? p.init_sigma_bg_radps * p.init_sigma_bg_radps
                            : 0.01 * 0.01;
  P.block<3, 3>(kBg, kBg) = bg_var * Matrix3d::Identity();
  P.block<3, 3>(kV, kV) = p.init_sigma_v_mps * p.init_sigma_v_mps * Matrix3d::Identity();
  P.block<3, 3>(kPig, kPig) = p.init_sigma_p_IG_m * p.init_sigma_p_IG_m * Matrix3d::Identity();
  P.block<3, 3>(kPhi, kPhi) = p.init_sigma_phi_rad * p.init_sigma_phi_rad * Matrix3d::Identity();
  P.block<3, 3>(kMw, kMw) = p.init_sigma_m_W_ut * p.init_sigma_m_W_ut * Matrix3d::Identity();
  P.block<3, 3>(kPip, kPip) = p.init_sigma_p_IP_m * p.init_sigma_p_IP_m * Matrix3d::Identity();

  // Position and the receiver's correlated error. With a position hint (on the pad),
  // e_b = −e_p − w; from GPS alone, e_p = −(b + w): either way p and b_gps are anti-correlated.
  const Vector3d gps_avg = s->init_gps_sum / static_cast<double>(s->init_gps_n);
  const Vector3d gm(p.gps_bias_sigma_h_m, p.gps_bias_sigma_h_m, p.gps_bias_sigma_v_m);
  const Vector3d w(p.gps_pos_sigma_h_m, p.gps_pos_sigma_h_m, p.gps_pos_sigma_v_m);
  const double n_gps = static_cast<double>(s->init_gps_n);
  const Vector3d antenna_W = x.q_WI * x.p_IG_m;
  if (s->hint.position_valid) {
    x.p_WI_m = s->hint.p_W_m;
    x.b_gps_W_m = gps_avg - antenna_W - x.p_WI_m;
    const double hp = s->hint.position_sigma_m * s->hint.position_sigma_m;
    for (int i = 0; i < 3; ++i) {
      P(kP + i, kP + i) = hp;
      P(kBgps + i, kBgps + i) = hp + w[i] * w[i] / n_gps;
      P(kP + i, kBgps + i) = P(kBgps + i, kP + i) = -hp;
    }
  } else {
    x.p_WI_m = gps_avg - antenna_W;
    for (int i = 0; i < 3; ++i) {
      P(kP + i, kP + i) = gm[i] * gm[i] + w[i] * w[i] / n_gps;
      P(kBgps + i, kBgps + i) = gm[i] * gm[i];
      P(kP + i, kBgps + i) = P(kBgps + i, kP + i) = -gm[i] * gm[i];
    }
  }
  // Pressure bias aligns the pressure height with the (GPS or pad) height: e_bp = −e_pz − w.
  const double baro_avg = s->init_baro_sum / static_cast<double>(s->init_baro_n);
  x.b_p_m = baro_avg - (x.p_WI_m.z() + (x.q_WI * x.p_IP_m).z());
  P(kBp, kBp) = P(kP + 2, kP + 2) + p.baro_sigma_m * p.baro_sigma_m / s->init_baro_n;
  P(kBp, kP + 2) = P(kP + 2, kBp) = -P(kP + 2, kP + 2);
  P(kBp, kBgps + 2) = P(kBgps + 2, kBp) = -P(kP + 2, kBgps + 2);

  s->x = x;
  s->P = P;
  s->status = Status::kOk;
  s->had_estimate = true;
  // The horizon starts just before the oldest buffered IMU sample; the output predictor
  // integrates the buffer up to now.
  s->t_ns = s->ring_count > 0 ? RingAt(*s, 0).t_ns - 1'000'000 : t_ns;
  s->cov_t_ns = s->t_ns;
  s->cov_n = 0;
  s->cov_acc_sum.setZero();
  s->cov_gyro_sum.setZero();
  s->pending_count = 0;
  for (SensorHealth& h : s->health) h.rejecting_since_ns = -1;
  Repropagate(p, s);
  return true;
}

}  // namespace

// ---- mathematics -------------------------------------------------------------------------------

Matrix3d Skew(const Vector3d& v) {
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Quaterniond ExpQ(const Vector3d& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 < 4e-4) {
    // |θ| < 0.02 rad (every 1 kHz IMU step below 20 rad/s): the series of cos(|θ|/2) and
    // sin(|θ|/2)/|θ| to h⁶, h = |θ|/2, whose first omitted term is below 1e-20: the same value
    // as sin and cos to double precision, without a square root, sin, cos or division.
    const double h2 = 0.25 * a2;
    const double c = 1.0 - h2 * (1.0 / 2 - h2 * (1.0 / 24 - h2 * (1.0 / 720)));
    const double sa = 0.5 * (1.0 - h2 * (1.0 / 6 - h2 * (1.0 / 120 - h2 * (1.0 / 5040))));
    return Quaterniond(c, sa * theta.x(), sa * theta.y(), sa * theta.z());
  }
  const double a = std::sqrt(a2);
  const Vector3d axis = theta / a;
  const double sh = std::sin(0.5 * a);
  return Quaterniond(std::cos(0.5 * a), sh * axis.x(), sh * axis.y(), sh * axis.z());
}

Vector3d LogQ(const Quaterniond& q_in) {
  Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vector3d v = q.vec();
  const double n = v.norm();
  if (n < 1e-12) return 2.0 * v / q.w();
  return 2.0 * std::atan2(n, q.w()) * v / n;
}

double Yaw(const Quaterniond& q) {
  const Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

Nominal BoxPlus(const Nominal& x, const ErrVec& d) {
  Nominal y = x;
  y.p_WI_m += d.segment<3>(kP);
  y.v_W_mps += d.segment<3>(kV);
  y.q_WI = (x.q_WI * ExpQ(d.segment<3>(kTh))).normalized();
  y.b_g_radps += d.segment<3>(kBg);
  y.b_a_mps2 += d.segment<3>(kBa);
  y.p_IG_m += d.segment<3>(kPig);
  y.q_IM = (x.q_IM * ExpQ(d.segment<3>(kPhi))).normalized();
  y.m_W_ut += d.segment<3>(kMw);
  y.b_p_m += d(kBp);
  y.p_IP_m += d.segment<3>(kPip);
  y.b_gps_W_m += d.segment<3>(kBgps);
  return y;
}

ErrVec BoxMinus(const Nominal& x, const Nominal& y) {
  ErrVec d;
  d.segment<3>(kP) = x.p_WI_m - y.p_WI_m;
  d.segment<3>(kV) = x.v_W_mps - y.v_W_mps;
  d.segment<3>(kTh) = LogQ(y.q_WI.conjugate() * x.q_WI);
  d.segment<3>(kBg) = x.b_g_radps - y.b_g_radps;
  d.segment<3>(kBa) = x.b_a_mps2 - y.b_a_mps2;
  d.segment<3>(kPig) = x.p_IG_m - y.p_IG_m;
  d.segment<3>(kPhi) = LogQ(y.q_IM.conjugate() * x.q_IM);
  d.segment<3>(kMw) = x.m_W_ut - y.m_W_ut;
  d(kBp) = x.b_p_m - y.b_p_m;
  d.segment<3>(kPip) = x.p_IP_m - y.p_IP_m;
  d.segment<3>(kBgps) = x.b_gps_W_m - y.b_gps_W_m;
  return d;
}

void PropagateNominal(const EskfParams& p, const ImuMeas& m, double dt, Nominal* x) {
  const Vector3d w = m.gyro_radps - x->b_g_radps;
  const Vector3d a_W = x->q_WI * (m.accel_mps2 - x->b_a_mps2) + GravityW(p);
  x->p_WI_m += x->v_W_mps * dt + 0.5 * dt * dt * a_W;
  x->v_W_mps += a_W * dt;
  x->q_WI = (x->q_WI * ExpQ(w * dt)).normalized();
  x->b_gps_W_m *= Decay(dt / p.gps_bias_tau_s);
}

Transition MakeTransition(const EskfParams& p, const Nominal& x, const Vector3d& accel_m,
                          const Vector3d& gyro_m, double dt) {
  Transition t;
  t.dt_s = dt;
  const Matrix3d R = x.q_WI.toRotationMatrix();
  const Vector3d a = accel_m - x.b_a_mps2;
  const Vector3d phi = (gyro_m - x.b_g_radps) * dt;
  const Matrix3d RA = R * Skew(a);
  t.p_th = -0.5 * dt * dt * RA;
  t.p_ba = -0.5 * dt * dt * R;
  t.v_th = -dt * RA;
  t.v_ba = -dt * R;
  t.th_th = ExpQ(phi).toRotationMatrix().transpose();
  t.th_bg = -dt * RightJacobian(phi);
  t.gps_phi = Decay(dt / p.gps_bias_tau_s);
  return t;
}

Cov DenseTransition(const Transition& t) {
  Cov F = Cov::Identity();
  F.block<3, 3>(kP, kV) = t.dt_s * Matrix3d::Identity();
  F.block<3, 3>(kP, kTh) = t.p_th;
  F.block<3, 3>(kP, kBa) = t.p_ba;
  F.block<3, 3>(kV, kTh) = t.v_th;
  F.block<3, 3>(kV, kBa) = t.v_ba;
  F.block<3, 3>(kTh, kTh) = t.th_th;
  F.block<3, 3>(kTh, kBg) = t.th_bg;
  F.block<3, 3>(kBgps, kBgps) = t.gps_phi * Matrix3d::Identity();
  return F;
}

ErrVec ProcessNoiseDiagonal(const EskfParams& p, double dt) {
  ErrVec q = ErrVec::Zero();
  const double an = p.accel_noise_density * p.accel_noise_density * dt;
  q.segment<3>(kP).setConstant(an * dt * dt / 3.0);
  q.segment<3>(kV).setConstant(an);
  q.segment<3>(kTh).setConstant(p.gyro_noise_density * p.gyro_noise_density * dt);
  q.segment<3>(kBg).setConstant(p.gyro_bias_walk * p.gyro_bias_walk * dt);
  q.segment<3>(kBa).setConstant(p.accel_bias_walk * p.accel_bias_walk * dt);
  const double cw = p.calibration_walk * p.calibration_walk * dt;
  q.segment<3>(kPig).setConstant(cw);
  q.segment<3>(kPhi).setConstant(cw);
  q.segment<3>(kPip).setConstant(cw);
  q.segment<3>(kMw).setConstant(p.mag_field_walk * p.mag_field_walk * dt);
  q(kBp) = p.baro_bias_walk * p.baro_bias_walk * dt;
  const double phi2 = 1.0 - std::exp(-2.0 * dt / p.gps_bias_tau_s);
  q(kBgps) = q(kBgps + 1) = p.gps_bias_sigma_h_m * p.gps_bias_sigma_h_m * phi2;
  q(kBgps + 2) = p.gps_bias_sigma_v_m * p.gps_bias_sigma_v_m * phi2;
  return q;
}

namespace {
// M ← F M for the block-structured F (rows p, v, θ, b_gps).
// M ← M Fᵀ on column blocks: P is column-major, so each column is contiguous and the loop over
// rows vectorises (the same sums on 3-row blocks walked memory with a stride of 31 doubles, and
// Eigen's small-product expressions on 31 × 3 blocks cost three times these loops). The new
// position and velocity columns read the attitude and bias columns before those change.
void ApplyTransitionCols(const Transition& t, Cov* M) {
  double* const m = M->data();
  double* const cp = m + kP * kN;
  double* const cv = m + kV * kN;
  double* const ct = m + kTh * kN;
  const double* const cg = m + kBg * kN;
  const double* const ca = m + kBa * kN;
  const double dt = t.dt_s;
  double pt[3][3], pa[3][3], vt[3][3], va[3][3], tt[3][3], tg[3][3];
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) {
      pt[j][k] = t.p_th(j, k), pa[j][k] = t.p_ba(j, k), vt[j][k] = t.v_th(j, k);
      va[j][k] = t.v_ba(j, k), tt[j][k] = t.th_th(j, k), tg[j][k] = t.th_bg(j, k);
    }
  }
  for (int r = 0; r < kN; ++r) {
    const double t0 = ct[r], t1 = ct[r + kN], t2 = ct[r + 2 * kN];
    const double a0 = ca[r], a1 = ca[r + kN], a2 = ca[r + 2 * kN];
    const double g0 = cg[r], g1 = cg[r + kN], g2 = cg[r + 2 * kN];
    for (int j = 0; j < 3; ++j) {
      const double v = cv[r + j * kN];
      cp[r + j * kN] += dt * v + pt[j][0] * t0 + pt[j][1] * t1 + pt[j][2] * t2 + pa[j][0] * a0 +
                        pa[j][1] * a1 + pa[j][2] * a2;
      cv[r + j * kN] = v + vt[j][0] * t0 + vt[j][1] * t1 + vt[j][2] * t2 + va[j][0] * a0 +
                       va[j][1] * a1 + va[j][2] * a2;
      ct[r + j * kN] = tt[j][0] * t0 + tt[j][1] * t1 + tt[j][2] * t2 + tg[j][0] * g0 +
                       tg[j][1] * g1 + tg[j][2] * g2;
    }
  }
  M->middleCols<3>(kBgps) *= t.gps_phi;
}
}  // namespace

void PropagateCovariance(const Transition& t, const ErrVec& q, Cov* P) {
  ApplyTransitionCols(t, P);          // P Fᵀ
  P->transposeInPlace();              // (P Fᵀ)ᵀ = F P
  ApplyTransitionCols(t, P);          // F P Fᵀ (symmetric)
  P->diagonal() += q;
}

Vector3d PredictGpsPos(const Nominal& x) { return x.p_WI_m + x.q_WI * x.p_IG_m + x.b_gps_W_m; }

Eigen::Matrix<double, 3, kN> JacobianGpsPos(const Nominal& x) {
  Eigen::Matrix<double, 3, kN> Hm = Eigen::Matrix<double, 3, kN>::Zero();
  const Matrix3d R = x.q_WI.toRotationMatrix();
  Hm.block<3, 3>(0, kP).setIdentity();
  Hm.block<3, 3>(0, kTh) = -R * Skew(x.p_IG_m);
  Hm.block<3, 3>(0, kPig) = R;
  Hm.block<3, 3>(0, kBgps).setIdentity();
  return Hm;
}

Vector3d PredictGpsVel(const Nominal& x, const Vector3d& gyro_m) {
  return x.v_W_mps + x.q_WI * (gyro_m - x.b_g_radps).cross(x.p_IG_m);
}

Eigen::Matrix<double, 3, kN> JacobianGpsVel(const Nominal& x, const Vector3d& gyro_m) {
  Eigen::Matrix<double, 3, kN> Hm = Eigen::Matrix<double, 3, kN>::Zero();
  const Matrix3d R = x.q_WI.toRotationMatrix();
  const Vector3d w = gyro_m - x.b_g_radps;
  Hm.block<3, 3>(0, kV).setIdentity();
  Hm.block<3, 3>(0, kTh) = -R * Skew(w.cross(x.p_IG_m));
  Hm.block<3, 3>(0, kBg) = R * Skew(x.p_IG_m);
  Hm.block<3, 3>(0, kPig) = R * Skew(w);
  return Hm;
}

Vector3d PredictPadFix(const Nominal& x) { return x.p_WI_m; }

Eigen::Matrix<double, 3, kN> JacobianPadFix(const Nominal& /*x*/) {
  Eigen::Matrix<double, 3, kN> Hm = Eigen::Matrix<double, 3, kN>::Zero();
  Hm.block<3, 3>(0, kP).setIdentity();
  return Hm;
}

double PredictBaro(const Nominal& x) { return x.p_WI_m.z() + (x.q_WI * x.p_IP_m).z() + x.b_p_m; }

Eigen::Matrix<double, 1, kN> JacobianBaro(const Nominal& x) {
  Eigen::Matrix<double, 1, kN> Hm = Eigen::Matrix<double, 1, kN>::Zero();
  const Matrix3d R = x.q_WI.toRotationMatrix();
  Hm(0, kP + 2) = 1.0;
  Hm.block<1, 3>(0, kTh) = -(R * Skew(x.p_IP_m)).row(2);
  Hm.block<1, 3>(0, kPip) = R.row(2);
  Hm(0, kBp) = 1.0;
  return Hm;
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

double PressureHeight(double pa) {
  constexpr double kP0 = 101325.0, kT0 = 288.15, kL = 0.0065, kExp = 5.255877;
  return kT0 / kL * (1.0 - std::pow(pa / kP0, 1.0 / kExp));
}

// ---- the filter's operations ------------------------------------------------------------------

void RequestInit(const EskfParams& /*p*/, int64_t t_ns, const InitHint& hint, EskfState* s) {
  if (s->had_estimate) s->previous_yaw_rad = Yaw(s->x.q_WI);
  s->status = Status::kInitialising;
  s->hint = hint;
  s->init_restarts = 0;
  s->init_yaw_source = 0;
  s->pending_count = 0;
  const int32_t resets = s->reset.counter;
  s->reset = ResetEvent{};
  s->reset.counter = resets;
  RestartAveraging(t_ns, s);
}

void Standby(EskfState* s) {
  s->status = Status::kUninitialised;
  s->pending_count = 0;
  s->ring_count = 0;
  s->cov_n = 0;
}

void AddImu(const EskfParams& p, const ImuMeas& m, EskfState* s) {
  if (!Finite(m.accel_mps2) || !Finite(m.gyro_radps) || m.accel_mps2.norm() > 400.0 ||
      m.gyro_radps.norm() > 100.0) {
    ++s->imu_invalid;
    return;
  }
  if (s->last_imu_t_ns >= 0 && m.t_ns <= s->last_imu_t_ns) {
    ++s->imu_out_of_order;
    return;
  }
  s->last_imu_t_ns = m.t_ns;
  if (s->status == Status::kUninitialised) return;  // not started, or in standby
  PushRing(m, s);
  if (s->status == Status::kInitialising) {
    // Keep only the delay window buffered: it becomes the output predictor's history.
    while (s->ring_count > 0 && RingAt(*s, 0).t_ns < m.t_ns - p.fusion_delay_ns) {
      s->ring_head = (s->ring_head + 1) % kImuRing;
      --s->ring_count;
    }
    s->win_acc_sum += m.accel_mps2;
    s->win_gyro_sum += m.gyro_radps;
    if (++s->win_n < 50) return;
    if (!Stationary(p, s->win_acc_sum / s->win_n, s->win_gyro_sum / s->win_n)) {
      ++s->init_restarts;
      RestartAveraging(m.t_ns, s);
      return;
    }
    s->init_n += s->win_n;
    s->init_acc_sum += s->win_acc_sum;
    s->init_gyro_sum += s->win_gyro_sum;
    s->win_n = 0;
    s->win_acc_sum.setZero();
    s->win_gyro_sum.setZero();
    if (m.t_ns - s->init_start_ns >= p.init_duration_ns) CompleteInit(p, m.t_ns, s);
    return;
  }
  if (!Running(*s)) return;
  bool corrected = false;
  ErrVec dx = ErrVec::Zero();
  while (s->ring_count > 0 && RingAt(*s, 0).t_ns <= m.t_ns - p.fusion_delay_ns) {
    corrected |= ConsumeOldest(p, s, &dx);
  }
  if (corrected && s->t_ns - s->out_resync_t_ns >= p.output_resync_ns) {
    // Exact resynchronisation: re-integrate the buffered samples from the corrected horizon,
    // so the first-order transfers in between cannot accumulate.
    Repropagate(p, s);
    s->out_resync_t_ns = s->t_ns;
  } else {
    PropagateNominal(p, m, static_cast<double>(m.t_ns - s->out_t_ns) * 1e-9, &s->out);
    s->out_t_ns = m.t_ns;
    if (corrected) TransferCorrection(p, dx, m, s);
  }
  SetOutputRates(p, m, s);
}

void AddGps(const EskfParams& /*p*/, const GpsMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kGpsPos);
  if (!Finite(m.p_W_m) || !Finite(m.v_W_mps) || m.p_W_m.norm() > 1e6 || m.v_W_mps.norm() > 200) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  H(s, Sensor::kGpsVel).last_t_ns = m.t_ns;
  if (s->status == Status::kInitialising) {
    s->init_gps_sum += m.p_W_m;
    ++s->init_gps_n;
    return;
  }
  if (Running(*s)) QueueMeasurement({kKindGps, m.t_ns, m.p_W_m, m.v_W_mps}, Sensor::kGpsPos, s);
}

void AddBaro(const EskfParams& /*p*/, const BaroMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kBaro);
  if (!std::isfinite(m.height_m) || m.height_m < -1000.0 || m.height_m > 12000.0) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  if (s->status == Status::kInitialising) {
    s->init_baro_sum += m.height_m;
    ++s->init_baro_n;
    return;
  }
  if (Running(*s)) {
    QueueMeasurement({kKindBaro, m.t_ns, Vector3d(m.height_m, 0, 0), Vector3d::Zero()},
                     Sensor::kBaro, s);
  }
}

void AddMag(const EskfParams& p, const MagMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kMag);
  if (!Finite(m.field_M_ut) || m.field_M_ut.norm() > 5000.0) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  const Vector3d field = m.field_M_ut - p.calibration.hard_iron_M_ut;
  if (s->status == Status::kInitialising) {
    s->init_mag_sum += field;
    ++s->init_mag_n;
    return;
  }
  if (Running(*s)) QueueMeasurement({kKindMag, m.t_ns, field, Vector3d::Zero()}, Sensor::kMag, s);
}

void AddPadFix(const EskfParams& /*p*/, const PadFixMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kPad);
  if (!Finite(m.p_WI_m) || !Finite(m.sigma_m) || m.sigma_m.minCoeff() <= 0.0 || m.p_WI_m.norm() > 1e6) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  if (Running(*s)) QueueMeasurement({kKindPad, m.t_ns, m.p_WI_m, m.sigma_m}, Sensor::kPad, s);
}

bool GpsAiding(const EskfParams& p, const EskfState& s, int64_t now_ns) {
  const SensorHealth& h = s.health[static_cast<int>(Sensor::kGpsPos)];
  return h.last_t_ns >= 0 && now_ns - h.last_t_ns <= p.gps_timeout_ns &&
         (h.rejecting_since_ns < 0 || now_ns - h.rejecting_since_ns <= 1'000'000'000);
}

void UpdateHealth(const EskfParams& p, int64_t now_ns, EskfState* s) {
  if (!Running(*s)) return;
  // A negative variance means the covariance lost positive definiteness: a filter failure,
  // reported, never silently clamped. One NaN or infinity anywhere in P makes its sum non-finite
  // (a sum is a tenth of the cost of testing 961 entries, at 1 kHz).
  const bool finite = std::isfinite(s->P.sum()) && s->x.p_WI_m.allFinite() && s->x.v_W_mps.allFinite() &&
                      s->x.q_WI.coeffs().allFinite() && s->P.diagonal().minCoeff() >= 0.0;
  const double pos_sigma = std::sqrt(std::max(
      {s->P(kP, kP), s->P(kP + 1, kP + 1), s->P(kP + 2, kP + 2)}));
  if (!finite || pos_sigma > p.fail_position_sigma_m ||
      (s->last_imu_t_ns >= 0 && now_ns - s->last_imu_t_ns > p.imu_timeout_ns)) {
    s->status = Status::kFailed;
    return;
  }
  auto stale = [&](Sensor k, int64_t timeout) {
    const SensorHealth& h = s->health[static_cast<int>(k)];
    return h.last_t_ns < 0 || now_ns - h.last_t_ns > timeout ||
           (h.rejecting_since_ns >= 0 && now_ns - h.rejecting_since_ns > 1'000'000'000);
  };
  const bool degraded = stale(Sensor::kGpsPos, p.gps_timeout_ns) ||
                        stale(Sensor::kGpsVel, p.gps_timeout_ns) ||
                        stale(Sensor::kBaro, p.baro_timeout_ns) ||
                        stale(Sensor::kMag, p.mag_timeout_ns);
  s->status = degraded ? Status::kDegraded : Status::kOk;
}

}  // namespace roost::estimator
