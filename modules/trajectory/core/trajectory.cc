#include "modules/trajectory/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "modules/math/core/dmath.h"

namespace roost::trajectory {
namespace {

using Eigen::Matrix;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Mat10 = Matrix<double, 10, 10>;

double Falling(int k, int n) {  // k! / (k − n)!
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= (k - i);
  return r;
}

// Endpoint map: derivatives 0..4 at τ = 0 and τ = 1 from the coefficients.
const Mat10& EndpointMatrix() {
  static const Mat10 m = [] {
    Mat10 a = Mat10::Zero();
    for (int n = 0; n < 5; ++n) {
      a(n, n) = Falling(n, n);
      for (int k = n; k < 10; ++k) a(5 + n, k) = Falling(k, n);
    }
    return a;
  }();
  return m;
}

const Mat10& EndpointInverse() {
  static const Mat10 inv = EndpointMatrix().fullPivLu().inverse();
  return inv;
}

// ∫₀¹ (d⁴p/dτ⁴)² dτ as a quadratic form in the coefficients.
const Mat10& SnapCost() {
  static const Mat10 q = [] {
    Mat10 a = Mat10::Zero();
    for (int i = 4; i < 10; ++i)
      for (int j = 4; j < 10; ++j) a(i, j) = Falling(i, 4) * Falling(j, 4) / (i + j - 7);
    return a;
  }();
  return q;
}

// Cost of one segment in its physical end derivatives (orders 0..4 at both ends).
Mat10 SegmentCost(double T) {
  Matrix<double, 10, 1> s;
  for (int n = 0; n < 5; ++n) s(n) = s(5 + n) = dmath::Pow(T, n);
  const Mat10 A = EndpointInverse() * s.asDiagonal();
  return dmath::Pow(T, -7) * A.transpose() * SnapCost() * A;
}

std::array<double, 10> Coefficients(const Matrix<double, 10, 1>& d_phys, double T) {
  Matrix<double, 10, 1> s;
  for (int n = 0; n < 5; ++n) s(n) = s(5 + n) = dmath::Pow(T, n);
  const Matrix<double, 10, 1> c = EndpointInverse() * s.asDiagonal() * d_phys;
  std::array<double, 10> out;
  for (int k = 0; k < 10; ++k) out[k] = c(k);
  return out;
}

// Minimum-snap derivatives for one axis over a run of stops-to-stop segments: returns the
// derivatives (orders 0..4) at every point of the run.
MatrixXd SolveRun(const std::vector<double>& values, const std::vector<double>& T) {
  const int k = static_cast<int>(T.size());
  const int n = 5 * (k + 1);
  // Fixed: every position, and derivatives 1..4 at both ends (stops). Free: the rest. The cost
  // is block-tridiagonal in the point derivatives, so the free system is banded: sparse LDLᵀ.
  std::vector<int> slot(n, -1);  // free index of a variable, −1 if fixed
  int n_free = 0;
  for (int j = 0; j <= k; ++j) {
    for (int o = 0; o < 5; ++o) {
      const bool is_fixed = (o == 0) || j == 0 || j == k;
      if (!is_fixed) slot[5 * j + o] = n_free++;
    }
  }
  VectorXd d = VectorXd::Zero(n);
  for (int j = 0; j <= k; ++j) d(5 * j) = values[j];
  if (n_free > 0) {
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(static_cast<size_t>(k) * 100);
    VectorXd rhs = VectorXd::Zero(n_free);
    for (int i = 0; i < k; ++i) {
      const Mat10 c = SegmentCost(T[i]);
      for (int a = 0; a < 10; ++a) {
        const int ia = (a < 5) ? 5 * i + a : 5 * (i + 1) + (a - 5);
        if (slot[ia] < 0) continue;
        for (int b = 0; b < 10; ++b) {
          const int ib = (b < 5) ? 5 * i + b : 5 * (i + 1) + (b - 5);
          if (slot[ib] >= 0) {
            trip.emplace_back(slot[ia], slot[ib], c(a, b));
          } else {
            rhs(slot[ia]) -= c(a, b) * d(ib);
          }
        }
      }
    }
    Eigen::SparseMatrix<double> Rff(n_free, n_free);
    Rff.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Rff);
    const VectorXd df = ldlt.solve(rhs);
    for (int v = 0; v < n; ++v)
      if (slot[v] >= 0) d(v) = df(slot[v]);
  }
  MatrixXd out(k + 1, 5);
  for (int j = 0; j <= k; ++j)
    for (int o = 0; o < 5; ++o) out(j, o) = d(5 * j + o);
  return out;
}

double EvalPoly(const std::array<double, 10>& c, double tau, int n) {
  double r = 0.0, pw = 1.0;
  for (int k = n; k < 10; ++k) {
    r += Falling(k, n) * c[k] * pw;
    pw *= tau;
  }
  return r;
}

struct Point {
  Vector3d p;
  double yaw;
  double hover_s;
  int user_index;  // index of the requested waypoint, −1 for the start and corridor points
};

double DistanceToSegment(const Vector3d& x, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double u = L2 > 0 ? std::clamp((x - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (x - (a + u * ab)).norm();
}

// Builds all segments for the given per-segment durations (hover segments included).
void Build(const std::vector<Point>& pts, const std::vector<double>& T, Trajectory* out) {
  out->segments.clear();
  double t = 0.0;
  size_t run_start = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    const bool stop = (i + 1 == pts.size()) || pts[i].hover_s > 0.0;
    if (!stop) continue;
    std::vector<double> run_T(T.begin() + run_start, T.begin() + i);
    MatrixXd axes[4];
    for (int ax = 0; ax < 4; ++ax) {
      std::vector<double> vals;
      for (size_t j = run_start; j <= i; ++j) vals.push_back(ax < 3 ? pts[j].p[ax] : pts[j].yaw);
      axes[ax] = SolveRun(vals, run_T);
    }
    for (size_t s = 0; s < run_T.size(); ++s) {
      Segment seg;
      seg.t0_s = t;
      seg.T_s = run_T[s];
      std::array<double, 10>* cs[4] = {&seg.cx, &seg.cy, &seg.cz, &seg.cyaw};
      for (int ax = 0; ax < 4; ++ax) {
        Matrix<double, 10, 1> d;
        for (int o = 0; o < 5; ++o) {
          d(o) = axes[ax](s, o);
          d(5 + o) = axes[ax](s + 1, o);
        }
        *cs[ax] = Coefficients(d, run_T[s]);
      }
      out->segments.push_back(seg);
      t += run_T[s];
    }
    // (each run's last point; fly-through points are recorded below)
    if (pts[i].hover_s > 0.0) {
      Segment h;
      h.t0_s = t;
      h.T_s = pts[i].hover_s;
      h.cx[0] = pts[i].p.x();
      h.cy[0] = pts[i].p.y();
      h.cz[0] = pts[i].p.z();
      h.cyaw[0] = pts[i].yaw;
      out->segments.push_back(h);
      t += pts[i].hover_s;
    }
    run_start = i;
  }
  out->duration_s = t;
  // When each requested waypoint is done: the end of the segment that reaches it, plus its
  // hover segment.
  out->waypoint_done_s.clear();
  size_t seg = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    ++seg;  // the segment arriving at point i
    if (pts[i].hover_s > 0.0) ++seg;
    if (pts[i].user_index >= 0) {
      const Segment& last = out->segments[std::min(seg, out->segments.size()) - 1];
      out->waypoint_done_s.push_back(last.t0_s + last.T_s);
    }
  }
}

// Index of the first segment (by arrival point) that leaves the corridor, or 0 if none.
size_t CorridorViolation(const std::vector<Point>& pts, const Trajectory& traj, double corridor,
                         double g) {
  size_t seg = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    const Segment& s = traj.segments[seg];
    for (int k = 1; k < 20; ++k) {
      const Vector3d x = Evaluate(traj, s.t0_s + s.T_s * k / 20.0, g).p_W_m;
      if (DistanceToSegment(x, pts[i - 1].p, pts[i].p) > corridor) return i;
    }
    ++seg;
    if (pts[i].hover_s > 0.0) ++seg;
  }
  return 0;
}

}  // namespace

