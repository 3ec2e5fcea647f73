// Adapters of the autonomy engine: autonomy.health, autonomy.master and autonomy.pilots (all
// 20 Hz, in that order). The master talks to the pilots only through AutopilotRequest and
// AutopilotStatus; the pilots reach the rest of the stack through the ports the sortie
// sequencer used to own.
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
  SensorPolicyParams gps{1.0, "continue"};   // the estimator coasts and resets; landing is by vision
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
    init.Declare("report", &report_);
  }
  void Step(const TickContext& ctx) override {
    FailureInputs in;
    in.t_ns = ctx.t_ns;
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
    report_.Commit(ctx);
  }

 private:
  FailureDetectorParams p_;
  Input<estimator::NavState> nav_;
  Input<io::ImuSample> imu_;
  Input<control::ControlMode> mode_;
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

// ---- autonomy.pilots ---------------------------------------------------------------------------

struct PilotsModuleParams {
  PilotParams pilot;
  std::string mission_yaml = mission::kDefaultMissionYaml;
  std::string mission_file = "(built-in default mission)";
  double origin_lat_deg = 47.3769, origin_lon_deg = 8.5417, origin_alt_m = 408.0;
  Eigen::Vector3d pad_W_m = Eigen::Vector3d::Zero();
  double pad_yaw_rad = 0.0;
  double rest_height_m = 0.1187;  // IMU height above the pad when resting on the legs
  trajectory::Limits vehicle;
  bool use_stored_home = true;
  // On the ground with the motors off (charging, paused, alert, done) the estimator is stopped:
  // every take-off re-initialises it from rest (paper §III-A), so filtering the hours between
  // sorties only spends power and CPU on the pad.
  bool estimator_standby_landed = true;
  static constexpr std::string_view kTypeName = "roost.autonomy.PilotsModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "pilot", s.pilot);
    v(2, "mission_yaml", s.mission_yaml, {.doc = "mission file text (roost sim --mission puts it here)"});
    v(3, "mission_file", s.mission_file, {.doc = "name for messages"});
    v(4, "origin_lat_deg", s.origin_lat_deg, {.unit = "deg", .min = -90, .max = 90});
    v(5, "origin_lon_deg", s.origin_lon_deg, {.unit = "deg", .min = -180, .max = 180});
    v(6, "origin_alt_m", s.origin_alt_m, {.unit = "m", .min = -500, .max = 9000});
    v(7, "pad_W_m", s.pad_W_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(8, "pad_yaw_rad", s.pad_yaw_rad, {.unit = "rad", .min = -7, .max = 7});
    v(9, "rest_height_m", s.rest_height_m, {.unit = "m", .min = 0, .max = 2});
    v(10, "vehicle", s.vehicle);
    v(11, "use_stored_home", s.use_stored_home, {.doc = "land at the home store's take-off point when it has one"});
    v(12, "estimator_standby_landed", s.estimator_standby_landed,
      {.doc = "stop the estimator while no pilot runs (landed, motors off); take-off re-initialises it"});
  }
};

struct PilotsModuleState {
  int32_t seq = 0;          // the master request being served
  int32_t pilot = 0;
  TakeoffState takeoff;
  MissionState mission;
  LandingState landing;
  EmergencyState emergency;
  int32_t request_id = 0;   // trajectory request ids
  int32_t init_counter = 0;
  int32_t motors = 0;       // MotorMode of the last tick
  int32_t result = 0;
  int32_t captures = 0;
  int32_t invalid_before = 0;  // invalid transitions of pilots already reset
  bool home_checked = false;   // the home store's record has been looked at
  bool home_from_store = false;
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();
  double home_yaw_rad = 0;
  // Mission updates (issue 10): the flown mission's text ("" = the parameters'), a validated
  // one waiting for the next take-off, and the counters. Text in the state, so a replay from a
  // snapshot flies the mission that was active then.
  std::string mission_yaml;
  std::string pending_yaml;
  int32_t mission_generation = 0;
  uint64_t command_counter = 0;
  int32_t missions_received = 0, missions_applied = 0, missions_rejected = 0;
  bool estimator_standby = false;  // the estimator was last told to stop
  static constexpr std::string_view kTypeName = "roost.autonomy.PilotsModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "seq", s.seq);
    v(2, "pilot", s.pilot);
    v(3, "takeoff", s.takeoff);
    v(4, "mission", s.mission);
    v(5, "landing", s.landing);
    v(6, "emergency", s.emergency);
    v(7, "request_id", s.request_id);
    v(8, "init_counter", s.init_counter);
    v(9, "motors", s.motors);
    v(10, "result", s.result);
    v(11, "captures", s.captures);
    v(12, "invalid_before", s.invalid_before);
    v(13, "home_checked", s.home_checked);
    v(14, "home_from_store", s.home_from_store);
    v(15, "home_W_m", s.home_W_m, {.unit = "m"});
    v(16, "home_yaw_rad", s.home_yaw_rad, {.unit = "rad"});
    v(17, "mission_yaml", s.mission_yaml);
    v(18, "pending_yaml", s.pending_yaml);
    v(19, "mission_generation", s.mission_generation);
    v(20, "command_counter", s.command_counter);
    v(21, "missions_received", s.missions_received);
    v(22, "missions_applied", s.missions_applied);
    v(23, "missions_rejected", s.missions_rejected);
    v(24, "estimator_standby", s.estimator_standby);
  }
};

