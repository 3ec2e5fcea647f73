#include "modules/control/core/control.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::control {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

double Sign(double x) { return x < 0 ? -1.0 : 1.0; }

// Keeps the horizontal acceleration inside the tilt cone of the vertical one and the vertical
// inside its limits; vertical first (altitude keeps priority over speed).
Vector3d LimitAcceleration(const PositionGains& g, double gravity, const Vector3d& a) {
  Vector3d out = a;
  out.z() = std::clamp(a.z(), -g.max_accel_down_mps2, g.max_accel_up_mps2);
  const double max_h = (out.z() + gravity) * dmath::Tan(g.max_tilt_rad);
  const double h = out.head<2>().norm();
  if (h > max_h && h > 0.0) out.head<2>() *= std::max(max_h, 0.0) / h;
  return out;
}

}  // namespace

void ResetPosition(const Vector3d& p, const Vector3d& v, PositionState* s) {
  s->initialised = true;
  s->p_f_W_m = p;
  s->v_f_W_mps = v;
  s->integral_mps2.setZero();
  s->saturated = false;
}

void ShiftPosition(const Vector3d& dp, PositionState* s) { s->p_f_W_m += dp; }

PositionGains GainsForUncertainty(const PositionGains& g, double sigma_xy_m, double sigma_full_m) {
  if (!(sigma_xy_m > sigma_full_m) || !(sigma_full_m > 0)) return g;  // also a NaN σ: unchanged
  const double f = (sigma_full_m / sigma_xy_m) * (sigma_full_m / sigma_xy_m);
  PositionGains out = g;
  for (int i = 0; i < 2; ++i) {
    out.kp[i] *= f;
    out.ki[i] *= f;
  }
  return out;
}

Vector3d PositionControl(const PositionGains& g, double gravity, double dt, const Reference& r,
                         const Vector3d& p, const Vector3d& v, PositionState* s) {
  if (!s->initialised) ResetPosition(p, v, s);
  // Reference model (semi-implicit Euler at the loop rate).
  const double w = g.prefilter_omega_radps;
  // The model's own acceleration is bounded like the vehicle's: a step becomes a feasible ramp.
  const Vector3d a_f = LimitAcceleration(
      g, gravity,
      r.a_W_mps2 + w * w * (r.p_W_m - s->p_f_W_m) + 2 * g.prefilter_zeta * w * (r.v_W_mps - s->v_f_W_mps));
  Vector3d e_p = s->p_f_W_m - p;
  const double e_xy = e_p.head<2>().norm();
  if (e_xy > g.max_position_error_m) e_p.head<2>() *= g.max_position_error_m / e_xy;
  const Vector3d e_v = s->v_f_W_mps - v;
  s->v_f_W_mps += a_f * dt;
  const Eigen::Vector2d dv = s->v_f_W_mps.head<2>() - r.v_W_mps.head<2>();
  const double dv_n = dv.norm();
  if (dv_n > g.max_catchup_speed_mps) {
    s->v_f_W_mps.head<2>() = r.v_W_mps.head<2>() + dv * (g.max_catchup_speed_mps / dv_n);
  }
  s->p_f_W_m += s->v_f_W_mps * dt;
  const Vector3d drag_ff(g.drag_per_mass_hz * s->v_f_W_mps.x(), g.drag_per_mass_hz * s->v_f_W_mps.y(), 0.0);
  const Vector3d a_pd = a_f + drag_ff + g.kp.cwiseProduct(e_p) + g.kd.cwiseProduct(e_v);
  const Vector3d a_unlimited = a_pd + s->integral_mps2;
  const Vector3d a_cmd = LimitAcceleration(g, gravity, a_unlimited);
  s->saturated = (a_cmd - a_unlimited).norm() > 1e-9;
  // Conditional integration: an axis does not integrate while the limit holds it back in the
  // direction its error pushes.
  for (int i = 0; i < 3; ++i) {
    const double clipped = a_unlimited[i] - a_cmd[i];
    if (s->saturated && clipped * e_p[i] > 0) continue;
    s->integral_mps2[i] = std::clamp(s->integral_mps2[i] + g.ki[i] * e_p[i] * dt,
                                     -g.integral_limit_mps2, g.integral_limit_mps2);
  }
  return a_cmd;
}

