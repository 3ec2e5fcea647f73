// Adapters of the autonomy engine's monitors and master: autonomy.health and autonomy.master
// (20 Hz, in that order, before the pilots) and autonomy.failure (1 kHz). The master talks to
// the pilots only through AutopilotRequest and AutopilotStatus; the pilots and the modules around
// them are in pilot_modules.cc.
#include "modules/autonomy/autonomy_modules.h"

#include <cmath>


#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/failure_detector.h"
#include "modules/autonomy/core/health.h"
#include "modules/autonomy/core/master.h"
#include "modules/autonomy/msgs.h"
#include "modules/autonomy/reflection.h"
#include "modules/control/msgs.h"
#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "modules/math/core/geodesy.h"
#include "modules/mission/mission_file.h"
#include "modules/trajectory/msgs.h"
#include "modules/trajectory/reflection.h"
#include "modules/vision/msgs.h"
#include "runtime/config_error.h"

namespace roost::autonomy {
namespace {

// ---- autonomy.health ---------------------------------------------------------------------------

struct SensorPolicyParams {
  double timeout_s = 1.0;
  std::string policy = "continue";
  static constexpr std::string_view kTypeName = "roost.autonomy.SensorPolicyParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "timeout_s", s.timeout_s, {.unit = "s", .min = 0.002, .max = 3600});
    v(2, "policy", s.policy, {.doc = "failure (emergency landing) | land | hold | continue"});
  }
  std::string Validate() const {
    if (policy != "failure" && policy != "land" && policy != "hold" && policy != "continue") {
      return "policy: '" + policy + "' is not one of failure, land, hold, continue";
    }
    return "";
  }
  Policy ToPolicy() const {
    if (policy == "failure") return Policy::kFailure;
    if (policy == "land") return Policy::kLand;
    if (policy == "hold") return Policy::kHold;
    return Policy::kContinue;
  }
};

struct HealthModuleParams {
  BatteryMonitorParams battery;
  double return_soc = 0.30, low_soc = 0.15, critical_soc = 0.07, takeoff_soc = 0.90;
  double preflight_min_soc = 0.5, preflight_min_cell_v = 3.7, charge_current_a = 0.3;
  double critical_cell_v = 3.2, critical_cell_s = 1.0;
  double fence_sigmas = 0.0;  // off: see core/health.h
  SensorPolicyParams imu{0.05, "failure"};
  // GPS lost in the air for 3 s: come home, where the pad's tags are the one other absolute
  // reference (the estimator's pad fix). Flying on through a long outage on drag-aided dead
  // reckoning drifted 80-150 m off the route in gusts (issue 17, campaign 1400000 runs 316,
  // 368, 939); a receiver's 1-2 s dropout is ridden out.
  SensorPolicyParams gps{3.0, "land"};
  SensorPolicyParams baro{1.0, "land"};
  SensorPolicyParams mag{1.0, "continue"};
  SensorPolicyParams power{2.0, "land"};     // blind to the battery: come home while it lasts
  SensorPolicyParams camera{1.0, "continue"};  // the landing pilot retries and falls back itself
  static constexpr std::string_view kTypeName = "roost.autonomy.HealthModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "battery", s.battery);
    v(2, "return_soc", s.return_soc, {.min = 0, .max = 1, .doc = "continuous missions return below this"});
    v(3, "low_soc", s.low_soc, {.min = 0, .max = 1, .doc = "land now (PX4 BAT_LOW_THR)"});
    v(4, "critical_soc", s.critical_soc, {.min = 0, .max = 1, .doc = "emergency landing (PX4 BAT_CRIT_THR)"});
    v(5, "takeoff_soc", s.takeoff_soc, {.min = 0, .max = 1.05, .doc = "the next sortie starts at this charge"});
    v(6, "preflight_min_soc", s.preflight_min_soc, {.min = 0, .max = 1});
    v(7, "preflight_min_cell_v", s.preflight_min_cell_v, {.unit = "V", .min = 2.5, .max = 4.3});
    v(8, "charge_current_a", s.charge_current_a, {.unit = "A", .min = 0, .max = 100});
    v(9, "imu", s.imu);
    v(10, "gps", s.gps);
    v(11, "baro", s.baro);
    v(12, "mag", s.mag);
    v(13, "power", s.power);
    v(14, "camera", s.camera);
    v(15, "critical_cell_v", s.critical_cell_v, {.unit = "V", .min = 2.5, .max = 4.2,
                                                 .doc = "sag-compensated, per cell: critical below it"});
    v(16, "critical_cell_s", s.critical_cell_s, {.unit = "s", .min = 0.05, .max = 60});
    v(17, "fence_sigmas", s.fence_sigmas, {.min = 0, .max = 100,
        .doc = "emergency landing when distance + this x horizontal sigma passes the fence; 0: off"});
  }
  std::string Validate() const {
    if (const char* e = CheckBatteryMonitorParams(battery); e[0]) return std::string("battery: ") + e;
    if (!(critical_soc < low_soc && low_soc < return_soc && return_soc < takeoff_soc)) {
      return "need critical_soc < low_soc < return_soc < takeoff_soc";
    }
    return "";
  }
  HealthParams Core() const {
    HealthParams h;
    h.battery = battery;
    h.return_soc = return_soc;
    h.low_soc = low_soc;
    h.critical_soc = critical_soc;
    h.takeoff_soc = takeoff_soc;
    h.preflight_min_soc = preflight_min_soc;
    h.preflight_min_cell_v = preflight_min_cell_v;
    h.charge_current_a = charge_current_a;
    h.critical_cell_v = critical_cell_v;
    h.critical_cell_s = critical_cell_s;
    h.fence_sigmas = fence_sigmas;
    const SensorPolicyParams* ps[kSensors] = {&imu, &gps, &baro, &mag, &power, &camera};
    for (int i = 0; i < kSensors; ++i) {
      h.timeout_s[i] = ps[i]->timeout_s;
      h.policy[i] = ps[i]->ToPolicy();
    }
    return h;
  }
};