class PilotsModule final : public StatefulModule<PilotsModuleState> {
 public:
  explicit PilotsModule(ModuleInit& init)
      : p_(init.Params<PilotsModuleParams>()),
        plan_(mission::ParseMission(p_.mission_yaml, p_.mission_file,
                                    {p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m}, p_.vehicle)),
        enu_(p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m) {
    BuildRoute();
    init.Declare("request", &request_in_);
    init.Declare("command", &command_);
    init.Declare("health", &health_);
    init.Declare("nav", &nav_);
    init.Declare("trajectory_status", &traj_status_);
    init.Declare("control_status", &control_status_);
    init.Declare("rotors", &rotors_);
    init.Declare("charger", &charger_);
    init.Declare("setpoint", &setpoint_);
    init.Declare("pad", &pad_);
    init.Declare("estimator_command", &est_cmd_);
    init.Declare("trajectory_request", &traj_request_);
    init.Declare("mode", &mode_);
    init.Declare("camera_control", &camera_);
    init.Declare("payload_trigger", &payload_);
    init.Declare("stored_home", &stored_home_);
    init.Declare("home", &home_);
    init.Declare("status", &status_);
  }

  void Step(const TickContext& ctx) override {
    PilotsModuleState& s = state_;
    TakeMissionUpdate(ctx);
    SyncPlan();  // a restored snapshot may carry another mission
    if (!s.home_checked) {
      // Home: the last take-off point from the home store when it has one (a restart in the
      // middle of a campaign), else the surveyed pad of the parameters.
      s.home_checked = true;
      s.home_W_m = p_.pad_W_m;
      s.home_yaw_rad = p_.pad_yaw_rad;
      const io::HomeRecord& h = stored_home_.Get();
      if (p_.use_stored_home && h.valid) {
        enu_.Forward(h.lat_e7 * 1e-7, h.lon_e7 * 1e-7, h.alt_mm * 1e-3, &s.home_W_m.x(), &s.home_W_m.y(),
                     &s.home_W_m.z());
        s.home_yaw_rad = h.yaw_rad;
        s.home_from_store = true;
      }
    }
    route_.home_W_m = s.home_W_m;
    route_.home_yaw_rad = s.home_yaw_rad;
    const AutopilotRequest& req = request_in_.Get();
    if (req.seq != s.seq) {
      // Waking a pilot resets it; the one that ran before is aborted (it simply is not stepped,
      // and keeps its last state for the status until it is woken again).
      s.seq = req.seq;
      s.pilot = req.pilot;
      switch (static_cast<Pilot>(s.pilot)) {
        case Pilot::kNone: break;
        case Pilot::kTakeoff:
          s.invalid_before += s.takeoff.invalid_transitions;
          s.takeoff = {};
          if (!s.pending_yaml.empty()) {
            // Between sorties: a new mission is taken up when the next take-off starts.
            s.mission_yaml = std::move(s.pending_yaml);
            s.pending_yaml.clear();
            ++s.mission_generation;
            ++s.missions_applied;
            SyncPlan();
          }
          break;
        case Pilot::kMission: s.invalid_before += s.mission.invalid_transitions; s.mission = {}; break;
        case Pilot::kLanding: s.invalid_before += s.landing.invalid_transitions; s.landing = {}; break;
        case Pilot::kEmergency: s.invalid_before += s.emergency.invalid_transitions; s.emergency = {}; break;
      }
    }
    const PilotInputs in = Inputs(ctx);
    PilotOutputs out;
    PilotResult result = PilotResult::kRunning;
    const bool battery_ok = health_.Get().flags & kBatteryTakeoffOk;
    switch (static_cast<Pilot>(s.pilot)) {
      case Pilot::kNone: break;
      case Pilot::kTakeoff: result = StepTakeoff(p_.pilot, route_, in, battery_ok, &s.takeoff, &out); break;
      case Pilot::kMission: result = StepMission(p_.pilot, route_, in, req.hold, &s.mission, &out); break;
      case Pilot::kLanding: result = StepLanding(p_.pilot, route_, in, &s.landing, &out); break;
      case Pilot::kEmergency: result = StepEmergency(p_.pilot, in, &s.emergency, &out); break;
    }
    s.result = static_cast<int32_t>(result);
    if (out.new_motion || out.update_motion) WriteMotion(out, ctx);
    if (p_.estimator_standby_landed && static_cast<Pilot>(s.pilot) == Pilot::kNone && !s.estimator_standby) {
      estimator::EstimatorCommand c;
      c.t_ns = ctx.t_ns;
      c.init_counter = s.init_counter;
      c.standby = true;
      est_cmd_.Write(c, ctx);
      s.estimator_standby = true;
    }
    if (out.estimator_init) {
      s.estimator_standby = false;
      estimator::EstimatorCommand c;
      c.t_ns = ctx.t_ns;
      c.init_counter = ++s.init_counter;
      // On the pad the heading and position are known better than the sensors give them: the
      // pad is surveyed, and its metal disturbs the magnetometer.
      c.yaw_hint_valid = true;
      c.position_hint_valid = out.init_on_pad;
      c.p_hint_W_m = s.home_W_m + Eigen::Vector3d(0, 0, p_.rest_height_m);
      c.yaw_hint_rad = s.home_yaw_rad;
      est_cmd_.Write(c, ctx);
    }
    if (out.store_home) {
      // The point on the pad under the IMU, in WGS84 for the home store.
      const Eigen::Vector3d h = out.home_W_m - Eigen::Vector3d(0, 0, p_.rest_height_m);
      double lat = 0, lon = 0, alt = 0;
      enu_.Reverse(h.x(), h.y(), h.z(), &lat, &lon, &alt);
      home_.Write({ctx.t_ns, true, static_cast<int32_t>(std::llround(lat * 1e7)),
                   static_cast<int32_t>(std::llround(lon * 1e7)), static_cast<int32_t>(std::llround(alt * 1e3)),
                   static_cast<float>(p_.pad_yaw_rad)},
                  ctx);
    }
    const bool capture = out.capture && out.capture_waypoint >= 0 &&
                         out.capture_waypoint < static_cast<int32_t>(route_.capture.size()) &&
                         route_.capture[static_cast<size_t>(out.capture_waypoint)];
    if (capture) {
      // The trigger carries the metadata the onboard store keeps with the image.
      const estimator::NavState& n = nav_.Get();
      io::PayloadTrigger t;
      t.t_ns = ctx.t_ns;
      t.capture_id = static_cast<uint32_t>(++s.captures);
      t.sortie = req.sortie;
      t.waypoint = out.capture_waypoint;
      t.p_WB_m = n.p_WB_m;
      t.q_WB = n.q_WB;
      payload_.Write(t, ctx);
    }
    s.motors = static_cast<int32_t>(out.motors);
    control::Motors m = control::Motors::kOff;
    switch (out.motors) {
      case MotorMode::kOff: m = control::Motors::kOff; break;
      case MotorMode::kIdle: m = control::Motors::kIdle; break;
      case MotorMode::kFly: m = control::Motors::kFly; break;
      case MotorMode::kDescend: m = control::Motors::kDescend; break;
    }
    mode_.Write({ctx.t_ns, m}, ctx);
    camera_.Write({ctx.t_ns, out.camera_on}, ctx);
    if (ctx.tick == 0) payload_.Write({ctx.t_ns, 0}, ctx);  // capture id 0: none requested yet
    status_.Write(Status(ctx, out), ctx);
  }

