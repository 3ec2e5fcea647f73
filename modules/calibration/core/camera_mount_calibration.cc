#include "modules/calibration/core/camera_mount_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "modules/calibration/core/radtan.h"
#include "modules/calibration/core/statistics.h"

namespace roost::calibration {
namespace {

Eigen::Matrix3d FromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d ToRpy(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(-std::clamp(R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
}

// One corner's reprojection error, in units of the prior pixel σ.
struct CornerCost {
  CornerCost(const CameraMountInput& in, const CameraMountNav& f, double dt0_s, const CameraCorner& c)
      : k1(in.k1), k2(in.k2), p1(in.p1), p2(in.p2), inv_sigma(1.0 / in.pixel_sigma_px), dt0(dt0_s), p_P(c.p_P_m),
        uv(c.uv_px), p_WB(f.p_WB_m), v_W(f.v_W_mps), omega_B(f.omega_B_radps),
        R_BW(f.q_WB.toRotationMatrix().transpose()), R_CB0(FromRpy(in.rpy_BC_nominal_rad).transpose()),
        p_BC(in.p_BC_m) {}

  template <typename T>
  bool Project(const T* delta_C, const T* dt_abs, const T* pad_rot, const T* p_WP, const T* K, T* u, T* v) const {
    const T dt[1] = {dt_abs[0] - T(dt0)};  // from the linearisation point the pose was taken at
    // The corner in W.
    T pP[3] = {T(p_P.x()), T(p_P.y()), T(p_P.z())}, pW[3];
    ceres::AngleAxisRotatePoint(pad_rot, pP, pW);
    // Relative to the body at the exposure t − Δt: p_WB(t − Δt) = p_WB − v Δt. The camera's
    // offset uses the attitude at the stamp: Δt ω × p_BC is below a micrometre.
    const Eigen::Vector3d off_W = R_BW.transpose() * p_BC;
    T d[3];
    for (int i = 0; i < 3; ++i) d[i] = pW[i] + p_WP[i] - (T(p_WB(i)) - T(v_W(i)) * dt[0]) - T(off_W(i));
    // Into the body at the exposure: R_WB(t − Δt) = R_WB Exp(−ω Δt), so R_BW(t − Δt) = Exp(ω Δt) R_BW.
    T dB0[3];
    for (int i = 0; i < 3; ++i) dB0[i] = T(R_BW(i, 0)) * d[0] + T(R_BW(i, 1)) * d[1] + T(R_BW(i, 2)) * d[2];
    const T w[3] = {T(omega_B.x()) * dt[0], T(omega_B.y()) * dt[0], T(omega_B.z()) * dt[0]};
    T dB[3];
    ceres::AngleAxisRotatePoint(w, dB0, dB);
    // Into the camera: R_CB = Exp(−δ) R_CB0.
    T dC0[3];
    for (int i = 0; i < 3; ++i) dC0[i] = T(R_CB0(i, 0)) * dB[0] + T(R_CB0(i, 1)) * dB[1] + T(R_CB0(i, 2)) * dB[2];
    const T nd[3] = {-delta_C[0], -delta_C[1], -delta_C[2]};
    T dC[3];
    ceres::AngleAxisRotatePoint(nd, dC0, dC);
    if (!(dC[2] > T(1e-3))) return false;
    // The lens (held), then the intrinsics.
    T xd, yd;
    DistortRadTan(dC[0] / dC[2], dC[1] / dC[2], T(k1), T(k2), T(p1), T(p2), &xd, &yd);
    *u = K[0] * xd + K[2];
    *v = K[1] * yd + K[3];
    return true;
  }

  template <typename T>
  bool operator()(const T* delta_C, const T* dt, const T* pad_rot, const T* p_WP, const T* K, T* r) const {
    T u, v;
    if (!Project(delta_C, dt, pad_rot, p_WP, K, &u, &v)) return false;
    r[0] = (u - T(uv.x())) * T(inv_sigma);
    r[1] = (v - T(uv.y())) * T(inv_sigma);
    return true;
  }

  double k1, k2, p1, p2, inv_sigma, dt0;
  Eigen::Vector3d p_P;
  Eigen::Vector2d uv;
  Eigen::Vector3d p_WB, v_W, omega_B;
  Eigen::Matrix3d R_BW, R_CB0;
  Eigen::Vector3d p_BC;
};

// The pad is installed level to about pad_level_sigma_rad: a prior on its normal's tilt. Without
// it a flight at one heading would trade the mount's tilt for the pad's freely.
struct PadLevelPrior {
  explicit PadLevelPrior(double sigma_rad) : inv_sigma(1.0 / sigma_rad) {}
  template <typename T>
  bool operator()(const T* pad_rot, T* r) const {
    const T ez[3] = {T(0), T(0), T(1)};
    T n[3];
    ceres::AngleAxisRotatePoint(pad_rot, ez, n);
    r[0] = n[0] * T(inv_sigma);
    r[1] = n[1] * T(inv_sigma);
    return true;
  }
  double inv_sigma;
};

// The mount's tolerance and the offset's plausible range as priors: a direction the flight does
// not observe stays where the nominal is, and its uncertainty reaches the others' σ (holding it at
// the nominal instead biased the mount's tilt by 0.3° in a hover at one heading).
struct MountPrior {
  MountPrior(double sigma_rot, double sigma_dt) : inv_rot(1.0 / sigma_rot), inv_dt(1.0 / sigma_dt) {}
  template <typename T>
  bool operator()(const T* delta, const T* dt, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = delta[i] * T(inv_rot);
    r[3] = dt[0] * T(inv_dt);
    return true;
  }
  double inv_rot, inv_dt;
};

// The data sheet's intrinsics as a prior.
struct IntrinsicsPrior {
  explicit IntrinsicsPrior(const CameraMountInput& in)
      : k0{in.fx, in.fy, in.cx, in.cy},
        inv{1.0 / (in.prior_sigma_focal * in.fx), 1.0 / (in.prior_sigma_focal * in.fy), 1.0 / in.prior_sigma_principal_px,
            1.0 / in.prior_sigma_principal_px} {}
  template <typename T>
  bool operator()(const T* K, T* r) const {
    for (int i = 0; i < 4; ++i) r[i] = (K[i] - T(k0[i])) * T(inv[i]);
    return true;
  }
  double k0[4], inv[4];
};

struct Solve {
  double K[4] = {0, 0, 0, 0};
  double delta[3] = {0, 0, 0};
  double dt[1] = {0};
  double pad_rot[3] = {0, 0, 0};
  std::vector<std::array<double, 3>> pads;
};

}  // namespace

bool InterpolateNav(const std::vector<CameraMountNav>& tr, int64_t t_ns, CameraMountNav* out) {
  if (tr.empty() || t_ns < tr.front().t_ns || t_ns > tr.back().t_ns) return false;
  const auto it = std::lower_bound(tr.begin(), tr.end(), t_ns, [](const CameraMountNav& n, int64_t t) { return n.t_ns < t; });
  if (it->t_ns == t_ns) {
    *out = *it;
    return true;
  }
  const CameraMountNav& b = *it;
  const CameraMountNav& a = *(it - 1);
  if (b.t_ns - a.t_ns > 100'000'000) return false;
  // Cubic Hermite on the states' rates: the log has them at 20 Hz, and a dash's angular
  // acceleration (≈ 20 rad/s²) put a linear (slerp) attitude 0.3° off mid-interval, 2 px.
  const double h = static_cast<double>(b.t_ns - a.t_ns) * 1e-9;
  const double w = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const double w2 = w * w, w3 = w2 * w;
  const double h10 = w3 - 2 * w2 + w, h01 = -2 * w3 + 3 * w2, h11 = w3 - w2, h00 = 1 - h01;
  out->t_ns = t_ns;
  out->p_WB_m = h00 * a.p_WB_m + h10 * h * a.v_W_mps + h01 * b.p_WB_m + h11 * h * b.v_W_mps;
  out->v_W_mps = a.v_W_mps + w * (b.v_W_mps - a.v_W_mps);
  out->omega_B_radps = a.omega_B_radps + w * (b.omega_B_radps - a.omega_B_radps);
  const Eigen::AngleAxisd d(a.q_WB.conjugate() * b.q_WB);
  const Eigen::Vector3d phi_ab = d.angle() * d.axis();  // in a's body frame
  const Eigen::Vector3d phi = h10 * h * a.omega_B_radps + h01 * phi_ab + h11 * h * b.omega_B_radps;
  const double angle = phi.norm();
  out->q_WB = angle > 1e-15 ? a.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle)) : a.q_WB;
  out->q_WB.normalize();
  return true;
}

bool ProjectCameraMountCorner(const CameraMountInput& in, const CameraMountNav& at, double dt0_s, const CameraCorner& c,
                              const double* delta_C, const double* dt_s, const double* pad_rotvec_W,
                              const double* p_WP_m, const double* fxfycxcy, Eigen::Vector2d* uv_px) {
  const CornerCost cost(in, at, dt0_s, c);
  return cost.Project(delta_C, dt_s, pad_rotvec_W, p_WP_m, fxfycxcy, &uv_px->x(), &uv_px->y());
}

std::unique_ptr<ceres::CostFunction> CameraMountCornerCost(const CameraMountInput& in, const CameraMountNav& at,
                                                           double dt0_s, const CameraCorner& c) {
  return std::make_unique<ceres::AutoDiffCostFunction<CornerCost, 2, 3, 1, 3, 3, 4>>(new CornerCost(in, at, dt0_s, c));
}

namespace {

CameraMountResult SolveCameraMount(const CameraMountInput& in) {
  CameraMountResult res;
  std::vector<const CameraMountFrame*> frames;
  for (const CameraMountFrame& f : in.frames) {
    CameraMountNav n;
    // A margin of the largest offset either side, so that every linearisation point has a pose.
    const int64_t m_ns = static_cast<int64_t>(in.max_abs_time_offset_s * 1e9);
    if (f.corners.size() >= 4 && InterpolateNav(in.trajectory, f.t_ns - m_ns, &n) &&
        InterpolateNav(in.trajectory, f.t_ns + m_ns, &n)) {
      frames.push_back(&f);
    }
  }
  if (static_cast<int32_t>(frames.size()) < in.min_frames) {
    res.error = "too few frames with tags (" + std::to_string(frames.size()) + ", need " +
                std::to_string(in.min_frames) + "): fly the manoeuvres over the pad with the camera on";
    return res;
  }
  std::sort(frames.begin(), frames.end(), [](const auto* a, const auto* b) { return a->t_ns < b->t_ns; });
  // Segments: a new one every segment_s, and at any gap over a second (another approach).
  std::vector<int32_t> seg(frames.size());
  const int64_t seg_ns = static_cast<int64_t>(in.segment_s * 1e9);
  int64_t seg_start = frames[0]->t_ns;
  int32_t s = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && (frames[i]->t_ns - seg_start >= seg_ns || frames[i]->t_ns - frames[i - 1]->t_ns > 1'000'000'000)) {
      ++s;
      seg_start = frames[i]->t_ns;
    }
    seg[i] = s;
  }
  const int32_t n_seg = s + 1;