class HealthModule final : public StatefulModule<HealthState> {
 public:
  explicit HealthModule(ModuleInit& init) : p_(init.Params<HealthModuleParams>().Core()) {
    init.Declare("imu", &imu_);
    init.Declare("gps", &gps_);
    init.Declare("baro", &baro_);
    init.Declare("mag", &mag_);
    init.Declare("power", &power_);
    init.Declare("camera", &camera_);
    init.Declare("charger", &charger_);
    init.Declare("nav", &nav_);
    init.Declare("pad", &pad_);
    init.Declare("pilot_status", &pilot_);
    init.Declare("report", &report_);
  }
  void Step(const TickContext& ctx) override {
    HealthInputs in;
    in.t_ns = ctx.t_ns;
    const AutopilotStatus& ps = pilot_.Get();
    in.airborne = ps.airborne;
    in.camera_streaming = ps.camera_on;
    in.pad_needed = ps.camera_on;
    in.home_W_m = ps.home_W_m;
    in.fence_radius_m = ps.fence_radius_m;
    in.fence_max_alt_m = ps.fence_max_alt_m;
    // A sensor that never reported has stamp 0 on an unwritten channel: judged by tick.
    auto last = [&](const auto& port) { return port.ever_written() ? port.Get().t_ns : int64_t{-1}; };
    in.last_sample_ns = {last(imu_), last(gps_), last(baro_), last(mag_), last(power_), last(camera_)};
    const io::PowerSample& pw = power_.Get();
    in.power_t_ns = power_.ever_written() ? pw.t_ns : -1;
    in.voltage_v = pw.voltage_mv * 1e-3;
    in.current_a = pw.current_ma * 1e-3;
    const estimator::NavState& n = nav_.Get();
    in.estimator_status = n.status;
    in.p_W_m = n.p_WB_m;
    in.sigma_h_m = n.sigma_p_m.head<2>().norm();
    in.pad_valid = pad_.Get().valid;
    const io::ChargerStatus& c = charger_.Get();
    in.contact = c.contact;
    in.charge_current_a = c.current_ma * 1e-3;
    in.charger_state = c.state;
    StepHealth(p_, in, &state_);
    HealthReport r;
    r.t_ns = ctx.t_ns;
    r.flags = state_.flags;
    r.timed_out = state_.timed_out;
    const BatteryEstimate& b = state_.battery;
    r.soc = b.soc;
    r.soc_voltage = b.soc_voltage;
    r.v_oc = b.v_oc;
    r.voltage_v = b.voltage_v;
    r.current_a = b.current_a;
    r.charged_ah = b.charged_ah;
    r.power_rejected = state_.power_rejected;
    r.contact = in.contact;  // passed on for the landing pilot's charge check
    r.charge_current_a = in.charge_current_a;
    report_.Write(r, ctx);
  }

