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

// A point in the body (IMU) frame into the image: the nominal mount R_CB0, its correction
// Exp(−δ), the lens (held), then the intrinsics. False behind the camera.
template <typename T>
bool BodyToPixel(const Eigen::Matrix3d& R_CB0, const T* delta_C, const T* dB, const T* K, double k1, double k2,
                 double p1, double p2, T* u, T* v) {
  T dC0[3];
  for (int i = 0; i < 3; ++i) dC0[i] = T(R_CB0(i, 0)) * dB[0] + T(R_CB0(i, 1)) * dB[1] + T(R_CB0(i, 2)) * dB[2];
  const T nd[3] = {-delta_C[0], -delta_C[1], -delta_C[2]};
  T dC[3];
  ceres::AngleAxisRotatePoint(nd, dC0, dC);
  if (!(dC[2] > T(1e-3))) return false;
  T xd, yd;
  DistortRadTan(dC[0] / dC[2], dC[1] / dC[2], T(k1), T(k2), T(p1), T(p2), &xd, &yd);
  *u = K[0] * xd + K[2];
  *v = K[1] * yd + K[3];
  return true;
}

// One corner's reprojection error, in units of the prior pixel σ.
struct CornerCost {
  CornerCost(const CameraMountInput& in, const CameraMountNav& f, double dt0_s, const CameraCorner& c,
             double sigma_px = 0)
      : k1(in.k1), k2(in.k2), p1(in.p1), p2(in.p2), inv_sigma(1.0 / (sigma_px > 0 ? sigma_px : in.pixel_sigma_px)),
        dt0(dt0_s), p_P(c.p_P_m),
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
    return BodyToPixel(R_CB0, delta_C, dB, K, k1, k2, p1, p2, u, v);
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

// The IMU's motion from a window's start to the sample just before one frame's exposure
// (t_k), pre-integrated at the bias estimates the window started from, in that window's frame.
struct ViIncrement {
  double tau_s = 0;     // t_k − the window's start
  double eps_s = 0;     // the frame's stamp less the linearised offset Δt0, less t_k (< 1 sample)
  ImuPreintegration pi;
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();  // bias-corrected rate at t_k
};

// One corner on the visual-inertial trajectory: the window's start pose (p_w, v_w, the
// estimator's attitude C_w corrected by Exp(θ_w)) carried to the exposure by the IMU's increments
// with the window's bias corrections δb_a, δb_g:
//   R_WI(t_k) = Exp(θ_w) C_w ΔR Exp(J_R δb_g),  p_WI(t_k) = p_w + v_w τ + ½ g τ² + Exp(θ_w) C_w (Δp + J δb),
// then over s = ε − (Δt − Δt0) at the rate and velocity there (under a millisecond plus the
// offset's correction). The pad's position is held (the windows' positions are free instead).
struct ViCornerCost {
  ViCornerCost(const CameraMountInput& in, const ViIncrement& inc, const Eigen::Matrix3d& C_w, double dt0_s,
               const Eigen::Vector3d& p_WP_m, const CameraCorner& c, double sigma_px = 0)
      : k1(in.k1), k2(in.k2), p1(in.p1), p2(in.p2), inv_sigma(1.0 / (sigma_px > 0 ? sigma_px : in.pixel_sigma_px)),
        dt0(dt0_s), g(in.gravity_mps2),
        inc(inc), C_w(C_w), p_WP(p_WP_m), p_P(c.p_P_m), uv(c.uv_px), R_CB0(FromRpy(in.rpy_BC_nominal_rad).transpose()),
        p_BC(in.p_BC_m) {}

  template <typename T>
  static void Mul(const Eigen::Matrix3d& M, const T* x, T* y) {
    for (int i = 0; i < 3; ++i) y[i] = T(M(i, 0)) * x[0] + T(M(i, 1)) * x[1] + T(M(i, 2)) * x[2];
  }