  Solve x;
  x.K[0] = in.fx, x.K[1] = in.fy, x.K[2] = in.cx, x.K[3] = in.cy;
  x.pads.assign(static_cast<size_t>(n_seg), {0, 0, 0});
  std::vector<int32_t> count(static_cast<size_t>(n_seg), 0);
  double sin_sum = 0, cos_sum = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (int k = 0; k < 3; ++k) x.pads[seg[i]][k] += frames[i]->p_WP_init_m(k);
    ++count[seg[i]];
    sin_sum += std::sin(frames[i]->yaw_WP_init_rad);
    cos_sum += std::cos(frames[i]->yaw_WP_init_rad);
  }
  for (int32_t k = 0; k < n_seg; ++k) {
    for (int j = 0; j < 3; ++j) x.pads[k][j] /= std::max(1, count[k]);
  }
  x.pad_rot[2] = std::atan2(sin_sum, cos_sum);

  // The poses the model is linearised at: each frame's stamp less dt0.
  double dt0 = 0.0;
  std::vector<CameraMountNav> at(frames.size());
  auto relinearise = [&](double dt) {
    dt0 = dt;
    for (size_t i = 0; i < frames.size(); ++i) {
      InterpolateNav(in.trajectory, frames[i]->t_ns - static_cast<int64_t>(std::llround(dt0 * 1e9)), &at[i]);
    }
  };
  relinearise(0.0);
  auto project = [&](size_t i, size_t c, Eigen::Vector2d* uv) {
    return ProjectCameraMountCorner(in, at[i], dt0, frames[i]->corners[c], x.delta, x.dt, x.pad_rot,
                                    x.pads[seg[i]].data(), x.K, uv);
  };