 private:
  HealthParams p_;
  Input<io::ImuSample> imu_;
  Input<io::GpsFix> gps_;
  Input<io::BaroSample> baro_;
  Input<io::MagSample> mag_;
  Input<io::PowerSample> power_;
  Input<io::CameraFrame> camera_;
  Input<io::ChargerStatus> charger_;
  Input<estimator::NavState> nav_;
  Input<vision::PadEstimate> pad_;
  Input<AutopilotStatus> pilot_;
  Output<HealthReport> report_;
};

// ---- autonomy.failure --------------------------------------------------------------------------

struct FailureModuleParams {
  FailureDetectorParams d;
  static constexpr std::string_view kTypeName = "roost.autonomy.FailureModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "flip_tilt_rad", s.d.flip_tilt_rad, {.unit = "rad", .min = 1.2, .max = 3.1, .doc = "upside down beyond this"});
    v(2, "tip_tilt_rad", s.d.tip_tilt_rad, {.unit = "rad", .min = 0.5, .max = 2.0, .doc = "tipped over near the ground beyond this"});
    v(3, "near_ground_m", s.d.near_ground_m, {.unit = "m", .min = 0.1, .max = 20, .doc = "height above the landing point"});
    v(4, "persist_s", s.d.persist_s, {.unit = "s", .min = 0.005, .max = 0.09, .doc = "a tilt condition holds this long"});
    v(5, "impact_mps2", s.d.impact_mps2, {.unit = "m/s^2", .min = 20, .max = 1000});
    v(6, "impact_tilt_rad", s.d.impact_tilt_rad, {.unit = "rad", .min = 0.1, .max = 2.0});
    v(7, "impact_window_s", s.d.impact_window_s, {.unit = "s", .min = 0.01, .max = 2});
    v(8, "raw_flip_g", s.d.raw_flip_g, {.unit = "g", .min = 0.1, .max = 1, .doc = "body-z specific force below -this: upside down"});
    v(9, "rest_band_g", s.d.rest_band_g, {.unit = "g", .min = 0.05, .max = 0.5, .doc = "|f| within 1 g ± this: at rest"});
    v(10, "raw_tip_persist_s", s.d.raw_tip_persist_s, {.unit = "s", .min = 0.05, .max = 2});
    v(11, "ground_height_m", s.d.ground_height_m, {.unit = "m", .min = 0, .max = 5,
        .doc = "on the legs below this estimated height"});
    v(12, "ground_tilt_rad", s.d.ground_tilt_rad, {.unit = "rad", .min = 0.2, .max = 1.6,
        .doc = "on the legs and tilted past this: tipping over"});
    v(13, "ground_persist_s", s.d.ground_persist_s, {.unit = "s", .min = 0.01, .max = 2});
  }
  std::string Validate() const { return CheckFailureDetectorParams(d); }
};

// Runs after the estimator, before the attitude controller, so the motors stop on the tick of
// detection.
class FailureModule final : public StatefulModule<FailureDetectorState> {
 public:
  explicit FailureModule(ModuleInit& init) : p_(init.Params<FailureModuleParams>().d) {
    init.Declare("nav", &nav_);
    init.Declare("imu", &imu_);
    init.Declare("mode", &mode_);
    init.Declare("command", &command_);
    init.Declare("report", &report_);
  }
  void Step(const TickContext& ctx) override {
    FailureInputs in;
    in.t_ns = ctx.t_ns;
    // The kill switch acts here, at 1 kHz, ahead of the mixer: not through the master's 20 Hz.
    const io::Command& c = command_.Get();
    if (command_.ever_written() && c.counter != state_.kill_counter &&
        static_cast<io::CommandKind>(c.kind) == io::CommandKind::kKill) {
      state_.kill_counter = c.counter;
      if (c.authenticated) {
        in.kill = true;
      } else {
        ++state_.kills_refused;  // never obeyed; the master counts it rejected as well
      }
    }
    in.armed = mode_.Get().motors != control::Motors::kOff;
    const estimator::NavState& n = nav_.Get();
    in.attitude_valid = n.status >= 2 && n.status <= 3;
    in.q_WB = n.q_WB;
    in.height_m = n.p_WB_m.z();
    const io::ImuSample& imu = imu_.Get();
    // IMU axes as body axes: the mount's few degrees do not matter at these thresholds.
    in.f_B_mps2 = {imu.accel_counts[0] * imu.accel_scale, imu.accel_counts[1] * imu.accel_scale,
                   imu.accel_counts[2] * imu.accel_scale};
    StepFailureDetector(p_, in, &state_);
    FailureReport& r = report_.Mutable();
    r.t_ns = ctx.t_ns;
    r.reason = state_.reason;
    r.detected_t_ns = state_.detected_t_ns;
    r.tilt_rad = state_.tilt_rad;
    r.peak_force_mps2 = state_.peak_force_mps2;
    r.detections = state_.detections;
    r.kills_refused = state_.kills_refused;
    report_.Commit(ctx);
  }

