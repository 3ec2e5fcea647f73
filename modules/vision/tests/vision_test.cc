// Vision core on frames rendered by the simulator at known poses: pose accuracy by height, only
// the small tags, only the big tag, a fronto-parallel single tag without flip, partial
// occlusion, no tags, an id outside the bundle; the PnP Jacobian against finite differences; the
// RLS pad filter (convergence, hold with growing uncertainty, outlier rejection).
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "modules/sim/core/camera.h"
#include "modules/vision/core/vision.h"

namespace roost::vision {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

BundleLayout Layout() {
  BundleLayout b;
  for (const sim::TagPlacement& t : sim::DefaultPadBundle()) b.tags.push_back({t.id, t.size_m, t.x_m, t.y_m, t.yaw_rad});
  return b;
}

struct Rig {
  sim::CameraModel cam;
  sim::PadScene scene;
  sim::GroundRenderer renderer{cam, scene, 7};
  Intrinsics k;
  Rectifier rect{k};
  std::vector<uint8_t> raw = std::vector<uint8_t>(752 * 480), rectified = std::vector<uint8_t>(752 * 480);

  // Camera pose for the vehicle at (x, y, z) with heading yaw and a roll.
  void Pose(const Vector3d& p_WB, double yaw, double roll, Matrix3d* R_WC, Vector3d* p_WC) const {
    const Matrix3d R_WB = (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Vector3d::UnitX())).toRotationMatrix();
    *R_WC = R_WB * cam.R_BC;
    *p_WC = p_WB + R_WB * cam.p_BC_m;
  }
  struct Out {
    std::vector<TagDetection> dets;
    DetectStats stats;
    PnpResult pnp;
    double dz = 0, dxy = 0, dyaw = 0;  // pad pose errors
  };
  Out Run(const Vector3d& p_WB, double yaw, const BundleLayout& layout, float decimate = 1.0f,
          double occlusion = 0.0, double noise = 2.0, double roll = 0.0) {
    Matrix3d R_WC;
    Vector3d p_WC;
    Pose(p_WB, yaw, roll, &R_WC, &p_WC);
    renderer.Render(p_WC, R_WC, noise, 1.0, 1, raw.data(), occlusion);
    rect.Rectify(raw.data(), 0, 0, 752, 480, rectified.data());
    TagDetector det(DetectorParams{}, layout);
    Out o;
    o.dets = det.Detect(rectified.data(), 752, 480, 752, 0, 0, decimate, &o.stats);
    o.pnp = SolveBundlePnP(o.dets, layout, k, R_WC.transpose() * Vector3d::UnitZ(), PnpParams{});
    if (o.pnp.ok) {
      // Truth: the pad at the origin with yaw 0: T_CP = T_CW.
      const Vector3d t_true = R_WC.transpose() * (Vector3d::Zero() - p_WC);
      const Matrix3d R_true = R_WC.transpose();
      const Vector3d e = o.pnp.t_CP_m - t_true;
      const Vector3d e_W = R_WC * e;
      o.dz = std::abs(e_W.z());
      o.dxy = e_W.head<2>().norm();
      o.dyaw = Eigen::AngleAxisd(R_true.transpose() * o.pnp.R_CP).angle();
    }
    return o;
  }
};

std::vector<int> Ids(const std::vector<TagDetection>& d) {
  std::vector<int> ids;
  for (const auto& t : d) ids.push_back(t.id);
  return ids;
}

