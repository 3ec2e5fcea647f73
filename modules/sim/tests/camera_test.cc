// The downward camera renders the real tag bundle where the pinhole model says it is: tags
// detected by libapriltag in the rendered image have corners within 0.5 px of the projected
// corners (after AprilTag's +0.5 px convention), at several heights and attitudes. The corner
// test uses the pinhole without distortion: AprilTag fits straight edges, which a distorted
// image does not have (the vision module rectifies first); the distortion itself is tested by
// its inverse.
#include "modules/sim/core/camera.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace roost::sim {
namespace {

struct Detected {
  int id;
  std::array<Eigen::Vector2d, 4> corners;
};

std::vector<Detected> Detect(const std::vector<uint8_t>& img, int w, int h) {
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* det = apriltag_detector_create();
  apriltag_detector_add_family(det, fam);
  det->quad_decimate = 1.0;
  det->nthreads = 1;
  image_u8_t im{w, h, w, const_cast<uint8_t*>(img.data())};
  zarray_t* ds = apriltag_detector_detect(det, &im);
  std::vector<Detected> out;
  for (int i = 0; i < zarray_size(ds); ++i) {
    apriltag_detection_t* d;
    zarray_get(ds, i, &d);
    Detected x{d->id, {}};
    for (int k = 0; k < 4; ++k) x.corners[k] = {d->p[k][0] - 0.5, d->p[k][1] - 0.5};
    out.push_back(x);
  }
  apriltag_detections_destroy(ds);
  apriltag_detector_destroy(det);
  tag36h11_destroy(fam);
  return out;
}

// Camera pose above the landing point: height h, yawed and tilted.
void Pose(const CameraModel& m, double h, double yaw, double tilt, Eigen::Vector3d* p_WC,
          Eigen::Matrix3d* R_WC) {
  const Eigen::Matrix3d R_WB = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  *p_WC = Eigen::Vector3d(0.03, 0.6, h) + R_WB * m.p_BC_m;
  *R_WC = R_WB * m.R_BC;
}

class CameraTest : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(CameraTest, DetectedCornersMatchTheProjection) {
  const auto [h, yaw, tilt] = GetParam();
  CameraModel m;
  m.k1 = m.k2 = m.p1 = m.p2 = 0.0;
  PadScene scene;
  GroundRenderer r(m, scene, 3);
  Eigen::Vector3d p_WC;
  Eigen::Matrix3d R_WC;
  Pose(m, h, yaw, tilt, &p_WC, &R_WC);
  std::vector<uint8_t> img(m.width * m.height);
  r.Render(p_WC, R_WC, 1.0, 1.0, 0, img.data());
  const auto det = Detect(img, m.width, m.height);
  ASSERT_FALSE(det.empty()) << "no tag detected at " << h << " m";
  std::map<int, const TagPlacement*> by_id;
  for (const auto& t : scene.tags) by_id[t.id] = &t;
  double worst = 0;
  for (const auto& d : det) {
    ASSERT_TRUE(by_id.count(d.id)) << "decoded a tag that is not in the bundle: " << d.id;
    const auto corners = TagCornersW(scene, *by_id[d.id]);
    for (const auto& c : d.corners) {
      double best = 1e9;
      for (const auto& cw : corners) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(ProjectPoint(m, R_WC.transpose() * (cw - p_WC), &uv));
        best = std::min(best, (uv - c).norm());
      }
      worst = std::max(worst, best);
    }
  }
  std::printf("%zu tags at %.1f m: worst corner error %.3f px\n", det.size(), h, worst);
  EXPECT_LT(worst, 0.5) << det.size() << " tags at " << h << " m";
}

INSTANTIATE_TEST_SUITE_P(Heights, CameraTest,
                         ::testing::Values(std::make_tuple(1.0, 0.0, 0.0),
                                           std::make_tuple(1.5, 0.4, 0.1),
                                           std::make_tuple(2.5, -1.2, -0.15),
                                           std::make_tuple(3.5, 2.0, 0.05)));

