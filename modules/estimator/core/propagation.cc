// Propagation: the strapdown nominal step and the error-state transition, and the block
// covariance propagation at 200 Hz on the mean rates (eskf.h, "Process model").
#include "modules/estimator/core/eskf_internal.h"

#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void FlushCovariance(const EskfParams& p, EskfState* s) {
  if (s->cov_n == 0) return;
  const double dt = static_cast<double>(s->t_ns - s->cov_t_ns) * 1e-9;
  if (dt > 0.0) {
    const Transition t =
        MakeTransition(p, s->x, s->cov_acc_sum / s->cov_n, s->cov_gyro_sum / s->cov_n, dt);
    PropagateCovariance(t, ProcessNoiseDiagonal(p, dt, GustSigma(p, *s)), &s->P);
  }
  s->cov_acc_sum.setZero();
  s->cov_gyro_sum.setZero();
  s->cov_n = 0;
  s->cov_t_ns = s->t_ns;
}

void PropagateNominal(const EskfParams& p, const ImuMeas& m, double dt, Nominal* x) {
  const Vector3d w = m.gyro_radps - x->b_g_radps;
  const Vector3d a_W = x->q_WI * (m.accel_mps2 - x->b_a_mps2) + GravityW(p);
  x->p_WI_m += x->v_W_mps * dt + 0.5 * dt * dt * a_W;
  x->v_W_mps += a_W * dt;
  x->q_WI = (x->q_WI * ExpQ(w * dt)).normalized();
  x->b_gps_W_m *= Decay(dt / p.gps_bias_tau_s);
  x->g_W_mps *= Decay(dt / p.gust_tau_s);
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
  t.gust_phi = Decay(dt / p.gust_tau_s);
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
  F.block<2, 2>(kG, kG) = t.gust_phi * Eigen::Matrix2d::Identity();
  return F;
}

ErrVec ProcessNoiseDiagonal(const EskfParams& p, double dt, double gust_sigma) {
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
  const double phi2 = 1.0 - dmath::Exp(-2.0 * dt / p.gps_bias_tau_s);
  q(kBgps) = q(kBgps + 1) = p.gps_bias_sigma_h_m * p.gps_bias_sigma_h_m * phi2;
  q(kBgps + 2) = p.gps_bias_sigma_v_m * p.gps_bias_sigma_v_m * phi2;
  q.segment<2>(kW).setConstant(p.wind_walk_mps * p.wind_walk_mps * dt);
  q(kKd) = p.drag_coef_walk * p.drag_coef_walk * dt;
  q.segment<2>(kG).setConstant(gust_sigma * gust_sigma *
                               (1.0 - dmath::Exp(-2.0 * dt / p.gust_tau_s)));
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
  M->middleCols<2>(kG) *= t.gust_phi;
}
}  // namespace

void PropagateCovariance(const Transition& t, const ErrVec& q, Cov* P) {
  ApplyTransitionCols(t, P);          // P Fᵀ
  P->transposeInPlace();              // (P Fᵀ)ᵀ = F P
  ApplyTransitionCols(t, P);          // F P Fᵀ (symmetric)
  P->diagonal() += q;
}
}  // namespace roost::estimator
