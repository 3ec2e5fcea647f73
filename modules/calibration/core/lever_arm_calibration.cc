#include "modules/calibration/core/lever_arm_calibration.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <tuple>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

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
  Eigen::Matrix3d JR = Eigen::Matrix3d::Zero(), JR_sg = Eigen::Matrix3d::Zero();  // its right Jacobians in δb_g, δs_g
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();   // bias-corrected rate at the measurement
};

// Eq. 2b on the pre-integrated window, with the window's start attitude corrected by a
// world-frame rotation δθ = (θx, θy, ψ): v_gps = v_w + g Δt + Exp(δθ) C_w (Δv + J δb_a) + C(q)(ω × p_IG).
// The logged attitude's tilt error (≈ 0.3°) would otherwise drift the increments by g δθ Δt,
// as much as the GPS noise over a window, and leak into p_IG. The heading ψ is held at 0 unless
// the magnetometer is in the solve: the logged heading can be 20° off in the spins.
struct GpsVelResidual {
  GpsVelResidual(const Increment& inc, const Eigen::Vector3d& v, double sigma)
      : inc_(inc), lever_(inc.R_WI * Skew(inc.omega_I)), v_(v), w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* x_w, const T* db_a, const T* db_g, const T* p_IG, const T* ds_a, const T* ds_g,
                  T* r) const {
    // The start-attitude correction δθ = (x_w[4], x_w[5], x_w[6]) rotates both the increment and
    // the lever-arm velocity. (Without the magnetometer the heading is held: in hover the GPS
    // alone leaves it unobservable, fitted noise of 3-15° RMS.)
    const T th[3] = {x_w[4], x_w[5], x_w[6]};
    T u[3];
    for (int i = 0; i < 3; ++i) {
      u[i] = T(inc_.f_W(i));
      for (int j = 0; j < 3; ++j) {
        u[i] += T(inc_.Jv_W(i, j)) * db_a[j] + T(inc_.Jvg_W(i, j)) * db_g[j] + T(lever_(i, j)) * p_IG[j] +
                T(inc_.Jv_sa_W(i, j)) * ds_a[j] + T(inc_.Jv_sg_W(i, j)) * ds_g[j];
      }
    }
    T rot[3];
    ceres::AngleAxisRotatePoint(th, u, rot);
    for (int i = 0; i < 3; ++i) {
      const T pred = x_w[i] + T(inc_.dv_W(i) - inc_.f_W(i)) + rot[i];
      r[i] = (T(v_(i)) - pred) * T(w_);
    }
    return true;
  }
  Increment inc_;
  Eigen::Matrix3d lever_;
  Eigen::Vector3d v_;
  double w_;
};

// Eq. 2c on the window: h = z_w + v_w,z Δt + e_z^T C_w(Δp + J δb_a) + e_z^T C(q) p_IP (a heading
// correction leaves heights alone, a tilt one to first order).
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