TEST(Vision, PnpJacobianMatchesFiniteDifferences) {
  std::mt19937_64 g(3);
  Intrinsics k;
  std::vector<Vector3d> p;
  std::vector<Eigen::Vector2d> uv;
  for (int i = 0; i < 12; ++i) {
    p.push_back(Vector3d((g() % 1000) * 1e-3, (g() % 1000) * 1e-3, 0));
    uv.push_back(Eigen::Vector2d(300 + i, 200 - i));
  }
  const Matrix3d R = Eigen::AngleAxisd(2.8, Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Vector3d t(0.1, -0.2, 3.0);
  Eigen::VectorXd r0, rp, rm;
  Eigen::MatrixXd J;
  PnpResiduals(p, uv, k, R, t, &r0, &J);
  constexpr double e = 1e-6;
  for (int j = 0; j < 6; ++j) {
    Vector3d dth = Vector3d::Zero(), dt = Vector3d::Zero();
    (j < 3 ? dth : dt)[j % 3] = e;
    PnpResiduals(p, uv, k, Eigen::AngleAxisd(dth.norm(), dth.norm() > 0 ? dth.normalized() : Vector3d::UnitX()).toRotationMatrix() * R, t + dt, &rp, nullptr);
    PnpResiduals(p, uv, k, Eigen::AngleAxisd(dth.norm(), dth.norm() > 0 ? dth.normalized() : Vector3d::UnitX()).toRotationMatrix().transpose() * R, t - dt, &rm, nullptr);
    EXPECT_LT(((rp - rm) / (2 * e) - J.col(j)).cwiseAbs().maxCoeff(), 1e-4 * std::max(1.0, J.col(j).cwiseAbs().maxCoeff())) << j;
  }
}

TEST(Vision, BundlePoseFromKnownRendersByHeight) {
  Rig rig;
  const BundleLayout b = Layout();
  // Over the bundle's middle (the tags sit at y 0.49–0.90 m of the pad frame).
  for (const auto& [h, bound_z] : std::vector<std::pair<double, double>>{{1.0, 0.005}, {2.0, 0.01}, {3.0, 0.03}, {4.0, 0.05}}) {
    const auto o = rig.Run(Vector3d(0.05, 0.6, h), 0.3, b, 1.0f);
    std::printf("h %.1f m: tags %zu, rms %.2f px, |dz| %.4f m, |dxy| %.4f m, rot %.3f deg\n", h, o.dets.size(),
                o.pnp.rms_px, o.dz, o.dxy, o.dyaw * 180 / M_PI);
    ASSERT_TRUE(o.pnp.ok) << h;
    EXPECT_LT(o.dz, bound_z) << h;
    EXPECT_LT(o.dxy, 2 * bound_z) << h;
    EXPECT_LT(o.dyaw, 1.0 * M_PI / 180) << h;
  }
}

TEST(Vision, OnlyTheSmallTagsCloseUp) {
  Rig rig;
  const auto o = rig.Run(Vector3d(0.03, 0.45, 0.55), 0.0, Layout());
  const auto ids = Ids(o.dets);
  EXPECT_TRUE(std::find(ids.begin(), ids.end(), 25) == ids.end()) << "the 48 cm tag should not fit in view";
  EXPECT_GE(ids.size(), 2u);
  ASSERT_TRUE(o.pnp.ok);
  EXPECT_LT(o.dz, 0.005);
}

TEST(Vision, OnlyTheBigTagFromHigh) {
  Rig rig;
  const auto o = rig.Run(Vector3d(0.0, 0.9, 6.0), 0.0, Layout(), 2.0f);
  EXPECT_EQ(Ids(o.dets), std::vector<int>{25});
  ASSERT_TRUE(o.pnp.ok);
  EXPECT_LT(o.dz, 0.15);
}

TEST(Vision, NearlyFrontoParallelSingleTagDoesNotFlip) {
  Rig rig;
  BundleLayout big_only;
  big_only.tags = {Layout().tags[3]};
  // One 48 cm tag seen almost face-on, the vehicle rolled a few degrees: the two IPPE solutions
  // mirror the tilt, so a flip would show as twice the roll in the pad's normal.
  int resolved = 0;
  for (int i = 0; i < 8; ++i) {
    const double roll = (i % 2 ? 1 : -1) * (2.0 + i) * M_PI / 180;
    const auto o = rig.Run(Vector3d(0.0336 + 0.05 * i, 0.9046, 2.0 + 0.3 * i), 0.2 * i, big_only, 1.0f, 0.0, 3.0, roll);
    ASSERT_TRUE(o.pnp.ok) << i;
    EXPECT_LT(o.dyaw, 3.0 * M_PI / 180) << "flipped at " << i << " (roll " << roll * 180 / M_PI << " deg)";
    resolved += o.pnp.flip_resolved_by_prior;
  }
  std::printf("lower-error IPPE solution contradicted gravity (flip prevented) in %d of 8 frames\n", resolved);
}

TEST(Vision, PartialOcclusionUsesWhatIsLeft) {
  Rig rig;
  const auto clear = rig.Run(Vector3d(0.05, 0.6, 2.0), 0.0, Layout());
  const auto half = rig.Run(Vector3d(0.05, 0.6, 2.0), 0.0, Layout(), 1.0f, 0.5);
  std::printf("occlusion: %zu of %zu tags left, |dz| %.4f m (clear %.4f m), rms %.2f px\n", half.dets.size(),
              clear.dets.size(), half.dz, clear.dz, half.pnp.rms_px);
  EXPECT_LT(half.dets.size(), clear.dets.size());
  ASSERT_TRUE(half.pnp.ok);
  EXPECT_LT(half.dz, 0.05);
}

TEST(Vision, NoTagsNoDetection) {
  Rig rig;
  const auto o = rig.Run(Vector3d(8.0, -6.0, 2.0), 0.0, Layout());
  EXPECT_TRUE(o.dets.empty());
  EXPECT_FALSE(o.pnp.ok);
  TagDetector det(DetectorParams{}, Layout());
  DetectStats st;
  EXPECT_TRUE(det.Detect(nullptr, 752, 480, 752, 0, 0, 1.0f, &st).empty());  // an empty frame
}

TEST(Vision, TagIdsOutsideTheBundleAreIgnored) {
  Rig rig;
  BundleLayout without_11;
  for (const BundleTag& t : Layout().tags)
    if (t.id != 11) without_11.tags.push_back(t);
  const auto o = rig.Run(Vector3d(0.05, 0.6, 2.0), 0.0, without_11);
  const auto ids = Ids(o.dets);
  EXPECT_TRUE(std::find(ids.begin(), ids.end(), 11) == ids.end());
  EXPECT_GE(o.stats.not_in_bundle, 1);
  ASSERT_TRUE(o.pnp.ok);
}

TEST(Vision, PadFilterConvergesHoldsAndRejects) {
  PadFilterParams p;
  PadFilterState s;
  std::mt19937_64 g(1);
  std::normal_distribution<double> n(0.0, 0.02);  // test-only noise
  for (int i = 0; i < 40; ++i) {
    PadMeasurement m;
    m.t_ns = i * 50'000'000LL;
    m.p_WP_m = Vector3d(1.0 + n(g), -2.0 + n(g), 0.0 + n(g));
    m.yaw_rad = 0.5 + n(g);
    m.R = Eigen::Matrix4d::Identity() * 0.02 * 0.02;
    StepPadFilter(p, &m, &s);
  }
  EXPECT_LT((s.theta.head<3>() - Vector3d(1, -2, 0)).norm(), 0.02);
  EXPECT_TRUE(PadValid(p, s, 40 * 50'000'000LL));
  const double sigma_before = std::sqrt(s.P(0, 0));
  for (int i = 0; i < 20; ++i) StepPadFilter(p, nullptr, &s);  // tags out of view: hold
  EXPECT_GT(std::sqrt(s.P(0, 0)), sigma_before * 1.3);
  EXPECT_LT((s.theta.head<3>() - Vector3d(1, -2, 0)).norm(), 0.02);
  PadMeasurement outlier;
  outlier.t_ns = 61 * 50'000'000LL;
  outlier.p_WP_m = Vector3d(3.0, -2.0, 0.0);
  outlier.yaw_rad = 0.5;
  outlier.R = Eigen::Matrix4d::Identity() * 0.02 * 0.02;
  EXPECT_FALSE(StepPadFilter(p, &outlier, &s));
  EXPECT_EQ(s.rejected, 1);
  EXPECT_FALSE(PadValid(p, s, 200 * 50'000'000LL));  // too old
}

// GPS lost: the pad is held at its last GPS-aided estimate, however the estimate drifts, and
// each sighting fixes the vehicle instead: the fix is the held pad minus the measured offset.
TEST(Vision, PadAnchorHoldsThePadAndFixesTheVehicleWhileGpsIsLost) {
  PadFilterParams fp;
  PadAnchorParams ap;
  PadFilterState f;
  PadAnchor a;
  const Vector3d pad(1.0, -2.0, 0.0), offset(0.4, 0.3, -3.5);  // pad seen 3.5 m below
  auto meas = [&](int i, const Vector3d& nav_error) {
    PadMeasurement m;
    m.t_ns = i * 50'000'000LL;
    m.p_WP_m = pad + nav_error;  // the estimate's error moves the measured pad with it
    m.R = Eigen::Matrix4d::Identity() * 0.01 * 0.01;
    return m;
  };
  int i = 0;
  for (; i < 20; ++i) {  // GPS aids: the filter tracks, the anchor follows it
    const PadMeasurement m = meas(i, Vector3d::Zero());
    ASSERT_FALSE(PadAnchorStep(ap, fp, true, m.t_ns, &f, &a));
    if (StepPadFilter(fp, &m, &f)) NotePadEstimate(ap, fp, f, true, m.t_ns, &a);
  }
  ASSERT_TRUE(a.have && a.gps_aided);
  EXPECT_LT((a.theta.head<3>() - pad).norm(), 0.01);
  for (; i < 100; ++i) {  // GPS lost, the estimate drifts 0.05 m per frame
    const Vector3d err(0.05 * (i - 20), 0.0, 0.0);
    const PadMeasurement m = meas(i, err);
    ASSERT_TRUE(PadAnchorStep(ap, fp, false, m.t_ns, &f, &a));
    Vector3d fix, sigma;
    const Vector3d p_WB_est = pad + offset + err;  // where the drifting estimate puts the vehicle
    PadFixFromAnchor(ap, a, m, false, p_WB_est, &fix, &sigma);
    EXPECT_LT((fix - (pad + offset)).norm(), 0.02) << i;  // the true position, not the drifted one
    EXPECT_GT(sigma.minCoeff(), ap.anchor_extra_sigma_m);
    f.last_t_ns = m.t_ns;
  }
  EXPECT_LT((f.theta.head<3>() - pad).norm(), 0.01);  // the held pad did not follow the drift
  EXPECT_TRUE(PadValid(fp, f, i * 50'000'000LL));
  EXPECT_EQ(a.activations, 1);
  EXPECT_FALSE(PadAnchorStep(ap, fp, true, i * 50'000'000LL, &f, &a));  // GPS back
  EXPECT_TRUE(a.have);
}

// A precision landing's fix carries the measurement's σ only (plus landing_extra_sigma_m): the
// anchor's error is one offset for the whole descent, not noise of each fix.
TEST(Vision, APrecisionLandingFixCarriesTheMeasurementsSigma) {
  PadAnchorParams ap;
  PadAnchor a;
  a.have = true;
  a.theta << 1.0, -2.0, 0.0, 0.0;
  a.sigma_m = Vector3d(0.3, 0.3, 0.5);  // the filter's σ at the anchor
  PadMeasurement m;
  m.p_WP_m = Vector3d(1.02, -2.01, 0.0);
  m.R = Eigen::Vector4d(0.004 * 0.004, 0.005 * 0.005, 0.003 * 0.003, 1e-4).asDiagonal();
  const Vector3d p_WB_est(0.6, -2.3, 3.5);
  Vector3d fix, sigma, fix_outage, sigma_outage;
  PadFixFromAnchor(ap, a, m, true, p_WB_est, &fix, &sigma);
  PadFixFromAnchor(ap, a, m, false, p_WB_est, &fix_outage, &sigma_outage);
  EXPECT_EQ(fix, fix_outage);  // the same position: the held pad minus the measured offset
  EXPECT_LT((fix - Vector3d(0.58, -2.29, 3.5)).norm(), 1e-12);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sigma[i], std::sqrt(m.R(i, i) + ap.landing_extra_sigma_m * ap.landing_extra_sigma_m), 1e-12);
    EXPECT_GT(sigma_outage[i], ap.anchor_extra_sigma_m);
  }
}

