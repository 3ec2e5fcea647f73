// The camera intrinsics calibration on synthetic views of a flat tag grid: its cost's
// derivatives against numeric differentiation (ceres::GradientChecker), the homography's
// initial pose, recovery of a camera drawn off its data sheet (focal length, principal point and
// distortion) within 3σ, an outlier dropped, and surveys that cannot observe the intrinsics
// (too few views, the image's corners never reached, fronto-parallel views only) refused.
#include "modules/calibration/core/camera_intrinsics_calibration.h"
#include "modules/calibration/tests/derivatives.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

namespace roost::calibration {
namespace {

constexpr double kDeg = M_PI / 180;

// This camera against the data sheet's (CameraIntrinsicsInput::nominal).
IntrinsicVector TrueCamera() {
  IntrinsicVector k = CameraIntrinsicsInput{}.nominal;
  k(0) *= 1.021, k(1) *= 1.021, k(2) += 9.0, k(3) -= 11.0;
  k(4) += 0.011, k(5) -= 0.005, k(6) += 0.0002, k(7) -= 0.00025;
  return k;
}

// A 6 × 6 grid of 8.8 cm tags, 2.64 cm apart (Kalibr's default AprilGrid): four corners each.
std::vector<Eigen::Vector2d> GridCorners() {
  std::vector<Eigen::Vector2d> p;
  const double s = 0.088, pitch = 0.088 * 1.3;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      const Eigen::Vector2d centre(c * pitch, r * pitch);
      for (const Eigen::Vector2d& d : {Eigen::Vector2d(-1, 1), Eigen::Vector2d(1, 1),
                                       Eigen::Vector2d(1, -1), Eigen::Vector2d(-1, -1)}) {
        p.push_back(centre + d * s / 2);
      }
    }
  }
  return p;
}

// Views with the grid's centre at a random pixel, 0.45–1.1 m away, tilted up to `max_tilt`.
// `edge` is how far into the image the centre may fall (1: anywhere).
CameraIntrinsicsInput Survey(int n, double max_tilt_rad, double edge, double noise_px,
                             uint32_t seed) {
  const IntrinsicVector k = TrueCamera();
  CameraIntrinsicsInput in;
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, noise_px);
  const std::vector<Eigen::Vector2d> grid = GridCorners();
  const Eigen::Vector2d mid = 0.5 * (grid.front() + grid.back());
  while (static_cast<int>(in.views.size()) < n) {
    const Eigen::Vector3d axis(u(g), u(g), 0);
    const double tilt = max_tilt_rad * std::abs(u(g));
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(M_PI * u(g), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(tilt, axis.normalized()))
                                  .toRotationMatrix();
    // The grid's centre on the ray of a random pixel.
    const Eigen::Vector2d px(k(2) + edge * 0.5 * in.width * u(g),
                             k(3) + edge * 0.5 * in.height * u(g));
    const double dist = 0.45 + 0.65 * (0.5 + 0.5 * u(g));
    const Eigen::Vector3d ray((px.x() - k(2)) / k(0), (px.y() - k(3)) / k(1), 1.0);
    const Eigen::Vector3d t = ray.normalized() * dist - R * Eigen::Vector3d(mid.x(), mid.y(), 0);
    double pose[6];
    ceres::RotationMatrixToAngleAxis(R.data(), pose);
    for (int i = 0; i < 3; ++i) pose[3 + i] = t(i);
    TargetView v;
    for (size_t j = 0; j < grid.size(); ++j) {
      Eigen::Vector2d uv;
      if (!ProjectTargetCorner(pose, k.data(), grid[j], &uv)) continue;
      if (uv.x() < 2 || uv.y() < 2 || uv.x() > in.width - 3 || uv.y() > in.height - 3) continue;
      v.corners.push_back(
          {grid[j], uv + Eigen::Vector2d(noise(g), noise(g)), static_cast<int32_t>(j / 4)});
    }
    if (v.corners.size() >= 16) in.views.push_back(v);
  }
  return in;
}

