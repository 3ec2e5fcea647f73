#include "modules/calibration/core/mag_calibration.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "modules/calibration/core/statistics.h"

namespace roost::calibration {
namespace {

}  // namespace

MagResidual::MagResidual(const Eigen::Vector3d& m, const Eigen::Quaterniond& q)
    : m_(m), R_IW_(q.conjugate().toRotationMatrix()) {}

namespace {

// |m_M − h| = radius: the hard iron without any attitude.
struct SphereResidual {
  explicit SphereResidual(const Eigen::Vector3d& m) : m_(m) {}
  template <class T>
  bool operator()(const T* h, const T* rad, T* r) const {
    const T dx = T(m_.x()) - h[0], dy = T(m_.y()) - h[1], dz = T(m_.z()) - h[2];
    r[0] = sqrt(dx * dx + dy * dy + dz * dz) - rad[0];
    return true;
  }
  Eigen::Vector3d m_;
};

}  // namespace

void FinishMagResult(const double* rot, const double* m_W, const double* h, const double* si, double max_sigma_rot,
                     double max_sigma_ut, MagCalibrationResult* r) {
  MagCalibrationResult& res = *r;
  res.soft_iron = SoftIronMatrix(si);
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(rot, ceres::ColumnMajorAdapter3x3(R.data()));
  // z-y-x Euler angles of C(q_IM), the calibration file's convention.
  res.rpy_IM_rad = Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(-std::clamp(R(2, 0), -1.0, 1.0)),
                                   std::atan2(R(1, 0), R(0, 0)));
  res.m_W_ut = Eigen::Vector3d(m_W[0], m_W[1], m_W[2]);
  res.hard_iron_ut = Eigen::Vector3d(h[0], h[1], h[2]);
  const char* axes[3] = {"roll", "pitch", "yaw"};
  for (int i = 0; i < 3; ++i) {
    if (res.sigma_rpy_rad(i) > max_sigma_rot) {
      res.warnings.push_back(std::string("q_IM ") + axes[i] + ": 1σ " + std::to_string(res.sigma_rpy_rad(i) * 180 / M_PI) +
                             " deg - not observable with this motion (rotate about more axes)");
    }
    if (res.sigma_soft_iron(i) > 0.01 || res.sigma_soft_iron(i + 3) > 0.01) {
      res.warnings.push_back("soft iron row " + std::to_string(i) + ": 1σ above 1 % - not observable with this motion");
    }
    if (res.sigma_hard_iron_ut(i) > max_sigma_ut) {
      res.warnings.push_back("hard iron axis " + std::to_string(i) + ": 1σ " + std::to_string(res.sigma_hard_iron_ut(i)) +
                             " uT - not observable with this motion");
    }
  }
}

