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
#include "modules/math/core/dmath.h"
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

// Collective thrust of the four rotors at idle and at full speed (f = k ω²).
double IdleThrust(const VehicleModel& m) { return 4 * m.k_thrust * m.rotor_idle_radps * m.rotor_idle_radps; }
double MaxThrust(const VehicleModel& m) { return 4 * m.k_thrust * m.rotor_max_radps * m.rotor_max_radps; }

// Body rates, mixer and motor map: an attitude command to the four throttles, and the status.
void Drive(const VehicleModel& m, const AttitudeGains& g, const AttitudeCommand& ac, const Eigen::Vector3d& omega_B,
           io::MotorCommand* cmd, ControlStatus* st) {
  const MixerOutput o = Mix(m, ac.thrust_n, RateControl(m, g, ac.omega_ref_B_radps, omega_B));
  for (int i = 0; i < 4; ++i) {
    cmd->throttle[i] = ThrottleForSpeed(m, o.rotor_radps[i]);
    st->rotor_cmd_radps[i] = o.rotor_radps[i];
  }
  st->thrust_n = o.thrust_applied_n;
  st->torque_B_nm = o.torque_applied_B;
  st->saturated_rp = o.saturated_rp;
  st->saturated_yaw = o.saturated_yaw;
  st->saturated_thrust = o.saturated_thrust;
}

// Armed, no control authority used: every rotor at idle.
void Idle(const VehicleModel& m, io::MotorCommand* cmd, ControlStatus* st) {
  for (int i = 0; i < 4; ++i) {
    cmd->throttle[i] = ThrottleForSpeed(m, m.rotor_idle_radps);
    st->rotor_cmd_radps[i] = m.rotor_idle_radps;
  }
  st->thrust_n = IdleThrust(m);
}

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
      Drive(m, p_.gains, ac, n.omega_B_radps, &cmd, &st);
      st.target_stale = stale;
    } else if (mode == Motors::kDescend && n.status != 0 && n.q_WB.coeffs().allFinite() &&
               n.v_W_mps.allFinite()) {
      // Emergency descent without a position solution: level at the current heading, thrust
      // from the vertical speed error alone; the gyro-propagated attitude outlives the rest.
      const double thrust = DescendThrust(m, st.hover_thrust_n, p_.descend_speed_mps, p_.descend_gain_hz, n.v_W_mps.z());
      const Eigen::Quaterniond q_level = dmath::QuatYaw(estimator::Yaw(n.q_WB));
      const AttitudeCommand ac = AttitudeControlQ(m, p_.gains, q_level, thrust, Eigen::Vector3d::Zero(), n.q_WB);
      Drive(m, p_.gains, ac, n.omega_B_radps, &cmd, &st);
    } else if (mode != Motors::kOff) {
      // Armed without a usable estimate, or at idle: rotors at idle, no control authority used.
      Idle(m, &cmd, &st);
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

// ---- control.offboard ---------------------------------------------------------------------------

struct OffboardModuleParams {
  VehicleModel vehicle;
  AttitudeGains gains;
  int64_t target_timeout_ns = 50'000'000;
  double descend_speed_mps = 0.5;
  double descend_gain_hz = 2.0;
  int32_t send_every_ticks = 5;  // 200 Hz: each position-loop target, once
  static constexpr std::string_view kTypeName = "roost.control.OffboardModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "vehicle", s.vehicle);
    v(2, "gains", s.gains);
    v(3, "target_timeout_ns", s.target_timeout_ns, {.unit = "ns", .min = 5e6, .max = 1e9});
    v(4, "descend_speed_mps", s.descend_speed_mps, {.unit = "m/s", .min = 0.1, .max = 3});
    v(5, "descend_gain_hz", s.descend_gain_hz, {.unit = "1/s", .min = 0.1, .max = 20});
    v(6, "send_every_ticks", s.send_every_ticks, {.unit = "ticks", .min = 1, .max = 100});
  }
};

struct OffboardModuleState {
  int64_t stale_ticks = 0;
  bool sent_armed = false, sent_force = false;
  static constexpr std::string_view kTypeName = "roost.control.OffboardModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "stale_ticks", s.stale_ticks);
    v(2, "sent_armed", s.sent_armed);
    v(3, "sent_force", s.sent_force);
  }
};