TEST(Vision, ThePadStepsWithTheEstimatorsFrame) {
  PadFilterParams fp;
  PadAnchorParams ap;
  PadFilterState f;
  PadAnchor a;
  const Vector3d pad(0.3, -0.2, 0.1), dp(-3.5, 3.8, -0.3);  // the step of an accepted GPS jump
  int i = 0;
  auto meas = [&](const Vector3d& p) {
    PadMeasurement m;
    m.t_ns = i * 50'000'000LL;
    m.p_WP_m = p;
    m.R = Eigen::Matrix4d::Identity() * 0.01 * 0.01;
    return m;
  };
  for (; i < 20; ++i) {
    const PadMeasurement m = meas(pad);
    if (StepPadFilter(fp, &m, &f)) NotePadEstimate(ap, fp, f, true, m.t_ns, &a);
  }
  ASSERT_TRUE(PadValid(fp, f, i * 50'000'000LL));
  ShiftPadForReset(dp, &f, &a);
  EXPECT_LT((f.theta.head<3>() - (pad + dp)).norm(), 1e-3);
  EXPECT_LT((a.theta.head<3>() - (pad + dp)).norm(), 1e-3);
  // The sightings in the new frame agree with the shifted pad: none is refused as an outlier.
  const int32_t rejected = f.rejected;
  for (int k = 0; k < 10; ++k, ++i) {
    const PadMeasurement m = meas(pad + dp);
    EXPECT_TRUE(StepPadFilter(fp, &m, &f)) << k;
  }
  EXPECT_EQ(f.rejected, rejected);
  EXPECT_LT((f.theta.head<3>() - (pad + dp)).norm(), 0.01);
}

