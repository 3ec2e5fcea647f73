#include "modules/calibration/core/camera_intrinsics_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "modules/calibration/core/radtan.h"

namespace roost::calibration {
namespace {

constexpr int kCellsX = 8, kCellsY = 6;

struct CornerCost {
  CornerCost(const TargetCorner& c, double sigma_px)
      : p_T(c.p_T_m), uv(c.uv_px), inv_sigma(1.0 / sigma_px) {}

  template <typename T>
  static bool Project(const T* pose, const T* K, const Eigen::Vector2d& p_T, T* u, T* v) {
    const T p[3] = {T(p_T.x()), T(p_T.y()), T(0.0)};
    T pC[3];
    ceres::AngleAxisRotatePoint(pose, p, pC);
    for (int i = 0; i < 3; ++i) pC[i] += pose[3 + i];
    if (!(pC[2] > T(1e-3))) return false;
    T xd, yd;
    DistortRadTan(pC[0] / pC[2], pC[1] / pC[2], K[4], K[5], K[6], K[7], &xd, &yd);
    *u = K[0] * xd + K[2];
    *v = K[1] * yd + K[3];
    return true;
  }

  template <typename T>
  bool operator()(const T* pose, const T* K, T* r) const {
    T u, v;
    if (!Project(pose, K, p_T, &u, &v)) return false;
    r[0] = (u - T(uv.x())) * T(inv_sigma);
    r[1] = (v - T(uv.y())) * T(inv_sigma);
    return true;
  }