Vector3d FlatBodyRates(const Vector3d& a, const Vector3d& j, double yaw, double yaw_rate,
                       double g) {
  const Vector3d t = a + Vector3d(0, 0, g);
  const double u = t.norm();
  if (u < 1e-6) return Vector3d::Zero();
  const Vector3d z_b = t / u;
  double sy, cy;
  dmath::SinCos(yaw, &sy, &cy);
  const Vector3d x_c(cy, sy, 0.0);
  Vector3d y_b = z_b.cross(x_c);
  if (y_b.norm() < 1e-9) return Vector3d::Zero();
  y_b.normalize();
  const Vector3d x_b = y_b.cross(z_b);
  const Vector3d h = (j - z_b.dot(j) * z_b) / u;
  const double p = -h.dot(y_b), q = h.dot(x_b);
  // Yaw rate from keeping y_B ⟂ x_C (d/dt x_C·y_B = 0); Mellinger's ψ̇ z_W·z_B drops the
  // p x_C·z_B term, which matters once the vehicle pitches.
  const Vector3d y_c(-sy, cy, 0.0);
  const double r = (yaw_rate * y_c.dot(y_b) + p * x_c.dot(z_b)) / x_c.dot(x_b);
  return {p, q, r};
}

Sample Evaluate(const Trajectory& traj, double t, double g) {
  Sample s;
  if (traj.segments.empty()) return s;
  t = std::clamp(t, 0.0, traj.duration_s);
  auto it = std::upper_bound(traj.segments.begin(), traj.segments.end(), t,
                             [](double v, const Segment& seg) { return v < seg.t0_s; });
  const Segment& seg = *(it == traj.segments.begin() ? it : std::prev(it));
  const double T = seg.T_s;
  const double tau = std::clamp((t - seg.t0_s) / T, 0.0, 1.0);
  const std::array<double, 10>* c[3] = {&seg.cx, &seg.cy, &seg.cz};
  for (int ax = 0; ax < 3; ++ax) {
    s.p_W_m[ax] = EvalPoly(*c[ax], tau, 0);
    s.v_W_mps[ax] = EvalPoly(*c[ax], tau, 1) / T;
    s.a_W_mps2[ax] = EvalPoly(*c[ax], tau, 2) / (T * T);
    s.j_W_mps3[ax] = EvalPoly(*c[ax], tau, 3) / (T * T * T);
    s.s_W_mps4[ax] = EvalPoly(*c[ax], tau, 4) / (T * T * T * T);
  }
  s.yaw_rad = EvalPoly(seg.cyaw, tau, 0);
  s.yaw_rate_radps = EvalPoly(seg.cyaw, tau, 1) / T;
  s.omega_B_radps = FlatBodyRates(s.a_W_mps2, s.j_W_mps3, s.yaw_rad, s.yaw_rate_radps, g);
  s.thrust_accel_mps2 = (s.a_W_mps2 + Vector3d(0, 0, g)).norm();
  return s;
}

