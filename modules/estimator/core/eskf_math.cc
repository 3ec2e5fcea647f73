// The error-state algebra: Exp/Log, ⊕/⊖, skew matrices, and the covariance edits that
// resets and rotation corrections make (eskf.h, "Error state").
#include "modules/estimator/core/eskf_internal.h"

#include <cmath>

#include "modules/math/core/rotation.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Matrix3d RightJacobian(const Vector3d& phi) {
  const double a = phi.norm();
  const Matrix3d K = Skew(phi);
  if (a < 1e-6) return Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  double sa, ca;
  dmath::SinCos(a, &sa, &ca);
  return Matrix3d::Identity() - (1.0 - ca) / (a * a) * K + (a - sa) / (a * a * a) * K * K;
}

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
  return dmath::QuatRpy(rpy);
}

Quaterniond RollPitchOnly(const Quaterniond& q) {
  return dmath::QuatYaw(-Yaw(q)) * q;
}

void ReportReset(EskfState* s, const Vector3d& dp, const Vector3d& dv, double dyaw, double dbp) {
  ++s->reset.counter;
  s->reset.dp_W_m = dp;
  s->reset.dv_W_mps = dv;
  s->reset.dyaw_rad = dyaw;
  s->reset.db_p_m = dbp;
  s->reset.onto_pad = false;
}

void SetBlockVariance(int idx, int n, double var, Cov* P) {
  ZeroCrossCovariance(idx, n, P);
  for (int i = 0; i < n; ++i) (*P)(idx + i, idx + i) = var;
}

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
  double sh, ch;
  dmath::SinCos(0.5 * a, &sh, &ch);
  return Quaterniond(ch, sh * axis.x(), sh * axis.y(), sh * axis.z());
}

Vector3d LogQ(const Quaterniond& q_in) {
  Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vector3d v = q.vec();
  const double n = v.norm();
  if (n < 1e-12) return 2.0 * v / q.w();
  return 2.0 * dmath::Atan2(n, q.w()) * v / n;
}

double Yaw(const Quaterniond& q) {
  const Matrix3d R = q.toRotationMatrix();
  return dmath::Atan2(R(1, 0), R(0, 0));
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
  y.w_W_mps += d.segment<2>(kW);
  y.g_W_mps += d.segment<2>(kG);
  y.k_drag_per_s += d(kKd);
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
  d.segment<2>(kW) = x.w_W_mps - y.w_W_mps;
  d.segment<2>(kG) = x.g_W_mps - y.g_W_mps;
  d(kKd) = x.k_drag_per_s - y.k_drag_per_s;
  return d;
}

double PressureHeight(double pa) {
  constexpr double kP0 = 101325.0, kT0 = 288.15, kL = 0.0065, kExp = 5.255877;
  return kT0 / kL * (1.0 - dmath::Pow(pa / kP0, 1.0 / kExp));
}
}  // namespace roost::estimator
