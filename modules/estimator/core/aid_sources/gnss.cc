// GNSS aiding: position with the antenna lever arm and the receiver's correlated error (Eq. 2a),
// velocity with ω × lever arm (Eq. 2b), the resets after sustained rejection, and GpsAiding().
#include <algorithm>
#include <cmath>

#include "modules/estimator/core/eskf_internal.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

// The white part of a reported accuracy: what is left after the correlated error the b_gps
// states model, never below the configured white noise.
double WhiteSigma(double reported, double correlated, double floor) {
  const double w2 = reported * reported - correlated * correlated;
  return w2 > floor * floor ? std::sqrt(w2) : floor;
}

// Position to the fix, the receiver's correlated error to its steady state. Returns the step,
// which the caller reports (one report per update: a second would overwrite the first's step).
// `axes` 2: horizontal only (the baro kept the height through the outage; a GPS height is worse).
Vector3d ResetPositionToGps(const EskfParams& p, const Pending& m, int axes, SensorHealth* hp, EskfState* s) {
  const Vector3d p_old = s->x.p_WI_m;
  const Vector3d p_fix = m.a - s->x.q_WI * s->x.p_IG_m;
  s->x.b_gps_W_m.head(axes).setZero();
  s->x.p_WI_m.head(axes) = p_fix.head(axes);
  const Vector3d gm(p.gps_bias_sigma_h_m, p.gps_bias_sigma_h_m, p.gps_bias_sigma_v_m);
  const Vector3d w(p.gps_pos_sigma_h_m, p.gps_pos_sigma_h_m, p.gps_pos_sigma_v_m);
  for (int i = 0; i < axes; ++i) {
    ZeroCrossCovariance(kP + i, 1, &s->P);
    ZeroCrossCovariance(kBgps + i, 1, &s->P);
    s->P(kP + i, kP + i) = gm[i] * gm[i] + w[i] * w[i];
    s->P(kBgps + i, kBgps + i) = gm[i] * gm[i];
    s->P(kP + i, kBgps + i) = s->P(kBgps + i, kP + i) = -gm[i] * gm[i];
  }
  ++hp->resets;
  hp->rejecting_since_ns = -1;
  return s->x.p_WI_m - p_old;
}

Vector3d ResetVelocityToGps(const EskfParams& p, const Pending& m, int axes, SensorHealth* hv, EskfState* s) {
  const Vector3d v_old = s->x.v_W_mps;
  const Vector3d v_fix = m.b - s->x.q_WI * (s->horizon_gyro_radps - s->x.b_g_radps).cross(s->x.p_IG_m);
  s->x.v_W_mps.head(axes) = v_fix.head(axes);
  for (int i = 0; i < axes; ++i) SetBlockVariance(kV + i, 1, p.gps_vel_sigma_mps * p.gps_vel_sigma_mps, &s->P);
  ++hv->resets;
  hv->rejecting_since_ns = -1;
  return s->x.v_W_mps - v_old;
}

}  // namespace

void FuseGps(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& hp = H(s, Sensor::kGpsPos);
  SensorHealth& hv = H(s, Sensor::kGpsVel);
  const bool resumed = hp.last_horizon_t_ns >= 0 && m.t_ns - hp.last_horizon_t_ns > p.gps_resume_reset_ns;
  if (resumed && s->x.p_WI_m.z() < p.gps_reset_min_height_m) {
    // In the touch-down the step waits, like the other resets (the landing chased a 0.8 m
    // resume step along the ground and tipped over, campaign 1400000 run 404): not fused
    // either, and still an outage for the next fix (last_horizon_t_ns is left where it was).
    return;
  }
  hp.last_horizon_t_ns = m.t_ns;
  if (resumed) {
    // Back from an outage: the dead-reckoned horizontal state is replaced, not corrected.
    const Vector3d dp = ResetPositionToGps(p, m, 2, &hp, s);
    const Vector3d dv = ResetVelocityToGps(p, m, 2, &hv, s);
    ReportReset(s, dp, dv, 0.0, 0.0);
    return;
  }
  const Vector3d rp = m.a - PredictGpsPos(s->x);
  const double sh = WhiteSigma(m.c.x(), p.gps_bias_sigma_h_m, p.gps_pos_sigma_h_m);
  const double sv = WhiteSigma(m.c.y(), p.gps_bias_sigma_v_m, p.gps_pos_sigma_v_m);
  const double svel = std::max(m.c.z(), p.gps_vel_sigma_mps);
  const Eigen::Matrix3d Rp = Eigen::Vector3d(sh * sh, sh * sh, sv * sv).asDiagonal();
  if (!Fuse<3>(rp, JacobianGpsPos(s->x), Rp, p.gate_gps_pos, &hp, m.t_ns, s) &&
      SustainedRejection(p, hp, m.t_ns) && s->x.p_WI_m.z() >= p.gps_reset_min_height_m) {
    // (Below gps_reset_min_height_m the reset waits: a metres-long step in the touch-down made
    // the landing chase it along the ground and tip over, issue 17.)
    // The receiver and the filter disagree for too long: believe the receiver, in the
    // horizontal only while the baro holds the height (a GPS jump's 3.3 m height step in the
    // final descent, undone by the baro 50 ms later, had already moved the references down
    // with it: campaign 3700000 run 17 plunged at 1.4 m/s and crashed).
    const SensorHealth& hb = H(s, Sensor::kBaro);
    const bool baro_holds = hb.last_t_ns >= 0 && m.t_ns - hb.last_t_ns <= p.baro_timeout_ns &&
                            (hb.rejecting_since_ns < 0 || m.t_ns - hb.rejecting_since_ns <= 1'000'000'000);
    ReportReset(s, ResetPositionToGps(p, m, baro_holds ? 2 : 3, &hp, s), Vector3d::Zero(), 0.0, 0.0);
  }
  const Vector3d rv = m.b - PredictGpsVel(s->x, s->horizon_gyro_radps);
  const Eigen::Matrix3d Rv = Eigen::Matrix3d::Identity() * (svel * svel);
  if (!Fuse<3>(rv, JacobianGpsVel(s->x, s->horizon_gyro_radps), Rv, p.gate_gps_vel, &hv, m.t_ns,
               s) &&
      SustainedRejection(p, hv, m.t_ns)) {
    ReportReset(s, Vector3d::Zero(), ResetVelocityToGps(p, m, 3, &hv, s), 0.0, 0.0);
  }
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
  if (Running(*s)) {
    const Vector3d acc(std::isfinite(m.h_acc_m) ? m.h_acc_m : 0.0, std::isfinite(m.v_acc_m) ? m.v_acc_m : 0.0,
                       std::isfinite(m.s_acc_mps) ? m.s_acc_mps : 0.0);
    QueueMeasurement({kKindGps, m.t_ns, m.p_W_m, m.v_W_mps, acc}, Sensor::kGpsPos, s);
  }
}

bool GpsAiding(const EskfParams& p, const EskfState& s, int64_t now_ns) {
  const SensorHealth& h = s.health[static_cast<int>(Sensor::kGpsPos)];
  return h.last_t_ns >= 0 && now_ns - h.last_t_ns <= p.gps_timeout_ns &&
         (h.rejecting_since_ns < 0 || now_ns - h.rejecting_since_ns <= 1'000'000'000);
}
}  // namespace roost::estimator
