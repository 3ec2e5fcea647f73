// Drag aiding: the accelerometer as a rotor-drag measurement (eskf.h, "(drag)"). Not in the
// paper; PX4 EKF2's aid_sources/drag is the reference.
#include <algorithm>
#include <cmath>

#include "modules/estimator/core/eskf_internal.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Rotor drag scales with the summed rotor speed, which scales with √thrust.
double ThrustScale(const EskfParams& p, double f_z_mps2) {
  return std::sqrt(std::max(f_z_mps2, 0.0) / p.gravity_mps2);
}

// Air-relative velocity in I: C(q)^T (v − w − g), the wind horizontal.
Vector3d AirVelocityI(const Nominal& x) {
  const Eigen::Vector2d air_W = x.w_W_mps + x.g_W_mps;
  const Vector3d v_air_W = x.v_W_mps - Vector3d(air_W.x(), air_W.y(), 0.0);
  return x.q_WI.conjugate() * v_air_W;
}

}  // namespace

double GustSigma(const EskfParams& p, const EskfState& s) {
  if (s.gust_var_m2ps2 < 0.0) return p.gust_sigma_mps;
  return std::clamp(std::sqrt(s.gust_var_m2ps2), p.gust_sigma_min_mps, p.gust_sigma_mps);
}

Vector2d PredictDrag(const EskfParams& p, const Nominal& x, double f_z_mps2) {
  const double k = x.k_drag_per_s * ThrustScale(p, f_z_mps2);
  return x.b_a_mps2.head<2>() - k * AirVelocityI(x).head<2>();
}

Eigen::Matrix<double, 2, kN> JacobianDrag(const EskfParams& p, const Nominal& x, double f_z_mps2) {
  Eigen::Matrix<double, 2, kN> Hm = Eigen::Matrix<double, 2, kN>::Zero();
  const double s = ThrustScale(p, f_z_mps2);
  const double k = x.k_drag_per_s * s;
  const Matrix3d Rt = x.q_WI.toRotationMatrix().transpose();
  const Vector3d u = AirVelocityI(x);
  Hm.block<2, 3>(0, kV) = -k * Rt.topRows<2>();
  // C(q̂ Exp(δθ))^T y ≈ (I − [δθ]×) C(q̂)^T y = u + [u]× δθ.
  Hm.block<2, 3>(0, kTh) = -k * Skew(u).topRows<2>();
  Hm.block<2, 2>(0, kBa).setIdentity();
  Hm.block<2, 2>(0, kW) = k * Rt.topLeftCorner<2, 2>();
  Hm.block<2, 2>(0, kG) = Hm.block<2, 2>(0, kW);
  Hm.col(kKd) = -s * u.head<2>();
  return Hm;
}

bool FuseDrag(const EskfParams& p, const Vector3d& accel_mean_mps2, const Vector3d& gyro_mean_radps,
              EskfState* s) {
  SensorHealth& h = H(s, Sensor::kDrag);
  if (s->on_ground) {
    // Still on the legs: no drag, but the velocity is known to be zero, which also holds the
    // tilt and the horizontal bias against the accelerometer. Not while it turns (a yaw at the
    // motor cut) or the legs slide.
    ++h.excluded;
    if (p.ground_zero_velocity_sigma_mps > 0.0 && gyro_mean_radps.allFinite() &&
        (gyro_mean_radps - s->x.b_g_radps).norm() < 0.1) {
      Eigen::Matrix<double, 3, kN> Hv = Eigen::Matrix<double, 3, kN>::Zero();
      Hv.block<3, 3>(0, kV).setIdentity();
      const Eigen::Matrix3d R =
          Eigen::Matrix3d::Identity() * (p.ground_zero_velocity_sigma_mps * p.ground_zero_velocity_sigma_mps);
      s->zero_velocity.last_t_ns = s->t_ns;
      return Fuse<3>(Vector3d(-s->x.v_W_mps), Hv, R, p.gate_gps_vel, &s->zero_velocity, s->t_ns, s);
    }
    return false;
  }
  const double f_z = accel_mean_mps2.z() - s->x.b_a_mps2.z();
  // Only in free flight on the rotors: the legs, the ground cushion and fast rotations (rotor
  // lag) break the model, and so would a free fall (no thrust, no rotor drag).
  if (s->on_ground || s->x.p_WI_m.z() < p.drag_min_height_m || f_z < 0.5 * p.gravity_mps2 ||
      f_z > 2.0 * p.gravity_mps2 ||
      (gyro_mean_radps - s->x.b_g_radps).norm() > p.drag_max_rate_radps) {
    ++h.excluded;
    return false;
  }
  if (!accel_mean_mps2.allFinite()) {
    ++h.invalid;
    return false;
  }
  h.last_t_ns = s->t_ns;
  const Vector2d r = accel_mean_mps2.head<2>() - PredictDrag(p, s->x, f_z);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * (p.drag_sigma_mps2 * p.drag_sigma_mps2);
  // The gusts' strength, learnt while GPS pins the velocity (then the gust states follow the
  // air); kept while it is lost.
  if (GpsAiding(p, *s, s->t_ns)) {
    const double g2 = 0.5 * s->x.g_W_mps.squaredNorm();
    const double a = std::min(1.0, p.drag_samples * 1e-3 / p.gust_learn_tau_s);
    s->gust_var_m2ps2 = s->gust_var_m2ps2 < 0.0 ? g2 : s->gust_var_m2ps2 + a * (g2 - s->gust_var_m2ps2);
  }
  if (Fuse<2>(r, JacobianDrag(p, s->x, f_z), R, p.gate_drag, &h, s->t_ns, s)) return true;
  // The clock of the reset below runs only while GPS is lost: rejections with GPS aiding (gusts
  // the gust states do not follow) say nothing of a drifted velocity, and counted from before
  // the outage they opened the velocity up within a second of it (3300000-class gusts: a drag
  // sample then pulled it 4 m/s off).
  if (GpsAiding(p, *s, s->t_ns)) h.rejecting_since_ns = s->t_ns;
  // Sustained rejection while GPS is lost: the velocity has drifted further than its covariance
  // admits, and the gate now refuses the one measurement that could bring it back (a campaign
  // run flew 55 m from the pad at 3 m/s while the estimate hovered over it). The velocity is
  // opened up, not the wind: with GPS gone nothing else tells the wind.
  if (p.drag_reset_sigma_v_mps > 0.0 && SustainedRejection(p, h, s->t_ns) && !GpsAiding(p, *s, s->t_ns)) {
    SetBlockVariance(kV, 3, p.drag_reset_sigma_v_mps * p.drag_reset_sigma_v_mps, &s->P);
    ++h.resets;
    h.rejecting_since_ns = -1;
  }
  return false;
}

}  // namespace roost::estimator