Quaterniond DesiredAttitude(const Vector3d& z_des, double yaw) {
  double sy, cy;
  dmath::SinCos(yaw, &sy, &cy);
  const Vector3d x_c(cy, sy, 0.0);
  Vector3d y_b = z_des.cross(x_c);
  if (y_b.norm() < 1e-6) {  // thrust along the heading (90° pitch): use the lateral axis
    const Vector3d y_c(-sy, cy, 0.0);
    y_b = y_c;
  }
  y_b.normalize();
  const Vector3d x_b = y_b.cross(z_des);
  Eigen::Matrix3d R;
  R.col(0) = x_b;
  R.col(1) = y_b;
  R.col(2) = z_des;
  return Quaterniond(R).normalized();
}

AttitudeCommand AttitudeControlQ(const VehicleModel& m, const AttitudeGains& g,
                                 const Quaterniond& q_des, double thrust,
                                 const Vector3d& omega_ff, const Quaterniond& q) {
  AttitudeCommand c;
  c.q_des_WB = q_des;
  Quaterniond e = q.conjugate() * q_des;
  if (e.w() < 0) e.coeffs() = -e.coeffs();  // shortest rotation
  const double n = std::sqrt(e.w() * e.w() + e.z() * e.z());
  Vector3d omega = omega_ff;
  if (n > 1e-9) {
    // q_e = q_xy ⊗ q_z: tilt part first, yaw part separately and slower.
    const double qxy_x = (e.w() * e.x() - e.y() * e.z()) / n;
    const double qxy_y = (e.w() * e.y() + e.x() * e.z()) / n;
    const double qz_w = e.w() / n, qz_z = e.z() / n;
    omega.x() += 2.0 * g.k_xy * qxy_x;
    omega.y() += 2.0 * g.k_xy * qxy_y;
    omega.z() += 2.0 * g.k_z * Sign(qz_w) * qz_z;
  } else {
    // Pure 180° tilt error (w = z = 0): rotate about the body x axis.
    omega.x() += 2.0 * g.k_xy * Sign(e.x());
  }
  const double xy = omega.head<2>().norm();
  if (xy > g.max_rate_xy_radps) omega.head<2>() *= g.max_rate_xy_radps / xy;
  omega.z() = std::clamp(omega.z(), -g.max_rate_z_radps, g.max_rate_z_radps);
  c.omega_ref_B_radps = omega;
  c.thrust_n = std::max(thrust, g.min_thrust_ratio * m.mass_kg * m.gravity_mps2);
  return c;
}

AttitudeCommand AttitudeControl(const VehicleModel& m, const AttitudeGains& g,
                                const Vector3d& a_cmd, double yaw_ref, const Vector3d& omega_ff,
                                const Quaterniond& q) {
  const Vector3d f = a_cmd + Vector3d(0, 0, m.gravity_mps2);
  const Vector3d z_des = f.norm() > 1e-6 ? Vector3d(f.normalized()) : Vector3d::UnitZ();
  const Vector3d z_b = q * Vector3d::UnitZ();
  // Collective thrust: the part of the wanted force along the current body axis.
  const double thrust = m.mass_kg * f.dot(z_b);
  return AttitudeControlQ(m, g, DesiredAttitude(z_des, yaw_ref), thrust, omega_ff, q);
}

Vector3d RateControl(const VehicleModel& m, const AttitudeGains& g, const Vector3d& omega_ref,
                     const Vector3d& omega) {
  const Vector3d J = m.inertia_kgm2;
  const Vector3d alpha = g.k_rate.cwiseProduct(omega_ref - omega);
  return J.cwiseProduct(alpha) + omega.cross(J.cwiseProduct(omega));
}