 private:
  int32_t Invalid() const {
    return state_.takeoff.invalid_transitions + state_.mission.invalid_transitions +
           state_.landing.invalid_transitions + state_.emergency.invalid_transitions;
  }
  PilotInputs Inputs(const TickContext& ctx) const {
    PilotInputs in;
    in.t_ns = ctx.t_ns;
    const estimator::NavState& n = nav_.Get();
    in.nav_status = static_cast<estimator::Status>(n.status);
    in.p_W_m = n.p_WB_m;
    in.v_W_mps = n.v_W_mps;
    in.yaw_rad = estimator::Yaw(n.q_WB);
    in.gps_aiding = n.gps_aiding;
    const trajectory::TrajectoryStatus& t = traj_status_.Get();
    const bool mine = t.request_id == state_.request_id && state_.request_id > 0;
    in.traj_done = mine && t.state == trajectory::TrajectoryState::kDone;
    in.traj_rejected = mine && t.state == trajectory::TrajectoryState::kRejected;
    in.traj_waypoint = mine ? t.waypoint_index : -1;
    in.z_ref_m = setpoint_.Get().p_W_m.z();
    const control::ControlStatus& cs = control_status_.Get();
    in.thrust_n = cs.thrust_n;
    in.hover_thrust_n = cs.hover_thrust_n > 0 ? cs.hover_thrust_n : 1.0;
    const io::MotorFeedback& fb = rotors_.Get();
    for (int i = 0; i < 4; ++i) {
      in.rotor_cmd_radps[i] = cs.rotor_cmd_radps[i];
      in.rotor_radps[i] = fb.rpm[i] * 2.0 * M_PI / 60.0;
    }
    const io::ChargerStatus& c = charger_.Get();
    in.contact = c.contact;
    in.charge_current_a = c.current_ma * 1e-3;
    const vision::PadEstimate& pad = pad_.Get();
    in.pad_valid = pad.valid;
    in.pad_initialised = pad.initialised;
    in.p_WP_m = pad.p_WP_m;
    in.pad_yaw_rad = pad.yaw_rad;
    in.pad_age_s = pad.initialised ? pad.age_s : 1e9;
    const HealthReport& h = health_.Get();
    in.soc = h.soc;
    in.voltage_v = h.voltage_v;
    const auto last = static_cast<MotorMode>(state_.motors);
    in.airborne = last == MotorMode::kFly || last == MotorMode::kDescend;
    return in;
  }
  void WriteMotion(const PilotOutputs& out, const TickContext& ctx) {
    trajectory::TrajectoryRequest r;
    r.t_ns = ctx.t_ns;
    r.id = out.new_motion ? ++state_.request_id : state_.request_id;
    r.kind = static_cast<trajectory::RequestKind>(out.motion.kind);
    for (const trajectory::Waypoint& w : out.motion.waypoints) r.waypoints.push_back({w.p_W_m, w.yaw_rad, w.hover_s});
    r.hold_p_W_m = out.motion.hold_p_W_m;
    r.hold_yaw_rad = out.motion.hold_yaw_rad;
    r.v_z_mps = out.motion.v_z_mps;
    r.z_stop_m = out.motion.z_stop_m;
    r.track_xy = out.motion.track_xy;
    r.from_estimate = out.motion.from_estimate;
    r.max_speed_mps = plan_.max_speed_mps;
    r.max_accel_mps2 = plan_.max_accel_mps2;
    r.max_vertical_speed_mps = plan_.max_vertical_speed_mps;
    traj_request_.Write(r, ctx);
  }
  mission::MissionPlan ParsePlan(const std::string& text, const std::string& name) const {
    return mission::ParseMission(text, name, {p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m}, p_.vehicle);
  }
  // The plan and route of the state's active mission ("" = the parameters'), rebuilt only when
  // its generation changed.
  void SyncPlan() {
    const PilotsModuleState& s = state_;
    if (s.mission_generation == built_generation_) return;
    plan_ = s.mission_yaml.empty() ? ParsePlan(p_.mission_yaml, p_.mission_file)
                                   : ParsePlan(s.mission_yaml, "base station mission");
    built_generation_ = s.mission_generation;
    BuildRoute();
  }
  void BuildRoute() {
    const Eigen::Vector3d home = route_.home_W_m;
    const double home_yaw = route_.home_yaw_rad;
    route_ = Route{};
    route_.waypoints = plan_.waypoints;
    route_.continuous = plan_.continuous;
    route_.capture = plan_.capture;
    route_.takeoff_altitude_m = plan_.takeoff_altitude_m;
    route_.approach_altitude_m = plan_.approach_altitude_m;
    route_.descent_speed_mps = plan_.descent_speed_mps;
    route_.planned_duration_s = plan_.planned_duration_s;
    route_.home_W_m = home;
    route_.home_yaw_rad = home_yaw;
  }
  // An authenticated NewMission command: validated now against this vehicle's site and limits,
  // kept until the next take-off. Anything else on the command input is the master's.
  void TakeMissionUpdate(const TickContext&) {
    PilotsModuleState& s = state_;
    const io::Command& c = command_.Get();
    if (!command_.ever_written() || c.counter == s.command_counter) return;
    s.command_counter = c.counter;
    if (static_cast<io::CommandKind>(c.kind) != io::CommandKind::kNewMission || !c.authenticated) return;
    ++s.missions_received;
    try {
      ParsePlan(c.payload, "base station mission");
      s.pending_yaml = c.payload;
    } catch (const ConfigError&) {
      ++s.missions_rejected;  // the current mission stays
    }
  }

