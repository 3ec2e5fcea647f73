#include "modules/estimator/estimator_module.h"


#include <cmath>

#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/estimator/reflection.h"
#include "modules/io/msgs.h"
#include "modules/math/core/geodesy.h"

namespace roost::estimator {
namespace {

struct EkfModuleParams {
  EskfParams filter;
  double origin_lat_deg = 47.3769;  // the site frame's origin (landing point), WGS84
  double origin_lon_deg = 8.5417;
  double origin_alt_m = 408.0;
  // The airframe this configuration is for (its serial): `roost calibrate` writes it into the
  // files it makes, and a calibration made for another airframe is refused at load.
  std::string airframe_id = "nominal";
  static constexpr std::string_view kTypeName = "roost.estimator.EkfModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "filter", s.filter);
    v(2, "origin_lat_deg", s.origin_lat_deg, {.unit = "deg", .min = -90, .max = 90});
    v(3, "origin_lon_deg", s.origin_lon_deg, {.unit = "deg", .min = -180, .max = 180});
    v(4, "origin_alt_m", s.origin_alt_m, {.unit = "m", .min = -500, .max = 9000,
                                          .doc = "ellipsoidal height of the site origin"});
    v(5, "airframe_id", s.airframe_id, {.doc = "this vehicle's serial; calibration files name the one they are for"});
  }
};

struct EkfModuleState {
  EskfState filter;
  int64_t imu_seq = 0, gps_seq = 0, baro_seq = 0, mag_seq = 0, cmd_seq = 0, pad_seq = 0, flow_seq = 0;
  int32_t init_counter = 0;
  int64_t input_invalid = 0;
  bool standby = false;     // stopped by command until the next initialisation
  int32_t standbys = 0;
  bool precision_landing = false;  // the command's flag, passed on to vision in NavState
  static constexpr std::string_view kTypeName = "roost.estimator.EkfModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "filter", s.filter);
    v(2, "imu_seq", s.imu_seq);
    v(3, "gps_seq", s.gps_seq);
    v(4, "baro_seq", s.baro_seq);
    v(5, "mag_seq", s.mag_seq);
    v(6, "cmd_seq", s.cmd_seq);
    v(7, "init_counter", s.init_counter);
    v(8, "input_invalid", s.input_invalid);
    v(9, "standby", s.standby);
    v(10, "standbys", s.standbys);
    v(11, "pad_seq", s.pad_seq);
    v(12, "flow_seq", s.flow_seq);
    v(13, "precision_landing", s.precision_landing);
  }
};

class EkfModule final : public StatefulModule<EkfModuleState> {
 public:
  explicit EkfModule(ModuleInit& init)
      : p_(init.Params<EkfModuleParams>()),
        enu_(p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m) {
    init.Declare("imu", &imu_);
    init.Declare("gps", &gps_);
    init.Declare("baro", &baro_);
    init.Declare("mag", &mag_);
    init.Declare("command", &command_);
    init.Declare("pad_fix", &pad_fix_);
    init.Declare("flow", &flow_);
    init.Declare("nav", &nav_);
    init.Declare("health", &health_);
    init.Declare("covariance", &covariance_);
  }