  std::vector<std::vector<bool>> keep(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) keep[i].assign(frames[i]->corners.size(), true);
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  auto build_and_solve = [&](bool robust) {
    problem = std::make_unique<ceres::Problem>();
    for (size_t i = 0; i < frames.size(); ++i) {
      for (size_t c = 0; c < frames[i]->corners.size(); ++c) {
        if (!keep[i][c]) continue;
        auto* cost = new ceres::AutoDiffCostFunction<CornerCost, 2, 3, 1, 3, 3, 4>(
            new CornerCost(in, at[i], dt0, frames[i]->corners[c]));
        ceres::LossFunction* loss = robust ? new ceres::HuberLoss(in.huber_px / in.pixel_sigma_px) : nullptr;
        problem->AddResidualBlock(cost, loss, x.delta, x.dt, x.pad_rot, x.pads[seg[i]].data(), x.K);
      }
    }
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PadLevelPrior, 2, 3>(new PadLevelPrior(in.pad_level_sigma_rad)),
                              nullptr, x.pad_rot);
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<MountPrior, 4, 3, 1>(
                                  new MountPrior(in.prior_sigma_rotation_rad, in.prior_sigma_time_offset_s)),
                              nullptr, x.delta, x.dt);
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<IntrinsicsPrior, 4, 4>(new IntrinsicsPrior(in)), nullptr, x.K);
    if (!in.solve_intrinsics) problem->SetParameterBlockConstant(x.K);
    problem->SetParameterLowerBound(x.dt, 0, -in.max_abs_time_offset_s);
    problem->SetParameterUpperBound(x.dt, 0, in.max_abs_time_offset_s);
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::SPARSE_SCHUR;
    opt.max_num_iterations = 100;
    opt.function_tolerance = 1e-10;
    opt.num_threads = 1;  // the same result on every machine
    ceres::Solve(opt, problem.get(), &summary);
    res.iterations += static_cast<int32_t>(summary.iterations.size());
  };

  build_and_solve(true);
  relinearise(x.dt[0]);
  build_and_solve(true);
  // Drop corners beyond outlier_px; the rest is solved without the robust loss.
  res.outliers = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (size_t c = 0; c < frames[i]->corners.size(); ++c) {
      Eigen::Vector2d uv;
      if (!project(i, c, &uv) || (uv - frames[i]->corners[c].uv_px).norm() > in.outlier_px) {
        keep[i][c] = false;
        ++res.outliers;
      }
    }
  }

  // Solve, re-linearised at the last Δt until it settles; then σ, rescaled by the residual
  // variance and its correlations.
  for (int pass = 0; pass < 10; ++pass) {
    build_and_solve(false);
    if (summary.termination_type == ceres::FAILURE) {
      res.error = "the solve failed: " + summary.message;
      return res;
    }
    double sq = 0, sq_frames = 0;
    int32_t m = 0;
    std::vector<double> fu, fv;
    fu.reserve(frames.size());
    fv.reserve(frames.size());
    for (size_t i = 0; i < frames.size(); ++i) {
      double su = 0, sv = 0;
      int32_t k = 0;
      for (size_t c = 0; c < frames[i]->corners.size(); ++c) {
        Eigen::Vector2d uv;
        if (!keep[i][c] || !project(i, c, &uv)) continue;
        const Eigen::Vector2d e = uv - frames[i]->corners[c].uv_px;
        sq += e.squaredNorm();
        su += e.x(), sv += e.y();
        m += 2;
        ++k;
      }
      if (k > 0) fu.push_back(su / k), fv.push_back(sv / k), sq_frames += (su * su + sv * sv) / k;
    }
    const int32_t n_params = 3 + 1 + 3 + 3 * n_seg + (in.solve_intrinsics ? 4 : 0);
    if (m <= n_params) {
      res.error = "too few corners for the unknowns";
      return res;
    }
    res.rms_px = std::sqrt(sq / (m / 2));
    res.corners = m / 2;
    // Corners of one frame share its pose error: Kish's design effect 1 + (k − 1) ρ, which is
    // Σ k ē² / Σ e² (1/k for independent corners, 1 for a frame's common shift) times the k
    // corners per frame; and the frames' errors are correlated over time.
    const double tau = std::max(IntegratedAutocorrelation(fu), IntegratedAutocorrelation(fv));
    const double corners_per_frame = fu.empty() ? 1.0 : 0.5 * m / static_cast<double>(fu.size());
    const double design = std::max(1.0, sq_frames / std::max(sq, 1e-300) * corners_per_frame);
    res.residual_autocorrelation = tau;
    res.design_effect = design;
    const double s2 = sq / (m - n_params) / (in.pixel_sigma_px * in.pixel_sigma_px) * tau * design;
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.null_space_rank = -1;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks = {{x.delta, x.delta}, {x.dt, x.dt}};
    if (in.solve_intrinsics) blocks.push_back({x.K, x.K});
    if (!cov.Compute(blocks, problem.get())) {
      res.error = "the covariance could not be computed: the motion leaves the problem rank-deficient";
      return res;
    }
    double c[9];
    cov.GetCovarianceBlock(x.delta, x.delta, c);
    for (int i = 0; i < 3; ++i) res.sigma_delta_C_rad(i) = std::sqrt(std::max(0.0, c[i * 4] * s2));
    double cd;
    cov.GetCovarianceBlock(x.dt, x.dt, &cd);
    res.sigma_time_offset_s = std::sqrt(std::max(0.0, cd * s2));
    if (in.solve_intrinsics) {
      double ck[16];
      cov.GetCovarianceBlock(x.K, x.K, ck);
      for (int i = 0; i < 4; ++i) res.sigma_intrinsics(i) = std::sqrt(std::max(0.0, ck[i * 5] * s2));
    }
    // Settled: the linearisation point within 20 µs, or a tenth of σ when Δt is poorly seen.
    // (An unobserved Δt is not written, so it need not settle.)
    if (res.sigma_time_offset_s <= in.max_sigma_time_offset_s &&
        std::abs(x.dt[0] - dt0) > std::max(2e-5, 0.1 * res.sigma_time_offset_s)) {
      relinearise(x.dt[0]);
      continue;
    }
    res.ok = true;
    break;
  }
  if (!res.ok) {
    res.error = "the time offset did not settle over the re-linearisations";
    return res;
  }
  // What the flight did not observe is reported, and written as the nominal.
  res.time_offset_observable = res.sigma_time_offset_s <= in.max_sigma_time_offset_s;
  if (!res.time_offset_observable) x.dt[0] = 0.0;
  for (int i = 0; i < 3; ++i) {
    res.observable[i] = res.sigma_delta_C_rad(i) <= in.max_sigma_rotation_rad;
    // Without rotation the mount's yaw has one cue left, the pad's apparent motion as the
    // vehicle moves about it, and that is what the offset makes of the velocity (v Δt, in the
    // same direction): with Δt unobserved, neither is written.
    if (i == 2 && !res.time_offset_observable) res.observable[i] = false;
    if (!res.observable[i]) x.delta[i] = 0.0;
  }
  res.delta_C_rad = Eigen::Vector3d(x.delta[0], x.delta[1], x.delta[2]);
  Eigen::Matrix3d dR;
  ceres::AngleAxisToRotationMatrix(x.delta, ceres::ColumnMajorAdapter3x3(dR.data()));
  res.rpy_BC_rad = ToRpy(FromRpy(in.rpy_BC_nominal_rad) * dR);
  res.time_offset_s = x.dt[0];
  res.intrinsics = Eigen::Vector4d(x.K[0], x.K[1], x.K[2], x.K[3]);
  res.pad_rotvec_W = Eigen::Vector3d(x.pad_rot[0], x.pad_rot[1], x.pad_rot[2]);
  res.frames = static_cast<int32_t>(frames.size());
  res.segments = n_seg;
  return res;
}

}  // namespace

