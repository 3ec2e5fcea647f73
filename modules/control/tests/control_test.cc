// Cascaded control: mixer allocation and saturation priority, the attitude loop recovering
// from large errors on the simulator's rigid body, and the reference model passing a smooth
// reference unchanged while smoothing a step.
#include <cmath>

#include <gtest/gtest.h>

#include "modules/control/core/control.h"
#include "modules/sim/core/vehicle.h"

namespace roost::control {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

TEST(Mixer, ReproducesThrustAndTorqueInsideTheRange) {
  VehicleModel m;
  const MixerOutput o = Mix(m, 16.0, Vector3d(0.3, -0.2, 0.05));
  EXPECT_NEAR(o.thrust_applied_n, 16.0, 1e-9);
  EXPECT_LT((o.torque_applied_B - Vector3d(0.3, -0.2, 0.05)).norm(), 1e-9);
  EXPECT_FALSE(o.saturated_rp || o.saturated_yaw || o.saturated_thrust);
  // The same wrench through the simulator's own rotor model.
  sim::VehicleParams vp;
  Vector3d f, tau;
  sim::RotorWrench(vp, o.rotor_radps, {1, 1, 1, 1}, &f, &tau);
  EXPECT_NEAR(f.z(), 16.0, 1e-6);
  EXPECT_LT((tau - Vector3d(0.3, -0.2, 0.05)).norm(), 1e-6);
}

TEST(Mixer, YawSaturationKeepsRollAndPitch) {
  VehicleModel m;
  const Vector3d want(0.8, -0.6, 2.0);  // yaw far beyond what the rotors can react
  const MixerOutput o = Mix(m, 16.0, want);
  EXPECT_TRUE(o.saturated_yaw);
  EXPECT_FALSE(o.saturated_rp);
  EXPECT_NEAR(o.torque_applied_B.x(), want.x(), 1e-9);
  EXPECT_NEAR(o.torque_applied_B.y(), want.y(), 1e-9);
  EXPECT_LT(o.torque_applied_B.z(), want.z());
  EXPECT_GE(o.torque_applied_B.z(), 0.0);
  // Roll/pitch beyond the range is scaled, keeping its direction.
  const MixerOutput big = Mix(m, 16.0, Vector3d(8.0, -6.0, 0.0));
  EXPECT_TRUE(big.saturated_rp);
  EXPECT_NEAR(big.torque_applied_B.x() / big.torque_applied_B.y(), 8.0 / -6.0, 1e-9);
}

// Attitude + rate loops + mixer at 1 kHz on the simulator's rigid body, from an initial error.
double Recover(const Quaterniond& q0, double yaw_ref, double seconds, double* min_z) {
  sim::VehicleParams vp;
  sim::VehicleState s;
  s.body.p_WB_m = Vector3d(0, 0, 20);
  s.body.q_WB = q0;
  VehicleModel m;
  AttitudeGains g;
  const double hover = std::sqrt(m.mass_kg * m.gravity_mps2 / 4 / m.k_thrust);
  s.rotor_radps = {hover, hover, hover, hover};
  *min_z = 20;
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) {
    const AttitudeCommand c = AttitudeControl(m, g, Vector3d::Zero(), yaw_ref, Vector3d::Zero(), s.body.q_WB);
    const Vector3d tau = RateControl(m, g, c.omega_ref_B_radps, s.body.omega_B_radps);
    const MixerOutput o = Mix(m, c.thrust_n, tau);
    sim::VehicleInputs in;
    in.rotor_cmd_radps = o.rotor_radps;
    sim::StepVehicle(vp, 0.001, in, &s);
    *min_z = std::min(*min_z, s.body.p_WB_m.z());
  }
  const Quaterniond q_des = DesiredAttitude(Vector3d::UnitZ(), yaw_ref);
  return Eigen::AngleAxisd(s.body.q_WB.conjugate() * q_des).angle();
}