// The companion role's end of the attitude loop: what control.attitude decides per mode, sent
// as an attitude and thrust setpoint to a flight controller that closes the loop itself.
class OffboardModule final : public StatefulModule<OffboardModuleState> {
 public:
  explicit OffboardModule(ModuleInit& init) : p_(init.Params<OffboardModuleParams>()) {
    init.Declare("target", &target_);
    init.Declare("nav", &nav_);
    init.Declare("mode", &mode_);
    init.Declare("failure", &failure_);
    init.Declare("fc", &fc_);
    init.Declare("setpoint", &setpoint_);
    init.Declare("status", &status_);
  }
  void Step(const TickContext& ctx) override {
    const VehicleModel& m = p_.vehicle;
    const bool cut = failure_.Get().reason != 0;
    const Motors mode = cut ? Motors::kOff : mode_.Get().motors;
    const estimator::NavState& n = nav_.Get();
    const bool flying = mode == Motors::kFly && NavUsable(n);
    const AttitudeTarget& t = target_.Get();
    const bool stale = flying && (!t.active || ctx.t_ns - t.t_ns > p_.target_timeout_ns);
    if (stale) ++state_.stale_ticks;
    // Every position-loop target once, and at once whatever changes the arming; the setpoint is
    // made only on the ticks it is sent.
    io::AttitudeSetpoint sp;
    sp.armed = mode != Motors::kOff;
    sp.force = cut;
    const bool arming_changed = sp.armed != state_.sent_armed || sp.force != state_.sent_force;
    if (arming_changed || ctx.tick % p_.send_every_ticks == 0) {
      sp.t_ns = ctx.t_ns;
      if (flying) {
        const AttitudeCommand ac =
            AttitudeControl(m, p_.gains, stale ? Eigen::Vector3d::Zero() : t.a_cmd_W_mps2,
                            stale ? estimator::Yaw(n.q_WB) : t.yaw_rad, Eigen::Vector3d::Zero(), n.q_WB);
        sp.q_WB = ac.q_des_WB;
        sp.thrust = ac.thrust_n / MaxThrust(m);
        if (!stale) sp.omega_ff_B_radps = t.omega_ff_B_radps;
      } else if (mode == Motors::kDescend && n.status != 0 && n.q_WB.coeffs().allFinite() && n.v_W_mps.allFinite()) {
        sp.q_WB = dmath::QuatYaw(estimator::Yaw(n.q_WB));
        sp.thrust =
            DescendThrust(m, m.mass_kg * m.gravity_mps2, p_.descend_speed_mps, p_.descend_gain_hz, n.v_W_mps.z()) /
            MaxThrust(m);
      } else if (n.q_WB.coeffs().allFinite()) {
        sp.q_WB = dmath::QuatYaw(estimator::Yaw(n.q_WB));  // idle or off: level, thrust 0
      }
      state_.sent_armed = sp.armed;
      state_.sent_force = sp.force;
      setpoint_.Write(sp, ctx);
    }
    if (ctx.tick % 5 == 0) {
      // For the rotor monitor: the controller's rotors from what it reports (ATTITUDE_TARGET's
      // thrust and HEARTBEAT's armed flag): its mixer's per-rotor split is not on the link, so
      // every rotor is given the collective's share. At idle, the spin-up check's case, exact.
      const io::FcStatus& fc = fc_.Get();
      ControlStatus st;
      st.t_ns = ctx.t_ns;
      st.motors = mode;
      st.hover_thrust_n = m.mass_kg * m.gravity_mps2;
      st.target_stale = stale;
      if (fc.armed) {
        st.thrust_n = std::max(fc.thrust * MaxThrust(m), IdleThrust(m));
        const double w = std::sqrt(st.thrust_n / (4 * m.k_thrust));
        st.rotor_cmd_radps = {w, w, w, w};
      }
      status_.Write(st, ctx);
    }
  }

 private:
  OffboardModuleParams p_;
  Input<AttitudeTarget> target_;
  Input<estimator::NavState> nav_;
  Input<ControlMode> mode_;
  Input<autonomy::FailureReport> failure_;
  Input<io::FcStatus> fc_;
  Output<io::AttitudeSetpoint> setpoint_;
  Output<ControlStatus> status_;
};

// ---- control.fc_attitude ------------------------------------------------------------------------

