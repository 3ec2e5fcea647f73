// Initialisation as the paper does it: 10 s at rest, level prior with the averaged specific
// force, yaw from the magnetometer or a hint, position from GPS or the pad; and standby.
#include "modules/estimator/core/eskf_internal.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/rotation.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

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
  // The calibration states belong to the deployment, not the flight (paper §III-A): initialised
  // once from the calibration, then carried with their covariance through every
  // re-initialisation at take-off. Not after a failure that left them non-finite.
  constexpr int kCal[] = {kPig, kPig + 1, kPig + 2, kPhi, kPhi + 1, kPhi + 2,
                          kMw,  kMw + 1,  kMw + 2,  kPip, kPip + 1, kPip + 2};
  bool carry = p.init_keep_calibration && s->had_estimate && s->x.p_IG_m.allFinite() &&
               s->x.q_IM.coeffs().allFinite() && s->x.m_W_ut.allFinite() && s->x.p_IP_m.allFinite();
  for (int i : kCal) carry = carry && std::isfinite(s->P(i, i)) && s->P(i, i) > 0.0;
  if (carry) {
    x.p_IG_m = s->x.p_IG_m;
    x.q_IM = s->x.q_IM;
    x.m_W_ut = s->x.m_W_ut;
    x.p_IP_m = s->x.p_IP_m;
  }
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
  // previous estimate; with none the filter cannot start. The hint (the pad's surveyed heading)
  // gives way to the previous estimate when the two disagree: the vehicle rests on the pad as it
  // came to rest, and it can turn there at the motor cut (campaign 1400000 run 939: 32° in the
  // touch-down in 6 m/s wind; the hint then put yaw 34° off, and the climb's tilt into the wind
  // became a 5.6° tilt error that taught the wind states 2.6 m/s of error).
  const bool previous_usable = s->had_estimate && s->previous_yaw_sigma_rad > 0.0 &&
                               s->previous_yaw_sigma_rad < p.init_previous_yaw_max_sigma_rad;
  const bool hint_disagrees =
      s->hint.yaw_valid && previous_usable &&
      std::abs(std::remainder(s->hint.yaw_rad - s->previous_yaw_rad, 2 * M_PI)) >
          3.0 * std::sqrt(p.init_yaw_hint_sigma_rad * p.init_yaw_hint_sigma_rad +
                          s->previous_yaw_sigma_rad * s->previous_yaw_sigma_rad);
  double yaw = 0.0;
  double yaw_sigma = p.init_sigma_yaw_rad;
  const Vector3d mag_avg = s->init_mag_n > 0
                               ? Vector3d(s->init_mag_sum / static_cast<double>(s->init_mag_n))
                               : Vector3d::Zero();
  if (s->init_mag_n >= 10 && MagConsistent(p, x, q_rp, mag_avg)) {
    yaw = YawFromMag(x, q_rp, mag_avg);
    s->init_yaw_source = 1;
  } else if (s->hint.yaw_valid && !hint_disagrees) {
    yaw = s->hint.yaw_rad;
    yaw_sigma = p.init_yaw_hint_sigma_rad;
    s->init_yaw_source = 2;
  } else if (s->had_estimate) {
    yaw = s->previous_yaw_rad;
    yaw_sigma = std::max(p.init_yaw_hint_sigma_rad, s->previous_yaw_sigma_rad);
    s->init_yaw_source = 3;
  } else {
    s->init_yaw_source = 0;
    return false;
  }
  x.q_WI = dmath::QuatYaw(yaw) * q_rp;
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
  if (carry) {
    // Their joint covariance as learnt; the correlations with the flight's states (position,
    // attitude) start at zero, like those states.
    for (int i : kCal) {
      for (int j : kCal) P(i, j) = s->P(i, j);
    }
  } else {
    P.block<3, 3>(kPig, kPig) = p.init_sigma_p_IG_m * p.init_sigma_p_IG_m * Matrix3d::Identity();
    P.block<3, 3>(kPhi, kPhi) = p.init_sigma_phi_rad * p.init_sigma_phi_rad * Matrix3d::Identity();
    P.block<3, 3>(kMw, kMw) = p.init_sigma_m_W_ut * p.init_sigma_m_W_ut * Matrix3d::Identity();
    P.block<3, 3>(kPip, kPip) = p.init_sigma_p_IP_m * p.init_sigma_p_IP_m * Matrix3d::Identity();
  }
  s->init_calibration_carried = carry;
  // The drag coefficient is the airframe's: what earlier flights learnt is kept, with its
  // variance. The wind is kept as a first guess, but wide open: on the pad nothing observes it.
  const bool learnt = s->had_estimate && std::isfinite(s->x.k_drag_per_s) &&
                      s->x.k_drag_per_s > 0.0 && std::isfinite(s->P(kKd, kKd)) &&
                      s->P(kKd, kKd) > 0.0 && s->x.w_W_mps.allFinite();
  x.k_drag_per_s = learnt ? s->x.k_drag_per_s : p.drag_coef_per_s;
  P(kKd, kKd) = learnt ? s->P(kKd, kKd) : p.init_sigma_drag_coef * p.init_sigma_drag_coef;
  x.w_W_mps = learnt ? s->x.w_W_mps : Eigen::Vector2d::Zero();
  P.block<2, 2>(kW, kW) = p.init_sigma_wind_mps * p.init_sigma_wind_mps * Eigen::Matrix2d::Identity();
  P.block<2, 2>(kG, kG) = GustSigma(p, *s) * GustSigma(p, *s) * Eigen::Matrix2d::Identity();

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
  s->drag_n = 0;
  s->drag_acc_sum.setZero();
  s->drag_gyro_sum.setZero();
  s->pending_count = 0;
  for (SensorHealth& h : s->health) {
    h.rejecting_since_ns = -1;
    h.last_horizon_t_ns = -1;  // a fresh filter has no outage to resume from
  }
  Repropagate(p, s);
  return true;
}

void RequestInit(const EskfParams& /*p*/, int64_t t_ns, const InitHint& hint, EskfState* s) {
  if (s->had_estimate) {
    s->previous_yaw_rad = Yaw(s->x.q_WI);
    const double var = s->P(kTh + 2, kTh + 2);
    s->previous_yaw_sigma_rad =
        s->status != Status::kFailed && std::isfinite(var) && var >= 0.0 ? std::sqrt(var) : 0.0;
  }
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
}  // namespace roost::estimator
