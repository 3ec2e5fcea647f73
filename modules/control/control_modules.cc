#include "modules/control/control_modules.h"

#include <algorithm>
#include <cmath>

#include "modules/autonomy/msgs.h"
#include "modules/control/core/control.h"
#include "modules/control/msgs.h"
#include "modules/control/reflection.h"
#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "modules/math/core/rotation.h"
#include "modules/trajectory/msgs.h"

namespace roost::control {
namespace {

bool NavUsable(const estimator::NavState& n) { return n.status == 2 || n.status == 3; }

// ---- control.position -------------------------------------------------------------------------

struct PositionModuleParams {
  PositionGains gains;
  double gravity_mps2 = 9.80665;
  int64_t setpoint_timeout_ns = 200'000'000;
  // Horizontal position σ up to which the position gains are full (GainsForUncertainty). GPS
  // gives 0.2–0.5 m; a 10 s GPS outage about 1 m.
  double full_gain_sigma_m = 1.5;
  static constexpr std::string_view kTypeName = "roost.control.PositionModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "gains", s.gains);
    v(2, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(3, "setpoint_timeout_ns", s.setpoint_timeout_ns, {.unit = "ns", .min = 5e7, .max = 5e9});
    v(4, "full_gain_sigma_m", s.full_gain_sigma_m,
      {.unit = "m", .min = 0.1, .max = 1e4, .doc = "position gains fall as (this/σ)² beyond it (GPS lost)"});
  }
};

struct PositionModuleState {
  PositionState pos;
  int32_t reset_counter = 0;
  bool flying = false;
  static constexpr std::string_view kTypeName = "roost.control.PositionModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "pos", s.pos);
    v(2, "reset_counter", s.reset_counter);
    v(3, "flying", s.flying);
  }
};

class PositionModule final : public StatefulModule<PositionModuleState> {
 public:
  explicit PositionModule(ModuleInit& init) : p_(init.Params<PositionModuleParams>()) {
    init.Declare("setpoint", &setpoint_);
    init.Declare("nav", &nav_);
    init.Declare("mode", &mode_);
    init.Declare("target", &target_);
  }
  void Step(const TickContext& ctx) override {
    const estimator::NavState& n = nav_.Get();
    const trajectory::TrajectorySetpoint& sp = setpoint_.Get();
    AttitudeTarget& out = target_.Mutable();
    out = AttitudeTarget{};
    out.t_ns = ctx.t_ns;
    const bool fresh = sp.valid && ctx.t_ns - sp.t_ns <= p_.setpoint_timeout_ns;
    if (mode_.Get().motors != Motors::kFly || !NavUsable(n) || !fresh) {
      state_.flying = false;
      target_.Commit(ctx);
      return;
    }
    if (!state_.flying) {
      ResetPosition(n.p_WB_m, n.v_W_mps, &state_.pos);
      state_.reset_counter = n.reset_counter;
      state_.flying = true;
    }
    if (n.reset_counter != state_.reset_counter) {
      // The estimate stepped on purpose: move the reference model with it, so the step is
      // absorbed over the model's time constant instead of as a jump in the error.
      ShiftPosition(n.reset_dp_W_m, &state_.pos);
      state_.reset_counter = n.reset_counter;
    }
    // The 20 Hz sample extrapolated to this tick along its derivatives.
    const double d = static_cast<double>(ctx.t_ns - sp.t_ns) * 1e-9;
    Reference r;
    r.p_W_m = sp.p_W_m + sp.v_W_mps * d + 0.5 * d * d * sp.a_W_mps2 + d * d * d / 6.0 * sp.j_W_mps3;
    r.v_W_mps = sp.v_W_mps + sp.a_W_mps2 * d + 0.5 * d * d * sp.j_W_mps3;
    r.a_W_mps2 = sp.a_W_mps2 + sp.j_W_mps3 * d;
    r.yaw_rad = sp.yaw_rad + sp.yaw_rate_radps * d;
    const double sigma_xy_m = std::sqrt(0.5 * n.sigma_p_m.head<2>().squaredNorm());  // RMS of the two
    const PositionGains gains = GainsForUncertainty(p_.gains, sigma_xy_m, p_.full_gain_sigma_m);
    out.a_cmd_W_mps2 = PositionControl(gains, p_.gravity_mps2, ctx.dt_s(), r, n.p_WB_m, n.v_W_mps, &state_.pos);
    if (mode_.Get().level) out.a_cmd_W_mps2.head<2>().setZero();
    out.active = true;
    out.yaw_rad = r.yaw_rad;
    out.omega_ff_B_radps = sp.omega_ff_B_radps;
    out.p_ref_W_m = state_.pos.p_f_W_m;
    out.v_ref_W_mps = state_.pos.v_f_W_mps;
    target_.Commit(ctx);
  }

 private:
  PositionModuleParams p_;
  Input<trajectory::TrajectorySetpoint> setpoint_;
  Input<estimator::NavState> nav_;
  Input<ControlMode> mode_;
  Output<AttitudeTarget> target_;
};

// ---- control.attitude -------------------------------------------------------------------------

struct AttitudeModuleParams {
  VehicleModel vehicle;
  AttitudeGains gains;
  int64_t target_timeout_ns = 50'000'000;
  double descend_speed_mps = 0.5;   // Motors::kDescend: sink rate held on the estimated v_z
  double descend_gain_hz = 2.0;     // its proportional gain, (m/s²)/(m/s)
  static constexpr std::string_view kTypeName = "roost.control.AttitudeModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "vehicle", s.vehicle);
    v(2, "gains", s.gains);
    v(3, "target_timeout_ns", s.target_timeout_ns, {.unit = "ns", .min = 5e6, .max = 1e9});
    v(4, "descend_speed_mps", s.descend_speed_mps, {.unit = "m/s", .min = 0.1, .max = 3});
    v(5, "descend_gain_hz", s.descend_gain_hz, {.unit = "1/s", .min = 0.1, .max = 20});
  }
};

