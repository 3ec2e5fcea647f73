#include "modules/sim/core/vehicle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "modules/sim/core/random.h"

namespace roost::sim {
namespace {

VehicleState Airborne(double z) {
  VehicleState s;
  s.body.p_WB_m = {0, 0, z};
  return s;
}

// Bit-equality of two rigid states, field by field (never over padding).
bool SameBits(const RigidState& a, const RigidState& b) {
  return std::memcmp(a.p_WB_m.data(), b.p_WB_m.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.v_W_mps.data(), b.v_W_mps.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.q_WB.coeffs().data(), b.q_WB.coeffs().data(), sizeof(double) * 4) == 0 &&
         std::memcmp(a.omega_B_radps.data(), b.omega_B_radps.data(), sizeof(double) * 3) == 0;
}

// The contact model in Eigen's vector form, as it was written before LegWrench went to scalars.
void LegWrenchVectorForm(const VehicleParams& p, const RigidState& s, Eigen::Vector3d* f_W, Eigen::Vector3d* tau_B) {
  f_W->setZero();
  tau_B->setZero();
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r_B = LegPosition(p, i);
    const Eigen::Vector3d x_W = s.p_WB_m + R * r_B;
    if (!(x_W.z() < 0.0)) continue;
    const Eigen::Vector3d v_W = s.v_W_mps + R * s.omega_B_radps.cross(r_B);
    const double fn = std::max(0.0, -p.ground_stiffness_npm * x_W.z() - p.ground_damping_nspm * v_W.z());
    Eigen::Vector3d f(0, 0, fn);
    const Eigen::Vector2d vt(v_W.x(), v_W.y());
    const double slip = vt.norm();
    if (slip > 1e-9) {
      const double scale = p.friction_mu * fn * std::min(1.0, slip / 0.05) / slip;
      f.x() = -scale * vt.x();
      f.y() = -scale * vt.y();
    }
    *f_W += f;
    *tau_B += r_B.cross(R.transpose() * f);
  }
}

// LegWrench is written in scalars for speed; its bits must stay the vector form's (every
// campaign's digests and the replay goldens rest on them), here over random resting and
// bouncing states with one to four legs down.
TEST(VehicleTest, TheScalarContactModelGivesTheVectorFormsBits) {
  const VehicleParams p;
  Rng rng(20261225);
  int compared = 0;
  for (int k = 0; k < 20000; ++k) {
    RigidState s;
    s.p_WB_m = {rng.Normal(2.0), rng.Normal(2.0), p.leg_height_m + rng.Normal(0.01)};
    s.v_W_mps = {rng.Normal(0.2), rng.Normal(0.2), rng.Normal(0.3)};
    s.q_WB = Eigen::Quaterniond(1, rng.Normal(0.05), rng.Normal(0.05), rng.Normal(1.0)).normalized();
    s.omega_B_radps = {rng.Normal(0.5), rng.Normal(0.5), rng.Normal(0.5)};
    Eigen::Vector3d f, tau, f_ref, tau_ref;
    std::array<bool, 4> contact{};
    LegWrench(p, s, &f, &tau, &contact);
    LegWrenchVectorForm(p, s, &f_ref, &tau_ref);
    ASSERT_EQ(std::memcmp(f.data(), f_ref.data(), sizeof(double) * 3), 0) << "state " << k;
    ASSERT_EQ(std::memcmp(tau.data(), tau_ref.data(), sizeof(double) * 3), 0) << "state " << k;
    compared += contact[0] || contact[1] || contact[2] || contact[3];
  }
  EXPECT_GT(compared, 10000);  // most states touch
}

TEST(VehicleTest, HoverThrustEqualsWeightWithinHalfAPercent) {
  VehicleParams p;
  VehicleState s = Airborne(5.0);
  const double w = RotorSpeedForThrust(p, p.mass_kg * p.gravity_mps2 / 4);
  VehicleInputs in;
  in.rotor_cmd_radps = {w, w, w, w};
  s.rotor_radps = in.rotor_cmd_radps;
  for (int k = 0; k < 2000; ++k) StepVehicle(p, 1e-3, in, &s);
  Eigen::Vector3d f, tau;
  RotorWrench(p, s.rotor_radps, in.rotor_efficiency, &f, &tau);
  EXPECT_NEAR(f.z(), p.mass_kg * p.gravity_mps2, 0.005 * p.mass_kg * p.gravity_mps2);
  EXPECT_NEAR(s.body.v_W_mps.norm(), 0.0, 1e-9);
  EXPECT_NEAR(s.body.p_WB_m.z(), 5.0, 1e-9);
  EXPECT_LT(tau.norm(), 1e-12);  // + configuration, equal speeds: no net torque
  EXPECT_NEAR(s.specific_force_B_mps2.z(), p.gravity_mps2, 1e-9);
  EXPECT_LT(w, p.rotor_max_radps);
}

TEST(VehicleTest, FreeFallIsExact) {
  VehicleParams p;
  VehicleState s = Airborne(10.0);
  VehicleInputs in;
  for (int k = 0; k < 1000; ++k) StepVehicle(p, 1e-3, in, &s);
  EXPECT_NEAR(s.body.p_WB_m.z(), 10.0 - 0.5 * p.gravity_mps2, 1e-9);
  EXPECT_NEAR(s.body.v_W_mps.z(), -p.gravity_mps2, 1e-9);
  EXPECT_NEAR(s.specific_force_B_mps2.norm(), 0.0, 1e-9);  // an IMU in free fall reads zero
}

TEST(VehicleTest, TorqueFreeTumblingConservesEnergyAndAngularMomentum) {
  VehicleParams p;
  p.inertia_kgm2 = {0.012, 0.018, 0.030};  // asymmetric: the motion is not trivial
  p.rotor_drag = 0.0;
  VehicleState s = Airborne(1000.0);
  s.body.omega_B_radps = {1.0, 2.0, 3.0};
  s.body.v_W_mps = {1.0, -2.0, 3.0};
  VehicleInputs in;
  const double e0 = MechanicalEnergy(p, s.body);
  const Eigen::Vector3d h0 = AngularMomentumW(p, s.body);
  for (int k = 0; k < 10'000; ++k) StepVehicle(p, 1e-3, in, &s);
  EXPECT_NEAR(MechanicalEnergy(p, s.body), e0, 1e-6 * std::abs(e0));
  EXPECT_LT((AngularMomentumW(p, s.body) - h0).norm(), 1e-6 * h0.norm());
  EXPECT_NEAR(s.body.q_WB.norm(), 1.0, 1e-12);
}

TEST(VehicleTest, DifferentialThrustGivesTheExpectedBodyTorque) {
  VehicleParams p;
  VehicleState s = Airborne(5.0);
  const double w = RotorSpeedForThrust(p, p.mass_kg * p.gravity_mps2 / 4);
  VehicleInputs in;
  in.rotor_cmd_radps = {w, w * 1.05, w, w};  // left rotor faster
  s.rotor_radps = in.rotor_cmd_radps;
  Eigen::Vector3d f, tau;
  RotorWrench(p, s.rotor_radps, in.rotor_efficiency, &f, &tau);
  const double dt = p.k_thrust * (w * w * 1.05 * 1.05 - w * w);
  EXPECT_NEAR(tau.x(), p.arm_m * dt, 1e-12);  // left side up: +x roll in FLU
  EXPECT_NEAR(tau.z(), RotorSpin(1) * p.k_moment * dt, 1e-12);
  StepVehicle(p, 1e-3, in, &s);
  EXPECT_NEAR(s.body.omega_B_radps.x(), tau.x() / p.inertia_kgm2.x() * 1e-3, 1e-6);
}

TEST(VehicleTest, DroppedFromTwentyCentimetresSettlesOnItsLegs) {
  VehicleParams p;
  VehicleState s = Airborne(p.leg_height_m + 0.2);
  VehicleInputs in;
  for (int k = 0; k < 4000; ++k) StepVehicle(p, 1e-3, in, &s);
  for (bool c : s.leg_contact) EXPECT_TRUE(c);
  EXPECT_LT(s.body.v_W_mps.norm(), 1e-3);
  EXPECT_LT(s.body.omega_B_radps.norm(), 1e-3);
  // Static compression: weight shared by four springs.
  const double z_rest = p.leg_height_m - p.mass_kg * p.gravity_mps2 / (4 * p.ground_stiffness_npm);
  EXPECT_NEAR(s.body.p_WB_m.z(), z_rest, 1e-4);
  EXPECT_NEAR(s.specific_force_B_mps2.z(), p.gravity_mps2, 1e-3);  // resting reads +g
}

// Static friction: a landed vehicle comes to be held, and a held one stands still to the bit
// (the pad phase of a campaign skips its dynamics) until a rotor or a push moves it.
TEST(VehicleTest, ALandedVehicleIsHeldStillUntilARotorOrAPushMovesIt) {
  VehicleParams p;
  VehicleState s = Airborne(p.leg_height_m + 0.2);
  s.body.v_W_mps = {0.3, -0.2, 0.0};  // lands sliding
  s.body.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 0).normalized()));
  s.rotor_radps = {300, 300, 300, 300};  // spinning down, commanded to stop
  VehicleInputs in;
  int held_at = -1;
  for (int k = 0; k < 6000 && held_at < 0; ++k) {
    StepVehicle(p, 1e-3, in, &s);
    if (s.held) held_at = k;
  }
  ASSERT_GE(held_at, 0) << "never came to rest";
  EXPECT_GT(held_at, static_cast<int>(p.static_hold_s * 1000));
  for (double w : s.rotor_radps) EXPECT_EQ(w, 0.0);  // the lag arrives
  EXPECT_EQ(s.body.v_W_mps, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.body.omega_B_radps, Eigen::Vector3d::Zero());
  EXPECT_NEAR((s.body.q_WB.conjugate() * Eigen::Vector3d::UnitZ()).dot(s.specific_force_B_mps2), p.gravity_mps2, 1e-12);

  // Held: a thousand steps change no bit, whatever the wind (rotor drag needs turning rotors).
  const VehicleState rest = s;
  in.wind_W_mps = {8, -3, 1};
  for (int k = 0; k < 1000; ++k) StepVehicle(p, 1e-3, in, &s);
  EXPECT_TRUE(SameBits(s.body, rest.body));
  EXPECT_TRUE(s.held);

  // Without the hold the same state creeps on: what the hold removes.
  VehicleParams no_hold = p;
  no_hold.static_speed_mps = 0.0;
  VehicleState creeping = rest;
  creeping.held = false;
  creeping.body.v_W_mps = {5e-10, 0, 0};  // below the regularised friction's 1e-9 m/s cut-off
  for (int k = 0; k < 1000; ++k) StepVehicle(no_hold, 1e-3, in, &creeping);
  EXPECT_FALSE(creeping.held);
  EXPECT_NE(creeping.body.p_WB_m.x(), rest.body.p_WB_m.x());

  // A push wakes it, and it moves.
  VehicleState pushed = rest;
  in.force_ext_W_n = {5, 0, 0};
  StepVehicle(p, 1e-3, in, &pushed);
  EXPECT_FALSE(pushed.held);
  EXPECT_GT(pushed.body.v_W_mps.x(), 0.0);
  in.force_ext_W_n.setZero();

  // Rotors wake it, and it lifts off as an unheld vehicle in the same state would.
  VehicleState woken = rest, free = rest;
  free.held = false;
  free.still_s = 0.0;
  in.rotor_cmd_radps = {700, 700, 700, 700};
  for (int k = 0; k < 1500; ++k) {
    StepVehicle(p, 1e-3, in, &woken);
    StepVehicle(p, 1e-3, in, &free);
  }
  EXPECT_FALSE(woken.held);
  EXPECT_TRUE(SameBits(woken.body, free.body));
  EXPECT_GT(woken.body.p_WB_m.z(), rest.body.p_WB_m.z() + 0.5);
}

