#include "modules/sim/core/vehicle.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::sim {
namespace {

struct Derivative {
  Eigen::Vector3d dp, dv;
  Eigen::Vector4d dq;  // w, x, y, z
  Eigen::Vector3d dw;
};

Eigen::Vector4d Coeffs(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond FromCoeffs(const Eigen::Vector4d& c) {
  return Eigen::Quaterniond(c[0], c[1], c[2], c[3]);
}

}  // namespace

void LegWrench(const VehicleParams& p, const RigidState& s, Eigen::Vector3d* f_W,
               Eigen::Vector3d* tau_B, std::array<bool, 4>* contact) {
  // Written out in scalars, in the association Eigen 3.4's SSE2 code gives `a + R * b`
  // (rows 0-1 in one packet: (m0 + m1) + m2; row 2 alone: m0 + (m1 + m2)) and `Rᵀ * f`
  // ((m0 + m1) + m2), so the bits are those of the vector form (sim_core_test compares the two);
  // the world steps this five times a tick, and the vector form's temporaries made it a third
  // of a resting vehicle's tick.
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  const Eigen::Vector3d& w = s.omega_B_radps;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r_B = LegPosition(p, i);
    const double rx = r_B.x(), ry = r_B.y(), rz = r_B.z();
    const double x_z = s.p_WB_m.z() + (R(2, 0) * rx + (R(2, 1) * ry + R(2, 2) * rz));
    const bool in_contact = x_z < 0.0;
    if (contact) (*contact)[i] = in_contact;
    if (!in_contact) continue;
    // ω × r_B, then R into W.
    const double cx = w.y() * rz - w.z() * ry, cy = w.z() * rx - w.x() * rz, cz = w.x() * ry - w.y() * rx;
    const double vx = s.v_W_mps.x() + ((R(0, 0) * cx + R(0, 1) * cy) + R(0, 2) * cz);
    const double vy = s.v_W_mps.y() + ((R(1, 0) * cx + R(1, 1) * cy) + R(1, 2) * cz);
    const double vz = s.v_W_mps.z() + (R(2, 0) * cx + (R(2, 1) * cy + R(2, 2) * cz));
    const double fn = std::max(0.0, -p.ground_stiffness_npm * x_z - p.ground_damping_nspm * vz);
    double lx = 0.0, ly = 0.0;
    // Regularised Coulomb friction: full μ·N above 5 cm/s of slip, linear below (keeps the
    // contact smooth enough for RK4 at 1 kHz and lets a resting vehicle stay put).
    const double slip = std::sqrt(vx * vx + vy * vy);
    if (slip > 1e-9) {
      const double scale = p.friction_mu * fn * std::min(1.0, slip / 0.05) / slip;
      lx = -scale * vx;
      ly = -scale * vy;
    }
    fx += lx;
    fy += ly;
    fz += fn;
    // r_B × (Rᵀ f).
    const double gx = (R(0, 0) * lx + R(1, 0) * ly) + R(2, 0) * fn;
    const double gy = (R(0, 1) * lx + R(1, 1) * ly) + R(2, 1) * fn;
    const double gz = (R(0, 2) * lx + R(1, 2) * ly) + R(2, 2) * fn;
    tx += ry * gz - rz * gy;
    ty += rz * gx - rx * gz;
    tz += rx * gy - ry * gx;
  }
  *f_W = Eigen::Vector3d(fx, fy, fz);
  *tau_B = Eigen::Vector3d(tx, ty, tz);
}

namespace {

Derivative Dynamics(const VehicleParams& p, const RigidState& s, const VehicleInputs& in,
                    const Eigen::Vector3d& f_rot_B, const Eigen::Vector3d& tau_rot_B,
                    double rotor_sum) {
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  const Eigen::Vector3d v_rel_B = R.transpose() * (s.v_W_mps - in.wind_W_mps);
  const Eigen::Vector3d f_drag_B(-p.rotor_drag * rotor_sum * v_rel_B.x(),
                                 -p.rotor_drag * rotor_sum * v_rel_B.y(), 0.0);
  Eigen::Vector3d f_legs_W, tau_legs_B;
  LegWrench(p, s, &f_legs_W, &tau_legs_B, nullptr);
  Derivative d;
  d.dp = s.v_W_mps;
  d.dv = (R * (f_rot_B + f_drag_B) + f_legs_W + in.force_ext_W_n) / p.mass_kg -
         Eigen::Vector3d(0, 0, p.gravity_mps2);
  const Eigen::Quaterniond w(0, s.omega_B_radps.x(), s.omega_B_radps.y(), s.omega_B_radps.z());
  d.dq = 0.5 * Coeffs(s.q_WB * w);
  const Eigen::Vector3d J = p.inertia_kgm2;
  const Eigen::Vector3d Jw = J.cwiseProduct(s.omega_B_radps);
  d.dw = (tau_rot_B + tau_legs_B - s.omega_B_radps.cross(Jw)).cwiseQuotient(J);
  return d;
}

RigidState Add(const RigidState& s, const Derivative& d, double h) {
  RigidState o;
  o.p_WB_m = s.p_WB_m + h * d.dp;
  o.v_W_mps = s.v_W_mps + h * d.dv;
  o.q_WB = FromCoeffs(Coeffs(s.q_WB) + h * d.dq);  // unnormalised inside the RK4 stages
  o.omega_B_radps = s.omega_B_radps + h * d.dw;
  return o;
}

}  // namespace

Eigen::Vector3d RotorPosition(const VehicleParams& p, int i) {
  static const double kX[4] = {1, 0, -1, 0}, kY[4] = {0, 1, 0, -1};
  return {p.arm_m * kX[i], p.arm_m * kY[i], 0.0};
}

