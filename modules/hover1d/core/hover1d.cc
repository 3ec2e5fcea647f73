#include "modules/hover1d/core/hover1d.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::hover1d {

AccelReading StepPlant(const PlantParams& p, double dt, double thrust_cmd_n, uint64_t seed,
                       PlantState* s) {
  sim::Rng rng = sim::ResumeRng(seed, s->initialised, s->rng);
  if (!s->initialised) {
    s->accel_bias_mps2 = rng.Normal(p.accel_turn_on_bias_sigma);
    s->initialised = true;
  }

  const double cmd = std::clamp(thrust_cmd_n, 0.0, p.max_thrust_n);
  // Exact discretisation of the first-order motor, so the response does not depend on dt.
  const double alpha = 1.0 - dmath::Exp(-dt / p.motor_tau_s);
  s->thrust_n += alpha * (cmd - s->thrust_n);

  const double weight = p.mass_kg * p.gravity_mps2;
  // Net force; the ground's normal force is whatever makes it zero while resting.
  double force = s->thrust_n - p.drag_ns_per_m * s->vz_mps - weight;
  if (s->on_ground && force <= 0.0) {
    force = 0.0;
    s->vz_mps = 0.0;
  } else {
    s->on_ground = false;
    // Semi-implicit Euler: velocity first, then position with the new velocity.
    s->vz_mps += force / p.mass_kg * dt;
    s->z_m += s->vz_mps * dt;
    if (s->z_m <= 0.0) {
      s->z_m = 0.0;
      s->vz_mps = 0.0;
      s->on_ground = true;
      force = 0.0;
    }
  }

  s->accel_bias_mps2 += rng.Normal(p.accel_bias_walk * std::sqrt(dt));
  // What an accelerometer senses: every force but gravity.
  const double specific_force = (force + weight) / p.mass_kg;
  const double measured =
      specific_force + s->accel_bias_mps2 + rng.Normal(p.accel_noise_density / std::sqrt(dt));
  const double scale = p.accel_range_mps2 / 32768.0;
  const double c = std::clamp(std::nearbyint(measured / scale), -32768.0, 32767.0);
  s->rng = rng.state();
  return {static_cast<int32_t>(c), scale, specific_force};
}

int32_t SampleAltimeter(const AltimeterParams& p, double dt, double z_true_m, uint64_t seed,
                        AltimeterState* s) {
  sim::Rng rng = sim::ResumeRng(seed, s->initialised, s->rng);
  if (!s->initialised) {
    s->drift_m = rng.Normal(p.drift_sigma_m);
    s->initialised = true;
  }
  // First-order Gauss–Markov drift with steady-state σ drift_sigma_m.
  const double phi = dmath::Exp(-dt / p.drift_tau_s);
  s->drift_m = phi * s->drift_m + rng.Normal(p.drift_sigma_m * std::sqrt(1.0 - phi * phi));
  const double z = z_true_m + s->drift_m + rng.Normal(p.white_sigma_m);
  s->rng = rng.state();
  return static_cast<int32_t>(std::nearbyint(z / p.resolution_m));
}

void PropagateEstimator(const EstimatorParams& p, double dt, double f, EstimatorState* s) {
  if (!s->initialised) {
    // At rest on the ground the specific force is g plus bias: average it for the bias.
    s->accel_sum += f;
    if (++s->init_count >= p.init_samples) {
      s->x[2] = s->accel_sum / s->init_count - p.gravity_mps2;
      s->initialised = true;
    }
    return;
  }
  const double a = f - s->x[2] - p.gravity_mps2;
  s->x[0] += s->x[1] * dt + 0.5 * a * dt * dt;
  s->x[1] += a * dt;
  // F = [[1, dt, -dt²/2], [0, 1, -dt], [0, 0, 1]];  P = F P Fᵀ + Q.
  const double F[9] = {1, dt, -0.5 * dt * dt, 0, 1, -dt, 0, 0, 1};
  double FP[9] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) FP[3 * i + j] += F[3 * i + k] * s->P[3 * k + j];
  double P[9] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) P[3 * i + j] += FP[3 * i + k] * F[3 * j + k];
  const double qa = p.accel_noise_density * p.accel_noise_density * dt;
  P[4] += qa;
  P[0] += 0.25 * qa * dt * dt;
  P[1] += 0.5 * qa * dt;
  P[3] += 0.5 * qa * dt;
  P[8] += p.accel_bias_walk * p.accel_bias_walk * dt;
  for (int i = 0; i < 9; ++i) s->P[i] = P[i];
}