TEST(CameraIntrinsicsCalibration, CostDerivativesAgreeWithNumericDifferentiation) {
  const CameraIntrinsicsInput in = Survey(5, 40 * kDeg, 1.0, 0.0, 3);
  int checked = 0;
  for (const TargetView& v : in.views) {
    for (size_t c = 0; c < v.corners.size(); c += 9) {
      const auto cost = TargetCornerCost(v.corners[c], 0.3);
      double pose[6];
      ASSERT_TRUE(InitialTargetPose(v, in.nominal, pose));
      IntrinsicVector k = TrueCamera();
      std::vector<const double*> blocks = {pose, k.data()};
      ceres::NumericDiffOptions nd;
      // The checker's Ridders steps start at 1 % of a parameter: 1.3 mm of a view's depth
      // bends the projection enough to leave a 0.3 % error in its extrapolation.
      nd.ridders_relative_initial_step_size = 1e-4;
      EXPECT_TRUE(testing::DerivativesAgree(*cost, blocks, nd));
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(CameraIntrinsicsCalibration, TheHomographyPlacesAViewNearItsTruePose) {
  const CameraIntrinsicsInput in = Survey(20, 40 * kDeg, 0.8, 0.0, 5);
  for (const TargetView& v : in.views) {
    double pose[6];
    ASSERT_TRUE(InitialTargetPose(v, TrueCamera(), pose));
    // With the true intrinsics the pose reprojects the corners exactly.
    double worst = 0;
    for (const TargetCorner& c : v.corners) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(ProjectTargetCorner(pose, TrueCamera().data(), c.p_T_m, &uv));
      worst = std::max(worst, (uv - c.uv_px).norm());
    }
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(CameraIntrinsicsCalibration, RecoversACameraOffItsDataSheetWithin3Sigma) {
  CameraIntrinsicsInput in = Survey(120, 45 * kDeg, 1.0, 0.2, 7);
  in.views[3].corners[2].uv_px += Eigen::Vector2d(9, -6);  // a corner detected on the wrong edge
  const CameraIntrinsicsResult r = CalibrateCameraIntrinsics(in);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GE(r.outliers, 1);
  EXPECT_LT(r.rms_px, 0.3);
  const IntrinsicVector truth = TrueCamera();
  const char* names[8] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"};
  for (int i = 0; i < 8; ++i) {
    EXPECT_LE(std::abs(r.intrinsics(i) - truth(i)), 3 * r.sigma(i) + 1e-12)
        << names[i] << " " << r.intrinsics(i) << " truth " << truth(i) << " 1σ " << r.sigma(i);
    EXPECT_GT(r.sigma(i), 0.0) << names[i];
  }
  // Against the goals of facts.md's "after a good calibration": focal ±0.2 %, principal ±1 px.
  EXPECT_LT(std::abs(r.intrinsics(0) / truth(0) - 1), 0.002);
  EXPECT_LT(std::abs(r.intrinsics(2) - truth(2)), 1.0);
  EXPECT_LT(std::abs(r.intrinsics(3) - truth(3)), 1.0);
}

TEST(CameraIntrinsicsCalibration, SurveysThatCannotObserveTheIntrinsicsAreRefused) {
  {
    const CameraIntrinsicsResult r = CalibrateCameraIntrinsics(Survey(5, 40 * kDeg, 1.0, 0.2, 9));
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("too few usable views"), std::string::npos) << r.error;
  }
  {
    // The grid only ever near the image's centre: the corners of the image are never seen.
    const CameraIntrinsicsResult r = CalibrateCameraIntrinsics(Survey(60, 40 * kDeg, 0.2, 0.2, 11));
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("cover"), std::string::npos) << r.error;
  }
  {
    // Fronto-parallel views: the focal length trades against the distance.
    const CameraIntrinsicsResult r = CalibrateCameraIntrinsics(Survey(60, 0.0, 1.0, 0.2, 13));
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(r.error.find("not observed") != std::string::npos ||
                r.error.find("rank-deficient") != std::string::npos)
        << r.error;
  }
}

}  // namespace
}  // namespace roost::calibration