// Front and back spin clockwise seen from above (reaction torque +z), left and right
// counter-clockwise (−z).
double RotorSpin(int i) { return (i % 2 == 0) ? 1.0 : -1.0; }

Eigen::Vector3d LegPosition(const VehicleParams& p, int i) {
  static const double kX[4] = {1, -1, -1, 1}, kY[4] = {1, 1, -1, -1};
  return {p.leg_half_span_m * kX[i], p.leg_half_span_m * kY[i], -p.leg_height_m};
}

void RotorWrench(const VehicleParams& p, const std::array<double, 4>& radps,
                 const std::array<double, 4>& eff, Eigen::Vector3d* f_B, Eigen::Vector3d* tau_B) {
  f_B->setZero();
  tau_B->setZero();
  for (int i = 0; i < 4; ++i) {
    const double t = eff[i] * p.k_thrust * radps[i] * radps[i];
    const Eigen::Vector3d f(0, 0, t);
    *f_B += f;
    *tau_B += RotorPosition(p, i).cross(f) + Eigen::Vector3d(0, 0, RotorSpin(i) * p.k_moment * t);
  }
}

double RotorSpeedForThrust(const VehicleParams& p, double t_n) {
  return std::clamp(std::sqrt(std::max(0.0, t_n) / p.k_thrust), 0.0, p.rotor_max_radps);
}

void StepVehicle(const VehicleParams& p, double dt, const VehicleInputs& in, VehicleState* s) {
  std::array<double, 4> cmd_radps;
  bool rotors_idle = true;
  for (int i = 0; i < 4; ++i) {
    cmd_radps[i] = std::clamp(in.rotor_cmd_radps[i], 0.0, p.rotor_max_radps);
    rotors_idle = rotors_idle && s->rotor_radps[i] == 0.0 && cmd_radps[i] == 0.0;
  }
  const bool pushed = !(in.force_ext_W_n.array() == 0.0).all();
  if (s->held) {
    if (rotors_idle && !pushed) return;
    s->held = false;
    s->still_s = 0.0;
  }
  double rotor_sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double cmd = cmd_radps[i];
    const double tau = cmd > s->rotor_radps[i] ? p.rotor_tau_up_s : p.rotor_tau_down_s;
    // At its command (a rotor at rest, say) the lag adds +0: skipped, the same bits.
    if (cmd != s->rotor_radps[i]) {
      s->rotor_radps[i] += (1.0 - dmath::Exp(-dt / tau)) * (cmd - s->rotor_radps[i]);
      // The first-order lag alone never arrives: a rotor commanded to stop ran on at 1e-323
      // rad/s, in denormals, from every landing to the next take-off. Within a milliradian per
      // second (thrust below 1e-11 N) it is at its command.
      if (std::abs(cmd - s->rotor_radps[i]) < kRotorSettledRadps) s->rotor_radps[i] = cmd;
    }
    rotor_sum += s->rotor_radps[i];
  }
  Eigen::Vector3d f_B, tau_B;
  RotorWrench(p, s->rotor_radps, in.rotor_efficiency, &f_B, &tau_B);

  const RigidState& x = s->body;
  const Derivative k1 = Dynamics(p, x, in, f_B, tau_B, rotor_sum);
  const Derivative k2 = Dynamics(p, Add(x, k1, dt / 2), in, f_B, tau_B, rotor_sum);
  const Derivative k3 = Dynamics(p, Add(x, k2, dt / 2), in, f_B, tau_B, rotor_sum);
  const Derivative k4 = Dynamics(p, Add(x, k3, dt), in, f_B, tau_B, rotor_sum);
  Derivative sum;
  sum.dp = (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp) / 6;
  sum.dv = (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv) / 6;
  sum.dq = (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq) / 6;
  sum.dw = (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw) / 6;
  RigidState next = Add(x, sum, dt);
  next.q_WB.normalize();
  // Specific force at the CoM: total acceleration minus gravity, in B (from the final slope).
  const Eigen::Vector3d a_W = sum.dv + Eigen::Vector3d(0, 0, p.gravity_mps2);
  s->specific_force_B_mps2 = next.q_WB.conjugate() * a_W;
  s->body = next;
  Eigen::Vector3d f_legs, tau_legs;
  LegWrench(p, s->body, &f_legs, &tau_legs, &s->leg_contact);

  // Static friction. What the regularised friction leaves (a slip under its 1e-9 m/s cut-off,
  // the springs' last 1e-15 m/s) would never end; a real vehicle on a pad is still.
  const bool on_legs = std::all_of(s->leg_contact.begin(), s->leg_contact.end(), [](bool c) { return c; });
  if (rotors_idle && !pushed && on_legs && s->body.v_W_mps.norm() < p.static_speed_mps &&
      s->body.omega_B_radps.norm() < p.static_rate_radps) {
    s->still_s += dt;
    if (s->still_s >= p.static_hold_s) {
      s->held = true;
      s->body.v_W_mps.setZero();
      s->body.omega_B_radps.setZero();
      s->specific_force_B_mps2 = s->body.q_WB.conjugate() * Eigen::Vector3d(0, 0, p.gravity_mps2);
    }
  } else {
    s->still_s = 0.0;
  }
}

double MechanicalEnergy(const VehicleParams& p, const RigidState& s) {
  const double kin = 0.5 * p.mass_kg * s.v_W_mps.squaredNorm() +
                     0.5 * s.omega_B_radps.dot(p.inertia_kgm2.cwiseProduct(s.omega_B_radps));
  return kin + p.mass_kg * p.gravity_mps2 * s.p_WB_m.z();
}

Eigen::Vector3d AngularMomentumW(const VehicleParams& p, const RigidState& s) {
  return s.q_WB * p.inertia_kgm2.cwiseProduct(s.omega_B_radps);
}

}  // namespace roost::sim
