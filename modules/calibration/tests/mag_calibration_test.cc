// The magnetometer calibration on synthetic samples: its residual's derivatives against numeric
// differentiation (ceres::GradientChecker), the recovery of a known orientation, field, hard and
// soft iron from attitudes spread over the sphere, and the second pass that leaves disturbed
// samples out.
#include "modules/calibration/core/mag_calibration.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

namespace roost::calibration {
namespace {

constexpr double kDeg = M_PI / 180;

struct Truth {
  Eigen::Vector3d rpy{0.02, -0.04, 0.05};
  Eigen::Vector3d m_W{0.8, 21.5, -42.8};
  Eigen::Vector3d h{-35.0, 60.0, -20.0};
  Eigen::Matrix3d S = (Eigen::Matrix3d() << 0.97, 0.03, -0.02, 0.03, 1.04, 0.01, -0.02, 0.01, 0.99).finished();
};

Eigen::Matrix3d RotZYX(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Samples over many attitudes; `disturbed` of them with a 30 µT offset (a motor, a passing car).
std::vector<MagSampleWithAttitude> Samples(const Truth& t, int n, int disturbed, double noise_ut) {
  std::mt19937_64 g(7);  // the test's own fixed engine; values drawn by our arithmetic below
  auto u = [&] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  const Eigen::Matrix3d R_IM = RotZYX(t.rpy);
  std::vector<MagSampleWithAttitude> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u() - 0.5, u() - 0.5, u() - 0.5).normalized();
    const Eigen::Quaterniond q(Eigen::AngleAxisd(2 * M_PI * u(), axis));
    MagSampleWithAttitude s;
    s.q_WI = q;
    s.m_M_ut = t.S * (R_IM.transpose() * (q.conjugate() * t.m_W)) + t.h +
               noise_ut * Eigen::Vector3d(u() - 0.5, u() - 0.5, u() - 0.5) * std::sqrt(12.0);
    if (i < disturbed) s.m_M_ut += Eigen::Vector3d(30, -30, 30);
    out.push_back(s);
  }
  return out;
}

TEST(MagCalibration, ResidualDerivativesAgreeWithNumericDifferentiation) {
  const Truth t;
  const auto samples = Samples(t, 20, 0, 0.0);
  for (const auto& s : samples) {
    ceres::AutoDiffCostFunction<MagResidual, 3, 3, 3, 3, 6> cost(new MagResidual(s.m_M_ut, s.q_WI));
    double rot[3] = {0.03, -0.02, 0.05}, m_W[3] = {1, 20, -40}, h[3] = {-30, 50, -10};
    double si[6] = {0.98, 1.03, 0.99, 0.02, -0.01, 0.015};
    std::vector<const double*> blocks = {rot, m_W, h, si};
    ceres::NumericDiffOptions nd;
    const std::vector<const ceres::Manifold*>* euclidean = nullptr;
    ceres::GradientChecker checker(&cost, euclidean, nd);
    ceres::GradientChecker::ProbeResults res;
    EXPECT_TRUE(checker.Probe(blocks.data(), 1e-6, &res)) << res.error_log;
  }
}

TEST(MagCalibration, RecoversOrientationFieldHardAndSoftIron) {
  const Truth t;
  const MagCalibrationResult r = CalibrateMagnetometer(Samples(t, 3000, 0, 0.1));
  ASSERT_TRUE(r.ok) << r.error;
  // The soft iron's scale is the field's (trace held at 3): compare the products.
  const double k = t.S.trace() / 3.0;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.rpy_IM_rad(a), t.rpy(a), 0.02 * kDeg) << a;
    EXPECT_NEAR(r.hard_iron_ut(a), t.h(a), 0.02) << a;
    EXPECT_NEAR(r.m_W_ut(a), t.m_W(a) * k, 0.02) << a;
  }
  EXPECT_LT((r.soft_iron - t.S / k).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NEAR(r.soft_iron.trace(), 3.0, 1e-6);
  EXPECT_EQ(r.rejected, 0);
}

TEST(MagCalibration, TheSecondPassLeavesDisturbedSamplesOut) {
  const Truth t;
  const MagCalibrationResult r = CalibrateMagnetometer(Samples(t, 3000, 150, 0.1));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GE(r.rejected, 150);
  EXPECT_LT(r.rejected, 200);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(r.hard_iron_ut(a), t.h(a), 0.05) << a;
}

}  // namespace
}  // namespace roost::calibration