bool UpdateAltimeter(const EstimatorParams& p, double z_meas, EstimatorState* s) {
  if (!s->initialised) return false;
  const double r = p.altimeter_sigma_m * p.altimeter_sigma_m;
  const double innov = z_meas - s->x[0];
  const double S = s->P[0] + r;
  s->last_nis = innov * innov / S;
  if (s->last_nis > p.gate_chi2) {
    ++s->rejected;
    return false;
  }
  const double K[3] = {s->P[0] / S, s->P[3] / S, s->P[6] / S};
  for (int i = 0; i < 3; ++i) s->x[i] += K[i] * innov;
  // Joseph form keeps P symmetric positive definite: P = (I-KH) P (I-KH)ᵀ + K R Kᵀ.
  double IKH[9] = {1 - K[0], 0, 0, -K[1], 1, 0, -K[2], 0, 1};
  double A[9] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) A[3 * i + j] += IKH[3 * i + k] * s->P[3 * k + j];
  double P[9] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) P[3 * i + j] += A[3 * i + k] * IKH[3 * j + k];
      P[3 * i + j] += K[i] * r * K[j];
    }
  for (int i = 0; i < 9; ++i) s->P[i] = P[i];
  ++s->accepted;
  return true;
}

double ControlThrust(const ControllerParams& p, double dt, double z_ref, double vz_ref, double z,
                     double vz, ControllerState* s) {
  const double ez = z_ref - z;
  const double a_cmd = p.kp * ez + p.kd * (vz_ref - vz) + s->integral_mps2;
  const double thrust = p.mass_kg * (p.gravity_mps2 + a_cmd);
  const double clamped = std::clamp(thrust, 0.0, p.max_thrust_n);
  // Conditional integration: do not integrate further into a saturated output.
  const bool saturated_up = thrust >= p.max_thrust_n && ez > 0;
  const bool saturated_down = thrust <= 0.0 && ez < 0;
  if (!saturated_up && !saturated_down) {
    s->integral_mps2 =
        std::clamp(s->integral_mps2 + p.ki * ez * dt, -p.i_limit_mps2, p.i_limit_mps2);
  }
  return clamped;
}

void StepSequencer(const SequencerParams& p, double dt, double z_est, double vz_est,
                   bool failsafe, SequencerState* s) {
  s->phase_time_s += dt;
  auto enter = [s](Phase ph) {
    s->phase = ph;
    s->phase_time_s = 0.0;
  };
  if (failsafe && (s->phase == Phase::kClimb || s->phase == Phase::kHover)) {
    enter(Phase::kDescend);
  }
  switch (s->phase) {
    case Phase::kGround:
      s->motors_on = false;
      s->z_ref_m = 0.0;
      s->vz_ref_mps = 0.0;
      if (s->sortie >= p.sorties) {
        enter(Phase::kDone);
      } else if (s->phase_time_s >= p.ground_wait_s && !failsafe) {
        s->z_ref_m = std::max(0.0, z_est);
        enter(Phase::kClimb);
      }
      break;
    case Phase::kClimb:
      s->motors_on = true;
      s->vz_ref_mps = p.climb_mps;
      s->z_ref_m = std::min(p.hover_altitude_m, s->z_ref_m + p.climb_mps * dt);
      if (s->z_ref_m >= p.hover_altitude_m) {
        s->vz_ref_mps = 0.0;
        enter(Phase::kHover);
      }
      break;
    case Phase::kHover:
      s->motors_on = true;
      s->z_ref_m = p.hover_altitude_m;
      s->vz_ref_mps = 0.0;
      if (s->phase_time_s >= p.hover_s) enter(Phase::kDescend);
      break;
    case Phase::kDescend:
      s->motors_on = true;
      s->vz_ref_mps = -p.descend_mps;
      s->z_ref_m -= p.descend_mps * dt;
      // Touch-down: the reference is well below us and yet we do not move. A descending vehicle
      // in the air moves, so this cannot fire in flight, whatever the altimeter drift says.
      if (s->z_ref_m < z_est - p.touchdown_margin_m && std::abs(vz_est) < p.touchdown_speed_mps) {
        s->still_time_s += dt;
      } else {
        s->still_time_s = 0.0;
      }
      if (s->still_time_s >= p.touchdown_time_s) {
        s->still_time_s = 0.0;
        s->motors_on = false;
        s->z_ref_m = 0.0;
        s->vz_ref_mps = 0.0;
        ++s->sortie;
        enter(Phase::kGround);
      }
      break;
    case Phase::kDone:
      s->motors_on = false;
      s->z_ref_m = 0.0;
      s->vz_ref_mps = 0.0;
      break;
  }
}

}  // namespace roost::hover1d