MixerOutput Mix(const VehicleModel& m, double thrust, const Vector3d& tau) {
  MixerOutput o;
  const double f_min = m.k_thrust * m.rotor_idle_radps * m.rotor_idle_radps;
  const double f_max = m.k_thrust * m.rotor_max_radps * m.rotor_max_radps;
  const double l = m.arm_m, k = m.k_moment;
  // Allocation inverse for the + layout (see header).
  std::array<double, 4> rp = {-tau.y() / (2 * l), tau.x() / (2 * l), tau.y() / (2 * l),
                              -tau.x() / (2 * l)};
  const std::array<double, 4> yaw_unit = {1 / (4 * k), -1 / (4 * k), 1 / (4 * k), -1 / (4 * k)};
  double collective = std::clamp(thrust, 4 * f_min, 4 * f_max) / 4.0;
  o.saturated_thrust = collective * 4 != thrust;
  // Roll/pitch first: if their spread exceeds the range, scale them; then shift the collective
  // so every rotor fits.
  const double lo = *std::min_element(rp.begin(), rp.end());
  const double hi = *std::max_element(rp.begin(), rp.end());
  if (hi - lo > f_max - f_min) {
    const double s = (f_max - f_min) / (hi - lo);
    for (double& v : rp) v *= s;
    o.saturated_rp = true;
  }
  const double lo2 = *std::min_element(rp.begin(), rp.end());
  const double hi2 = *std::max_element(rp.begin(), rp.end());
  const double shifted = std::clamp(collective, f_min - lo2, f_max - hi2);
  if (shifted != collective) o.saturated_thrust = true;
  collective = shifted;
  // Yaw gets the largest share that keeps every rotor inside the range.
  double alpha = 1.0;
  for (int i = 0; i < 4; ++i) {
    const double base = collective + rp[i];
    const double dy = yaw_unit[i] * tau.z();
    if (dy > 0 && base + dy > f_max) alpha = std::min(alpha, (f_max - base) / dy);
    if (dy < 0 && base + dy < f_min) alpha = std::min(alpha, (f_min - base) / dy);
  }
  alpha = std::clamp(alpha, 0.0, 1.0);
  o.saturated_yaw = alpha < 1.0;
  for (int i = 0; i < 4; ++i) {
    o.thrust_n[i] = std::clamp(collective + rp[i] + alpha * yaw_unit[i] * tau.z(), f_min, f_max);
    o.rotor_radps[i] = std::sqrt(o.thrust_n[i] / m.k_thrust);
  }
  const std::array<double, 4>& f = o.thrust_n;
  o.thrust_applied_n = f[0] + f[1] + f[2] + f[3];
  o.torque_applied_B = Vector3d(l * (f[1] - f[3]), l * (f[2] - f[0]), k * (f[0] - f[1] + f[2] - f[3]));
  return o;
}

uint16_t ThrottleForSpeed(const VehicleModel& m, double radps) {
  const double u = std::clamp(radps / m.rotor_max_radps, 0.0, 1.0);
  return static_cast<uint16_t>(std::lround(u * 65535.0));
}

double DescendThrust(const VehicleModel& m, double hover_thrust_n, double speed_mps, double gain_hz, double v_z_mps) {
  const double a_z = gain_hz * (-speed_mps - v_z_mps);
  return std::clamp(hover_thrust_n * (1.0 + a_z / m.gravity_mps2), 0.3 * hover_thrust_n, 1.5 * hover_thrust_n);
}

OffboardFailsafe SuperviseOffboard(const OffboardLossParams& p, bool armed_cmd, bool idle, int64_t setpoint_age_ns,
                                   double v_z_mps, int64_t t_ns, OffboardLossState* s) {
  if (!armed_cmd) {
    // The companion disarmed: whatever happened is over, the next arming starts clean.
    *s = {};
    return OffboardFailsafe::kNone;
  }
  if (s->failsafe == OffboardFailsafe::kNone && setpoint_age_ns > p.timeout_ns) {
    s->failsafe = idle ? OffboardFailsafe::kLanded : OffboardFailsafe::kLanding;
    s->still_since_ns = -1;
  }
  if (s->failsafe == OffboardFailsafe::kLanding) {
    // A NaN speed is not stillness: the landing goes on.
    if (std::abs(v_z_mps) < p.landed_speed_mps) {
      if (s->still_since_ns < 0) s->still_since_ns = t_ns;
      if (t_ns - s->still_since_ns >= p.landed_ns) s->failsafe = OffboardFailsafe::kLanded;
    } else {
      s->still_since_ns = -1;
    }
  }
  return s->failsafe;
}

}  // namespace roost::control
