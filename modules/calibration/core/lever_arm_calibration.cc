#include "modules/calibration/core/lever_arm_calibration.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>

#include "modules/calibration/core/imu_preintegration.h"
#include "modules/calibration/core/statistics.h"

namespace roost::calibration {
namespace {

// The pre-integrated motion from a window's start to one measurement, all already in W except
// the unknowns: everything the residuals need is affine in the parameters.
struct Increment {
  double dt_s = 0;
  Eigen::Vector3d dv_W = Eigen::Vector3d::Zero();   // C_w Δv + g Δt
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();    // C_w Δv alone: what a start-tilt error rotates
  Eigen::Matrix3d Jv_W = Eigen::Matrix3d::Zero();   // ∂(C_w Δv)/∂δb_a
  Eigen::Matrix3d Jvg_W = Eigen::Matrix3d::Zero();  // ∂(C_w Δv)/∂δb_g
  Eigen::Vector3d dp_W = Eigen::Vector3d::Zero();   // C_w Δp + ½ g Δt²
  Eigen::Vector3d s_W = Eigen::Vector3d::Zero();    // C_w Δp alone
  Eigen::Matrix3d Jp_W = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Jpg_W = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Jv_sa_W = Eigen::Matrix3d::Zero(), Jv_sg_W = Eigen::Matrix3d::Zero();  // scale factors
  Eigen::Matrix3d Jp_sa_W = Eigen::Matrix3d::Zero(), Jp_sg_W = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d R_WI = Eigen::Matrix3d::Identity();  // attitude at the measurement
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();   // bias-corrected rate at the measurement
};

// Eq. 2b on the pre-integrated window, with the window's start attitude corrected by a small
// world-frame tilt δθ = (θx, θy, 0): v_gps = v_w + g Δt + (I + [δθ]×) C_w (Δv + J δb_a) + C(q)(ω × p_IG).
// The logged attitude's tilt error (≈ 0.3°) would otherwise drift the increments by g δθ Δt,
// as much as the GPS noise over a window, and leak into p_IG.
struct GpsVelResidual {
  GpsVelResidual(const Increment& inc, const Eigen::Vector3d& v, double sigma)
      : inc_(inc), lever_(inc.R_WI * Skew(inc.omega_I)), v_(v), w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* x_w, const T* db_a, const T* db_g, const T* p_IG, const T* ds_a, const T* ds_g,
                  T* r) const {
    // The start-tilt correction δθ = (x_w[4], x_w[5], 0) rotates both the increment and the
    // lever-arm velocity: (I + [δθ]×) u = u + δθ × u. (A yaw correction was tried: in hover it is
    // unobservable, fitted noise of 3-15° RMS, and did not change p_IG.)
    const T th[3] = {x_w[4], x_w[5], T(0)};
    T u[3];
    for (int i = 0; i < 3; ++i) {
      u[i] = T(inc_.f_W(i));
      for (int j = 0; j < 3; ++j) {
        u[i] += T(inc_.Jv_W(i, j)) * db_a[j] + T(inc_.Jvg_W(i, j)) * db_g[j] + T(lever_(i, j)) * p_IG[j] +
                T(inc_.Jv_sa_W(i, j)) * ds_a[j] + T(inc_.Jv_sg_W(i, j)) * ds_g[j];
      }
    }
    const T rot[3] = {th[1] * u[2] - th[2] * u[1], th[2] * u[0] - th[0] * u[2], th[0] * u[1] - th[1] * u[0]};
    for (int i = 0; i < 3; ++i) {
      const T pred = x_w[i] + T(inc_.dv_W(i) - inc_.f_W(i)) + u[i] + rot[i];
      r[i] = (T(v_(i)) - pred) * T(w_);
    }
    return true;
  }
  Increment inc_;
  Eigen::Matrix3d lever_;
  Eigen::Vector3d v_;
  double w_;
};

// Eq. 2c on the window: h = z_w + v_w,z Δt + e_z^T C_w(Δp + J δb_a) + e_z^T C(q) p_IP.
struct BaroResidual {
  BaroResidual(const Increment& inc, double h, double sigma) : inc_(inc), h_(h), w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* x_w, const T* db_a, const T* db_g, const T* p_IP, const T* ds_a, const T* ds_g,
                  T* r) const {
    T pred = x_w[3] + x_w[2] * T(inc_.dt_s) + T(inc_.dp_W.z()) + x_w[4] * T(inc_.s_W.y()) - x_w[5] * T(inc_.s_W.x());
    for (int j = 0; j < 3; ++j) {
      pred += T(inc_.Jp_W(2, j)) * db_a[j] + T(inc_.Jpg_W(2, j)) * db_g[j] + T(inc_.R_WI(2, j)) * p_IP[j] +
              T(inc_.Jp_sa_W(2, j)) * ds_a[j] + T(inc_.Jp_sg_W(2, j)) * ds_g[j];
    }
    r[0] = (T(h_) - pred) * T(w_);
    return true;
  }
  Increment inc_;
  double h_;
  double w_;
};

