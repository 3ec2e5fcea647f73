// Minimum-snap trajectories: waypoints passed, continuity up to snap, stops at hover points,
// limits respected after time allocation, infeasible requests refused, flatness rates checked
// against finite differences of the attitude they imply.
#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "modules/trajectory/core/trajectory.h"

namespace roost::trajectory {
namespace {

using Eigen::Vector3d;

std::vector<Waypoint> Square() {
  return {{{10, 0, 5}, 0.0, 0.0}, {{10, 10, 6}, 1.57, 0.0}, {{0, 10, 5}, 3.14, 2.0},
          {{0, 0, 5}, -1.57, 0.0}, {{5, -5, 3}, 0.0, 1.0}};
}

TEST(Trajectory, PassesEveryWaypointAndIsContinuousUpToSnap) {
  Trajectory t;
  Feasibility f;
  Limits l;
  ASSERT_TRUE(Plan({{0, 0, 1}, 0.0, 0.0}, Square(), l, &t, &f)) << f.reason;
  // Segment boundaries (hover segments included) are the waypoints.
  std::vector<Vector3d> boundary_points;
  for (const Segment& s : t.segments) boundary_points.push_back(Evaluate(t, s.t0_s, l.gravity_mps2).p_W_m);
  int matched = 0;
  for (const Waypoint& w : Square()) {
    for (const Vector3d& p : boundary_points) matched += (p - w.p_W_m).norm() < 1e-6;
  }
  EXPECT_GE(matched, 5);
  EXPECT_NEAR((Evaluate(t, t.duration_s, l.gravity_mps2).p_W_m - Vector3d(5, -5, 3)).norm(), 0, 1e-6);
  for (size_t i = 1; i < t.segments.size(); ++i) {
    const double tb = t.segments[i].t0_s;
    const Sample a = Evaluate(t, tb - 1e-7, l.gravity_mps2), b = Evaluate(t, tb + 1e-7, l.gravity_mps2);
    EXPECT_LT((a.p_W_m - b.p_W_m).norm(), 1e-5) << "boundary " << i;
    EXPECT_LT((a.v_W_mps - b.v_W_mps).norm(), 1e-4) << "boundary " << i;
    EXPECT_LT((a.a_W_mps2 - b.a_W_mps2).norm(), 1e-4) << "boundary " << i;
    EXPECT_LT((a.j_W_mps3 - b.j_W_mps3).norm(), 1e-3) << "boundary " << i;
    EXPECT_LT((a.s_W_mps4 - b.s_W_mps4).norm(), 1e-2) << "boundary " << i;
  }
}

TEST(Trajectory, HoverWaypointsStopAndLimitsHold) {
  Trajectory t;
  Feasibility f;
  Limits l;
  l.max_speed_mps = 2.0;
  l.max_accel_mps2 = 1.5;
  ASSERT_TRUE(Plan({{0, 0, 1}, 0.0, 0.0}, Square(), l, &t, &f)) << f.reason;
  EXPECT_LE(f.peak_speed_mps, l.max_speed_mps * 1.001);
  EXPECT_LE(f.peak_accel_mps2, l.max_accel_mps2 * 1.001);
  EXPECT_GT(f.peak_speed_mps, 0.6 * l.max_speed_mps) << "time allocation far too slow";
  bool found_hover = false;
  for (const Segment& s : t.segments) {
    double higher = 0;
    for (int k = 1; k < 10; ++k) higher += std::abs(s.cx[k]) + std::abs(s.cy[k]) + std::abs(s.cz[k]);
    if (higher > 0) continue;  // a hover segment is constant
    if ((Vector3d(s.cx[0], s.cy[0], s.cz[0]) - Vector3d(0, 10, 5)).norm() < 1e-9) {
      found_hover = true;
      EXPECT_NEAR(s.T_s, 2.0, 1e-12);
      EXPECT_LT(Evaluate(t, s.t0_s + 1.0, l.gravity_mps2).v_W_mps.norm(), 1e-12);
    }
  }
  EXPECT_TRUE(found_hover);
}

TEST(Trajectory, InfeasibleRequestsAreRefusedWithAReason) {
  Trajectory t;
  Feasibility f;
  Limits l;
  l.max_thrust_accel_mps2 = 9.0;  // cannot even hover
  EXPECT_FALSE(Plan({{0, 0, 1}, 0.0, 0.0}, Square(), l, &t, &f));
  EXPECT_NE(f.reason.find("hover"), std::string::npos) << f.reason;
  Limits ok;
  EXPECT_FALSE(Plan({{0, 0, 1}, 0.0, 0.0}, {}, ok, &t, &f));
  EXPECT_FALSE(f.reason.empty());
}

Eigen::Matrix3d FlatAttitude(const Sample& s, double g) {
  const Vector3d z = (s.a_W_mps2 + Vector3d(0, 0, g)).normalized();
  const Vector3d xc(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0);
  const Vector3d y = z.cross(xc).normalized();
  Eigen::Matrix3d R;
  R << y.cross(z), y, z;
  return R;
}

TEST(Trajectory, FlatnessBodyRatesMatchTheAttitudeDerivative) {
  Trajectory t;
  Feasibility f;
  Limits l;
  l.max_speed_mps = 4;
  l.max_accel_mps2 = 3;
  ASSERT_TRUE(Plan({{0, 0, 1}, 0.0, 0.0}, Square(), l, &t, &f)) << f.reason;
  const double h = 1e-5;
  for (double tt = 0.5; tt < t.duration_s - 0.5; tt += 0.73) {
    const Sample s = Evaluate(t, tt, l.gravity_mps2);
    const Eigen::Matrix3d R0 = FlatAttitude(Evaluate(t, tt - h, l.gravity_mps2), l.gravity_mps2);
    const Eigen::Matrix3d R1 = FlatAttitude(Evaluate(t, tt + h, l.gravity_mps2), l.gravity_mps2);
    const Eigen::AngleAxisd d(R0.transpose() * R1);
    const Vector3d omega_fd = d.axis() * d.angle() / (2 * h);
    EXPECT_LT((omega_fd - s.omega_B_radps).norm(), 1e-4 + 1e-3 * omega_fd.norm()) << "t " << tt;
  }
}

}  // namespace
}  // namespace roost::trajectory
