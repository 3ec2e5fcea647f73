// The camera's ground velocity (core/flow.h) on frames rendered by the simulator's camera over
// its textured ground: translation and rotation between two exposures, heights 2–7 m, the
// velocity recovered within its stated σ; a rotation alone reads as no velocity; a flat image
// and a search that leaves the frame are refused; the shrink and the geometry on their own.
#include "modules/vision/core/flow.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "modules/sim/core/camera.h"
#include "modules/vision/core/vision.h"

namespace roost::vision {
namespace {

struct Rig {
  sim::CameraModel cam;
  sim::PadScene scene;
  Intrinsics k;
  Rectifier rect{k};
  sim::GroundRenderer renderer{cam, scene, 11};
  FlowParams p;

  // A full rectified frame, shrunk, of a camera at p_WC looking down, turned by rpy (rad) and yaw.
  std::vector<uint8_t> Shot(const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC, uint64_t i) {
    std::vector<uint8_t> raw(static_cast<size_t>(cam.width) * cam.height), rect_px(raw.size()), out;
    renderer.Render(p_WC, R_WC, 2.0, 1.0, i, raw.data());
    rect.Rectify(raw.data(), 0, 0, k.width, k.height, rect_px.data());
    ShrinkFrame(rect_px.data(), k.width, k.height, p.shrink, &out);
    return out;
  }
};

Eigen::Matrix3d Down(double yaw, double roll, double pitch) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The velocity between two frames Δt apart, or NaN when refused.
Eigen::Vector2d Measure(Rig& r, const Eigen::Vector3d& p1, const Eigen::Matrix3d& R1,
                        const Eigen::Vector3d& p2, const Eigen::Matrix3d& R2, double dt,
                        FlowMatch* match = nullptr) {
  const std::vector<uint8_t> a = r.Shot(p1, R1, 1), b = r.Shot(p2, R2, 2);
  const Eigen::Vector2d c1 = FlowPatchCentre(r.p, r.k.width, r.k.height);
  const FlowMatch m = MatchFlow(r.p, a.data(), b.data(), a.size(), r.k.width, r.k.height,
                                RotationOnlyPixel(r.k, R1, R2, c1));
  if (match) *match = m;
  Eigen::Vector2d v = Eigen::Vector2d::Constant(std::nan(""));
  if (m.ok) FlowVelocity(r.k, R1, R2, p1.z(), p2.z(), dt, m.c1_px, m.c2_px, &v);
  return v;
}

TEST(Flow, TheVelocityOverTheGroundWithinItsSigma) {
  Rig r;
  r.scene.pad_origin_W_m = {40.0, 40.0};  // the pad out of view: ground texture only
  const double dt = 0.05;
  struct Case {
    double h, vx, vy, yaw, droll, dpitch;
  } cases[] = {{4.0, 1.2, -0.4, 0.3, 0.0, 0.0},
               {4.0, -0.3, 0.8, -1.0, 0.01, -0.008},
               {2.0, 0.5, 0.5, 2.0, -0.01, 0.0},
               {7.0, 2.0, 1.0, 0.0, 0.005, 0.01}};
  for (const Case& c : cases) {
    const Eigen::Vector3d p1(3.0, -2.0, c.h), p2 = p1 + Eigen::Vector3d(c.vx, c.vy, 0.0) * dt;
    const Eigen::Matrix3d R1 = Down(c.yaw, 0.05, -0.03),
                          R2 = Down(c.yaw + 0.01, 0.05 + c.droll, -0.03 + c.dpitch);
    FlowMatch m;
    const Eigen::Vector2d v = Measure(r, p1, R1, p2, R2, dt, &m);
    ASSERT_TRUE(m.ok) << "h " << c.h << " reason " << m.reason << " texture " << m.texture
                      << " ratio " << m.sad_ratio;
    const double sigma = r.p.match_sigma_px * c.h / r.k.fx / dt;
    EXPECT_LT((v - Eigen::Vector2d(c.vx, c.vy)).norm(), 2.0 * sigma)
        << "h " << c.h << ": " << v.transpose() << " against " << c.vx << " " << c.vy << " (σ "
        << sigma << ")";
  }
}

TEST(Flow, ARotationAloneIsNoVelocity) {
  Rig r;
  r.scene.pad_origin_W_m = {40.0, 40.0};
  const Eigen::Vector3d p(1.0, 1.0, 4.0);
  const Eigen::Vector2d v = Measure(r, p, Down(0.2, 0.0, 0.0), p, Down(0.2, 0.012, -0.008), 0.05);
  ASSERT_TRUE(v.allFinite());
  // 0.014 rad in 50 ms (0.3 rad/s) would read as 1.1 m/s at 4 m if it were not taken out; what
  // is left (0.18 m/s here) is the rotation's warp across the patch, which the block match does
  // not model: within the 1σ of 0.25 m/s the flow states at this height.
  EXPECT_LT(v.norm(), 0.25) << v.transpose();
}

TEST(Flow, FlatFramesAndSearchesOffTheFrameAreRefused) {
  FlowParams p;
  const Intrinsics k;
  std::vector<uint8_t> flat(static_cast<size_t>(k.width / p.shrink) * (k.height / p.shrink), 120);
  const Eigen::Vector2d c = FlowPatchCentre(p, k.width, k.height);
  EXPECT_EQ(MatchFlow(p, flat.data(), flat.data(), flat.size(), k.width, k.height, c).reason, 1);
  std::vector<uint8_t> noise(flat.size());
  for (size_t i = 0; i < noise.size(); ++i)
    noise[i] = static_cast<uint8_t>((i * 2654435761u) >> 24);
  EXPECT_EQ(MatchFlow(p, noise.data(), noise.data(), noise.size(), k.width, k.height,
                      c + Eigen::Vector2d(400, 0))
                .reason,
            3);
  EXPECT_EQ(MatchFlow(p, noise.data(), noise.data(), noise.size() - 1, k.width, k.height, c).reason,
            3);
  const FlowMatch same =
      MatchFlow(p, noise.data(), noise.data(), noise.size(), k.width, k.height, c);
  ASSERT_TRUE(same.ok);
  EXPECT_NEAR((same.c2_px - same.c1_px).norm(), 0.0, 0.01);
}

TEST(Flow, ShrinkAveragesBlocksAndTheGeometryMeetsTheGround) {
  const std::vector<uint8_t> img = {10, 20, 30, 40, 50, 60, 70, 80};  // 4 × 2
  std::vector<uint8_t> out;
  ShrinkFrame(img.data(), 4, 2, 2, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], 35);  // (10 + 20 + 50 + 60) / 4
  EXPECT_EQ(out[1], 55);
  // Straight down, the image centre moved by 10 px in x at 5 m over 0.1 s: the camera moved
  // 10 / fx × 5 m the other way in its x, which looking down with yaw 0 is −y in W... by the
  // frames' own definitions; checked against the ray geometry directly.
  const Intrinsics k;
  const Eigen::Matrix3d R = Down(0.0, 0.0, 0.0);
  Eigen::Vector2d v;
  ASSERT_TRUE(FlowVelocity(k, R, R, 5.0, 5.0, 0.1, {k.cx, k.cy}, {k.cx + 10.0, k.cy}, &v));
  const Eigen::Vector3d ray_x = R * Eigen::Vector3d(10.0 / k.fx, 0.0, 1.0);
  EXPECT_NEAR(v.x(), -5.0 * ray_x.x() / -ray_x.z() / 0.1, 1e-12);
  EXPECT_NEAR(v.y(), -5.0 * ray_x.y() / -ray_x.z() / 0.1, 1e-12);
  EXPECT_FALSE(
      FlowVelocity(k, Down(0.0, 1.5, 0.0), R, 5.0, 5.0, 0.1, {k.cx, k.cy}, {k.cx, k.cy}, &v));
}

}  // namespace
}  // namespace roost::vision