TEST(CameraModelTest, CentreRayHitsThePrincipalPointAndDistortionInverts) {
  CameraModel m;
  Eigen::Vector2d uv;
  ASSERT_TRUE(ProjectPoint(m, {0, 0, 1}, &uv));
  EXPECT_NEAR(uv.x(), m.cx, 1e-12);
  EXPECT_NEAR(uv.y(), m.cy, 1e-12);
  // 100° horizontal FOV: the edge of the undistorted pinhole is at tan(50°).
  EXPECT_NEAR(m.fx * std::tan(50.0 * M_PI / 180), m.width / 2.0, 1.0);
}

TEST(CameraModelTest, UndistortInvertsTheDistortionAcrossTheImage) {
  CameraModel m;
  double worst = 0;
  for (int v = 0; v < m.height; v += 17) {
    for (int u = 0; u < m.width; u += 17) {
      const Eigen::Vector2d uv(u, v);
      worst = std::max(worst, (ProjectNormalized(m, UndistortPixel(m, uv)) - uv).norm());
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(CameraModelTest, SameSeedAndFrameGiveTheSameImage) {
  CameraModel m;
  PadScene scene;
  GroundRenderer a(m, scene, 5), b(m, scene, 5);
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  Pose(m, 2.0, 0.3, 0.0, &p, &R);
  std::vector<uint8_t> x(m.width * m.height), y(m.width * m.height), z(m.width * m.height);
  a.Render(p, R, 2.0, 1.0, 7, x.data());
  b.Render(p, R, 2.0, 1.0, 7, y.data());
  b.Render(p, R, 2.0, 1.0, 8, z.data());
  EXPECT_EQ(x, y);
  EXPECT_NE(x, z);  // noise differs per frame
}

TEST(CameraModelTest, AWindowReadsOutExactlyTheFullFramesPixels) {
  CameraModel m;
  PadScene scene;
  GroundRenderer r(m, scene, 5);
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  // Tilted so part of the frame sees the sky: those blocks take the per-pixel path.
  Pose(m, 1.5, 0.4, 0.9, &p, &R);
  std::vector<uint8_t> full(m.width * m.height);
  r.Render(p, R, 2.0, 1.0, 3, full.data());
  int sky = 0;
  for (uint8_t v : full) sky += v >= 190 && v <= 210;
  ASSERT_GT(sky, 1000);
  // Edges on and off the 8-px block grid, at the sensor's borders, and a single-block window.
  const PixelWindow windows[] = {{0, 0, 752, 480}, {8, 16, 64, 40}, {13, 7, 101, 77},
                                 {700, 430, 52, 50}, {0, 451, 752, 29}, {745, 0, 7, 480}, {3, 5, 1, 1}};
  for (const PixelWindow& w : windows) {
    std::vector<uint8_t> win(static_cast<size_t>(w.w) * w.h, 0);
    r.Render(p, R, 2.0, 1.0, 3, w, win.data());
    int diff = 0;
    for (int y = 0; y < w.h; ++y)
      for (int x = 0; x < w.w; ++x) diff += win[y * w.w + x] != full[(w.y0 + y) * m.width + w.x0 + x];
    EXPECT_EQ(diff, 0) << w.x0 << "," << w.y0 << " " << w.w << "x" << w.h;
  }
}

TEST(CameraModelTest, RequestedWindowsAreMadeValidForTheSensor) {
  CameraModel m;
  auto eq = [](const PixelWindow& a, const PixelWindow& b) {
    return a.x0 == b.x0 && a.y0 == b.y0 && a.w == b.w && a.h == b.h;
  };
  EXPECT_TRUE(eq(ClampWindow(m, {0, 0, 0, 0}, 32), {0, 0, 752, 480}));      // unset: full frame
  EXPECT_TRUE(eq(ClampWindow(m, {10, 10, 0, 50}, 32), {0, 0, 752, 480}));
  EXPECT_TRUE(eq(ClampWindow(m, {100, 50, 200, 100}, 32), {100, 50, 200, 100}));
  EXPECT_TRUE(eq(ClampWindow(m, {700, 470, 200, 100}, 32), {700, 448, 52, 32}));  // cut at the edge
  EXPECT_TRUE(eq(ClampWindow(m, {5, 5, 4, 4}, 32), {5, 5, 32, 32}));              // grown to the minimum
  EXPECT_TRUE(eq(ClampWindow(m, {-5, -9, 900, 900}, 32), {0, 0, 752, 480}));
}

}  // namespace
}  // namespace roost::sim