 private:
  FailureDetectorParams p_;
  Input<estimator::NavState> nav_;
  Input<io::ImuSample> imu_;
  Input<control::ControlMode> mode_;
  Input<io::Command> command_;
  Output<FailureReport> report_;
};

// ---- autonomy.master ---------------------------------------------------------------------------

struct MasterParams {
  int32_t sorties = 0;      // 0: no limit
  double campaign_s = 0;    // 0: no limit; after it no new sortie starts
  // A take-off refused on the ground because the estimator did not initialise (GPS lost on the
  // pad) goes back to the pad and tries again, this many times in a row, before an alert.
  int32_t takeoff_deferrals = 30;
  FlightWindow window;      // daily take-off window; default always open
  static constexpr std::string_view kTypeName = "roost.autonomy.MasterParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "sorties", s.sorties, {.min = 0, .max = 1000000, .doc = "campaign length in sorties; 0 = no limit"});
    v(2, "campaign_s", s.campaign_s, {.unit = "s", .min = 0, .max = 1e8,
                                       .doc = "campaign length in time (no take-off after it); 0 = no limit"});
    v(3, "takeoff_deferrals", s.takeoff_deferrals, {.min = 0, .max = 100000,
        .doc = "take-offs refused for an uninitialised estimator retried in a row before an alert"});
    v(4, "window_start_h", s.window.start_h, {.unit = "h", .min = 0, .max = 24,
        .doc = "daily flight window: first hour of take-offs, local time (start = end: always open)"});
    v(5, "window_end_h", s.window.end_h, {.unit = "h", .min = 0, .max = 24,
        .doc = "daily flight window: no take-off from this hour on; a sortie in the air finishes"});
    v(6, "time_of_day_at_start_h", s.window.time_of_day_at_start_h, {.unit = "h", .min = 0, .max = 24,
        .doc = "local time at t = 0"});
  }
};

struct MasterModuleState {
  AutonomyStatus status;
  AutopilotRequest request;
  uint64_t command_counter = 0;
  int64_t charging_since_ns = -1;
  int32_t takeoff_deferrals = 0;  // in a row, since the last take-off that flew
  static constexpr std::string_view kTypeName = "roost.autonomy.MasterModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "status", s.status);
    v(2, "request", s.request);
    v(3, "command_counter", s.command_counter);
    v(4, "charging_since_ns", s.charging_since_ns, {.unit = "ns"});
    v(5, "takeoff_deferrals", s.takeoff_deferrals);
  }
};