TEST(AttitudeControl, RecoversFromLargeInitialErrors) {
  double min_z = 0;
  const Quaterniond roll90(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()));
  EXPECT_LT(Recover(roll90, 0.0, 2.0, &min_z), 0.02);
  EXPECT_GT(min_z, 15.0) << "lost too much height recovering";
  const Quaterniond pitch_yaw(Eigen::AngleAxisd(2.0, Vector3d::UnitZ()) * Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitY()));
  EXPECT_LT(Recover(pitch_yaw, 0.0, 4.0, &min_z), 0.02);
  const Quaterniond almost_inverted(Eigen::AngleAxisd(3.0, Vector3d(1, 1, 0).normalized()));
  EXPECT_LT(Recover(almost_inverted, 1.0, 4.0, &min_z), 0.02);
}

TEST(AttitudeControl, TiltIsCorrectedBeforeYaw) {
  VehicleModel m;
  AttitudeGains g;
  // 30° roll and 90° yaw error: the commanded rate is mostly about x.
  const Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()) * Eigen::AngleAxisd(0.52, Vector3d::UnitX()));
  const AttitudeCommand c = AttitudeControl(m, g, Vector3d::Zero(), 0.0, Vector3d::Zero(), q);
  EXPECT_LT(c.omega_ref_B_radps.x(), -3.0);
  EXPECT_LE(std::abs(c.omega_ref_B_radps.z()), g.max_rate_z_radps + 1e-12);
}

TEST(PositionControl, ReferenceModelPassesASmoothReferenceAndSmoothsAStep) {
  PositionGains g;
  PositionState s;
  ResetPosition(Vector3d::Zero(), Vector3d(1, 0, 0), &s);
  // Constant-velocity reference consistent with the state: no feedback correction at all.
  for (int i = 0; i < 200; ++i) {
    Reference r;
    r.p_W_m = Vector3d(i * 0.005, 0, 0);
    r.v_W_mps = Vector3d(1, 0, 0);
    const Vector3d a = PositionControl(g, 9.80665, 0.005, r, r.p_W_m, r.v_W_mps, &s);
    // Only the rotor-drag feed-forward remains: d · v.
    EXPECT_LT((a - Vector3d(g.drag_per_mass_hz * 1.0, 0, 0)).norm(), 1e-6);
  }
  // A 5 m step: the model's acceleration is bounded by the limits, not a spike of K_p × 5.
  PositionState t;
  ResetPosition(Vector3d::Zero(), Vector3d::Zero(), &t);
  Reference step;
  step.p_W_m = Vector3d(5, 0, 0);
  const Vector3d a0 = PositionControl(g, 9.80665, 0.005, step, Vector3d::Zero(), Vector3d::Zero(), &t);
  EXPECT_LT(a0.norm(), 9.80665 * std::tan(g.max_tilt_rad) + 1e-9);
  EXPECT_LT(a0.x(), 0.25 * g.kp.x() * 5);
}

TEST(PositionControl, AFarStepIsFlownAtTheCatchUpSpeed) {
  // A 15 m step (GPS back after an outage, the estimate reset): the reference model converges
  // without passing max_catchup_speed_mps, and the vehicle following it ends at the setpoint.
  PositionGains g;
  PositionState s;
  ResetPosition(Vector3d::Zero(), Vector3d::Zero(), &s);
  Reference step;
  step.p_W_m = Vector3d(-9, -12, 0);
  Vector3d p = Vector3d::Zero(), v = Vector3d::Zero();
  double max_speed = 0;
  for (int i = 0; i < 200 * 30; ++i) {  // 30 s at 200 Hz, a point mass following the command
    const Vector3d a = PositionControl(g, 9.80665, 0.005, step, p, v, &s);
    max_speed = std::max(max_speed, s.v_f_W_mps.head<2>().norm());
    v += (a - Vector3d(g.drag_per_mass_hz * v.x(), g.drag_per_mass_hz * v.y(), 0)) * 0.005;
    p += v * 0.005;
  }
  EXPECT_LE(max_speed, g.max_catchup_speed_mps + 1e-9);
  EXPECT_GT(max_speed, 0.9 * g.max_catchup_speed_mps);  // it did fly there, not creep
  EXPECT_LT((p - step.p_W_m).norm(), 0.05);
  // The trajectory's own speed is not limited: the bound is on the difference.
  PositionState t;
  ResetPosition(Vector3d::Zero(), Vector3d(5, 0, 0), &t);
  Reference fast;
  fast.v_W_mps = Vector3d(5, 0, 0);
  for (int i = 0; i < 200; ++i) {
    fast.p_W_m = Vector3d(i * 0.025, 0, 0);
    PositionControl(g, 9.80665, 0.005, fast, fast.p_W_m, fast.v_W_mps, &t);
  }
  EXPECT_NEAR(t.v_f_W_mps.x(), 5.0, 1e-9);
}