  template <typename T>
  bool Project(const T* delta_C, const T* dt_abs, const T* pad_rot, const T* K, const T* xw, const T* ba,
               const T* bg, T* u, T* v) const {
    const T* p_w = xw;
    const T* v_w = xw + 3;
    const T* th = xw + 6;
    const ImuPreintegration& pi = inc.pi;
    // Increments corrected for the bias changes, in the window's start frame.
    T dp[3], dv[3], phi[3];
    for (int i = 0; i < 3; ++i) {
      dp[i] = T(pi.dp(i)) + T(pi.Jp(i, 0)) * ba[0] + T(pi.Jp(i, 1)) * ba[1] + T(pi.Jp(i, 2)) * ba[2] +
              T(pi.Jpg(i, 0)) * bg[0] + T(pi.Jpg(i, 1)) * bg[1] + T(pi.Jpg(i, 2)) * bg[2];
      dv[i] = T(pi.dv(i)) + T(pi.Jv(i, 0)) * ba[0] + T(pi.Jv(i, 1)) * ba[1] + T(pi.Jv(i, 2)) * ba[2] +
              T(pi.Jvg(i, 0)) * bg[0] + T(pi.Jvg(i, 1)) * bg[1] + T(pi.Jvg(i, 2)) * bg[2];
      phi[i] = T(pi.JR(i, 0)) * bg[0] + T(pi.JR(i, 1)) * bg[1] + T(pi.JR(i, 2)) * bg[2];
    }
    T cdp[3], cdv[3], wdp[3], wdv[3];
    Mul(C_w, dp, cdp);
    Mul(C_w, dv, cdv);
    ceres::AngleAxisRotatePoint(th, cdp, wdp);
    ceres::AngleAxisRotatePoint(th, cdv, wdv);
    const T tau(inc.tau_s);
    const T s = T(inc.eps_s) - (dt_abs[0] - T(dt0));
    T pe[3];
    for (int i = 0; i < 3; ++i) {
      const T gi = i == 2 ? T(-g) : T(0);
      const T vk = v_w[i] + gi * tau + wdv[i];
      pe[i] = p_w[i] + v_w[i] * tau + T(0.5) * gi * tau * tau + wdp[i] + vk * s;
    }
    // The corner relative to the IMU, rotated into the IMU's axes at the exposure:
    // R_eᵀ = Exp(−ω s) Exp(−φ) ΔRᵀ C_wᵀ Exp(−θ).
    T pP[3] = {T(p_P.x()), T(p_P.y()), T(p_P.z())}, pW[3];
    ceres::AngleAxisRotatePoint(pad_rot, pP, pW);
    T d[3];
    for (int i = 0; i < 3; ++i) d[i] = pW[i] + T(p_WP(i)) - pe[i];
    const T nth[3] = {-th[0], -th[1], -th[2]};
    T a1[3], a2[3], a3[3], a4[3], dI[3];
    ceres::AngleAxisRotatePoint(nth, d, a1);
    Mul(C_w.transpose(), a1, a2);
    Mul(pi.dR.transpose(), a2, a3);
    const T nphi[3] = {-phi[0], -phi[1], -phi[2]};
    ceres::AngleAxisRotatePoint(nphi, a3, a4);
    const T nws[3] = {-(T(inc.omega_I.x()) - bg[0]) * s, -(T(inc.omega_I.y()) - bg[1]) * s,
                      -(T(inc.omega_I.z()) - bg[2]) * s};
    ceres::AngleAxisRotatePoint(nws, a4, dI);
    T dB[3];
    for (int i = 0; i < 3; ++i) dB[i] = dI[i] - T(p_BC(i));
    return BodyToPixel(R_CB0, delta_C, dB, K, k1, k2, p1, p2, u, v);
  }

  template <typename T>
  bool operator()(const T* delta_C, const T* dt, const T* pad_rot, const T* K, const T* xw, const T* ba, const T* bg,
                  T* r) const {
    T u, v;
    if (!Project(delta_C, dt, pad_rot, K, xw, ba, bg, &u, &v)) return false;
    r[0] = (u - T(uv.x())) * T(inv_sigma);
    r[1] = (v - T(uv.y())) * T(inv_sigma);
    return true;
  }