// Lost before the pad was ever seen with GPS: the first valid estimate of the outage is held
// (drift relative to the pad stops there), and it is dropped when GPS returns.
TEST(Vision, PadAnchorFromTheFirstSightingOfAnOutage) {
  PadFilterParams fp;
  PadAnchorParams ap;
  PadFilterState f;
  PadAnchor a;
  int i = 0;
  for (; i < 10; ++i) {
    PadMeasurement m;
    m.t_ns = i * 50'000'000LL;
    m.p_WP_m = Vector3d(3.0 + 0.01 * i, 0.0, 0.0);
    m.R = Eigen::Matrix4d::Identity() * 0.01 * 0.01;
    if (!PadAnchorStep(ap, fp, false, m.t_ns, &f, &a) && StepPadFilter(fp, &m, &f)) {
      NotePadEstimate(ap, fp, f, false, m.t_ns, &a);
    }
  }
  ASSERT_TRUE(a.have);
  EXPECT_FALSE(a.gps_aided);
  EXPECT_TRUE(a.active);
  EXPECT_FALSE(PadAnchorStep(ap, fp, true, i * 50'000'000LL, &f, &a));
  EXPECT_FALSE(a.have);  // held in a drifted frame: no use once GPS is back
}

// Between landings the filter sees no frame for many minutes; forgetting must not overflow the
// covariance (it did at λ 0.85: inf after ≈ 4000 steps, then NaN and no pad at the next approach).
TEST(Vision, PadFilterSurvivesHoursWithoutFrames) {
  PadFilterParams p;
  PadFilterState s;
  PadMeasurement m;
  m.p_WP_m = Vector3d(0.3, 0.2, 0.0);
  m.R = Eigen::Matrix4d::Identity() * 1e-4;
  for (int i = 0; i < 10; ++i) {
    m.t_ns = i * 50'000'000LL;
    StepPadFilter(p, &m, &s);
  }
  for (int i = 0; i < 20 * 3600; ++i) StepPadFilter(p, nullptr, &s);  // an hour at 20 Hz
  EXPECT_TRUE(s.P.allFinite());
  EXPECT_LE(s.P.diagonal().maxCoeff(), p.max_sigma_m * p.max_sigma_m * 1.0001);
  for (int i = 0; i < 10; ++i) {
    m.t_ns = (72010 + i) * 50'000'000LL;
    m.p_WP_m = Vector3d(0.0, 0.0, 0.0);  // the estimator's frame moved 0.36 m meanwhile
    EXPECT_TRUE(StepPadFilter(p, &m, &s));
  }
  EXPECT_TRUE(s.theta.allFinite());
  EXPECT_LT(s.theta.head<3>().norm(), 0.01);
  EXPECT_TRUE(PadValid(p, s, m.t_ns));
}

}  // namespace
}  // namespace roost::vision