  Eigen::Vector2d p_T, uv;
  double inv_sigma;
};

// The normalised undistorted point of a raw pixel (fixed-point iteration on the model).
Eigen::Vector2d Undistort(const IntrinsicVector& K, const Eigen::Vector2d& uv) {
  const double xd = (uv.x() - K(2)) / K(0), yd = (uv.y() - K(3)) / K(1);
  double x = xd, y = yd;
  for (int i = 0; i < 30; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + K(4) * r2 + K(5) * r2 * r2;
    const double dx = 2 * K(6) * x * y + K(7) * (r2 + 2 * x * x);
    const double dy = K(6) * (r2 + 2 * y * y) + 2 * K(7) * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

}  // namespace

bool ProjectTargetCorner(const double* pose, const double* intrinsics, const Eigen::Vector2d& p_T_m,
                         Eigen::Vector2d* uv_px) {
  return CornerCost::Project(pose, intrinsics, p_T_m, &uv_px->x(), &uv_px->y());
}

std::unique_ptr<ceres::CostFunction> TargetCornerCost(const TargetCorner& c,
                                                      double pixel_sigma_px) {
  return std::make_unique<ceres::AutoDiffCostFunction<CornerCost, 2, 6, 8>>(
      new CornerCost(c, pixel_sigma_px));
}

bool InitialTargetPose(const TargetView& v, const IntrinsicVector& intrinsics, double* pose) {
  const int n = static_cast<int>(v.corners.size());
  if (n < 4) return false;
  // DLT on normalised coordinates (the target's centred and scaled, for conditioning).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const TargetCorner& c : v.corners) mean += c.p_T_m;
  mean /= n;
  double spread = 0;
  for (const TargetCorner& c : v.corners) spread += (c.p_T_m - mean).norm();
  spread /= n;
  if (!(spread > 1e-6)) return false;
  const double s = 1.0 / spread;
  Eigen::MatrixXd A(2 * n, 9);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d q = (v.corners[i].p_T_m - mean) * s;
    const Eigen::Vector2d m = Undistort(intrinsics, v.corners[i].uv_px);
    A.row(2 * i) << q.x(), q.y(), 1, 0, 0, 0, -m.x() * q.x(), -m.x() * q.y(), -m.x();
    A.row(2 * i + 1) << 0, 0, 0, q.x(), q.y(), 1, -m.y() * q.x(), -m.y() * q.y(), -m.y();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  // Undo the target's normalisation: q = s (p − mean).
  Eigen::Matrix3d N;
  N << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  H = H * N;
  // H ∝ [r1 r2 t]; the target in front of the camera (t_z > 0).
  double lambda = 2.0 / (H.col(0).norm() + H.col(1).norm());
  if (H(2, 2) * lambda < 0) lambda = -lambda;
  Eigen::Matrix3d R;
  R.col(0) = H.col(0) * lambda;
  R.col(1) = H.col(1) * lambda;
  R.col(2) = R.col(0).cross(R.col(1));
  const Eigen::Vector3d t = H.col(2) * lambda;
  const Eigen::JacobiSVD<Eigen::Matrix3d> rs(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = rs.matrixU() * rs.matrixV().transpose();
  if (R.determinant() < 0 || !(t.z() > 0) || !R.allFinite() || !t.allFinite()) return false;
  ceres::RotationMatrixToAngleAxis(R.data(), pose);
  for (int i = 0; i < 3; ++i) pose[3 + i] = t(i);
  return true;
}

CameraIntrinsicsResult CalibrateCameraIntrinsics(const CameraIntrinsicsInput& in) {
  CameraIntrinsicsResult res;
  // Views: enough corners and a pose to start from.
  std::vector<const TargetView*> views;
  std::vector<std::array<double, 6>> poses;
  for (const TargetView& v : in.views) {
    std::array<double, 6> pose{};
    if (static_cast<int32_t>(v.corners.size()) < in.min_corners_per_view ||
        !InitialTargetPose(v, in.nominal, pose.data())) {
      ++res.views_dropped;
      continue;
    }
    views.push_back(&v);
    poses.push_back(pose);
  }
  if (static_cast<int32_t>(views.size()) < in.min_views) {
    res.error = "too few usable views (" + std::to_string(views.size()) + ", need " +
                std::to_string(in.min_views) + ")";
    return res;
  }
  // Coverage of the image.
  std::array<bool, kCellsX * kCellsY> cell{};
  for (const TargetView* v : views) {
    for (const TargetCorner& c : v->corners) {
      const int cx = std::clamp(static_cast<int>(c.uv_px.x() * kCellsX / in.width), 0, kCellsX - 1);
      const int cy =
          std::clamp(static_cast<int>(c.uv_px.y() * kCellsY / in.height), 0, kCellsY - 1);
      cell[cy * kCellsX + cx] = true;
    }
  }
  res.coverage = static_cast<double>(std::count(cell.begin(), cell.end(), true)) / cell.size();
  const bool corners_seen =
      cell[0] && cell[kCellsX - 1] && cell[(kCellsY - 1) * kCellsX] && cell[kCellsY * kCellsX - 1];
  if (res.coverage < in.min_coverage || !corners_seen) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the views cover %.0f %% of the image%s (need %.0f %% and every corner of it)",
                  100 * res.coverage, corners_seen ? "" : ", not all its corners",
                  100 * in.min_coverage);
    res.error = buf;
    return res;
  }

  double K[8];
  for (int i = 0; i < 8; ++i) K[i] = in.nominal(i);
  std::vector<std::vector<bool>> keep(views.size());
  for (size_t i = 0; i < views.size(); ++i) keep[i].assign(views[i]->corners.size(), true);
  auto residual = [&](size_t i, size_t c, Eigen::Vector2d* e) {
    Eigen::Vector2d uv;
    if (!ProjectTargetCorner(poses[i].data(), K, views[i]->corners[c].p_T_m, &uv)) return false;
    *e = uv - views[i]->corners[c].uv_px;
    return true;
  };
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  auto solve = [&](bool robust) {
    problem = std::make_unique<ceres::Problem>();
    for (size_t i = 0; i < views.size(); ++i) {
      for (size_t c = 0; c < views[i]->corners.size(); ++c) {
        if (!keep[i][c]) continue;
        ceres::LossFunction* loss =
            robust ? new ceres::HuberLoss(in.huber_px / in.pixel_sigma_px) : nullptr;
        problem->AddResidualBlock(
            TargetCornerCost(views[i]->corners[c], in.pixel_sigma_px).release(), loss,
            poses[i].data(), K);
      }
    }
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::SPARSE_SCHUR;
    opt.max_num_iterations = 200;
    opt.function_tolerance = 1e-12;
    opt.num_threads = 1;  // the same result on every machine
    ceres::Solve(opt, problem.get(), &summary);
    res.iterations += static_cast<int32_t>(summary.iterations.size());
  };
  solve(true);
  if (summary.termination_type == ceres::FAILURE) {
    res.error = "the solve failed: " + summary.message;
    return res;
  }
  res.outliers = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t c = 0; c < views[i]->corners.size(); ++c) {
      Eigen::Vector2d e;
      if (!residual(i, c, &e) || e.norm() > in.outlier_px) {
        keep[i][c] = false;
        ++res.outliers;
      }
    }
  }
  solve(false);
  if (summary.termination_type == ceres::FAILURE) {
    res.error = "the solve failed: " + summary.message;
    return res;
  }