// The IMU biases walk (accelerometer ≈ 6e-3 m/s³/√Hz, gyro ≈ 4e-5 rad/s²/√Hz on this class of
// IMU, facts.md): over a flight the accelerometer's moves by ±0.07 m/s², which integrated over a
// window is as large as the GPS noise. Each window has its own corrections, tied to the previous
// window's by the random walk.

// A scale factor's data-sheet tolerance as a prior (what a flight does not observe stays at 0).
struct ScalePrior {
  explicit ScalePrior(double sigma) : w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* s, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = s[i] * T(w_);
    return true;
  }
  double w_;
};

Eigen::Quaterniond AttitudeAt(const std::vector<AttitudeSample>& att, int64_t t, bool* ok) {
  auto it = std::upper_bound(att.begin(), att.end(), t, [](int64_t v, const AttitudeSample& a) { return v < a.t_ns; });
  *ok = it != att.begin() && it != att.end();
  if (!*ok) return Eigen::Quaterniond::Identity();
  const AttitudeSample& b = *it;
  const AttitudeSample& a = *(it - 1);
  const double w = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return a.q_WI.slerp(w, b.q_WI);
}

struct Window {
  std::vector<std::pair<Increment, Eigen::Vector3d>> gps;
  std::vector<std::pair<Increment, double>> baro;
  std::array<double, 6> x{};  // start velocity v_w (W, m/s), start height z_w (m), start tilt δθ_xy (rad)
  std::array<double, 3> ba{};  // accelerometer-bias correction over this window (m/s²)
  std::array<double, 3> bg{};  // gyro-bias correction over this window (rad/s)
  int64_t t0_ns = 0;
  bool follows = false;  // the previous window ends where this one starts (same span)
};

constexpr int64_t kMaxImuGapNs = 5'000'000;

}  // namespace