  void Step(const TickContext& ctx) override {
    EskfState& f = state_.filter;
    const EskfParams& fp = p_.filter;
    if (command_.seq() != state_.cmd_seq) {
      state_.cmd_seq = command_.seq();
      const EstimatorCommand& c = command_.Get();
      f.on_ground = c.on_ground;
      state_.precision_landing = c.precision_landing;
      if (c.init_counter != state_.init_counter) {
        state_.init_counter = c.init_counter;
        InitHint hint;
        hint.yaw_valid = c.yaw_hint_valid && std::isfinite(c.yaw_hint_rad);
        hint.yaw_rad = c.yaw_hint_rad;
        hint.position_valid = c.position_hint_valid && c.p_hint_W_m.allFinite();
        hint.p_W_m = c.p_hint_W_m;
        RequestInit(fp, ctx.t_ns, hint, &f);
        state_.standby = false;
      } else if (c.standby && !state_.standby) {
        Standby(&f);
        state_.standby = true;
        ++state_.standbys;
      }
    }
    if (state_.standby) {
      // Stopped: the samples are taken (their sequence numbers) and left alone.
      state_.gps_seq = gps_.seq();
      state_.baro_seq = baro_.seq();
      state_.mag_seq = mag_.seq();
      state_.imu_seq = imu_.seq();
      state_.pad_seq = pad_fix_.seq();
      state_.flow_seq = flow_.seq();
      PublishNav(ctx);
      if (ctx.tick % 50 == 0) PublishHealth(ctx);
      return;
    }
    // Aiding sensors first: a sample that arrived this tick is queued before the IMU sample
    // moves the horizon.
    if (gps_.seq() != state_.gps_seq) {
      state_.gps_seq = gps_.seq();
      const io::GpsFix& g = gps_.Get();
      if (g.fix_type >= 3) {
        GpsMeas m;
        m.t_ns = g.fix_t_ns;
        double e, n, u;
        enu_.Forward(g.lat_e7 * 1e-7, g.lon_e7 * 1e-7, g.alt_mm * 1e-3, &e, &n, &u);
        m.p_W_m = {e, n, u};
        m.v_W_mps = {g.vel_ned_mm_s[1] * 1e-3, g.vel_ned_mm_s[0] * 1e-3, -g.vel_ned_mm_s[2] * 1e-3};
        m.h_acc_m = g.h_acc_mm * 1e-3;
        m.v_acc_m = g.v_acc_mm * 1e-3;
        m.s_acc_mps = g.s_acc_mm_s * 1e-3;
        AddGps(fp, m, &f);
      } else {
        ++state_.input_invalid;  // no 3D fix: counted, the outage shows in the GPS age
      }
    }
    if (baro_.seq() != state_.baro_seq) {
      state_.baro_seq = baro_.seq();
      const io::BaroSample& b = baro_.Get();
      const double pa = b.pressure_counts * b.pressure_scale;
      if (std::isfinite(pa) && pa > 1000.0) {
        AddBaro(fp, {b.t_ns, PressureHeight(pa)}, &f);
      } else {
        ++state_.input_invalid;
      }
    }
    if (mag_.seq() != state_.mag_seq) {
      state_.mag_seq = mag_.seq();
      const io::MagSample& m = mag_.Get();
      const double k = m.scale * 1e6;  // T/count → µT/count
      AddMag(fp, {m.t_ns, Eigen::Vector3d(m.field_counts[0], m.field_counts[1], m.field_counts[2]) * k},
             &f);
    }
    if (pad_fix_.seq() != state_.pad_seq) {
      state_.pad_seq = pad_fix_.seq();
      const PadFix& pf = pad_fix_.Get();
      AddPadFix(fp, {pf.t_ns, pf.p_WB_m, pf.sigma_m}, &f);  // the IMU is the body origin
    }
    if (flow_.seq() != state_.flow_seq) {
      state_.flow_seq = flow_.seq();
      const FlowVelocity& fv = flow_.Get();
      AddFlow(fp, {fv.t_ns, fv.v_W_mps, fv.sigma_mps}, &f);
    }
    if (imu_.seq() != state_.imu_seq) {
      state_.imu_seq = imu_.seq();
      const io::ImuSample& s = imu_.Get();
      ImuMeas m;
      m.t_ns = s.t_ns;
      for (int i = 0; i < 3; ++i) {
        m.accel_mps2[i] = s.accel_counts[i] * s.accel_scale;
        m.gyro_radps[i] = s.gyro_counts[i] * s.gyro_scale;
      }
      AddImu(fp, m, &f);  // non-finite samples are counted there, never integrated
    }
    UpdateHealth(fp, ctx.t_ns, &f);
    PublishNav(ctx);
    if (ctx.tick % 50 == 0) PublishHealth(ctx);
  }