namespace roost::vision {
namespace {

// The exposure's pose from the nearest navigation state: a constant body rate rotates about the
// body axes (a roll rate while yawed 90° is a rotation about W's y), and the velocity moves it.
TEST(Vision, PoseAfterPropagatesAtTheBodyRates) {
  const Eigen::Quaterniond q_WB(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  PoseAfter({1, 2, 3}, {0.5, 0, -1}, q_WB, {0.4, 0, 0}, 0.02, &p, &q);
  EXPECT_NEAR((p - Eigen::Vector3d(1.01, 2, 2.98)).norm(), 0, 1e-12);
  const Eigen::Quaterniond want = Eigen::Quaterniond(Eigen::AngleAxisd(0.008, Eigen::Vector3d::UnitY())) * q_WB;
  EXPECT_LT(q.angularDistance(want), 1e-12);
  PoseAfter({1, 2, 3}, {0.5, 0, -1}, q_WB, {0.4, 0, 0}, -0.02, &p, &q);  // before the state
  EXPECT_LT(q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(-0.008, Eigen::Vector3d::UnitY())) * q_WB), 1e-12);
  PoseAfter({1, 2, 3}, {0, 0, 0}, q_WB, Eigen::Vector3d::Zero(), 0.02, &p, &q);
  EXPECT_LT(q.angularDistance(q_WB), 1e-15);
}

}  // namespace
}  // namespace roost::vision