struct AttitudeModuleState {
  int64_t stale_ticks = 0;  // ticks flown without a fresh target (levelled at hover)
  static constexpr std::string_view kTypeName = "roost.control.AttitudeModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) { v(1, "stale_ticks", s.stale_ticks); }
};

class AttitudeModule final : public StatefulModule<AttitudeModuleState> {
 public:
  explicit AttitudeModule(ModuleInit& init) : p_(init.Params<AttitudeModuleParams>()) {
    init.Declare("target", &target_);
    init.Declare("nav", &nav_);
    init.Declare("mode", &mode_);
    init.Declare("failure", &failure_);
    init.Declare("motors", &motors_);
    init.Declare("status", &status_);
  }
  void Step(const TickContext& ctx) override {
    const VehicleModel& m = p_.vehicle;
    // A latched crash or flip overrides whatever the pilots command, on the tick it is found.
    const bool cut = failure_.Get().reason != 0;
    const Motors mode = cut ? Motors::kOff : mode_.Get().motors;
    const estimator::NavState& n = nav_.Get();
    io::MotorCommand& cmd = motors_.Mutable();
    cmd.t_ns = ctx.t_ns;
    ControlStatus st;
    st.t_ns = ctx.t_ns;
    st.motors = mode;
    st.hover_thrust_n = m.mass_kg * m.gravity_mps2;
    if (mode == Motors::kFly && NavUsable(n)) {
      const AttitudeTarget& t = target_.Get();
      const bool stale = !t.active || ctx.t_ns - t.t_ns > p_.target_timeout_ns;
      // Without a fresh target: level, at hover thrust, heading held (a failsafe, counted).
      const Eigen::Vector3d a_cmd = stale ? Eigen::Vector3d::Zero() : t.a_cmd_W_mps2;
      const double yaw = stale ? estimator::Yaw(n.q_WB) : t.yaw_rad;
      if (stale) ++state_.stale_ticks;
      const AttitudeCommand ac = AttitudeControl(m, p_.gains, a_cmd, yaw,
                                                 stale ? Eigen::Vector3d::Zero() : t.omega_ff_B_radps, n.q_WB);
      const Eigen::Vector3d tau = RateControl(m, p_.gains, ac.omega_ref_B_radps, n.omega_B_radps);
      const MixerOutput o = Mix(m, ac.thrust_n, tau);
      for (int i = 0; i < 4; ++i) {
        cmd.throttle[i] = ThrottleForSpeed(m, o.rotor_radps[i]);
        st.rotor_cmd_radps[i] = o.rotor_radps[i];
      }
      st.thrust_n = o.thrust_applied_n;
      st.torque_B_nm = o.torque_applied_B;
      st.saturated_rp = o.saturated_rp;
      st.saturated_yaw = o.saturated_yaw;
      st.saturated_thrust = o.saturated_thrust;
      st.target_stale = stale;
    } else if (mode == Motors::kDescend && n.status != 0 && n.q_WB.coeffs().allFinite() &&
               n.v_W_mps.allFinite()) {
      // Emergency descent without a position solution: level at the current heading, thrust
      // from the vertical speed error alone; the gyro-propagated attitude outlives the rest.
      const double a_z = p_.descend_gain_hz * (-p_.descend_speed_mps - n.v_W_mps.z());
      const double thrust = std::clamp(m.mass_kg * (m.gravity_mps2 + a_z), 0.3 * st.hover_thrust_n,
                                       1.5 * st.hover_thrust_n);
      const Eigen::Quaterniond q_level = dmath::QuatYaw(estimator::Yaw(n.q_WB));
      const AttitudeCommand ac = AttitudeControlQ(m, p_.gains, q_level, thrust, Eigen::Vector3d::Zero(), n.q_WB);
      const MixerOutput o = Mix(m, ac.thrust_n, RateControl(m, p_.gains, ac.omega_ref_B_radps, n.omega_B_radps));
      for (int i = 0; i < 4; ++i) {
        cmd.throttle[i] = ThrottleForSpeed(m, o.rotor_radps[i]);
        st.rotor_cmd_radps[i] = o.rotor_radps[i];
      }
      st.thrust_n = o.thrust_applied_n;
      st.torque_B_nm = o.torque_applied_B;
    } else if (mode != Motors::kOff) {
      // Armed without a usable estimate, or at idle: rotors at idle, no control authority used.
      for (int i = 0; i < 4; ++i) {
        cmd.throttle[i] = ThrottleForSpeed(m, m.rotor_idle_radps);
        st.rotor_cmd_radps[i] = m.rotor_idle_radps;
      }
      st.thrust_n = 4 * m.k_thrust * m.rotor_idle_radps * m.rotor_idle_radps;
    } else {
      cmd.throttle = {0, 0, 0, 0};
    }
    motors_.Commit(ctx);
    if (ctx.tick % 5 == 0) status_.Write(st, ctx);
  }

 private:
  AttitudeModuleParams p_;
  Input<AttitudeTarget> target_;
  Input<estimator::NavState> nav_;
  Input<ControlMode> mode_;
  Input<autonomy::FailureReport> failure_;
  Output<io::MotorCommand> motors_;
  Output<ControlStatus> status_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"control.position", "stack: position PID with reference model → commanded acceleration (200 Hz)",
          &Make<PositionModule>});
  r->Add({"control.attitude",
          "stack: tilt-prioritised attitude, body-rate control, mixer and motor map (1 kHz)",
          &Make<AttitudeModule>});
}

}  // namespace roost::control