 private:
  void PublishNav(const TickContext& ctx) {
    const EskfState& f = state_.filter;
    NavState& n = nav_.Mutable();
    n.t_ns = ctx.t_ns;
    n.status = static_cast<int32_t>(f.status);
    n.p_WB_m = f.out.p_WI_m;
    n.v_W_mps = f.out.v_W_mps;
    n.q_WB = f.out.q_WI;
    n.omega_B_radps = f.out_omega_I_radps;
    n.accel_W_mps2 = f.out_accel_W_mps2;
    for (int i = 0; i < 3; ++i) {
      n.sigma_p_m[i] = std::sqrt(f.P(kP + i, kP + i));
      n.sigma_v_mps[i] = std::sqrt(f.P(kV + i, kV + i));
      n.sigma_theta_rad[i] = std::sqrt(f.P(kTh + i, kTh + i));
    }
    n.reset_counter = f.reset.counter;
    n.reset_dp_W_m = f.reset.dp_W_m;
    n.reset_onto_pad = f.reset.onto_pad;
    n.reset_dv_W_mps = f.reset.dv_W_mps;
    n.reset_dyaw_rad = f.reset.dyaw_rad;
    n.gps_aiding = GpsAiding(p_.filter, f, ctx.t_ns);
    n.precision_landing = state_.precision_landing;
    nav_.Commit(ctx);
  }

  void PublishHealth(const TickContext& ctx) {
    const EskfState& f = state_.filter;
    EstimatorHealth& h = health_.Mutable();
    h.t_ns = ctx.t_ns;
    h.status = static_cast<int32_t>(f.status);
    h.init_progress =
        f.status == Status::kInitialising
            ? std::min(1.0, static_cast<double>(ctx.t_ns - f.init_start_ns) /
                                static_cast<double>(p_.filter.init_duration_ns))
            : (f.status == Status::kUninitialised ? 0.0 : 1.0);
    h.init_restarts = f.init_restarts;
    h.init_yaw_source = f.init_yaw_source;
    for (int i = 0; i < kSensors; ++i) {
      h.accepted[i] = f.health[i].accepted;
      h.rejected[i] = f.health[i].rejected;
      h.invalid[i] = f.health[i].invalid;
      h.late[i] = f.health[i].late;
      h.resets[i] = f.health[i].resets;
      h.nis[i] = std::isfinite(f.health[i].last_nis) ? f.health[i].last_nis : -1.0;
    }
    h.mag_excluded = f.health[static_cast<int>(Sensor::kMag)].excluded;
    h.flow_accepted = f.flow.accepted;
    h.flow_rejected = f.flow.rejected;
    h.flow_excluded = f.flow.excluded;
    h.flow_late = f.flow.late;
    h.imu_invalid = f.imu_invalid;
    h.imu_out_of_order = f.imu_out_of_order;
    h.imu_overflow = f.imu_overflow;
    h.pending_overflow = f.pending_overflow;
    h.input_invalid = state_.input_invalid;
    h.b_g_radps = f.x.b_g_radps;
    h.b_a_mps2 = f.x.b_a_mps2;
    h.p_IG_m = f.x.p_IG_m;
    h.q_IM = f.x.q_IM;
    h.m_W_ut = f.x.m_W_ut;
    h.b_p_m = f.x.b_p_m;
    h.b_gps_W_m = f.x.b_gps_W_m;
    h.wind_W_mps = f.x.w_W_mps;
    h.k_drag_per_s = f.x.k_drag_per_s;
    h.drag_excluded = f.health[static_cast<int>(Sensor::kDrag)].excluded;
    h.gust_sigma_mps = GustSigma(p_.filter, f);
    health_.Commit(ctx);
    EstimatorCovariance& c = covariance_.Mutable();
    c.t_ns = f.t_ns;
    for (int r = 0; r < kN; ++r)
      for (int k = 0; k < kN; ++k) c.P[r * kN + k] = f.P(r, k);
    covariance_.Commit(ctx);
  }

  EkfModuleParams p_;
  dmath::LocalTangentPlane enu_;  // deterministic, unlike GeographicLib on libm (issue 22)
  Input<io::ImuSample> imu_;
  Input<io::GpsFix> gps_;
  Input<io::BaroSample> baro_;
  Input<io::MagSample> mag_;
  Input<EstimatorCommand> command_;
  Input<PadFix> pad_fix_;
  Input<FlowVelocity> flow_;
  Output<NavState> nav_;
  Output<EstimatorHealth> health_;
  Output<EstimatorCovariance> covariance_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"estimator.ekf",
          "stack: GPS-inertial error-state EKF with calibration states (paper §III-A)",
          &Make<EkfModule>});
}

}  // namespace roost::estimator
