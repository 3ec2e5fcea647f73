// The camera mount and time-offset calibration on synthetic sightings of the real pad's bundle:
// its cost's derivatives against numeric differentiation (ceres::GradientChecker), recovery of
// a known mount, time offset and pad tilt from a hover that spins and rocks over the pad, the
// outlier pass, the visual-inertial solve on the raw IMU against a wandering estimator, and a
// hover without rotation, where the time offset is reported unobservable instead of being made up.
#include "modules/calibration/core/camera_mount_calibration.h"
#include "modules/calibration/tests/derivatives.h"

#include <cmath>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

namespace roost::calibration {
namespace {

constexpr double kDeg = M_PI / 180;

Eigen::Matrix3d RotZYX(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

struct Truth {
  Eigen::Vector3d delta_C{0.02, -0.015, 0.01};  // 1.1°, 0.9°, 0.6° off the nominal mount
  double dt_s = 0.018;
  Eigen::Vector3d pad_rot{0.015, -0.01, 0.4};   // the pad tilted about a degree, yawed 23°
  Eigen::Vector3d p_WP{0.3, -0.2, 0.0};
  double focal_error = 0.015;               // this camera's against the data sheet
  Eigen::Vector2d principal_offset{8.0, -12.0};
};

// The real pad's bundle (vision.pad's default) as corners in the pad frame.
std::vector<Eigen::Vector3d> BundleCorners() {
  struct Tag { double s, x, y, yaw; };
  const Tag tags[] = {{0.15, -0.2541, 0.4854, 0}, {0.15, 0.0421, 0.4854, 0}, {0.15, 0.3211, 0.4854, 0},
                      {0.48, 0.0336, 0.9046, M_PI / 2}};
  std::vector<Eigen::Vector3d> out;
  for (const Tag& t : tags) {
    const double cy = std::cos(t.yaw), sy = std::sin(t.yaw), h = t.s / 2;
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(-h, -h), Eigen::Vector2d(h, -h), Eigen::Vector2d(h, h), Eigen::Vector2d(-h, h)}) {
      const Eigen::Vector2d p(t.x + cy * c.x() - sy * c.y(), t.y + sy * c.x() + cy * c.y());
      out.emplace_back(p.x(), p.y(), 0.0);
    }
  }
  return out;
}

CameraMountInput BaseInput() {
  CameraMountInput in;
  in.p_BC_m = {0.0, 0.0, -0.06};
  in.rpy_BC_nominal_rad = {M_PI, 0.0, -M_PI / 2};
  in.pixel_sigma_px = 0.5;
  return in;
}

// The vehicle over the pad at 2.5-3.5 m: `spin` rad/s of yaw, `rock` rad of roll and pitch.
void Pose(double t, double spin, double rock, Eigen::Vector3d* p, Eigen::Matrix3d* R) {
  *p = Eigen::Vector3d(0.3 + 0.5 * std::cos(0.3 * t), -0.2 + 0.5 * std::sin(0.3 * t), 3.0 + 0.5 * std::sin(0.2 * t));
  *R = RotZYX({rock * std::sin(2 * M_PI * 0.5 * t), 0.8 * rock * std::sin(2 * M_PI * 0.4 * t + 1.0), spin * t});
}

// The estimator's attitude error that wanders over tens of seconds (what a GPS-aided filter's
// tilt and heading do), `wander_deg` in amplitude about each axis of W.
Eigen::Matrix3d Wander(double t, double wander_deg) {
  const Eigen::Vector3d e = wander_deg * kDeg *
                            Eigen::Vector3d(std::sin(2 * M_PI * t / 40), std::cos(2 * M_PI * t / 55),
                                            std::sin(2 * M_PI * t / 70 + 1.0));
  return e.norm() > 0 ? Eigen::AngleAxisd(e.norm(), e.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

CameraMountInput Flight(const Truth& tr, double spin, double rock, double seconds, double noise_px, int outliers,
                        double wander_deg = 0.0) {
  std::mt19937_64 g(11);  // the test's own fixed engine
  std::normal_distribution<double> n01(0.0, 1.0);
  CameraMountInput in = BaseInput();
  const Eigen::Matrix3d R_BC = RotZYX(in.rpy_BC_nominal_rad) * Eigen::AngleAxisd(tr.delta_C.norm(), tr.delta_C.normalized()).toRotationMatrix();
  const Eigen::Matrix3d R_WP = Eigen::AngleAxisd(tr.pad_rot.norm(), tr.pad_rot.normalized()).toRotationMatrix();
  const auto corners = BundleCorners();
  // What the estimator says, at 200 Hz (with 0.03° of attitude noise and 3 mm of position).
  for (double t = -0.2; t < seconds + 0.2; t += 0.005) {
    CameraMountNav n;
    n.t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    Eigen::Vector3d p, p2;
    Eigen::Matrix3d R, R2;
    Pose(t, spin, rock, &p, &R);
    const double h = 1e-5;
    Pose(t + h, spin, rock, &p2, &R2);
    const Eigen::AngleAxisd w(R.transpose() * R2);
    n.omega_B_radps = w.axis() * w.angle() / h;
    n.v_W_mps = (p2 - p) / h;
    const Eigen::Vector3d att_err(n01(g), n01(g), n01(g));
    n.q_WB = Eigen::Quaterniond(Wander(t, wander_deg) * R * Eigen::AngleAxisd(0.03 * kDeg * att_err.norm(), att_err.normalized()).toRotationMatrix());
    n.p_WB_m = p + 0.003 * Eigen::Vector3d(n01(g), n01(g), n01(g));
    in.trajectory.push_back(n);
  }
  int bad = 0;
  for (double t = 0; t < seconds; t += 0.05) {
    CameraMountFrame f;
    f.t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    Eigen::Vector3d pe;
    Eigen::Matrix3d Re;
    f.p_WP_init_m = tr.p_WP + Eigen::Vector3d(0.05, -0.04, 0.03);
    f.yaw_WP_init_rad = tr.pad_rot.z() + 0.02;
    // What the camera saw: the scene at t − Δt.
    Pose(t - tr.dt_s, spin, rock, &pe, &Re);
    const Eigen::Matrix3d R_WC = Re * R_BC;
    const Eigen::Vector3d p_WC = pe + Re * in.p_BC_m;
    for (const Eigen::Vector3d& c : corners) {
      const Eigen::Vector3d pc = R_WC.transpose() * (tr.p_WP + R_WP * c - p_WC);
      if (pc.z() < 0.2) continue;
      // This camera: the data sheet's distortion, its own focal length and principal point.
      const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), r2 = x * x + y * y;
      const double radial = 1.0 + in.k1 * r2 + in.k2 * r2 * r2;
      const double xd = x * radial + 2 * in.p1 * x * y + in.p2 * (r2 + 2 * x * x);
      const double yd = y * radial + in.p1 * (r2 + 2 * y * y) + 2 * in.p2 * x * y;
      Eigen::Vector2d uv(in.fx * (1 + tr.focal_error) * xd + in.cx + tr.principal_offset.x(),
                         in.fy * (1 + tr.focal_error) * yd + in.cy + tr.principal_offset.y());
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > 751 || uv.y() > 479) continue;
      uv += noise_px * Eigen::Vector2d(n01(g), n01(g));
      if (bad < outliers && (f.t_ns / 50'000'000) % 37 == 0) uv.x() += 20.0, ++bad;
      f.corners.push_back({c, uv});
    }
    in.frames.push_back(f);
  }
  return in;
}

TEST(CameraMountCalibration, CostDerivativesAgreeWithNumericDifferentiation) {
  const Truth tr;
  const CameraMountInput in = Flight(tr, 0.8, 0.15, 2.0, 0.0, 0);
  int checked = 0;
  for (size_t i = 0; i < in.frames.size(); i += 7) {
    for (size_t c = 0; c < in.frames[i].corners.size(); c += 5) {
      CameraMountNav at;
      ASSERT_TRUE(InterpolateNav(in.trajectory, in.frames[i].t_ns - 5'000'000, &at));
      const auto cost = CameraMountCornerCost(in, at, 0.005, in.frames[i].corners[c]);
      double delta[3] = {0.01, -0.02, 0.005}, dt[1] = {0.01}, rot[3] = {0.01, 0.02, 0.3}, pad[3] = {0.2, -0.1, 0.05};
      double K[4] = {320.0, 318.0, 380.0, 230.0};
      std::vector<const double*> blocks = {delta, dt, rot, pad, K};
      EXPECT_TRUE(testing::DerivativesAgree(*cost, blocks));
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

std::vector<ImuSampleSi> ImuOf(double seconds, double spin, double rock, const Eigen::Vector3d& b_g,
                               const Eigen::Vector3d& b_a);

TEST(CameraMountCalibration, VisualInertialCostDerivativesAgreeWithNumericDifferentiation) {
  const Truth tr;
  CameraMountInput in = Flight(tr, 0.8, 0.15, 2.0, 0.0, 0);
  in.imu = ImuOf(2.0, 0.8, 0.15, Eigen::Vector3d(0.003, -0.002, 0.004), Eigen::Vector3d(0.05, -0.04, 0.08));
  in.imu.erase(in.imu.begin(), in.imu.begin() + 200);  // the window starts at t = 0
  Eigen::Vector3d p0;
  Eigen::Matrix3d R0;
  Pose(0.0, 0.8, 0.15, &p0, &R0);
  int checked = 0;
  for (size_t i = 3; i < in.frames.size(); i += 7) {
    for (size_t c = 0; c < in.frames[i].corners.size(); c += 5) {
      const auto cost = CameraMountViCornerCost(in, R0, in.frames[i].t_ns - 5'000'000, 0.005, tr.p_WP,
                                                in.frames[i].corners[c]);
      double delta[3] = {0.01, -0.02, 0.005}, dt[1] = {0.012}, rot[3] = {0.01, 0.02, 0.4};
      double K[4] = {320.0, 318.0, 380.0, 230.0};
      double xw[9] = {p0.x() + 0.01, p0.y() - 0.02, p0.z() + 0.01, 0.1, -0.05, 0.02, 0.002, -0.003, 0.004};
      double ba[3] = {0.01, -0.02, 0.005}, bg[3] = {0.0005, -0.0003, 0.0002};
      double* blocks[7] = {delta, dt, rot, K, xw, ba, bg};
      const int sizes[7] = {3, 1, 3, 4, 9, 3, 3};
      // Central differences, coordinate by coordinate, against the autodiff Jacobian. (Ceres's
      // GradientChecker reported 0.07-0.6 % on the mount's pitch at a few image-edge corners
      // where these differences, at every step from 1e-3 to 1e-8, agree with autodiff to 1e-9.)
      double r[2], J[7][18];
      double* jac[7];
      for (int b = 0; b < 7; ++b) jac[b] = J[b];
      ASSERT_TRUE(cost->Evaluate(blocks, r, jac));
      for (int b = 0; b < 7; ++b) {
        for (int k = 0; k < sizes[b]; ++k) {
          const double x0 = blocks[b][k], h = 1e-6 * std::max(1.0, std::abs(x0));
          double rp[2], rm[2];
          blocks[b][k] = x0 + h;
          ASSERT_TRUE(cost->Evaluate(blocks, rp, nullptr));
          blocks[b][k] = x0 - h;
          ASSERT_TRUE(cost->Evaluate(blocks, rm, nullptr));
          blocks[b][k] = x0;
          for (int row = 0; row < 2; ++row) {
            const double num = (rp[row] - rm[row]) / (2 * h), ad = J[b][row * sizes[b] + k];
            EXPECT_NEAR(ad, num, 1e-5 * std::max(1.0, std::abs(ad))) << "block " << b << " coordinate " << k;
          }
        }
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(CameraMountCalibration, RecoversMountTimeOffsetAndPadTiltFromASpinningRockingHover) {
  const Truth tr;
  CameraMountInput in = Flight(tr, 0.8, 0.15, 60.0, 0.3, 25);
  const CameraMountResult r = CalibrateCameraMount(in);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GE(r.outliers, 25);
  EXPECT_LT(r.outliers, 60);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(r.observable[i]);
    const double err = std::abs(r.delta_C_rad(i) - tr.delta_C(i));
    EXPECT_LT(err, 0.1 * kDeg);
    EXPECT_LT(err, 3 * r.sigma_delta_C_rad(i) + 1e-4) << "σ " << r.sigma_delta_C_rad(i);
  }
  EXPECT_TRUE(r.time_offset_observable);
  EXPECT_NEAR(r.time_offset_s, tr.dt_s, 0.0005);
  EXPECT_LT(std::abs(r.time_offset_s - tr.dt_s), 3 * r.sigma_time_offset_s + 1e-5);
  // The pad's tilt is told from the mount's because the vehicle yaws through every heading.
  const Eigen::AngleAxisd pad(r.pad_rotvec_W.norm(), r.pad_rotvec_W.normalized());
  const Eigen::AngleAxisd want(tr.pad_rot.norm(), tr.pad_rot.normalized());
  const Eigen::Vector3d nz = pad.toRotationMatrix().col(2), wz = want.toRotationMatrix().col(2);
  EXPECT_LT(std::acos(std::min(1.0, nz.dot(wz))), 0.05 * kDeg);
  EXPECT_LT(r.rms_px, 0.8);
  // The focal length and principal point, told from the mount by the bundle's perspective.
  const Eigen::Vector4d K(in.fx * (1 + tr.focal_error), in.fy * (1 + tr.focal_error), in.cx + tr.principal_offset.x(),
                          in.cy + tr.principal_offset.y());
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(r.intrinsics(i), K(i), i < 2 ? 1.0 : 1.5);
    EXPECT_LT(std::abs(r.intrinsics(i) - K(i)), 3 * r.sigma_intrinsics(i) + 0.05) << r.sigma_intrinsics(i);
  }  // 0.3 px corners, 3 mm and 0.03° of pose: about 0.66 px per corner
}

// The raw IMU of the same flight at 1 kHz, each sample the average over the interval ending at
// its stamp (the rotation increment's rate; the specific force at the interval's middle), with
// constant biases.
std::vector<ImuSampleSi> ImuOf(double seconds, double spin, double rock, const Eigen::Vector3d& b_g,
                               const Eigen::Vector3d& b_a) {
  std::vector<ImuSampleSi> out;
  const Eigen::Vector3d g_W(0, 0, -9.80665);
  for (double t = -0.2 + 0.001; t < seconds + 0.2; t += 0.001) {
    Eigen::Vector3d p0, p1, pm, pa, pb;
    Eigen::Matrix3d R0, R1, Rm, Ra, Rb;
    Pose(t - 0.001, spin, rock, &p0, &R0);
    Pose(t, spin, rock, &p1, &R1);
    const double h = 1e-4, tm = t - 0.0005;
    Pose(tm, spin, rock, &pm, &Rm);
    Pose(tm - h, spin, rock, &pa, &Ra);
    Pose(tm + h, spin, rock, &pb, &Rb);
    const Eigen::AngleAxisd d(R0.transpose() * R1);
    ImuSampleSi s;
    s.t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    s.omega_I_radps = d.axis() * d.angle() / 0.001 + b_g;
    const Eigen::Vector3d a_W = (pb - 2 * pm + pa) / (h * h);
    s.a_I_mps2 = Rm.transpose() * (a_W - g_W) + b_a;
    out.push_back(s);
  }
  return out;
}

// With the flight's raw IMU the trajectory is solved with the mount (visual-inertial): the
// estimator's attitude, wandering by 0.6° about every axis, and its position, wandering by 5 cm,
// only start it. Without the IMU the same flight's mount carries the estimator's errors.
TEST(CameraMountCalibration, TheVisualInertialSolveDoesNotCarryTheEstimatorsErrors) {
  const Truth tr;
  CameraMountInput in = Flight(tr, 0.8, 0.15, 60.0, 0.3, 0, 0.6);
  for (CameraMountNav& n : in.trajectory) {
    const double t = static_cast<double>(n.t_ns) * 1e-9;
    n.p_WB_m += 0.05 * Eigen::Vector3d(std::sin(2 * M_PI * t / 30), std::cos(2 * M_PI * t / 45), std::sin(2 * M_PI * t / 25));
  }
  in.solve_intrinsics = false;
  in.fx *= 1 + tr.focal_error, in.fy *= 1 + tr.focal_error;
  in.cx += tr.principal_offset.x(), in.cy += tr.principal_offset.y();
  in.time_batches = 0;
  const Eigen::Vector3d b_g(0.003, -0.002, 0.004), b_a(0.05, -0.04, 0.08);
  in.imu = ImuOf(60.0, 0.8, 0.15, b_g, b_a);
  in.b_g_radps = b_g + Eigen::Vector3d(0.001, -0.001, 0.0005);  // the estimator's, a little off
  in.b_a_mps2 = b_a + Eigen::Vector3d(-0.02, 0.02, 0.01);
  auto worst = [&](const CameraMountResult& r) {
    double e = 0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(r.delta_C_rad(i) - tr.delta_C(i)));
    return e;
  };
  const CameraMountResult r = CalibrateCameraMount(in);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.visual_inertial);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(r.observable[i]);
    EXPECT_LT(std::abs(r.delta_C_rad(i) - tr.delta_C(i)), 3 * r.sigma_delta_C_rad(i) + 1e-4) << r.sigma_delta_C_rad(i);
  }
  EXPECT_LT(worst(r), 0.05 * kDeg);
  EXPECT_TRUE(r.time_offset_observable);
  EXPECT_NEAR(r.time_offset_s, tr.dt_s, 0.0003);
  // The biases come out nearer than the estimator had them (what a 3 s window sees of a gyro
  // bias is its drift, 0.1° at 6e-4 rad/s, about the corners' noise).
  EXPECT_LT((r.b_g_radps - b_g).norm(), 0.5 * (in.b_g_radps - b_g).norm());
  EXPECT_LT((r.b_a_mps2 - b_a).norm(), 0.5 * (in.b_a_mps2 - b_a).norm());
  std::printf("visual-inertial: mount off by %.4f deg, offset by %+.3f ms; bias errors %.1e rad/s, %.1e m/s^2\n",
              worst(r) / kDeg, (r.time_offset_s - tr.dt_s) * 1e3, (r.b_g_radps - b_g).norm(), (r.b_a_mps2 - b_a).norm());
  in.imu.clear();  // the estimator's trajectory held
  const CameraMountResult held = CalibrateCameraMount(in);
  ASSERT_TRUE(held.ok) << held.error;
  EXPECT_FALSE(held.visual_inertial);
  EXPECT_GT(worst(held), 3 * worst(r)) << "held " << worst(held) / kDeg << " deg, visual-inertial " << worst(r) / kDeg;
  std::printf("the estimator's trajectory held: mount off by %.4f deg\n", worst(held) / kDeg);
}

TEST(CameraMountCalibration, WithoutRotationTheTimeOffsetIsReportedUnobservableNotMadeUp) {
  const Truth tr;
  const CameraMountInput in = Flight(tr, 0.0, 0.0, 30.0, 0.3, 0);
  const CameraMountResult r = CalibrateCameraMount(in);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.time_offset_observable) << r.sigma_time_offset_s;
  EXPECT_EQ(r.time_offset_s, 0.0);
  // Whatever is reported observable is within 4σ of the truth (its σ is optimistic when the
  // flight is degenerate: roll came out 3.7σ off before the intrinsics were solved too); the
  // rest is written as the nominal.
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    if (r.observable[i]) {
      const double err = std::abs(r.delta_C_rad(i) - tr.delta_C(i));
      EXPECT_LT(err, 4 * r.sigma_delta_C_rad(i)) << r.sigma_delta_C_rad(i);
    } else {
      EXPECT_EQ(r.delta_C_rad(i), 0.0);
    }
  }
}

TEST(CameraMountCalibration, TooFewFramesIsRefused) {
  const Truth tr;
  const CameraMountInput in = Flight(tr, 0.8, 0.15, 2.0, 0.3, 0);
  const CameraMountResult r = CalibrateCameraMount(in);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("too few frames with tags (40, need 100)"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace roost::calibration
