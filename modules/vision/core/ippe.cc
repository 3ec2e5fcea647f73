#include "modules/vision/core/ippe.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace roost::vision {
namespace {

using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// The square's corners on the unit square (the caller's corners divided by h).
constexpr double kUnit[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};

// Least-squares translation for a known rotation: each corner's ray through its normalised
// image point constrains t linearly (the algebraic error; the bundle PnP refines afterwards).
Vector3d Translation(const Matrix3d& R, const std::array<Vector2d, 4>& n, double h) {
  Matrix3d ata = Matrix3d::Zero();
  Vector3d atb = Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const Vector3d P = R * Vector3d(h * kUnit[i][0], h * kUnit[i][1], 0.0);
    const double u = n[i].x(), v = n[i].y();
    const Vector3d r0(1.0, 0.0, -u), r1(0.0, 1.0, -v);
    const double b0 = u * P.z() - P.x(), b1 = v * P.z() - P.y();
    ata += r0 * r0.transpose() + r1 * r1.transpose();
    atb += r0 * b0 + r1 * b1;
  }
  return ata.inverse() * atb;
}

double ReprojectionRms(const IppePose& s, const std::array<Vector2d, 4>& px, double h, double fx,
                       double fy, double cx, double cy) {
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vector3d x = s.R_CT * Vector3d(h * kUnit[i][0], h * kUnit[i][1], 0.0) + s.t_CT_m;
    if (!(x.z() > 0.0)) return std::numeric_limits<double>::infinity();
    const Vector2d e(fx * x.x() / x.z() + cx - px[i].x(), fy * x.y() / x.z() + cy - px[i].y());
    sum += e.squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

}  // namespace

int IppeSquare(const std::array<Vector2d, 4>& corners_px, double half_size_m, double fx, double fy,
               double cx, double cy, std::array<IppePose, 2>* poses) {
  if (!(half_size_m > 0.0) || !(fx > 0.0) || !(fy > 0.0)) return 0;
  std::array<Vector2d, 4> n;
  for (int i = 0; i < 4; ++i)
    n[i] = Vector2d((corners_px[i].x() - cx) / fx, (corners_px[i].y() - cy) / fy);

  // Homography from the unit square to the normalised image (h33 = 1), by its 8 equations.
  Eigen::Matrix<double, 8, 8> M;
  Eigen::Matrix<double, 8, 1> rhs;
  for (int i = 0; i < 4; ++i) {
    const double x = kUnit[i][0], y = kUnit[i][1], u = n[i].x(), v = n[i].y();
    M.row(2 * i) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    M.row(2 * i + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    rhs(2 * i) = u;
    rhs(2 * i + 1) = v;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(M);
  if (lu.rank() < 8) return 0;
  const Eigen::Matrix<double, 8, 1> hv = lu.solve(rhs);
  if (!hv.allFinite()) return 0;

  // The homography's value and Jacobian at the square's centre (per metre of the square).
  const double p = hv(2), q = hv(5);
  Matrix2d J;
  J << hv(0) - p * hv(6), hv(1) - p * hv(7), hv(3) - q * hv(6), hv(4) - q * hv(7);
  J /= half_size_m;

  // Rv turns the optical axis onto the ray through the centre (Collins & Bartoli, eq. 21).
  Matrix3d Rv = Matrix3d::Identity();
  const double pq2 = p * p + q * q;
  if (pq2 > 0.0) {
    const double pq = std::sqrt(pq2);
    const double len = std::sqrt(1.0 + pq2);
    const double c = 1.0 / len, s = pq / len;
    const Vector3d k(-q / pq, p / pq, 0.0);
    Matrix3d K;
    K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
    Rv += s * K + (1.0 - c) * (K * K);
  }
  // B: the projection's Jacobian at the centre in the Rv frame; A = B⁻¹J is γ times the
  // rotation's upper-left 2×2 block, γ its larger singular value (eqs. 22–26).
  Eigen::Matrix<double, 2, 3> P2;
  P2 << 1, 0, -p, 0, 1, -q;
  const Matrix2d B = P2 * Rv.leftCols<2>();
  const double detB = B(0, 0) * B(1, 1) - B(0, 1) * B(1, 0);
  if (!(std::abs(detB) > 0.0)) return 0;
  Matrix2d Binv;
  Binv << B(1, 1), -B(0, 1), -B(1, 0), B(0, 0);
  Binv /= detB;
  const Matrix2d A = Binv * J;
  const double s1 = std::sqrt((A(0, 0) + A(1, 1)) * (A(0, 0) + A(1, 1)) +
                              (A(0, 1) - A(1, 0)) * (A(0, 1) - A(1, 0)));
  const double s2 = std::sqrt((A(0, 0) - A(1, 1)) * (A(0, 0) - A(1, 1)) +
                              (A(0, 1) + A(1, 0)) * (A(0, 1) + A(1, 0)));
  const double gamma = 0.5 * (s1 + s2);
  if (!(gamma > 0.0) || !std::isfinite(gamma)) return 0;
  const Matrix2d R22 = A / gamma;
  // The third row of the first two columns is fixed up to one sign: the two solutions.
  double b0 = std::sqrt(std::max(0.0, 1.0 - R22(0, 0) * R22(0, 0) - R22(1, 0) * R22(1, 0)));
  const double off = R22(0, 0) * R22(0, 1) + R22(1, 0) * R22(1, 1);
  double b1 = std::sqrt(std::max(0.0, 1.0 - R22(0, 1) * R22(0, 1) - R22(1, 1) * R22(1, 1)));
  // The larger one from its norm, the other from the columns' orthogonality (well conditioned).
  if (b0 >= b1) {
    if (b0 > 0.0) b1 = -off / b0;
  } else {
    b0 = -off / b1;
  }
  for (int sol = 0; sol < 2; ++sol) {
    const double sign = sol == 0 ? 1.0 : -1.0;
    const Vector3d c0(R22(0, 0), R22(1, 0), sign * b0);
    const Vector3d c1(R22(0, 1), R22(1, 1), sign * b1);
    Matrix3d Rt;
    Rt.col(0) = c0;
    Rt.col(1) = c1;
    Rt.col(2) = c0.cross(c1);
    IppePose& out = (*poses)[sol];
    out.R_CT = Rv * Rt;
    out.t_CT_m = Translation(out.R_CT, n, half_size_m);
    out.rms_px = ReprojectionRms(out, corners_px, half_size_m, fx, fy, cx, cy);
  }
  if ((*poses)[1].rms_px < (*poses)[0].rms_px) std::swap((*poses)[0], (*poses)[1]);
  return 2;
}

}  // namespace roost::vision