// A tilted vehicle on three legs, or one still sliding, is not held.
TEST(VehicleTest, TheHoldNeedsAllFourLegsAndNoMotion) {
  VehicleParams p;
  VehicleState s = Airborne(p.leg_height_m - 0.005);
  s.body.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()));  // one side up
  s.body.omega_B_radps = {0.0, 0.0, 0.0};
  VehicleInputs in;
  StepVehicle(p, 1e-3, in, &s);
  EXPECT_FALSE(std::all_of(s.leg_contact.begin(), s.leg_contact.end(), [](bool c) { return c; }));
  for (int k = 0; k < 5; ++k) StepVehicle(p, 1e-3, in, &s);
  EXPECT_FALSE(s.held);
  EXPECT_EQ(s.still_s, 0.0);

  VehicleState sliding = Airborne(p.leg_height_m - p.mass_kg * p.gravity_mps2 / (4 * p.ground_stiffness_npm));
  sliding.body.v_W_mps = {1.0, 0, 0};
  for (int k = 0; k < 100; ++k) StepVehicle(p, 1e-3, in, &sliding);
  EXPECT_FALSE(sliding.held);
}

TEST(VehicleTest, RotorDragOpposesAirspeedAndWindPushes) {
  VehicleParams p;
  VehicleState s = Airborne(5.0);
  const double w = RotorSpeedForThrust(p, p.mass_kg * p.gravity_mps2 / 4);
  VehicleInputs in;
  in.rotor_cmd_radps = {w, w, w, w};
  s.rotor_radps = in.rotor_cmd_radps;
  in.wind_W_mps = {3.0, 0, 0};  // wind from the west pushes east
  for (int k = 0; k < 5000; ++k) StepVehicle(p, 1e-3, in, &s);
  // Drifts towards the wind speed as a first-order response with rate d = c_d Σω / m.
  const double d = p.rotor_drag * 4 * w / p.mass_kg;
  EXPECT_NEAR(s.body.v_W_mps.x(), 3.0 * (1.0 - std::exp(-d * 5.0)), 0.02);
  EXPECT_LT(s.body.v_W_mps.x(), 3.0 + 1e-9);
}

TEST(VehicleTest, RotorsFollowCommandsWithFirstOrderLag) {
  VehicleParams p;
  VehicleState s = Airborne(5.0);
  VehicleInputs in;
  in.rotor_cmd_radps = {500, 500, 500, 500};
  const int n = static_cast<int>(p.rotor_tau_up_s * 1000);
  for (int k = 0; k < n; ++k) StepVehicle(p, 1e-3, in, &s);
  EXPECT_NEAR(s.rotor_radps[0], 500 * (1 - std::exp(-n * 1e-3 / p.rotor_tau_up_s)), 1e-9);
  in.rotor_cmd_radps = {2000, 2000, 2000, 2000};  // beyond the limit
  for (int k = 0; k < 2000; ++k) StepVehicle(p, 1e-3, in, &s);
  EXPECT_NEAR(s.rotor_radps[0], p.rotor_max_radps, 1e-6);
}

}  // namespace
}  // namespace roost::sim