TEST(PositionControl, ALargeErrorIsClosedAtAboutTwoMetresASecond) {
  // The reference at the setpoint, the vehicle 3 m away at rest (what the scheduled gains let
  // build up in a GPS outage, met again at full gain when GPS returns): the loop acts on 1 m of
  // it, so the point mass closes it without passing ~kp/kd m/s.
  PositionGains g;
  PositionState s;
  ResetPosition(Vector3d::Zero(), Vector3d::Zero(), &s);
  Reference hold;
  Vector3d p(3.0, 0, 0), v = Vector3d::Zero();
  const Vector3d a0 = PositionControl(g, 9.80665, 0.005, hold, p, v, &s);
  EXPECT_LT(a0.x(), 0.0);
  EXPECT_LE(-a0.x(), g.kp.x() * g.max_position_error_m + 1e-9);  // (also the tilt limit's 6.7 m/s²)
  double max_speed = 0;
  for (int i = 0; i < 200 * 10; ++i) {
    const Vector3d a = PositionControl(g, 9.80665, 0.005, hold, p, v, &s);
    v += a * 0.005;
    p += v * 0.005;
    max_speed = std::max(max_speed, v.head<2>().norm());
  }
  EXPECT_LT(max_speed, 1.25 * g.kp.x() / g.kd.x() * g.max_position_error_m);  // 2.3 m/s with the integrator
  EXPECT_LT(p.head<2>().norm(), 0.05);
}

TEST(PositionControl, GainsFallWithTheHorizontalPositionUncertainty) {
  const PositionGains g;
  const PositionGains same = GainsForUncertainty(g, 1.0, 1.5);
  EXPECT_EQ(same.kp, g.kp);
  EXPECT_EQ(same.ki, g.ki);
  const PositionGains lost = GainsForUncertainty(g, 6.0, 1.5);  // GPS lost for 30 s
  EXPECT_DOUBLE_EQ(lost.kp.x(), g.kp.x() / 16);
  EXPECT_DOUBLE_EQ(lost.ki.y(), g.ki.y() / 16);
  EXPECT_EQ(lost.kp.z(), g.kp.z());  // the baro keeps the height: vertical gains stay
  EXPECT_EQ(lost.kd, g.kd);          // and the velocity damping
  const PositionGains nan = GainsForUncertainty(g, std::nan(""), 1.5);
  EXPECT_EQ(nan.kp, g.kp);
}

TEST(PositionControl, IntegratorDoesNotWindUpWhileSaturated) {
  PositionGains g;
  PositionState s;
  ResetPosition(Vector3d::Zero(), Vector3d::Zero(), &s);
  Reference far;
  far.p_W_m = Vector3d(0, 0, -100);  // wants to go down hard: vertical limit holds it
  for (int i = 0; i < 2000; ++i) PositionControl(g, 9.80665, 0.005, far, Vector3d::Zero(), Vector3d::Zero(), &s);
  EXPECT_LT(std::abs(s.integral_mps2.z()), 0.5);
}

