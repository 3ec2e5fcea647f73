// IppeSquare against the pose that made the corners, and against OpenCV's SOLVEPNP_IPPE_SQUARE,
// the implementation it replaces in the tick path (tests may use OpenCV's; see ippe.h).
#include "modules/vision/core/ippe.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

namespace roost::vision {
namespace {

constexpr double kFx = 315.0, kFy = 316.5, kCx = 321.0, kCy = 239.0;

std::array<Eigen::Vector2d, 4> Project(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                       double h) {
  const double sq[4][2] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
  std::array<Eigen::Vector2d, 4> px;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d x = R * Eigen::Vector3d(sq[i][0], sq[i][1], 0) + t;
    px[i] = Eigen::Vector2d(kFx * x.x() / x.z() + kCx, kFy * x.y() / x.z() + kCy);
  }
  return px;
}

TEST(Ippe, RecoversThePoseAndAgreesWithOpenCv) {
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double h = 0.02 + 0.3 * (u(rng) + 1.0);
    // Looking down at the square from 0.5–8 m, tilted up to ~40°, anywhere in the image.
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng)).normalized();
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.7 * u(rng), axis).toRotationMatrix() *
        Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double z = 0.5 + 3.75 * (u(rng) + 1.0);
    const Eigen::Vector3d t(0.4 * z * u(rng), 0.3 * z * u(rng), z);
    std::array<Eigen::Vector2d, 4> px = Project(R, t, h);
    bool inside = true;
    for (auto& p : px) inside = inside && p.x() > 0 && p.x() < 640 && p.y() > 0 && p.y() < 480;
    if (!inside) continue;
    std::array<IppePose, 2> poses;
    ASSERT_EQ(IppeSquare(px, h, kFx, kFy, kCx, kCy, &poses), 2);
    EXPECT_LT(poses[0].rms_px, 1e-6) << trial;
    EXPECT_LT((poses[0].R_CT - R).norm(), 1e-6) << trial;
    EXPECT_LT((poses[0].t_CT_m - t).norm(), 1e-6 * z) << trial;
    EXPECT_LE(poses[0].rms_px, poses[1].rms_px);
    // OpenCV's two solutions, the same two (order by its own reprojection error).
    const std::vector<cv::Point3d> obj = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
    std::vector<cv::Point2d> img;
    // Noise, so that the second solution is a distinct pose that both must find.
    std::normal_distribution<double> noise(0.0, 0.3);
    for (auto& p : px) p += Eigen::Vector2d(noise(rng), noise(rng));
    for (const auto& p : px) img.emplace_back(p.x(), p.y());
    const cv::Mat K = (cv::Mat_<double>(3, 3) << kFx, 0, kCx, 0, kFy, kCy, 0, 0, 1);
    std::vector<cv::Mat> rv, tv;
    cv::solvePnPGeneric(obj, img, K, cv::Mat(), rv, tv, false, cv::SOLVEPNP_IPPE_SQUARE);
    ASSERT_EQ(IppeSquare(px, h, kFx, kFy, kCx, kCy, &poses), 2);
    ASSERT_EQ(rv.size(), 2u);
    for (size_t s = 0; s < 2; ++s) {
      cv::Mat Rcv;
      cv::Rodrigues(rv[s], Rcv);
      Eigen::Matrix3d Ro;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Ro(i, j) = Rcv.at<double>(i, j);
      const Eigen::Vector3d to(tv[s].at<double>(0), tv[s].at<double>(1), tv[s].at<double>(2));
      // Match by rotation: the order may differ when the two errors are close.
      const int m = (poses[0].R_CT - Ro).norm() < (poses[1].R_CT - Ro).norm() ? 0 : 1;
      EXPECT_LT((poses[m].R_CT - Ro).norm(), 1e-6) << trial << " solution " << s;
      EXPECT_LT((poses[m].t_CT_m - to).norm(), 2e-3 * z) << trial << " solution " << s;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Ippe, DegenerateCornersGiveNoPose) {
  std::array<IppePose, 2> poses;
  const std::array<Eigen::Vector2d, 4> line = {Eigen::Vector2d(10, 10), Eigen::Vector2d(20, 20),
                                               Eigen::Vector2d(30, 30), Eigen::Vector2d(40, 40)};
  EXPECT_EQ(IppeSquare(line, 0.1, kFx, kFy, kCx, kCy, &poses), 0);
  const std::array<Eigen::Vector2d, 4> point = {Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10),
                                                Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10)};
  EXPECT_EQ(IppeSquare(point, 0.1, kFx, kFy, kCx, kCy, &poses), 0);
  EXPECT_EQ(IppeSquare(line, 0.0, kFx, kFy, kCx, kCy, &poses), 0);
}

}  // namespace
}  // namespace roost::vision