// A window's heading correction against nothing: loose, only so that a window neither the GPS
// nor the magnetometer sees stays regular.
struct HeadingPrior {
  explicit HeadingPrior(double sigma) : w_(1.0 / sigma) {}
  template <class T>
  bool operator()(const T* x_w, T* r) const {
    r[0] = x_w[6] * T(w_);
    return true;
  }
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
  std::vector<std::pair<Increment, Eigen::Vector3d>> mag;
  std::array<double, 7> x{};  // start velocity v_w (W, m/s), start height z_w (m), start attitude δθ (rad)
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
  const bool use_mag = in.mag_init != nullptr && in.mag_init->ok && in.mag.size() >= 200;
  if (in.mag_init != nullptr && !use_mag) res.mag.error = "no first magnetometer solve, or too few samples";
  std::vector<Window> windows;
  size_t gi = 0, bi = 0, mi = 0;
  for (const auto& [begin, end] : in.spans_ns) {
    while (gi < in.gps.size() && in.gps[gi].t_ns < begin) ++gi;
    while (bi < in.baro.size() && in.baro[bi].t_ns < begin) ++bi;
    while (mi < in.mag.size() && in.mag[mi].t_ns < begin) ++mi;
    while (gi < in.gps.size() && in.gps[gi].t_ns < end) {
      const int64_t t0 = in.gps[gi].t_ns, t1 = std::min(end, t0 + window_ns);
      while (bi < in.baro.size() && in.baro[bi].t_ns < t0) ++bi;
      while (mi < in.mag.size() && in.mag[mi].t_ns < t0) ++mi;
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
          inc.JR = pi.JR;
          inc.JR_sg = pi.JR_sg;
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
          // A magnetometer sample between IMU stamps is rotated back from this one by its rate.
          while (use_mag && mi < in.mag.size() && in.mag[mi].t_ns <= t && in.mag[mi].t_ns < t1) {
            if (in.mag[mi].m_M_ut.allFinite()) {
              Increment inc = snapshot(*k);
              inc.R_WI = inc.R_WI * ExpQ(inc.omega_I * (static_cast<double>(in.mag[mi].t_ns - t) * 1e-9)).toRotationMatrix();
              w.mag.emplace_back(inc, in.mag[mi].m_M_ut);
            }
            ++mi;
          }
        }
        if (broken) w.gps.clear();
      }
      // Skip whatever this window did not consume (an IMU gap or no attitude).
      while (gi < in.gps.size() && in.gps[gi].t_ns < t1) ++gi;
      while (bi < in.baro.size() && in.baro[bi].t_ns < t1) ++bi;
      while (mi < in.mag.size() && in.mag[mi].t_ns < t1) ++mi;
      if (w.gps.size() >= 10) windows.push_back(std::move(w));
    }
  }
  res.windows = static_cast<int32_t>(windows.size());
  for (const Window& w : windows) {
    res.gps_used += static_cast<int32_t>(w.gps.size());
    res.baro_used += static_cast<int32_t>(w.baro.size());
    res.mag_used += static_cast<int32_t>(w.mag.size());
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
  // The magnetometer's blocks as MagResidual takes them, from the first solve.
  double m_rot[3] = {0, 0, 0}, m_W[3] = {0, 0, 0}, m_h[3] = {0, 0, 0}, m_si[6] = {1, 1, 1, 0, 0, 0}, m_d = 0;
  if (use_mag) {
    const MagCalibrationResult& m0 = *in.mag_init;
    const Eigen::AngleAxisd aa(Eigen::AngleAxisd(m0.rpy_IM_rad.z(), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(m0.rpy_IM_rad.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(m0.rpy_IM_rad.x(), Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d v = aa.angle() * aa.axis();
    const Eigen::Matrix3d& S = m0.soft_iron;
    const double si0[6] = {S(0, 0), S(1, 1), S(2, 2), S(0, 1), S(0, 2), S(1, 2)};
    for (int i = 0; i < 3; ++i) {
      m_rot[i] = v(i);
      m_W[i] = m0.m_W_ut(i);
      m_h[i] = m0.hard_iron_ut(i);
    }
    std::copy(si0, si0 + 6, m_si);
  }
  double sigma_m = in.mag_sigma_ut;
  double tau_m = 1;
  // Two passes: the first with the nominal noise, the second with each sensor's weight set from
  // its own residual RMS and autocorrelation time, so the covariance needs no further scaling.
  double sigma_v = in.gps_vel_sigma_mps, sigma_b = in.baro_sigma_m;
  ceres::Solver::Summary summary;
  std::unique_ptr<ceres::Problem> problem;
  // The problem on the windows kept, solved from the current values.
  auto solve_on = [&](const std::vector<char>& keep, int max_iterations, ceres::Solver::Summary* summary) {
    auto problem = std::make_unique<ceres::Problem>();
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (size_t wi = 0; wi < windows.size(); ++wi) {
      if (!keep[wi]) continue;
      Window& w = windows[wi];
      for (const auto& [inc, v] : w.gps) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<GpsVelResidual, 3, 7, 3, 3, 3, 3, 3>(
                                      new GpsVelResidual(inc, v, sigma_v)),
                                  new ceres::HuberLoss(3.0), w.x.data(), w.ba.data(), w.bg.data(), p_IG, s_a, s_g);
      }
      for (const auto& [inc, h] : w.baro) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BaroResidual, 1, 7, 3, 3, 3, 3, 3>(
                                      new BaroResidual(inc, h, sigma_b)),
                                  new ceres::HuberLoss(3.0), w.x.data(), w.ba.data(), w.bg.data(), p_IP, s_a, s_g);
      }
      for (const auto& [inc, m] : w.mag) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<MagFlightResidual, 3, 7, 3, 3, 3, 3, 3, 6, 1>(
                                      new MagFlightResidual(inc.R_WI, inc.JR, inc.JR_sg, inc.omega_I, m, sigma_m)),
                                  new ceres::HuberLoss(3.0), w.x.data(), w.bg.data(), s_g, m_rot, m_W, m_h, m_si, &m_d);
      }
      if (use_mag) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<HeadingPrior, 1, 7>(
                                      new HeadingPrior(in.prior_sigma_heading_rad)),
                                  nullptr, w.x.data());
      } else {
        problem->SetManifold(w.x.data(), new ceres::SubsetManifold(7, {6}));
      }
      ordering->AddElementToGroup(w.x.data(), 0);
      ordering->AddElementToGroup(w.ba.data(), 1);
      ordering->AddElementToGroup(w.bg.data(), 1);
    }
    if (use_mag) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<SoftIronTrace, 1, 6>(new SoftIronTrace), nullptr, m_si);
      for (int k = 0; k < 6; ++k) {
        const double centre = k < 3 ? 1.0 : 0.0;
        problem->SetParameterLowerBound(m_si, k, centre - 0.2);
        problem->SetParameterUpperBound(m_si, k, centre + 0.2);
      }
      for (double* b : {m_rot, m_W, m_h, m_si, &m_d}) ordering->AddElementToGroup(b, 1);
    }
    for (size_t i = 1; i < windows.size(); ++i) {
      if (!windows[i].follows || !keep[i] || !keep[i - 1]) continue;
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
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ScalePrior, 3, 3>(
                                    new ScalePrior(in.prior_sigma_scale)),
                                nullptr, sc);
      ordering->AddElementToGroup(sc, 1);
      if (!in.solve_imu_scale) problem->SetParameterBlockConstant(sc);
    }
    ceres::Solver::Options opt;
    opt.linear_solver_type = ceres::SPARSE_SCHUR;
    opt.linear_solver_ordering.reset(ordering);
    opt.max_num_iterations = max_iterations;
    opt.function_tolerance = 1e-12;
    ceres::Solve(opt, problem.get(), summary);
    return problem;
  };
  for (int pass = 0; pass < 2; ++pass) {
    problem = solve_on(std::vector<char>(windows.size(), 1), 50, &summary);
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
    std::vector<double> rm[3];
    double sm = 0;
    for (Window& w : windows) {
      for (const auto& [inc, m] : w.mag) {
        double r[3];
        MagFlightResidual(inc.R_WI, inc.JR, inc.JR_sg, inc.omega_I, m, 1.0)(w.x.data(), w.bg.data(), s_g, m_rot, m_W, m_h, m_si, &m_d, r);
        for (int i = 0; i < 3; ++i) {
          rm[i].push_back(r[i]);
          sm += r[i] * r[i];
        }
      }
    }
    if (res.mag_used > 0) {
      res.mag.rms_ut = std::sqrt(sm / (3.0 * res.mag_used));
      tau_m = 1;
      for (const auto& r : rm) tau_m = std::max(tau_m, IntegratedAutocorrelation(r));
      sigma_m = res.mag.rms_ut * std::sqrt(tau_m);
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
  if (use_mag) blocks.insert(blocks.end(), {{m_rot, m_rot}, {m_W, m_W}, {m_h, m_h}, {m_si, m_si}, {&m_d, &m_d}});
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
  if (use_mag) {
    for (const Window& w : windows) res.rms_heading_correction_rad += w.x[6] * w.x[6] / windows.size();
    res.rms_heading_correction_rad = std::sqrt(res.rms_heading_correction_rad);
    MagCalibrationResult& m = res.mag;
    const auto sd = [&](const double* b) {
      cov.GetCovarianceBlock(b, b, c);
      return Eigen::Vector3d(std::sqrt(std::max(0.0, c[0])), std::sqrt(std::max(0.0, c[4])), std::sqrt(std::max(0.0, c[8])));
    };
    m.sigma_rpy_rad = sd(m_rot);
    m.sigma_m_W_ut = sd(m_W);
    m.sigma_hard_iron_ut = sd(m_h);
    double cs[36];
    cov.GetCovarianceBlock(m_si, m_si, cs);
    for (int i = 0; i < 6; ++i) m.sigma_soft_iron(i) = std::sqrt(std::max(0.0, cs[i * 7]));
    m.samples = res.mag_used;
    cov.GetCovarianceBlock(&m_d, &m_d, c);
    res.mag_delay_s = m_d;
    res.sigma_mag_delay_s = std::sqrt(std::max(0.0, c[0]));
    m.correlation_samples = tau_m;
    // The covariance above holds for white residuals and an exact model. Here the residuals are
    // white at the sensor's noise, yet over ten runs of one airframe the magnetometer's errors
    // spread 2-2.7× wider than its σ (the source not found: not the GPS, accelerometer or gyro
    // noise, each set to zero in turn). So the σ is also measured from the data: a
    // delete-a-group jackknife over runs of consecutive windows (each a part of one manoeuvre
    // block), and each parameter reports the larger of the two.
    const auto stack = [&]() {
      Eigen::Matrix<double, 19, 1> v;
      v << m_rot[0], m_rot[1], m_rot[2], m_h[0], m_h[1], m_h[2], m_W[0], m_W[1], m_W[2], s_a[0], s_a[1], s_a[2], s_g[0],
          s_g[1], s_g[2], p_IG[0], p_IG[1], p_IG[2], m_d;
      return v;
    };
    std::vector<std::array<double, 13>> saved(windows.size());
    for (size_t i = 0; i < windows.size(); ++i) {
      std::copy(windows[i].x.begin(), windows[i].x.end(), saved[i].begin());
      std::copy(windows[i].ba.begin(), windows[i].ba.end(), saved[i].begin() + 7);
      std::copy(windows[i].bg.begin(), windows[i].bg.end(), saved[i].begin() + 10);
    }
    std::array<double, 3 * 7 + 6 + 1> globals;
    {
      double* o = globals.data();
      for (const double* b : {m_rot, m_h, m_W, s_a, s_g, p_IG, p_IP}) o = std::copy(b, b + 3, o);
      o = std::copy(m_si, m_si + 6, o);
      *o = m_d;
    }
    const auto restore = [&]() {
      for (size_t i = 0; i < windows.size(); ++i) {
        std::copy(saved[i].begin(), saved[i].begin() + 7, windows[i].x.begin());
        std::copy(saved[i].begin() + 7, saved[i].begin() + 10, windows[i].ba.begin());
        std::copy(saved[i].begin() + 10, saved[i].end(), windows[i].bg.begin());
      }
      const double* o = globals.data();
      for (double* b : {m_rot, m_h, m_W, s_a, s_g, p_IG, p_IP}) {
        std::copy(o, o + 3, b);
        o += 3;
      }
      std::copy(o, o + 6, m_si);
      m_d = o[6];
    };
    std::vector<Eigen::Matrix<double, 19, 1>> est;
    Eigen::Matrix<double, 19, 1> mean = Eigen::Matrix<double, 19, 1>::Zero();
    for (int g = 0; g < in.jackknife_groups; ++g) {
      std::vector<char> keep(windows.size(), 1);
      const size_t a = g * windows.size() / in.jackknife_groups, b = (g + 1) * windows.size() / in.jackknife_groups;
      std::fill(keep.begin() + a, keep.begin() + b, 0);
      ceres::Solver::Summary sg;
      solve_on(keep, in.jackknife_iterations, &sg);
      res.solve_s += sg.total_time_in_seconds;
      est.push_back(stack());
      mean += est.back() / in.jackknife_groups;
      restore();
    }
    if (in.jackknife_groups >= 2) {
      Eigen::Matrix<double, 19, 1> var = Eigen::Matrix<double, 19, 1>::Zero();
      for (const auto& e : est) var += (e - mean).cwiseAbs2() * (in.jackknife_groups - 1.0) / in.jackknife_groups;
      const Eigen::Matrix<double, 19, 1> jk = var.cwiseSqrt();
      res.jackknife_sigma_mag_rot_rad = jk.segment<3>(0);
      res.jackknife_sigma_p_IG_m = jk.segment<3>(15);
      m.sigma_rpy_rad = m.sigma_rpy_rad.cwiseMax(jk.segment<3>(0));
      m.sigma_hard_iron_ut = m.sigma_hard_iron_ut.cwiseMax(jk.segment<3>(3));
      m.sigma_m_W_ut = m.sigma_m_W_ut.cwiseMax(jk.segment<3>(6));
      res.sigma_s_a = res.sigma_s_a.cwiseMax(jk.segment<3>(9));
      res.sigma_s_g = res.sigma_s_g.cwiseMax(jk.segment<3>(12));
      res.sigma_mag_delay_s = std::max(res.sigma_mag_delay_s, jk(18));
    }
    FinishMagResult(m_rot, m_W, m_h, m_si, in.max_sigma_mag_rot_rad, in.max_sigma_mag_ut, &m);
    m.ok = true;
  }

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
    for (auto [obs, sig, name] : {std::tuple{&res.s_a_observable, &res.sigma_s_a, "accelerometer"},
                                  std::tuple{&res.s_g_observable, &res.sigma_s_g, "gyro"}}) {
      (*obs)[i] = in.solve_imu_scale && (*sig)(i) <= in.max_sigma_scale;
      if (in.solve_imu_scale && !(*obs)[i]) {
        res.warnings.push_back(std::string(name) + " scale " + axes[i] + ": 1σ " + std::to_string(100 * (*sig)(i)) +
                               " % - not observable with this motion; 0 kept");
      }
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