struct FcAttitudeModuleParams {
  VehicleModel vehicle;
  AttitudeGains gains;
  OffboardLossParams loss;
  double descend_speed_mps = 0.5;
  double descend_gain_hz = 2.0;
  double hover_tau_s = 3.0;         // the hover-thrust estimate's time constant
  double brake_gain_hz = 1.0;       // failsafe landing: horizontal deceleration per m/s of velocity
  double brake_max_tilt_rad = 0.3;
  int32_t status_every_ticks = 20;  // 50 Hz, PX4's ATTITUDE_TARGET stream rate
  // The heading it rests at when it starts (the pad's): its estimator's first yaw where the
  // magnetometer is disturbed, as on a charging pad (the stack's estimator gets the same hint
  // from its mission). NaN: none, the magnetometer's or nothing.
  double rest_yaw_hint_rad = 0.0;
  // Where its IMU rests when it starts (the pad, 0.1187 m up on the legs): its estimator's first
  // position, so that the pad's magnetic exclusion zone is where the pad is (from GPS alone
  // the start was metres off, the pad's field was taken for the earth's just above it, and the
  // heading reset 135° at take-off: 5 m/s wind, seed 201). Later restarts take the estimate's
  // own position and heading. NaN: none.
  Eigen::Vector3d rest_position_hint_W_m{0.0, 0.0, 0.1187};
  // Disarmed this long, its estimator starts again (0: never). A filter left at rest for minutes
  // lost its covariance's definiteness at the next take-off (a roll variance of −2e-7 after a
  // 5 min charge, seed 7, nominal airframe: its failure left the rotors at idle 5 m up). The
  // stack's own estimator never rests running: it stands by on the pad and starts at take-off.
  double rest_reinit_s = 60.0;
  bool restart_at_disarm = true;  // its estimator starts again at each disarm
  static constexpr std::string_view kTypeName = "roost.control.FcAttitudeModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "vehicle", s.vehicle);
    v(2, "gains", s.gains);
    v(3, "loss", s.loss);
    v(4, "descend_speed_mps", s.descend_speed_mps, {.unit = "m/s", .min = 0.1, .max = 3});
    v(5, "descend_gain_hz", s.descend_gain_hz, {.unit = "1/s", .min = 0.1, .max = 20});
    v(6, "status_every_ticks", s.status_every_ticks, {.unit = "ticks", .min = 1, .max = 1000});
    v(7, "rest_yaw_hint_rad", s.rest_yaw_hint_rad, {.unit = "rad", .doc = "site ENU, from east; NaN: none"});
    v(8, "rest_reinit_s", s.rest_reinit_s, {.unit = "s", .min = 0, .max = 86400, .doc = "disarmed this long: its estimator restarts (0: never)"});
    v(9, "brake_gain_hz", s.brake_gain_hz, {.unit = "1/s", .min = 0, .max = 10, .doc = "failsafe landing: (m/s²)/(m/s) braking"});
    v(10, "brake_max_tilt_rad", s.brake_max_tilt_rad, {.unit = "rad", .min = 0, .max = 0.8});
    v(11, "hover_tau_s", s.hover_tau_s, {.unit = "s", .min = 0.1, .max = 100, .doc = "hover-thrust estimate from flight on setpoints"});
    v(12, "restart_at_disarm", s.restart_at_disarm, {.doc = "its estimator starts again at each disarm"});
    v(13, "rest_position_hint_W_m", s.rest_position_hint_W_m, {.unit = "m", .doc = "IMU at rest when it starts, site ENU; NaN: none"});
  }
};

struct FcAttitudeModuleState {
  OffboardLossState loss;
  bool armed = false;
  bool on_ground = true;
  double hover_thrust_n = 0.0;  // the model's m g at construction, then learnt in flight
  int32_t failsafes = 0;  // landings on the controller's own
  int32_t estimator_inits = 0;
  int64_t arm_refused_ticks = 0;  // the companion asked to arm, its estimate not ready
  int64_t disarmed_since_ns = 0;    // or since its estimator last restarted at rest
  static constexpr std::string_view kTypeName = "roost.control.FcAttitudeModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "loss", s.loss);
    v(2, "armed", s.armed);
    v(3, "failsafes", s.failsafes);
    v(4, "on_ground", s.on_ground);
    v(5, "estimator_inits", s.estimator_inits);
    v(6, "arm_refused_ticks", s.arm_refused_ticks);
    v(7, "disarmed_since_ns", s.disarmed_since_ns, {.unit = "ns"});
    v(8, "hover_thrust_n", s.hover_thrust_n, {.unit = "N"});
  }
};