  AutopilotStatus Status(const TickContext& ctx, const PilotOutputs& out) const {
    const PilotsModuleState& s = state_;
    AutopilotStatus st;
    st.t_ns = ctx.t_ns;
    st.seq = s.seq;
    st.pilot = s.pilot;
    st.result = s.result;
    st.airborne = out.motors == MotorMode::kFly || out.motors == MotorMode::kDescend;
    st.camera_on = out.camera_on;
    st.invalid_transitions = s.invalid_before + Invalid();
    switch (static_cast<Pilot>(s.pilot)) {
      case Pilot::kTakeoff: st.phase = static_cast<int32_t>(s.takeoff.phase); st.reason = static_cast<int32_t>(s.takeoff.reason); break;
      case Pilot::kMission: st.phase = static_cast<int32_t>(s.mission.phase); st.reason = static_cast<int32_t>(s.mission.reason); break;
      case Pilot::kLanding: st.phase = static_cast<int32_t>(s.landing.phase); st.reason = static_cast<int32_t>(s.landing.reason); break;
      case Pilot::kEmergency: st.phase = static_cast<int32_t>(s.emergency.phase); break;
      case Pilot::kNone: break;
    }
    st.touchdown_W_m = s.landing.touchdown_W_m;
    st.vision_landing = s.landing.on_vision;
    st.fallback = s.landing.fallback;
    st.tag_retries = s.landing.tag_retries;
    st.relands = s.landing.relands;
    st.descent_pauses = s.landing.descent_pauses;
    st.descent_paused = s.landing.paused && static_cast<Pilot>(s.pilot) == Pilot::kLanding;
    st.landing_reason = static_cast<int32_t>(s.landing.reason);
    st.passes = s.mission.passes;
    st.captures = s.captures;
    st.home_W_m = route_.home_W_m;
    st.missions_received = s.missions_received;
    st.missions_applied = s.missions_applied;
    st.missions_rejected = s.missions_rejected;
    st.mission_pending = !s.pending_yaml.empty();
    st.fence_radius_m = plan_.geofence_radius_m;
    st.fence_max_alt_m = plan_.geofence_max_altitude_m;
    st.home_from_store = s.home_from_store;
    return st;
  }