class MasterModule final : public StatefulModule<MasterModuleState> {
 public:
  explicit MasterModule(ModuleInit& init) : p_(init.Params<MasterParams>()) {
    init.Declare("health", &health_);
    init.Declare("command", &command_);
    init.Declare("pilot_status", &pilot_);
    init.Declare("failure", &failure_);
    init.Declare("request", &request_);
    init.Declare("status", &status_);
  }
  void Step(const TickContext& ctx) override {
    AutonomyStatus& st = state_.status;
    const MasterState s = static_cast<MasterState>(st.state);
    EventSet ev = 0;
    if (s == MasterState::kBoot) ev |= Bit(MasterEvent::kBooted);
    if (failure_.Get().reason != 0) ev |= Bit(MasterEvent::kCrashDetected);
    const uint32_t f = health_.Get().flags;
    const AutopilotStatus& ps = pilot_.Get();
    const bool airborne = ps.airborne;
    if (f & kBatteryCritical) ev |= Bit(MasterEvent::kBatteryCritical);
    if (f & kBatteryLow) ev |= Bit(MasterEvent::kBatteryLow);
    if (f & kBatteryReturn) ev |= Bit(MasterEvent::kBatteryReturn);
    if (airborne && (f & kEstimatorFailed)) ev |= Bit(MasterEvent::kEstimatorFailed);
    if (f & (kPolicyFailure | kPositionUncertain)) ev |= Bit(MasterEvent::kPolicyFailure);
    if (f & kPolicyLand) ev |= Bit(MasterEvent::kPolicyLand);
    if (f & kPolicyHold) ev |= Bit(MasterEvent::kPolicyHold);
    if (s == MasterState::kHold && !(f & kPolicyHold)) ev |= Bit(MasterEvent::kPolicyClear);
    if (f & kGeofence) ev |= Bit(MasterEvent::kGeofence);
    // Outside the flight window a full battery waits on the charger (overnight).
    const bool window_open = FlightWindowOpen(p_.window, ctx.t_ns);
    if ((f & kChargeReached) && window_open) ev |= Bit(MasterEvent::kChargeReached);
    st.window_closed = !window_open;
    if ((p_.sorties > 0 && st.sorties_done >= p_.sorties) ||
        (p_.campaign_s > 0 && static_cast<double>(ctx.t_ns) * 1e-9 >= p_.campaign_s)) {
      ev |= Bit(MasterEvent::kCampaignComplete);
    }
    const io::Command& c = command_.Get();
    if (command_.ever_written() && c.counter != state_.command_counter) {
      state_.command_counter = c.counter;
      if (!c.authenticated) {
        ++st.commands_rejected;  // the link layer marks what it could not verify; never obeyed
      } else {
        ++st.commands;
        switch (static_cast<io::CommandKind>(c.kind)) {
          case io::CommandKind::kForceTakeoff: ev |= Bit(MasterEvent::kCmdForceTakeoff); break;
          case io::CommandKind::kForceLand: ev |= Bit(MasterEvent::kCmdForceLand); break;
          case io::CommandKind::kReturnToHome: ev |= Bit(MasterEvent::kCmdReturnToHome); break;
          case io::CommandKind::kEmergencyLand: ev |= Bit(MasterEvent::kCmdEmergencyLand); break;
          case io::CommandKind::kEndMission: ev |= Bit(MasterEvent::kCmdMissionEnd); break;
          case io::CommandKind::kNewMission: break;  // the pilots validate it and apply it between sorties
          case io::CommandKind::kKill: break;        // the failure detector stops the motors (1 kHz)
          default: ++st.commands_rejected; break;
        }
      }
    }
    const Pilot awake = static_cast<Pilot>(state_.request.pilot);
    if (awake != Pilot::kNone && ps.seq == state_.request.seq && ps.pilot == state_.request.pilot) {
      const auto result = static_cast<PilotResult>(ps.result);
      if (result == PilotResult::kDone) {
        if (awake == Pilot::kTakeoff) ev |= Bit(MasterEvent::kTakeoffDone);
        if (awake == Pilot::kMission) ev |= Bit(MasterEvent::kMissionDone);
        if (awake == Pilot::kLanding) ev |= Bit(MasterEvent::kLandingDone);
        if (awake == Pilot::kEmergency) ev |= Bit(MasterEvent::kEmergencyDone);
      } else if (result == PilotResult::kFailed) {
        if (awake == Pilot::kTakeoff) {
          const bool retry = !airborne && ps.reason == static_cast<int32_t>(Reason::kEstimatorInitTimeout) &&
                             state_.takeoff_deferrals < p_.takeoff_deferrals;
          ev |= Bit(airborne ? MasterEvent::kTakeoffAborted
                             : retry ? MasterEvent::kTakeoffDeferred : MasterEvent::kTakeoffFailed);
        }
        if (awake == Pilot::kMission) ev |= Bit(MasterEvent::kMissionFailed);
        if (awake == Pilot::kLanding) ev |= Bit(MasterEvent::kLandingFailed);
      }
      if (st.takeoff_t_ns < 0 && airborne) st.takeoff_t_ns = ctx.t_ns;
    }
    MasterState to;
    MasterEvent cause;
    if (MasterStep(s, ev, &to, &cause)) Enter(s, to, cause, ps, ctx);
    st.t_ns = ctx.t_ns;
    st.flight_time_s = st.takeoff_t_ns >= 0 && airborne ? static_cast<double>(ctx.t_ns - st.takeoff_t_ns) * 1e-9 : 0.0;
    state_.request.t_ns = ctx.t_ns;
    state_.request.sortie = st.sortie;
    request_.Write(state_.request, ctx);
    status_.Write(st, ctx);
  }