// The flight controller's watch over its companion (companion role): PX4's offboard-loss
// failsafe with its land detector.
TEST(OffboardLoss, FreshSetpointsNoFailsafe) {
  OffboardLossParams p;
  OffboardLossState s;
  for (int64_t t = 0; t < 2'000'000'000; t += 1'000'000) {
    EXPECT_EQ(SuperviseOffboard(p, true, false, 5'000'000, 0.0, t, &s), OffboardFailsafe::kNone);
  }
}

TEST(OffboardLoss, SilenceInFlightLandsThenDisarmsWhenStill) {
  OffboardLossParams p;
  OffboardLossState s;
  EXPECT_EQ(SuperviseOffboard(p, true, false, p.timeout_ns, 0.0, 0, &s), OffboardFailsafe::kNone);
  EXPECT_EQ(SuperviseOffboard(p, true, false, p.timeout_ns + 1, 0.0, 1'000'000, &s), OffboardFailsafe::kLanding);
  // Descending: not landed however long it takes; a NaN speed is not stillness either.
  int64_t t = 2'000'000;
  for (; t < 20'000'000'000; t += 1'000'000) {
    EXPECT_EQ(SuperviseOffboard(p, true, false, t, t % 7 == 0 ? NAN : -0.5, t, &s), OffboardFailsafe::kLanding);
  }
  // On the ground: still for landed_ns, then landed.
  const int64_t still = t;
  for (; t < still + p.landed_ns; t += 1'000'000) {
    EXPECT_EQ(SuperviseOffboard(p, true, false, t, 0.02, t, &s), OffboardFailsafe::kLanding) << t - still;
  }
  EXPECT_EQ(SuperviseOffboard(p, true, false, t, 0.02, t, &s), OffboardFailsafe::kLanded);
  // A companion that comes back does not take the vehicle back: the failsafe holds while armed.
  EXPECT_EQ(SuperviseOffboard(p, true, false, 0, 0.0, t + 1'000'000, &s), OffboardFailsafe::kLanded);
  // Its disarm ends it; the next arming starts clean.
  EXPECT_EQ(SuperviseOffboard(p, false, true, 0, 0.0, t + 2'000'000, &s), OffboardFailsafe::kNone);
  EXPECT_EQ(SuperviseOffboard(p, true, true, 0, 0.0, t + 3'000'000, &s), OffboardFailsafe::kNone);
}

TEST(OffboardLoss, SilenceAtIdleDisarmsAtOnce) {
  OffboardLossParams p;
  OffboardLossState s;
  EXPECT_EQ(SuperviseOffboard(p, true, true, p.timeout_ns + 1, 0.0, 0, &s), OffboardFailsafe::kLanded);
}

TEST(OffboardLoss, DescendThrustHoldsTheSinkRateWithinBounds) {
  const VehicleModel m;
  const double hover = m.mass_kg * m.gravity_mps2;
  EXPECT_NEAR(DescendThrust(m, hover, 0.5, 2.0, -0.5), hover, 1e-12);         // at the sink rate: hover
  EXPECT_GT(DescendThrust(m, hover, 0.5, 2.0, -1.0), hover);                 // sinking too fast: more
  EXPECT_LT(DescendThrust(m, hover, 0.5, 2.0, 0.0), hover);                  // not sinking: less
  EXPECT_DOUBLE_EQ(DescendThrust(m, hover, 0.5, 2.0, -100.0), 1.5 * hover);  // bounded
  EXPECT_DOUBLE_EQ(DescendThrust(m, hover, 0.5, 2.0, 100.0), 0.3 * hover);
  // About a hover thrust learnt in flight (a heavier vehicle than the model): scaled with it.
  EXPECT_NEAR(DescendThrust(m, 1.1 * hover, 0.5, 2.0, -0.5), 1.1 * hover, 1e-12);
  EXPECT_NEAR(DescendThrust(m, 1.1 * hover, 0.5, 2.0, 0.0), 1.1 * DescendThrust(m, hover, 0.5, 2.0, 0.0), 1e-12);
}

}  // namespace
}  // namespace roost::control