  double k1, k2, p1, p2, inv_sigma, dt0, g;
  ViIncrement inc;
  Eigen::Matrix3d C_w;
  Eigen::Vector3d p_WP, p_P;
  Eigen::Vector2d uv;
  Eigen::Matrix3d R_CB0;
  Eigen::Vector3d p_BC;
};

// The same with the intrinsics held (`--hold-intrinsics`, the chain's way): they are data, and
// the autodiff carries 22 derivatives instead of 26 (the Jacobian is most of the solve's time).
struct ViCornerCostHeldK {
  ViCornerCostHeldK(const ViCornerCost& c, const double* K) : cost(c), k{K[0], K[1], K[2], K[3]} {}
  template <typename T>
  bool operator()(const T* delta_C, const T* dt, const T* pad_rot, const T* xw, const T* ba, const T* bg, T* r) const {
    const T K[4] = {T(k[0]), T(k[1]), T(k[2]), T(k[3])};
    return cost(delta_C, dt, pad_rot, K, xw, ba, bg, r);
  }
  ViCornerCost cost;
  double k[4];
};

// The estimator's attitude at a window's start, as a weak prior on its correction θ_w: it fixes
// the heading's gauge (the tags and the IMU see the vehicle's heading only relative to the pad).
struct WindowAttitudePrior {
  explicit WindowAttitudePrior(double sigma_rad) : inv_sigma(1.0 / sigma_rad) {}
  template <typename T>
  bool operator()(const T* xw, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = xw[6 + i] * T(inv_sigma);
    return true;
  }
  double inv_sigma;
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
  // Visual-inertial: per window, the start state (p_w, v_w, θ_w) and the bias corrections.
  std::vector<std::array<double, 9>> xw;
  std::vector<std::array<double, 3>> ba, bg;
};

// A window of the visual-inertial trajectory.
struct ViWindow {
  int64_t t0_ns = 0;          // its first IMU sample
  size_t imu0 = 0;            // that sample's index
  Eigen::Matrix3d C_w = Eigen::Matrix3d::Identity();  // the estimator's attitude there
  bool follows = false;       // the previous window ends where this one starts: the biases walk
};

constexpr int64_t kMaxImuGapNs = 5'000'000;

// Carries *pi from sample *k through every later sample stamped at or before t_ns (bias-corrected
// by the estimator's biases); false if it crossed a gap of more than kMaxImuGapNs.
bool IntegrateTo(const CameraMountInput& in, int64_t t_ns, size_t* k, ImuPreintegration* pi) {
  bool ok = true;
  while (*k + 1 < in.imu.size() && in.imu[*k + 1].t_ns <= t_ns) {
    const ImuSampleSi& a = in.imu[*k + 1];
    if (a.t_ns - in.imu[*k].t_ns > kMaxImuGapNs) ok = false;
    pi->Step(a.a_I_mps2 - in.b_a_mps2, a.omega_I_radps - in.b_g_radps, static_cast<double>(a.t_ns - in.imu[*k].t_ns) * 1e-9);
    ++*k;
  }
  return ok;
}

// The increment of a frame exposed at t_ns, from the window's start sample k0 with pi integrated to sample k.
ViIncrement IncrementAt(const CameraMountInput& in, size_t k0, size_t k, int64_t t_ns, const ImuPreintegration& pi) {
  ViIncrement inc;
  inc.pi = pi;
  inc.tau_s = static_cast<double>(in.imu[k].t_ns - in.imu[k0].t_ns) * 1e-9;
  inc.eps_s = static_cast<double>(t_ns - in.imu[k].t_ns) * 1e-9;
  inc.omega_I = in.imu[k].omega_I_radps - in.b_g_radps;
  return inc;
}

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

std::unique_ptr<ceres::CostFunction> CameraMountViCornerCost(const CameraMountInput& in, const Eigen::Matrix3d& C_w,
                                                             int64_t t_exposure_ns, double dt0_s,
                                                             const Eigen::Vector3d& p_WP_m, const CameraCorner& c) {
  ViIncrement inc;
  if (!in.imu.empty()) {
    ImuPreintegration pi;
    size_t k = 0;
    IntegrateTo(in, t_exposure_ns, &k, &pi);
    inc = IncrementAt(in, 0, k, t_exposure_ns, pi);
  }
  return std::make_unique<ceres::AutoDiffCostFunction<ViCornerCost, 2, 3, 1, 3, 4, 9, 3, 3>>(
      new ViCornerCost(in, inc, C_w, dt0_s, p_WP_m, c));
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
  const bool vi = !in.imu.empty();
  const int64_t seg_ns = static_cast<int64_t>((vi ? in.window_s : in.segment_s) * 1e9);
  int64_t seg_start = frames[0]->t_ns;
  int32_t s = 0;
  // A visual-inertial window needs frames spread over time, or its velocity is not seen: a
  // window is not cut where less than half a window would be left before the next gap, and the
  // frames of a stretch shorter than kMinWindowNs between gaps are left out.
  constexpr int64_t kGapNs = 1'000'000'000, kMinWindowNs = 500'000'000;
  std::vector<int64_t> stretch_end(frames.size());
  for (size_t i = frames.size(); i-- > 0;) {
    const bool last = i + 1 == frames.size() || frames[i + 1]->t_ns - frames[i]->t_ns > kGapNs;
    stretch_end[i] = last ? frames[i]->t_ns : stretch_end[i + 1];
  }
  std::vector<bool> too_short(frames.size(), false);
  int64_t stretch_begin = frames[0]->t_ns;
  for (size_t i = 0; i < frames.size(); ++i) {
    const bool gap = i > 0 && frames[i]->t_ns - frames[i - 1]->t_ns > kGapNs;
    if (gap) stretch_begin = frames[i]->t_ns;
    const bool full = frames[i]->t_ns - seg_start >= seg_ns && (!vi || stretch_end[i] - frames[i]->t_ns >= seg_ns / 2);
    if (i > 0 && (full || gap)) {
      ++s;
      seg_start = frames[i]->t_ns;
    }
    seg[i] = s;
    too_short[i] = vi && stretch_end[i] - stretch_begin < kMinWindowNs;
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
  // Visual-inertial: the pad's position is held where the frames put it (the windows' positions
  // are free, so it only fixes the gauge); each window starts at the estimator's state.
  std::vector<ViWindow> win;
  Eigen::Vector3d p_WP_vi = Eigen::Vector3d::Zero();
  const int64_t margin_ns = static_cast<int64_t>(in.max_abs_time_offset_s * 1e9);
  if (vi) {
    for (const auto* f : frames) p_WP_vi += f->p_WP_init_m / static_cast<double>(frames.size());
    win.resize(static_cast<size_t>(n_seg));
    x.xw.assign(static_cast<size_t>(n_seg), {});
    x.ba.assign(static_cast<size_t>(n_seg), {0, 0, 0});
    x.bg.assign(static_cast<size_t>(n_seg), {0, 0, 0});
    for (size_t i = 0; i < frames.size(); ++i) {
      if (i > 0 && seg[i] == seg[i - 1]) continue;
      ViWindow& w = win[static_cast<size_t>(seg[i])];
      const auto it = std::lower_bound(in.imu.begin(), in.imu.end(), frames[i]->t_ns - margin_ns,
                                       [](const ImuSampleSi& a, int64_t t) { return a.t_ns < t; });
      CameraMountNav n;
      if (it == in.imu.end() || !InterpolateNav(in.trajectory, it->t_ns, &n)) continue;
      w.imu0 = static_cast<size_t>(it - in.imu.begin());
      w.t0_ns = it->t_ns;
      w.C_w = n.q_WB.toRotationMatrix();
      std::array<double, 9>& st = x.xw[static_cast<size_t>(seg[i])];
      for (int k = 0; k < 3; ++k) st[k] = n.p_WB_m(k), st[3 + k] = n.v_W_mps(k), st[6 + k] = 0.0;
      if (seg[i] > 0) {
        const ViWindow& prev = win[static_cast<size_t>(seg[i] - 1)];
        w.follows = w.t0_ns - prev.t0_ns <= seg_ns + 1'000'000'000;
      }
    }
  }
  std::vector<ViIncrement> incs(vi ? frames.size() : 0);
  std::vector<bool> inc_ok(frames.size(), true);

  // The poses the model is linearised at: each frame's stamp less dt0.
  double dt0 = 0.0;
  std::vector<CameraMountNav> at(frames.size());
  auto relinearise = [&](double dt) {
    dt0 = dt;
    const int64_t dt0_ns = static_cast<int64_t>(std::llround(dt0 * 1e9));
    if (!vi) {
      for (size_t i = 0; i < frames.size(); ++i) InterpolateNav(in.trajectory, frames[i]->t_ns - dt0_ns, &at[i]);
      return;
    }
    // Each window integrated once, through its frames in time order.
    ImuPreintegration pi;
    size_t k = 0;
    bool broken = false;
    for (size_t i = 0; i < frames.size(); ++i) {
      const ViWindow& w = win[static_cast<size_t>(seg[i])];
      if (i == 0 || seg[i] != seg[i - 1]) pi = ImuPreintegration{}, k = w.imu0, broken = false;
      const int64_t te = frames[i]->t_ns - dt0_ns;
      if (!broken) broken = !IntegrateTo(in, te, &k, &pi);
      inc_ok[i] = !broken && !too_short[i] && w.t0_ns > 0 && te >= in.imu[k].t_ns && te - in.imu[k].t_ns <= kMaxImuGapNs;
      incs[i] = IncrementAt(in, w.imu0, k, te, pi);
    }
  };
  relinearise(0.0);
  auto project = [&](size_t i, size_t c, Eigen::Vector2d* uv) {
    if (!vi) {
      return ProjectCameraMountCorner(in, at[i], dt0, frames[i]->corners[c], x.delta, x.dt, x.pad_rot,
                                      x.pads[seg[i]].data(), x.K, uv);
    }
    if (!inc_ok[i]) return false;
    const size_t w = static_cast<size_t>(seg[i]);
    const ViCornerCost cost(in, incs[i], win[w].C_w, dt0, p_WP_vi, frames[i]->corners[c]);
    return cost.Project(x.delta, x.dt, x.pad_rot, x.K, x.xw[w].data(), x.ba[w].data(), x.bg[w].data(), &uv->x(),
                        &uv->y());
  };

  std::vector<std::vector<bool>> keep(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) keep[i].assign(frames[i]->corners.size(), true);
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  // The corners' weight: the prior σ until the first solve, then what the residuals show (their
  // RMS, times the frames' common error and its correlation over frames), so that the priors and
  // the bias walks count as much as they should against thousands of correlated corners.
  double sigma_px = in.pixel_sigma_px;
  auto build_and_solve = [&](bool robust) {
    problem = std::make_unique<ceres::Problem>();
    for (size_t i = 0; i < frames.size(); ++i) {
      for (size_t c = 0; c < frames[i]->corners.size(); ++c) {
        if (!keep[i][c] || (vi && !inc_ok[i])) continue;
        ceres::LossFunction* loss = robust ? new ceres::HuberLoss(in.huber_px / sigma_px) : nullptr;
        if (vi) {
          const size_t w = static_cast<size_t>(seg[i]);
          const ViCornerCost vc(in, incs[i], win[w].C_w, dt0, p_WP_vi, frames[i]->corners[c], sigma_px);
          if (!in.solve_intrinsics) {
            problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ViCornerCostHeldK, 2, 3, 1, 3, 9, 3, 3>(
                                          new ViCornerCostHeldK(vc, x.K)),
                                      loss, x.delta, x.dt, x.pad_rot, x.xw[w].data(), x.ba[w].data(), x.bg[w].data());
            continue;
          }
          problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ViCornerCost, 2, 3, 1, 3, 4, 9, 3, 3>(
                                        new ViCornerCost(vc)),
                                    loss, x.delta, x.dt, x.pad_rot, x.K, x.xw[w].data(), x.ba[w].data(), x.bg[w].data());
          continue;
        }
        auto* cost = new ceres::AutoDiffCostFunction<CornerCost, 2, 3, 1, 3, 3, 4>(
            new CornerCost(in, at[i], dt0, frames[i]->corners[c], sigma_px));
        problem->AddResidualBlock(cost, loss, x.delta, x.dt, x.pad_rot, x.pads[seg[i]].data(), x.K);
      }
    }
    for (size_t w = 0; vi && w < win.size(); ++w) {
      if (!problem->HasParameterBlock(x.xw[w].data())) continue;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<WindowAttitudePrior, 3, 9>(
                                    new WindowAttitudePrior(in.window_attitude_sigma_rad)),
                                nullptr, x.xw[w].data());
      if (w == 0 || !win[w].follows || !problem->HasParameterBlock(x.xw[w - 1].data())) continue;
      const double gap_s = static_cast<double>(win[w].t0_ns - win[w - 1].t0_ns) * 1e-9;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BiasWalkResidual, 3, 3, 3>(
                                    new BiasWalkResidual(in.accel_bias_walk * std::sqrt(gap_s))),
                                nullptr, x.ba[w - 1].data(), x.ba[w].data());
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BiasWalkResidual, 3, 3, 3>(
                                    new BiasWalkResidual(in.gyro_bias_walk * std::sqrt(gap_s))),
                                nullptr, x.bg[w - 1].data(), x.bg[w].data());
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
  // Drop corners beyond outlier_px (at the solve's offset, where the model is exact); the rest
  // is solved without the robust loss.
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
  bool reweighted = false;
  for (int pass = 0; pass < 11; ++pass) {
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
    const int32_t n_params = 3 + 1 + 3 + (vi ? 15 : 3) * n_seg + (in.solve_intrinsics ? 4 : 0);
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
    if (!reweighted) {
      // Once: the corners weighted as the residuals show, then solved again at that weight.
      reweighted = true;
      sigma_px = std::sqrt(sq / m * tau * design);
      continue;
    }
    const double s2 = sq / (m - n_params) / (sigma_px * sigma_px) * tau * design;
    // Visual-inertial, the windows make the Jacobian a few hundred columns wide: sparse QR (the
    // dense SVD of it took most of the solve's time); it needs full rank, which the priors give.
    ceres::Covariance::Options copt;
    copt.algorithm_type = vi ? ceres::SPARSE_QR : ceres::DENSE_SVD;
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
  if (vi && in.imu.size() > 2) {
    // Where inside its interval an IMU sample belongs (an average over it, the rate at its end,
    // a filter's delay) is one with the camera's offset, and no flight tells them apart: the 1σ
    // carries a sample's worth of it, uniform (the simulator's IMU reports the rate at its stamp,
    // this solve integrates it over the interval ending there: 0.5 ms apart at 1 kHz).
    std::vector<int64_t> gaps;
    for (size_t i = 1; i < in.imu.size() && gaps.size() < 1001; ++i) gaps.push_back(in.imu[i].t_ns - in.imu[i - 1].t_ns);
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
    const double sample_s = static_cast<double>(gaps[gaps.size() / 2]) * 1e-9;
    res.sigma_time_offset_s = std::hypot(res.sigma_time_offset_s, sample_s / std::sqrt(12.0));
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
  res.visual_inertial = vi;
  if (vi) {
    for (int32_t w = 0; w < n_seg; ++w) {
      res.b_a_mps2 += Eigen::Vector3d(x.ba[w][0], x.ba[w][1], x.ba[w][2]) / n_seg;
      res.b_g_radps += Eigen::Vector3d(x.bg[w][0], x.bg[w][1], x.bg[w][2]) / n_seg;
    }
    res.b_a_mps2 += in.b_a_mps2;
    res.b_g_radps += in.b_g_radps;
  }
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