 private:
  void Enter(MasterState from, MasterState to, MasterEvent cause, const AutopilotStatus& ps, const TickContext& ctx) {
    AutonomyStatus& st = state_.status;
    if (from == MasterState::kCharging || from == MasterState::kPaused || from == MasterState::kAlert) {
      if (state_.charging_since_ns >= 0) st.last_charge_s = static_cast<double>(ctx.t_ns - state_.charging_since_ns) * 1e-9;
      // A charge cycle is a stay that began with a landing (not a deferred take-off's return).
      if (cause == MasterEvent::kChargeReached && st.sorties_done > 0 &&
          st.last_event == static_cast<int32_t>(MasterEvent::kLandingDone)) {
        ++st.charge_cycles;
      }
    }
    if (cause == MasterEvent::kTakeoffDeferred) ++state_.takeoff_deferrals;
    if (cause == MasterEvent::kTakeoffDone) state_.takeoff_deferrals = 0;
    if (to == MasterState::kTakeoff) {
      // The retry of a deferred take-off is the same sortie (last_event entered the state we leave).
      if (st.last_event != static_cast<int32_t>(MasterEvent::kTakeoffDeferred)) ++st.sortie;
      st.takeoff_t_ns = -1;
    }
    if (cause == MasterEvent::kLandingDone || cause == MasterEvent::kEmergencyDone) {
      if (cause == MasterEvent::kLandingDone) ++st.sorties_done;
      if (st.takeoff_t_ns >= 0) st.last_flight_s = static_cast<double>(ctx.t_ns - st.takeoff_t_ns) * 1e-9;
    }
    if (to == MasterState::kCharging || to == MasterState::kPaused || to == MasterState::kAlert) {
      state_.charging_since_ns = ctx.t_ns;
    }
    if (to == MasterState::kAlert) {
      st.alert_reason = cause == MasterEvent::kCrashDetected ? static_cast<int32_t>(Reason::kCrashDetected) : ps.reason;
      st.failure_reason = cause == MasterEvent::kCrashDetected ? failure_.Get().reason : 0;
    }
    st.state = static_cast<int32_t>(to);
    st.state_since_ns = ctx.t_ns;
    st.last_event = static_cast<int32_t>(cause);
    st.last_event_t_ns = ctx.t_ns;
    ++st.transitions;
    // Only a change of pilot wakes one: mission ↔ hold keep the mission pilot running, and a
    // landing stays the same landing when its ending changes (pause, final).
    const Pilot next = PilotFor(to);
    if (static_cast<int32_t>(next) != state_.request.pilot) {
      ++state_.request.seq;
      state_.request.pilot = static_cast<int32_t>(next);
    }
    state_.request.hold = to == MasterState::kHold;
  }

  MasterParams p_;
  Input<HealthReport> health_;
  Input<io::Command> command_;
  Input<AutopilotStatus> pilot_;
  Input<FailureReport> failure_;
  Output<AutopilotRequest> request_;
  Output<AutonomyStatus> status_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"autonomy.health", "stack: health monitor - battery state of charge, sensor timeouts and policies, geofence, charging (20 Hz)",
          &Make<HealthModule>});
  r->Add({"autonomy.failure", "stack: failure detector - flip, tip-over near the ground, impact; cuts the motors (1 kHz)",
          &Make<FailureModule>});
  r->Add({"autonomy.master", "stack: master state machine - event-driven transitions, wakes the autopilots (20 Hz)",
          &Make<MasterModule>});
  RegisterPilotModules(r);
}

}  // namespace roost::autonomy
