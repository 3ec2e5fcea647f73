// The GPS-inertial-magnetic solve's magnetometer residual: its derivatives against numeric
// differentiation (ceres::GradientChecker), and with no corrections the same prediction as the
// magnetometer-only model (mag_calibration.h) on the same attitude. The solve itself is tested on
// recorded calibration flights (tests/calibration_sim_test.cc).
#include "modules/calibration/core/lever_arm_calibration.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "modules/calibration/tests/derivatives.h"

namespace roost::calibration {
namespace {

struct Case {
  Eigen::Matrix3d R_WI, JR, JR_sg;
  Eigen::Vector3d omega_I, m;
};

std::vector<Case> Cases(int n) {
  std::mt19937_64 g(11);  // the test's own fixed engine; values drawn by our arithmetic below
  auto u = [&] { return static_cast<double>(g() >> 11) * 0x1.0p-53 - 0.5; };
  std::vector<Case> out;
  for (int i = 0; i < n; ++i) {
    Case c;
    const Eigen::Vector3d axis = Eigen::Vector3d(u(), u(), u()).normalized();
    c.R_WI = Eigen::AngleAxisd(6.0 * u(), axis).toRotationMatrix();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        c.JR(r, k) = (r == k ? -3.0 : 0.0) + 0.4 * u();
        c.JR_sg(r, k) = 2.0 * u();
      }
    }
    c.omega_I = Eigen::Vector3d(u(), u(), 7.0 * u());
    c.m = Eigen::Vector3d(-40 + 10 * u(), 60 + 10 * u(), -20 + 10 * u());
    out.push_back(c);
  }
  return out;
}

TEST(LeverArmCalibration, MagnetometerResidualDerivativesAgreeWithNumericDifferentiation) {
  for (const Case& c : Cases(20)) {
    ceres::AutoDiffCostFunction<MagFlightResidual, 3, 7, 3, 3, 3, 3, 3, 6, 1> cost(
        new MagFlightResidual(c.R_WI, c.JR, c.JR_sg, c.omega_I, c.m, 0.1));
    double x_w[7] = {0.3, -0.2, 0.1, 5.0, 0.004, -0.006, 0.3};  // a heading correction of 17°
    double db_g[3] = {1e-3, -2e-3, 5e-4}, ds_g[3] = {0.004, -0.006, 0.009};
    double rot[3] = {0.03, -0.02, 0.05}, m_W[3] = {1, 20, -40}, h[3] = {-30, 50, -10};
    double si[6] = {0.98, 1.03, 0.99, 0.02, -0.01, 0.015}, d = 0.0005;
    EXPECT_TRUE(testing::DerivativesAgree(cost, {x_w, db_g, ds_g, rot, m_W, h, si, &d}));
  }
}

TEST(LeverArmCalibration, WithoutCorrectionsTheMagnetometerResidualIsTheMagnetometerModel) {
  for (const Case& c : Cases(10)) {
    const MagFlightResidual joint(c.R_WI, c.JR, c.JR_sg, c.omega_I, c.m, 1.0);
    const MagResidual alone(c.m, Eigen::Quaterniond(c.R_WI));
    double x_w[7] = {0.3, -0.2, 0.1, 5.0, 0, 0, 0}, zero[3] = {0, 0, 0}, d = 0;
    double rot[3] = {0.03, -0.02, 0.05}, m_W[3] = {1, 20, -40}, h[3] = {-30, 50, -10};
    double si[6] = {0.98, 1.03, 0.99, 0.02, -0.01, 0.015};
    double r_joint[3], r_alone[3];
    joint(x_w, zero, zero, rot, m_W, h, si, &d, r_joint);
    alone(rot, m_W, h, si, r_alone);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r_joint[i], r_alone[i], 1e-9) << i;
    // A heading correction ψ is a rotation of the world field about W's z.
    x_w[6] = 0.2;
    double m_W_turned[3];
    const double psi_inv[3] = {0, 0, -0.2};
    ceres::AngleAxisRotatePoint(psi_inv, m_W, m_W_turned);
    joint(x_w, zero, zero, rot, m_W, h, si, &d, r_joint);
    alone(rot, m_W_turned, h, si, r_alone);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r_joint[i], r_alone[i], 1e-9) << i;
  }
}

}  // namespace
}  // namespace roost::calibration