LeverArmResult CalibrateLeverArms(const LeverArmInput& in) {
  LeverArmResult res;
  const Eigen::Vector3d g_W(0, 0, -in.gravity_mps2);
  const int64_t window_ns = static_cast<int64_t>(in.window_s * 1e9);
  std::vector<Window> windows;
  size_t gi = 0, bi = 0;
  for (const auto& [begin, end] : in.spans_ns) {
    while (gi < in.gps.size() && in.gps[gi].t_ns < begin) ++gi;
    while (bi < in.baro.size() && in.baro[bi].t_ns < begin) ++bi;
    while (gi < in.gps.size() && in.gps[gi].t_ns < end) {
      const int64_t t0 = in.gps[gi].t_ns, t1 = std::min(end, t0 + window_ns);
      while (bi < in.baro.size() && in.baro[bi].t_ns < t0) ++bi;
      bool ok = false;
      const Eigen::Matrix3d C_w = AttitudeAt(in.attitude, t0, &ok).toRotationMatrix();
      auto k = std::lower_bound(in.imu.begin(), in.imu.end(), t0, [](const ImuSampleSi& s, int64_t v) { return s.t_ns < v; });
      Window w;
      w.t0_ns = t0;
      w.follows = !windows.empty() && windows.back().t0_ns >= begin && t0 - windows.back().t0_ns <= window_ns + 100'000'000;
      if (ok && k != in.imu.end() && k->t_ns - t0 < kMaxImuGapNs) {
        // Integrate from t0 to t1 on the raw samples; record the state at every measurement.
        ImuPreintegration pi;
        int64_t t = t0;
        auto snapshot = [&](const ImuSampleSi& s) {
          Increment inc;
          inc.dt_s = static_cast<double>(t - t0) * 1e-9;
          inc.f_W = C_w * pi.dv;
          inc.dv_W = inc.f_W + g_W * inc.dt_s;
          inc.Jv_W = C_w * pi.Jv;
          inc.Jvg_W = C_w * pi.Jvg;
          inc.s_W = C_w * pi.dp;
          inc.dp_W = inc.s_W + 0.5 * g_W * inc.dt_s * inc.dt_s;
          inc.Jp_W = C_w * pi.Jp;
          inc.Jpg_W = C_w * pi.Jpg;
          inc.R_WI = C_w * pi.dR;
          inc.Jv_sa_W = C_w * pi.Jv_sa;
          inc.Jv_sg_W = C_w * pi.Jv_sg;
          inc.Jp_sa_W = C_w * pi.Jp_sa;
          inc.Jp_sg_W = C_w * pi.Jp_sg;
          inc.omega_I = s.omega_I_radps - in.b_g_radps;
          return inc;
        };
        bool broken = false;
        // Sample k is the average over the interval ending at its time stamp (as an IMU
        // delivers it), so it is integrated over (t_{k-1}, t_k], with the rotation at the
        // interval's middle, before the measurements at t_k are taken.
        for (; k != in.imu.end() && k->t_ns < t1; ++k) {
          if (k->t_ns - t > kMaxImuGapNs) {
            broken = true;
            break;
          }
          if (k->t_ns > t) {
            const double dt = static_cast<double>(k->t_ns - t) * 1e-9;
            const Eigen::Vector3d a = k->a_I_mps2 - in.b_a_mps2;
            const Eigen::Vector3d w_I = k->omega_I_radps - in.b_g_radps;
            pi.Step(a, w_I, dt);
            t = k->t_ns;
          }
          while (gi < in.gps.size() && in.gps[gi].t_ns <= t && in.gps[gi].t_ns < t1) {
            if (in.gps[gi].t_ns == t && in.gps[gi].v_W_mps.allFinite()) w.gps.emplace_back(snapshot(*k), in.gps[gi].v_W_mps);
            ++gi;
          }
          while (bi < in.baro.size() && in.baro[bi].t_ns <= t && in.baro[bi].t_ns < t1) {
            if (in.baro[bi].t_ns == t && std::isfinite(in.baro[bi].h_m)) w.baro.emplace_back(snapshot(*k), in.baro[bi].h_m);
            ++bi;
          }
        }
        if (broken) w.gps.clear();
      }
      // Skip whatever this window did not consume (an IMU gap or no attitude).
      while (gi < in.gps.size() && in.gps[gi].t_ns < t1) ++gi;
      while (bi < in.baro.size() && in.baro[bi].t_ns < t1) ++bi;
      if (w.gps.size() >= 10) windows.push_back(std::move(w));
    }
  }
  res.windows = static_cast<int32_t>(windows.size());
  for (const Window& w : windows) {
    res.gps_used += static_cast<int32_t>(w.gps.size());
    res.baro_used += static_cast<int32_t>(w.baro.size());
    for (const auto& g : w.gps) res.rms_rate_radps += g.first.omega_I.cwiseAbs2();
  }
  if (res.gps_used > 0) res.rms_rate_radps = (res.rms_rate_radps / res.gps_used).cwiseSqrt();
  if (windows.size() < 20) {
    res.error = "too few flight windows with IMU, GPS velocity and attitude (" + std::to_string(windows.size()) +
                " of " + std::to_string(in.window_s) + " s, need 20): no calibration flight in this log?";
    return res;
  }
  if (res.baro_used < 200) {
    res.error = "too few barometer samples in flight (" + std::to_string(res.baro_used) + ", need 200)";
    return res;
  }

  double p_IG[3] = {0, 0, 0}, p_IP[3] = {in.p_IP_nominal_m.x(), in.p_IP_nominal_m.y(), in.p_IP_nominal_m.z()};
  double s_a[3] = {0, 0, 0}, s_g[3] = {0, 0, 0};
  // Two passes: the first with the nominal noise, the second with each sensor's weight set from
  // its own residual RMS and autocorrelation time, so the covariance needs no further scaling.
  double sigma_v = in.gps_vel_sigma_mps, sigma_b = in.baro_sigma_m;
  ceres::Solver::Summary summary;
  std::unique_ptr<ceres::Problem> problem;
  for (int pass = 0; pass < 2; ++pass) {
    problem = std::make_unique<ceres::Problem>();
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (Window& w : windows) {
      for (const auto& [inc, v] : w.gps) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<GpsVelResidual, 3, 6, 3, 3, 3, 3, 3>(
                                      new GpsVelResidual(inc, v, sigma_v)),
                                  new ceres::HuberLoss(3.0), w.x.data(), w.ba.data(), w.bg.data(), p_IG, s_a, s_g);
      }
      for (const auto& [inc, h] : w.baro) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BaroResidual, 1, 6, 3, 3, 3, 3, 3>(
                                      new BaroResidual(inc, h, sigma_b)),
                                  new ceres::HuberLoss(3.0), w.x.data(), w.ba.data(), w.bg.data(), p_IP, s_a, s_g);
      }
      ordering->AddElementToGroup(w.x.data(), 0);
      ordering->AddElementToGroup(w.ba.data(), 1);
      ordering->AddElementToGroup(w.bg.data(), 1);
    }
    for (size_t i = 1; i < windows.size(); ++i) {
      if (!windows[i].follows) continue;
      const double dt = static_cast<double>(windows[i].t0_ns - windows[i - 1].t0_ns) * 1e-9;
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BiasWalkResidual, 3, 3, 3>(
                                    new BiasWalkResidual(in.accel_bias_walk * std::sqrt(dt))),
                                nullptr, windows[i - 1].ba.data(), windows[i].ba.data());
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BiasWalkResidual, 3, 3, 3>(
                                    new BiasWalkResidual(in.gyro_bias_walk * std::sqrt(dt))),
                                nullptr, windows[i - 1].bg.data(), windows[i].bg.data());
    }
    problem->SetManifold(p_IP, new ceres::SubsetManifold(3, {2}));
    ordering->AddElementToGroup(p_IG, 1);
    ordering->AddElementToGroup(p_IP, 1);
    for (double* sc : {s_a, s_g}) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ScalePrior, 3, 3>(new ScalePrior(in.prior_sigma_scale)),
                                nullptr, sc);
      ordering->AddElementToGroup(sc, 1);
      if (!in.solve_imu_scale) problem->SetParameterBlockConstant(sc);
    }
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::SPARSE_SCHUR;
    opt.linear_solver_ordering.reset(ordering);
    opt.max_num_iterations = 50;
    opt.function_tolerance = 1e-12;
    ceres::Solve(opt, problem.get(), &summary);
    res.solve_s += summary.total_time_in_seconds;
    if (summary.termination_type == ceres::FAILURE) {
      res.error = "the solver failed: " + summary.message;
      return res;
    }
    // Unweighted residuals, in time order, per sensor.
    std::vector<double> rv[3], rb;
    double sv = 0, sb = 0;
    for (Window& w : windows) {
      for (const auto& [inc, v] : w.gps) {
        double r[3];
        GpsVelResidual(inc, v, 1.0)(w.x.data(), w.ba.data(), w.bg.data(), p_IG, s_a, s_g, r);
        for (int i = 0; i < 3; ++i) {
          rv[i].push_back(r[i]);
          sv += r[i] * r[i];
        }
      }
      for (const auto& [inc, h] : w.baro) {
        double r;
        BaroResidual(inc, h, 1.0)(w.x.data(), w.ba.data(), w.bg.data(), p_IP, s_a, s_g, &r);
        rb.push_back(r);
        sb += r * r;
      }
    }
    res.rms_vel_mps = std::sqrt(sv / (3.0 * res.gps_used));
    res.rms_baro_m = std::sqrt(sb / res.baro_used);
    double tau_v = 1;
    for (const auto& r : rv) tau_v = std::max(tau_v, IntegratedAutocorrelation(r));
    const double tau_b = IntegratedAutocorrelation(rb);
    res.correlation_samples = std::max(tau_v, tau_b);
    sigma_v = res.rms_vel_mps * std::sqrt(tau_v);
    sigma_b = res.rms_baro_m * std::sqrt(tau_b);
  }

  // Sparse QR: the Jacobian has 12 columns per window and a 10-minute flight has a hundred
  // windows; the dense SVD of it took 85 s and 2 GB (36 000 × 1 200), this takes about a second.
  // A rank-deficient problem makes Compute fail, which is reported below.
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance cov(copt);
  std::vector<std::pair<const double*, const double*>> blocks = {{p_IG, p_IG}, {p_IP, p_IP}};
  if (in.solve_imu_scale) blocks.insert(blocks.end(), {{s_a, s_a}, {s_g, s_g}});
  if (!cov.Compute(blocks, problem.get())) {
    res.error = "the covariance could not be computed: the motion leaves the problem rank-deficient";
    return res;
  }
  double c[9];
  cov.GetCovarianceBlock(p_IG, p_IG, c);
  res.sigma_p_IG_m = Eigen::Vector3d(std::sqrt(std::max(0.0, c[0])), std::sqrt(std::max(0.0, c[4])),
                                     std::sqrt(std::max(0.0, c[8])));
  cov.GetCovarianceBlock(p_IP, p_IP, c);
  res.sigma_p_IP_m = Eigen::Vector3d(std::sqrt(std::max(0.0, c[0])), std::sqrt(std::max(0.0, c[4])), 0.0);
  if (in.solve_imu_scale) {
    cov.GetCovarianceBlock(s_a, s_a, c);
    res.sigma_s_a = Eigen::Vector3d(std::sqrt(std::max(0.0, c[0])), std::sqrt(std::max(0.0, c[4])), std::sqrt(std::max(0.0, c[8])));
    cov.GetCovarianceBlock(s_g, s_g, c);
    res.sigma_s_g = Eigen::Vector3d(std::sqrt(std::max(0.0, c[0])), std::sqrt(std::max(0.0, c[4])), std::sqrt(std::max(0.0, c[8])));
  }
  res.s_a = Eigen::Vector3d(s_a[0], s_a[1], s_a[2]);
  res.s_g = Eigen::Vector3d(s_g[0], s_g[1], s_g[2]);
  res.p_IG_m = Eigen::Vector3d(p_IG[0], p_IG[1], p_IG[2]);
  res.p_IP_m = Eigen::Vector3d(p_IP[0], p_IP[1], p_IP[2]);
  for (const Window& w : windows) res.b_a_mps2 += Eigen::Vector3d(w.ba[0], w.ba[1], w.ba[2]) / windows.size();
  res.b_a_mps2 += in.b_a_mps2;
  for (const Window& w : windows) res.b_g_radps += Eigen::Vector3d(w.bg[0], w.bg[1], w.bg[2]) / windows.size();
  res.b_g_radps += in.b_g_radps;
  for (const Window& w : windows) {
    res.rms_tilt_correction_rad += (w.x[4] * w.x[4] + w.x[5] * w.x[5]) / windows.size();
  }
  res.rms_tilt_correction_rad = std::sqrt(res.rms_tilt_correction_rad);

  // Baro bias: pressure height minus the GPS height of the port (GPS interpolated to the
  // pressure sample, which the sensors take at their own phases).
  std::vector<double> d;
  size_t j = 0;
  for (const BaroHeightSample& b : in.baro) {
    while (j < in.gps.size() && in.gps[j].t_ns <= b.t_ns) ++j;
    if (j == 0 || j >= in.gps.size() || !std::isfinite(b.h_m)) continue;
    const GpsSampleW& g0 = in.gps[j - 1];
    const GpsSampleW& g1 = in.gps[j];
    if (g1.t_ns - g0.t_ns > 100'000'000) continue;
    bool airborne = false;
    for (const auto& [begin, end] : in.spans_ns) airborne |= b.t_ns >= begin && b.t_ns < end;
    bool ok = false;
    const Eigen::Quaterniond q = AttitudeAt(in.attitude, b.t_ns, &ok);
    if (!airborne || !ok) continue;
    const double u = static_cast<double>(b.t_ns - g0.t_ns) / static_cast<double>(g1.t_ns - g0.t_ns);
    const double h_gps = g0.h_W_m + u * (g1.h_W_m - g0.h_W_m);
    d.push_back(b.h_m - (h_gps - (q * res.p_IG_m).z() + (q * res.p_IP_m).z()));
  }
  if (!d.empty()) {
    double mean = 0;
    for (double x : d) mean += x / static_cast<double>(d.size());
    double var = 0;
    std::vector<double> centred;
    for (double x : d) {
      centred.push_back(x - mean);
      var += (x - mean) * (x - mean) / static_cast<double>(d.size());
    }
    res.b_p_m = mean;
    res.sigma_b_p_m = std::sqrt(var * IntegratedAutocorrelation(centred) / static_cast<double>(d.size()));
  }

  const char* axes = "xyz";
  for (int i = 0; i < 3; ++i) {
    res.p_IG_observable[i] = res.sigma_p_IG_m(i) <= in.max_sigma_p_IG_m;
    if (!res.p_IG_observable[i]) {
      res.warnings.push_back(std::string("p_IG ") + axes[i] + ": 1σ " + std::to_string(1e3 * res.sigma_p_IG_m(i)) +
                             " mm - not observable with this motion (" +
                             (i < 2 ? "turn faster in yaw" : "roll and pitch faster") + "); nominal kept");
    }
    res.p_IP_observable[i] = i < 2 && res.sigma_p_IP_m(i) <= in.max_sigma_p_IP_m;
    if (!res.p_IP_observable[i]) {
      res.warnings.push_back(
          std::string("p_IP ") + axes[i] +
          (i == 2 ? ": not observable (a height offset of the port is the same as the baro bias); nominal kept"
                  : ": 1σ " + std::to_string(1e3 * res.sigma_p_IP_m(i)) +
                        " mm - not observable with this motion (tilt more); nominal kept"));
    }
  }
  res.ok = true;
  return res;
}

}  // namespace roost::calibration