CameraMountResult CalibrateCameraMount(const CameraMountInput& in) {
  CameraMountResult res = SolveCameraMount(in);
  if (!res.ok || in.time_batches < 2) return res;
  // Batch means: the flight cut into time_batches stretches, each solved alone. What the
  // estimator's attitude error does to the mount wanders over tens of seconds, longer than the
  // residuals' correlation shows; the batches' spread, over √batches, is the σ it leaves.
  std::vector<CameraMountFrame> sorted = in.frames;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  // Per axis, only the batches that observed it: an axis a batch could not see is kept at
  // nominal there (0), which is no sample of the spread.
  std::array<std::vector<double>, 3> axes;
  std::vector<double> offsets;
  int32_t solved = 0;
  const size_t n = sorted.size(), b_count = static_cast<size_t>(in.time_batches);
  for (size_t b = 0; b < b_count; ++b) {
    CameraMountInput sub = in;
    sub.time_batches = 0;
    sub.frames.assign(sorted.begin() + static_cast<std::ptrdiff_t>(b * n / b_count),
                      sorted.begin() + static_cast<std::ptrdiff_t>((b + 1) * n / b_count));
    sub.min_frames = std::min<int32_t>(in.min_frames, static_cast<int32_t>(sub.frames.size()));
    const CameraMountResult r = SolveCameraMount(sub);
    if (!r.ok) continue;
    // Each batch about the full solve's mount, in the same camera axes.
    ++solved;
    for (int i = 0; i < 3; ++i) {
      if (r.observable[i]) axes[static_cast<size_t>(i)].push_back(r.delta_C_rad(i));
    }
    if (r.time_offset_observable) offsets.push_back(r.time_offset_s);
  }
  res.batches = solved;
  auto spread = [](const std::vector<double>& v) {
    double mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  };
  for (int i = 0; i < 3; ++i) {
    const std::vector<double>& axis = axes[static_cast<size_t>(i)];
    if (axis.size() < 3) continue;
    res.batch_sigma_delta_C_rad(i) = spread(axis);
    res.sigma_delta_C_rad(i) = std::max(res.sigma_delta_C_rad(i), res.batch_sigma_delta_C_rad(i));
  }
  if (offsets.size() >= 3) {
    res.batch_sigma_time_offset_s = spread(offsets);
    res.sigma_time_offset_s = std::max(res.sigma_time_offset_s, res.batch_sigma_time_offset_s);
  }
  return res;
}

}  // namespace roost::calibration