Feasibility CheckFeasibility(const Trajectory& traj, const Limits& l) {
  Feasibility f;
  f.min_thrust_accel = 1e9;
  auto fail = [&](double t, const char* what, double value, double limit) {
    if (!f.ok) return;
    f.ok = false;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %.3f exceeds the limit %.3f at t = %.2f s", what, value, limit, t);
    f.reason = buf;
  };
  const int n = std::max(2, static_cast<int>(traj.duration_s * 50.0) + 1);
  for (int i = 0; i < n; ++i) {
    const double t = traj.duration_s * i / (n - 1);
    const Sample s = Evaluate(traj, t, l.gravity_mps2);
    const double speed = s.v_W_mps.norm();
    const double accel = s.a_W_mps2.norm();
    const double tilt = dmath::Acos(std::clamp((s.a_W_mps2.z() + l.gravity_mps2) / s.thrust_accel_mps2, -1.0, 1.0));
    const double rate_xy = s.omega_B_radps.head<2>().norm();
    f.peak_speed_mps = std::max(f.peak_speed_mps, speed);
    f.peak_accel_mps2 = std::max(f.peak_accel_mps2, accel);
    f.peak_tilt_rad = std::max(f.peak_tilt_rad, tilt);
    f.peak_rate_radps = std::max(f.peak_rate_radps, rate_xy);
    f.min_thrust_accel = std::min(f.min_thrust_accel, s.thrust_accel_mps2);
    f.max_thrust_accel = std::max(f.max_thrust_accel, s.thrust_accel_mps2);
    if (speed > l.max_speed_mps * 1.001) fail(t, "speed (m/s)", speed, l.max_speed_mps);
    if (std::abs(s.v_W_mps.z()) > l.max_vertical_speed_mps * 1.001)
      fail(t, "vertical speed (m/s)", std::abs(s.v_W_mps.z()), l.max_vertical_speed_mps);
    if (accel > l.max_accel_mps2 * 1.001) fail(t, "acceleration (m/s^2)", accel, l.max_accel_mps2);
    if (s.thrust_accel_mps2 > l.max_thrust_accel_mps2)
      fail(t, "thrust per mass (m/s^2)", s.thrust_accel_mps2, l.max_thrust_accel_mps2);
    if (s.thrust_accel_mps2 < l.min_thrust_accel_mps2)
      fail(t, "thrust per mass below minimum (m/s^2)", s.thrust_accel_mps2, l.min_thrust_accel_mps2);
    if (tilt > l.max_tilt_rad) fail(t, "tilt (rad)", tilt, l.max_tilt_rad);
    if (rate_xy > l.max_rate_xy_radps) fail(t, "roll/pitch rate (rad/s)", rate_xy, l.max_rate_xy_radps);
    if (std::abs(s.omega_B_radps.z()) > l.max_rate_z_radps)
      fail(t, "yaw rate (rad/s)", std::abs(s.omega_B_radps.z()), l.max_rate_z_radps);
  }
  return f;
}