MagCalibrationResult CalibrateMagnetometer(const std::vector<MagSampleWithAttitude>& samples, double max_sigma_rot,
                                           double max_sigma_ut) {
  MagCalibrationResult res;
  res.samples = static_cast<int32_t>(samples.size());
  if (samples.size() < 200) {
    res.error = "too few magnetometer samples in flight away from the pad (" + std::to_string(samples.size()) +
                ", need 200): no calibration flight in this log?";
    return res;
  }
  // Initial values: no misalignment, hard iron from the mean, field from the mean world-frame reading.
  double rot[3] = {0, 0, 0};
  double h[3] = {0, 0, 0};
  double m_W[3] = {0, 20, -40};
  {
    ceres::Problem sphere;
    double radius = 45;
    for (const auto& s : samples) {
      sphere.AddResidualBlock(new ceres::AutoDiffCostFunction<SphereResidual, 1, 3, 1>(new SphereResidual(s.m_M_ut)), nullptr, h, &radius);
    }
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary sum;
    ceres::Solve(o, &sphere, &sum);
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    for (const auto& s : samples) w += (s.q_WI * (s.m_M_ut - Eigen::Vector3d(h[0], h[1], h[2]))) / static_cast<double>(samples.size());
    m_W[0] = w.x();
    m_W[1] = w.y();
    m_W[2] = w.z();
  }
  double si[6] = {1, 1, 1, 0, 0, 0};  // S00 S11 S22 S01 S02 S12
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 100;
  opt.function_tolerance = 1e-12;
  // Three solves: the soft iron held at identity first (a symmetric S and a rotation have more
  // than one product equal to the data's; started from the rotation that fits without S, the
  // solver finds the one near identity), then S free within ±20 %, then again without the
  // samples the second solve explains worst (a disturbed field, a bad attitude), so the
  // selection does not depend on the nominal being right.
  std::vector<char> keep(samples.size(), 1);
  std::unique_ptr<ceres::Problem> problem;
  for (int pass = 0; pass < 3; ++pass) {
    problem = std::make_unique<ceres::Problem>();
    for (size_t i = 0; i < samples.size(); ++i) {
      if (!keep[i]) continue;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<MagResidual, 3, 3, 3, 3, 6>(
                                    new MagResidual(samples[i].m_M_ut, samples[i].q_WI)),
                                new ceres::HuberLoss(1.0), rot, m_W, h, si);
    }
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<SoftIronTrace, 1, 6>(new SoftIronTrace), nullptr, si);
    if (pass == 0) {
      problem->SetParameterBlockConstant(si);
    } else {
      for (int k = 0; k < 6; ++k) {
        const double centre = k < 3 ? 1.0 : 0.0;
        problem->SetParameterLowerBound(si, k, centre - 0.2);
        problem->SetParameterUpperBound(si, k, centre + 0.2);
      }
    }
    ceres::Solver::Summary summary;
    ceres::Solve(opt, problem.get(), &summary);
    if (summary.termination_type == ceres::FAILURE) {
      res.error = "the solver failed: " + summary.message;
      return res;
    }
    if (pass != 1) continue;
    std::vector<double> norms;
    for (const auto& s : samples) {
      double r[3];
      MagResidual(s.m_M_ut, s.q_WI)(rot, m_W, h, si, r);
      norms.push_back(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]));
    }
    std::vector<double> sorted = norms;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double gate = 5.0 * std::max(sorted[sorted.size() / 2], 1e-3);
    int kept = 0;
    for (size_t i = 0; i < samples.size(); ++i) kept += keep[i] = norms[i] <= gate;
    res.rejected = static_cast<int32_t>(samples.size()) - kept;
  }
  double sq = 0;
  std::vector<Eigen::Vector3d> resid;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!keep[i]) continue;
    double r[3];
    MagResidual(samples[i].m_M_ut, samples[i].q_WI)(rot, m_W, h, si, r);
    sq += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    resid.emplace_back(r[0], r[1], r[2]);
  }
  const int m = 3 * static_cast<int>(resid.size());
  res.rms_ut = std::sqrt(sq / m);
  // The residuals are not white: the logged attitude's errors last seconds. The covariance of
  // independent samples would be too small by the integrated autocorrelation time (in samples),
  // so it is scaled by it (summed until the autocorrelation first drops below 0.05).
  double tau = 1.0;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> axis;
    axis.reserve(resid.size());
    for (const auto& r : resid) axis.push_back(r(a));
    tau = std::max(tau, IntegratedAutocorrelation(axis));
  }
  res.correlation_samples = tau;
  const double s2 = sq / (m - 14) * tau;
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;  // report, do not fail, on a rank-deficient problem
  ceres::Covariance cov(copt);
  const std::vector<std::pair<const double*, const double*>> blocks = {{rot, rot}, {m_W, m_W}, {h, h}, {si, si}};
  if (!cov.Compute(blocks, problem.get())) {
    res.error = "the covariance could not be computed: the motion leaves the problem rank-deficient";
    return res;
  }
  double c[9];
  auto sig = [&](const double* b) {
    cov.GetCovarianceBlock(b, b, c);
    return Eigen::Vector3d(std::sqrt(std::max(0.0, c[0] * s2)), std::sqrt(std::max(0.0, c[4] * s2)),
                           std::sqrt(std::max(0.0, c[8] * s2)));
  };
  res.sigma_rpy_rad = sig(rot);
  res.sigma_m_W_ut = sig(m_W);
  res.sigma_hard_iron_ut = sig(h);
  {
    double cs[36];
    cov.GetCovarianceBlock(si, si, cs);
    for (int i = 0; i < 6; ++i) res.sigma_soft_iron(i) = std::sqrt(std::max(0.0, cs[i * 7] * s2));
  }
  FinishMagResult(rot, m_W, h, si, max_sigma_rot, max_sigma_ut, &res);
  res.ok = true;
  return res;
}

}  // namespace roost::calibration