// A flight controller's attitude loop on its companion's setpoints (SET_ATTITUDE_TARGET): the
// same attitude, rate and mixer code as control.attitude, on the controller's own estimate,
// with the offboard-loss failsafe. The companion role's emulated controller (world side).
class FcAttitudeModule final : public StatefulModule<FcAttitudeModuleState> {
 public:
  explicit FcAttitudeModule(ModuleInit& init) : p_(init.Params<FcAttitudeModuleParams>()) {
    init.Declare("setpoint", &setpoint_);
    init.Declare("nav", &nav_);
    init.Declare("motors", &motors_);
    init.Declare("status", &status_);
    init.Declare("control", &control_);
    init.Declare("estimator_command", &estimator_command_);
    state_.hover_thrust_n = p_.vehicle.mass_kg * p_.vehicle.gravity_mps2;  // the model's, until flown
  }
  void Step(const TickContext& ctx) override {
    const VehicleModel& m = p_.vehicle;
    const io::AttitudeSetpoint& sp = setpoint_.Get();
    const estimator::NavState& n = nav_.Get();
    const double thrust_n = sp.thrust * MaxThrust(m);
    const bool idle = !(thrust_n > IdleThrust(m));
    // Its estimate ok or degraded (initialising has no attitude yet): arming waits for it, as a
    // flight controller's pre-arm check does; once flying, losing it leaves the rotors at idle.
    const bool attitude_ok = NavUsable(n) && n.q_WB.coeffs().allFinite() && n.omega_B_radps.allFinite();
    const OffboardFailsafe before = state_.loss.failsafe;
    const OffboardFailsafe fs = SuperviseOffboard(p_.loss, sp.armed, idle, ctx.t_ns - sp.t_ns,
                                                  attitude_ok ? n.v_W_mps.z() : 0.0, ctx.t_ns, &state_.loss);
    if (fs == OffboardFailsafe::kLanding && before != OffboardFailsafe::kLanding) ++state_.failsafes;
    const bool armed = sp.armed && fs != OffboardFailsafe::kLanded && (state_.armed || attitude_ok);
    if (sp.armed && !armed && !state_.armed && fs == OffboardFailsafe::kNone) ++state_.arm_refused_ticks;
    const bool changed = armed != state_.armed || fs != before;
    const bool was_armed = state_.armed;
    state_.armed = armed;
    io::MotorCommand& cmd = motors_.Mutable();
    cmd.t_ns = ctx.t_ns;
    ControlStatus st;
    st.t_ns = ctx.t_ns;
    st.motors = !armed ? Motors::kOff : fs == OffboardFailsafe::kLanding ? Motors::kDescend
                : idle                                                 ? Motors::kIdle
                                                                       : Motors::kFly;
    st.hover_thrust_n = m.mass_kg * m.gravity_mps2;
    if (!armed) {
      cmd.throttle = {0, 0, 0, 0};
    } else if (fs == OffboardFailsafe::kLanding && attitude_ok && n.v_W_mps.allFinite()) {
      // Down at the sink rate, braking to a stop over the ground on its own estimate's velocity
      // (PX4's land mode holds position; without braking it came down 16 m on from where its
      // companion went silent), the tilt bounded.
      const double t = DescendThrust(m, state_.hover_thrust_n, p_.descend_speed_mps, p_.descend_gain_hz, n.v_W_mps.z());
      Eigen::Vector3d a_cmd(-p_.brake_gain_hz * n.v_W_mps.x(), -p_.brake_gain_hz * n.v_W_mps.y(),
                            t / m.mass_kg - m.gravity_mps2);
      const double a_xy_max = dmath::Tan(p_.brake_max_tilt_rad) * (m.gravity_mps2 + a_cmd.z());
      if (a_cmd.head<2>().norm() > a_xy_max) a_cmd.head<2>() *= a_xy_max / a_cmd.head<2>().norm();
      Drive(m, p_.gains,
            AttitudeControl(m, p_.gains, a_cmd, estimator::Yaw(n.q_WB), Eigen::Vector3d::Zero(), n.q_WB),
            n.omega_B_radps, &cmd, &st);
    } else if (idle || !attitude_ok || !sp.q_WB.coeffs().allFinite() || !std::isfinite(thrust_n)) {
      Idle(m, &cmd, &st);
    } else {
      Drive(m, p_.gains,
            AttitudeControlQ(m, p_.gains, sp.q_WB.normalized(), thrust_n, sp.omega_ff_B_radps, n.q_WB),
            n.omega_B_radps, &cmd, &st);
      // The thrust that holds it up, learnt from its companion's flying (PX4's hover-thrust
      // estimate): the descent of a failsafe on the model's m g alone sank at 0.9 m/s, not 0.5,
      // on a drawn airframe whose true thrust per rotor speed differs from the model's.
      const double up = st.thrust_n * (n.q_WB * Eigen::Vector3d::UnitZ()).z();
      if (std::isfinite(up)) state_.hover_thrust_n += (up - state_.hover_thrust_n) * (1e-3 / p_.hover_tau_s);
    }
    motors_.Commit(ctx);
    if (ctx.tick % 5 == 0) control_.Write(st, ctx);
    // Its land detector, for its estimator: disarmed or at idle, the vehicle is on its legs. The
    // estimator starts on the first order (it waits for rest itself), again at each disarm (a
    // fresh filter for each flight, as the stack's estimator gets at each take-off), and again
    // if it failed on the ground. A filter left running across sorties failed in flight: its
    // covariance lost definiteness (a pitch variance of −7e-8 after three sorties and two
    // charges, seed 8, nominal airframe) and the rotors fell to idle at 5 m.
    const bool on_ground = st.motors == Motors::kOff || st.motors == Motors::kIdle;
    if (armed || was_armed) state_.disarmed_since_ns = ctx.t_ns;
    const bool rested = !armed && p_.rest_reinit_s > 0 && ctx.t_ns - state_.disarmed_since_ns >= p_.rest_reinit_s * 1e9;
    if (rested) state_.disarmed_since_ns = ctx.t_ns;
    const bool restart = state_.estimator_inits == 0 || (on_ground && n.status == 4) ||
                         (p_.restart_at_disarm && was_armed && !armed) || rested;
    if (on_ground != state_.on_ground || restart) {
      state_.on_ground = on_ground;
      if (restart) ++state_.estimator_inits;
      estimator::EstimatorCommand c;
      c.t_ns = ctx.t_ns;
      c.init_counter = state_.estimator_inits;
      if (NavUsable(n) && n.p_WB_m.allFinite() && n.q_WB.coeffs().allFinite()) {
        // A restart at rest after flying: it goes on from where and how it stands.
        c.yaw_hint_valid = c.position_hint_valid = true;
        c.yaw_hint_rad = estimator::Yaw(n.q_WB);
        c.p_hint_W_m = n.p_WB_m;
      } else {
        c.yaw_hint_valid = std::isfinite(p_.rest_yaw_hint_rad);
        c.yaw_hint_rad = c.yaw_hint_valid ? p_.rest_yaw_hint_rad : 0.0;
        c.position_hint_valid = p_.rest_position_hint_W_m.allFinite();
        if (c.position_hint_valid) c.p_hint_W_m = p_.rest_position_hint_W_m;
      }
      c.on_ground = on_ground;
      estimator_command_.Write(c, ctx);
    }
    if (changed || ctx.tick % p_.status_every_ticks == 0) {
      io::FcStatus& s = status_.Mutable();
      s.t_ns = ctx.t_ns;
      s.armed = armed;
      s.failsafe = static_cast<int32_t>(fs);
      s.thrust = st.thrust_n / MaxThrust(m);
      s.q_target_WB = sp.q_WB;
      status_.Commit(ctx);
    }
  }

 private:
  FcAttitudeModuleParams p_;
  Input<io::AttitudeSetpoint> setpoint_;
  Input<estimator::NavState> nav_;
  Output<io::MotorCommand> motors_;
  Output<io::FcStatus> status_;
  Output<ControlStatus> control_;
  Output<estimator::EstimatorCommand> estimator_command_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"control.position", "stack: position PID with reference model → commanded acceleration (200 Hz)",
          &Make<PositionModule>});
  r->Add({"control.attitude",
          "stack: tilt-prioritised attitude, body-rate control, mixer and motor map (1 kHz)",
          &Make<AttitudeModule>});
  r->Add({"control.offboard",
          "stack, companion role: the attitude and thrust setpoint (and arming) for a flight controller that closes the "
          "attitude loop (200 Hz over MAVLink)",
          &Make<OffboardModule>});
  r->Add({"control.fc_attitude",
          "flight controller: attitude, body-rate control and mixer on a companion's setpoints, its own estimate, the "
          "offboard-loss failsafe (the companion role's emulated controller)",
          &Make<FcAttitudeModule>});
}

}  // namespace roost::control