bool Plan(const Waypoint& start, const std::vector<Waypoint>& wps, const Limits& l,
          Trajectory* out, Feasibility* feas) {
  *feas = Feasibility{};
  if (wps.empty()) {
    feas->ok = false;
    feas->reason = "no waypoints";
    return false;
  }
  if (l.max_thrust_accel_mps2 < l.gravity_mps2 * 1.05 || l.min_thrust_accel_mps2 > l.gravity_mps2 * 0.95) {
    feas->ok = false;
    feas->reason = "thrust limits leave no margin around hover";
    return false;
  }
  std::vector<Point> pts;
  pts.push_back({start.p_W_m, start.yaw_rad, 0.0, -1});
  for (size_t k = 0; k < wps.size(); ++k) {
    // Yaw unwrapped so each turn takes the short way.
    const Waypoint& w = wps[k];
    const double prev = pts.back().yaw;
    const double yaw = prev + std::remainder(w.yaw_rad - prev, 2 * M_PI);
    pts.push_back({w.p_W_m, yaw, w.hover_s, static_cast<int>(k)});
  }
  auto allocate = [&l](const Point& a, const Point& b) {
    const Vector3d d = b.p - a.p;
    const double dh = d.head<2>().norm(), dz = std::abs(d.z());
    const double dyaw = std::abs(b.yaw - a.yaw);
    return std::max({1.0, 1.9 * dh / l.max_speed_mps, 1.9 * dz / l.max_vertical_speed_mps,
                     std::sqrt(6.0 * d.norm() / l.max_accel_mps2), 1.9 * dyaw / l.max_rate_z_radps});
  };
  // Corridor: split straying segments at their middle and re-plan the shape.
  std::vector<double> T;
  for (size_t i = 1; i < pts.size(); ++i) T.push_back(allocate(pts[i - 1], pts[i]));
  for (int added = 0; added < 64; ++added) {
    Build(pts, T, out);
    const size_t bad = CorridorViolation(pts, *out, l.corridor_m, l.gravity_mps2);
    if (bad == 0) break;
    const Point mid{0.5 * (pts[bad - 1].p + pts[bad].p), 0.5 * (pts[bad - 1].yaw + pts[bad].yaw), 0.0, -1};
    pts.insert(pts.begin() + static_cast<long>(bad), mid);
    T.erase(T.begin() + static_cast<long>(bad - 1));
    T.insert(T.begin() + static_cast<long>(bad - 1), allocate(mid, pts[bad + 1]));
    T.insert(T.begin() + static_cast<long>(bad - 1), allocate(pts[bad - 1], mid));
  }
  for (int iter = 0; iter < 12; ++iter) {
    Build(pts, T, out);
    *feas = CheckFeasibility(*out, l);
    if (feas->ok) return true;
    // Stretch time: speed scales with 1/T, acceleration and tilt with 1/T², rates with 1/T³.
    const double r = std::max({feas->peak_speed_mps / l.max_speed_mps, 1.0,
                               std::sqrt(feas->peak_accel_mps2 / l.max_accel_mps2),
                               dmath::Cbrt(feas->peak_rate_radps / l.max_rate_xy_radps)});
    const double scale = std::max(1.05, r * 1.02);
    for (double& t : T) t *= scale;
  }
  feas->ok = false;
  feas->reason = "no time allocation within the limits: " + feas->reason;
  return false;
}

}  // namespace roost::trajectory