  PilotsModuleParams p_;
  mission::MissionPlan plan_;
  dmath::LocalTangentPlane enu_;  // deterministic, unlike GeographicLib on libm (issue 22)
  Route route_;
  Input<AutopilotRequest> request_in_;
  Input<HealthReport> health_;
  Input<estimator::NavState> nav_;
  Input<trajectory::TrajectoryStatus> traj_status_;
  Input<control::ControlStatus> control_status_;
  Input<io::MotorFeedback> rotors_;
  Input<io::ChargerStatus> charger_;
  Input<trajectory::TrajectorySetpoint> setpoint_;
  Input<vision::PadEstimate> pad_;
  Input<io::HomeRecord> stored_home_;
  Output<estimator::EstimatorCommand> est_cmd_;
  Output<trajectory::TrajectoryRequest> traj_request_;
  Output<control::ControlMode> mode_;
  Output<io::CameraControl> camera_;
  Output<io::PayloadTrigger> payload_;
  Input<io::Command> command_;
  int32_t built_generation_ = 0;
  Output<io::HomeRecord> home_;
  Output<AutopilotStatus> status_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"autonomy.health", "stack: health monitor - battery state of charge, sensor timeouts and policies, geofence, charging (20 Hz)",
          &Make<HealthModule>});
  r->Add({"autonomy.failure", "stack: failure detector - flip, tip-over near the ground, impact; cuts the motors (1 kHz)",
          &Make<FailureModule>});
  r->Add({"autonomy.master", "stack: master state machine - event-driven transitions, wakes the autopilots (20 Hz)",
          &Make<MasterModule>});
  r->Add({"autonomy.pilots", "stack: take-off, mission, landing and emergency-landing autopilots (20 Hz)",
          &Make<PilotsModule>});
}

}  // namespace roost::autonomy