  double sq = 0;
  int32_t m = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    double sq_i = 0;
    int32_t k = 0;
    for (size_t c = 0; c < views[i]->corners.size(); ++c) {
      Eigen::Vector2d e;
      if (!keep[i][c] || !residual(i, c, &e)) continue;
      sq_i += e.squaredNorm();
      ++k;
    }
    if (k == 0) continue;
    sq += sq_i;
    m += 2 * k;
    res.view_rms_px.push_back(std::sqrt(sq_i / k));
    // The view's tilt: the target's normal against the optical axis.
    Eigen::Matrix3d R;
    ceres::AngleAxisToRotationMatrix(poses[i].data(), ceres::ColumnMajorAdapter3x3(R.data()));
    res.max_tilt_deg =
        std::max(res.max_tilt_deg, std::acos(std::clamp(std::abs(R(2, 2)), 0.0, 1.0)) * 180 / M_PI);
  }
  // Corners in one region of the image share what the model gets wrong there (the lens is never
  // exactly the model; a detector's corner bias depends on the tag's size and slant there), and
  // that does not average out over views: the design effect of the image's cells.
  std::array<Eigen::Vector2d, kCellsX * kCellsY> cell_sum;
  std::array<int32_t, kCellsX * kCellsY> cell_n{};
  cell_sum.fill(Eigen::Vector2d::Zero());
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t c = 0; c < views[i]->corners.size(); ++c) {
      Eigen::Vector2d e;
      if (!keep[i][c] || !residual(i, c, &e)) continue;
      const Eigen::Vector2d& uv = views[i]->corners[c].uv_px;
      const int cx = std::clamp(static_cast<int>(uv.x() * kCellsX / in.width), 0, kCellsX - 1);
      const int cy = std::clamp(static_cast<int>(uv.y() * kCellsY / in.height), 0, kCellsY - 1);
      cell_sum[cy * kCellsX + cx] += e;
      ++cell_n[cy * kCellsX + cx];
    }
  }
  double sq_cells = 0, sq_cell_means = 0;
  int32_t cells_used = 0;
  for (int j = 0; j < kCellsX * kCellsY; ++j) {
    if (cell_n[j] == 0) continue;
    sq_cells += cell_sum[j].squaredNorm() / cell_n[j];
    sq_cell_means += (cell_sum[j] / cell_n[j]).squaredNorm();
    ++cells_used;
  }
  res.systematic_px = cells_used > 0 ? std::sqrt(sq_cell_means / cells_used) : 0.0;
  const int32_t n_params = 8 + 6 * static_cast<int32_t>(views.size());
  if (m <= n_params) {
    res.error = "too few corners for the unknowns";
    return res;
  }
  res.corners = m / 2;
  res.rms_px = std::sqrt(sq / (m / 2));
  res.views = static_cast<int32_t>(views.size());
  // Kish's design effect 1 + (k − 1) ρ of groups of k corners with intra-group correlation ρ:
  // E[k ē²] = σ² (1 + (k − 1) ρ) per group, so it is Σ k ē² / Σ e² times the corners per group.
  const double corners_n = m / 2;
  res.cell_design_effect =
      std::max(1.0, sq_cells / std::max(sq, 1e-300) * corners_n / std::max(cells_used, 1));
  // The covariance, clustered by view (the sandwich, or Huber–White, estimator): whatever the
  // corners of a view share — the tag detections' errors, the pose's — is counted from the
  // residuals instead of assumed white. Each view's pose is eliminated (Schur complement):
  //   S = Σ_v (B_vᵀB_v − W_vᵀ U_v⁻¹ W_v),  g_v = B_vᵀ r_v − W_vᵀ U_v⁻¹ A_vᵀ r_v,
  //   Cov(K) = S⁻¹ (Σ_v g_v g_vᵀ) S⁻¹ · V / (V − 1),
  // with A_v, B_v the view's Jacobians in its pose and the intrinsics, U_v = A_vᵀA_v,
  // W_v = A_vᵀB_v. Errors shared across views by a region of the image are not in it: those
  // scale it by the image cells' design effect.
  Eigen::Matrix<double, 8, 8> S = Eigen::Matrix<double, 8, 8>::Zero(), meat = S;
  for (size_t i = 0; i < views.size(); ++i) {
    Eigen::Matrix<double, 6, 6> U = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 8> W = Eigen::Matrix<double, 6, 8>::Zero();
    Eigen::Matrix<double, 8, 8> V = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 6, 1> a = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Matrix<double, 8, 1> b = Eigen::Matrix<double, 8, 1>::Zero();
    for (size_t c = 0; c < views[i]->corners.size(); ++c) {
      if (!keep[i][c]) continue;
      const auto cost = TargetCornerCost(views[i]->corners[c], in.pixel_sigma_px);
      const double* params[2] = {poses[i].data(), K};
      double r[2];
      Eigen::Matrix<double, 2, 6, Eigen::RowMajor> A;
      Eigen::Matrix<double, 2, 8, Eigen::RowMajor> B;
      double* jac[2] = {A.data(), B.data()};
      if (!cost->Evaluate(params, r, jac)) continue;
      const Eigen::Vector2d rv(r[0], r[1]);
      U += A.transpose() * A;
      W += A.transpose() * B;
      V += B.transpose() * B;
      a += A.transpose() * rv;
      b += B.transpose() * rv;
    }
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> Ui(U);
    S += V - W.transpose() * Ui.solve(W);
    const Eigen::Matrix<double, 8, 1> g = b - W.transpose() * Ui.solve(a);
    meat += g * g.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> eig(S);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(7))) {
    res.error =
        "the covariance could not be computed: the views leave the intrinsics rank-deficient";
    return res;
  }
  const Eigen::Matrix<double, 8, 8> Si = eig.eigenvectors() *
                                         eig.eigenvalues().cwiseInverse().asDiagonal() *
                                         eig.eigenvectors().transpose();
  const double nv = static_cast<double>(views.size());
  const Eigen::Matrix<double, 8, 8> cov = Si * meat * Si * (nv / (nv - 1)) * res.cell_design_effect;
  // The white-noise covariance, for the report: S⁻¹ times the residual variance.
  const double s2 = sq / (m - n_params) / (in.pixel_sigma_px * in.pixel_sigma_px);
  for (int i = 0; i < 8; ++i) {
    res.intrinsics(i) = K[i];
    res.sigma(i) = std::sqrt(std::max(0.0, cov(i, i)));
    res.sigma_white(i) = std::sqrt(std::max(0.0, Si(i, i) * s2));
  }
  const char* names[8] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"};
  const double limits[8] = {in.max_sigma_focal_px,
                            in.max_sigma_focal_px,
                            in.max_sigma_principal_px,
                            in.max_sigma_principal_px,
                            in.max_sigma_k,
                            in.max_sigma_k,
                            in.max_sigma_p,
                            in.max_sigma_p};
  std::string unobserved;
  for (int i = 0; i < 8; ++i) {
    if (!(res.sigma(i) <= limits[i]))
      unobserved += std::string(unobserved.empty() ? "" : ", ") + names[i];
  }
  if (!unobserved.empty()) {
    res.error = "not observed by these views (1σ above the limit): " + unobserved +
                "; tilt the camera more and bring the target into the image's corners";
    return res;
  }
  if (res.max_tilt_deg < 20)
    res.warnings.push_back("no view tilted more than 20°: the focal length rests on few views");
  res.ok = true;
  return res;
}

}  // namespace roost::calibration
