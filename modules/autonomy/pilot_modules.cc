// Adapters of the autopilots and what surrounds them (20 Hz, in this order after the master):
// autonomy.mission (the mission and home) and autonomy.rotor_monitor (thrust and rotor speeds)
// → autonomy.pilots (take-off, mission, landing, emergency) → autonomy.estimator_control and
// autonomy.payload (acting on the pilots' status: the estimator's orders, the payload's triggers
// and the pad camera's streaming). The pilots were one module with 18 ports (issue 17); each
// part's logic is in core/, and the pilots keep ten ports.
#include <cmath>
#include <string>

#include "modules/autonomy/autonomy_modules.h"
#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/master.h"
#include "modules/autonomy/core/mission_manager.h"
#include "modules/autonomy/core/supervisors.h"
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

// ---- autonomy.mission ----------------------------------------------------------------------------

struct MissionModuleParams {
  std::string mission_yaml = mission::kDefaultMissionYaml;
  std::string mission_file = "(built-in default mission)";
  double origin_lat_deg = 47.3769, origin_lon_deg = 8.5417, origin_alt_m = 408.0;
  Eigen::Vector3d pad_W_m = Eigen::Vector3d::Zero();
  double pad_yaw_rad = 0.0;
  double rest_height_m = 0.1187;  // IMU height above the pad when resting on the legs
  trajectory::Limits vehicle;
  bool use_stored_home = true;
  static constexpr std::string_view kTypeName = "roost.autonomy.MissionModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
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
  }
};

class MissionModule final : public StatefulModule<MissionManagerState> {
 public:
  explicit MissionModule(ModuleInit& init)
      : p_(init.Params<MissionModuleParams>()),
        plan_(Parse(p_.mission_yaml, p_.mission_file)),  // a bad mission file fails the build, naming it
        enu_(p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m) {
    init.Declare("request", &request_);
    init.Declare("command", &command_);
    init.Declare("stored_home", &stored_home_);
    init.Declare("pilot_status", &pilot_status_);
    init.Declare("route", &route_);
    init.Declare("home", &home_);
  }

  void Step(const TickContext& ctx) override {
    MissionManagerState& s = state_;
    SyncPlan();  // a restored snapshot may carry another mission (its route is restored with it)
    bool changed = ctx.tick == 0;
    if (!s.home_resolved) {
      HomeSources h;
      h.use_store = p_.use_stored_home;
      h.pad_W_m = p_.pad_W_m;
      h.pad_yaw_rad = p_.pad_yaw_rad;
      const io::HomeRecord& r = stored_home_.Get();
      h.store_valid = r.valid;
      if (r.valid) {
        enu_.Forward(r.lat_e7 * 1e-7, r.lon_e7 * 1e-7, r.alt_mm * 1e-3, &h.store_W_m.x(), &h.store_W_m.y(),
                     &h.store_W_m.z());
        h.store_yaw_rad = r.yaw_rad;
      }
      ResolveHome(h, &s);
      changed = true;
    }
    if (command_.ever_written()) {
      const io::Command& c = command_.Get();
      const bool is_new = static_cast<io::CommandKind>(c.kind) == io::CommandKind::kNewMission;
      const bool check = c.counter != s.command_counter && is_new && c.authenticated;
      changed |= OfferMission(c.counter, is_new, c.authenticated, c.payload, check && Valid(c.payload), &s) !=
                 MissionOffer::kIgnored;
    }
    const AutopilotRequest& req = request_.Get();
    if (req.seq != s.request_seq) {
      s.request_seq = req.seq;
      // Between sorties: a new mission is taken up when the next take-off starts.
      if (static_cast<Pilot>(req.pilot) == Pilot::kTakeoff && TakeUpPending(&s)) {
        SyncPlan();
        changed = true;
      }
    }
    const AutopilotStatus& ps = pilot_status_.Get();
    if (pilot_status_.ever_written() && TakeHomeEvent(ps.home_events, &s)) {
      // The point on the pad under the IMU, in WGS84 for the home store.
      const Eigen::Vector3d h = ps.takeoff_W_m - Eigen::Vector3d(0, 0, p_.rest_height_m);
      double lat = 0, lon = 0, alt = 0;
      enu_.Reverse(h.x(), h.y(), h.z(), &lat, &lon, &alt);
      home_.Write({ctx.t_ns, true, static_cast<int32_t>(std::llround(lat * 1e7)),
                   static_cast<int32_t>(std::llround(lon * 1e7)), static_cast<int32_t>(std::llround(alt * 1e3)),
                   static_cast<float>(p_.pad_yaw_rad)},
                  ctx);
    }
    if (changed) route_.Write(Route(ctx), ctx);
  }

  bool LoadState(std::string_view bytes) override {
    built_generation_ = -1;  // the restored state's mission is parsed again at the next step
    return StatefulModule::LoadState(bytes);
  }

 private:
  mission::MissionPlan Parse(const std::string& text, const std::string& name) const {
    return mission::ParseMission(text, name, {p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m}, p_.vehicle);
  }
  bool Valid(const std::string& text) const {
    try {
      Parse(text, "base station mission");
      return true;
    } catch (const ConfigError&) {
      return false;  // counted rejected; the current mission stays
    }
  }
  // The plan of the state's flown mission ("" = the parameters'), re-parsed only when its
  // generation changed.
  void SyncPlan() {
    if (state_.generation == built_generation_) return;
    plan_ = state_.mission_yaml.empty() ? Parse(p_.mission_yaml, p_.mission_file)
                                        : Parse(state_.mission_yaml, "base station mission");
    built_generation_ = state_.generation;
  }
  ActiveRoute Route(const TickContext& ctx) const {
    const MissionManagerState& s = state_;
    ActiveRoute r;
    r.t_ns = ctx.t_ns;
    r.generation = s.generation;
    for (const trajectory::Waypoint& w : plan_.waypoints) r.waypoints.push_back({w.p_W_m, w.yaw_rad, w.hover_s});
    for (const bool c : plan_.capture) r.capture.push_back(c ? 1 : 0);
    for (const bool c : plan_.camera) r.camera.push_back(c ? 1 : 0);
    r.continuous = plan_.continuous;
    r.takeoff_altitude_m = plan_.takeoff_altitude_m;
    r.approach_altitude_m = plan_.approach_altitude_m;
    r.descent_speed_mps = plan_.descent_speed_mps;
    r.planned_duration_s = plan_.planned_duration_s;
    r.max_speed_mps = plan_.max_speed_mps;
    r.max_accel_mps2 = plan_.max_accel_mps2;
    r.max_vertical_speed_mps = plan_.max_vertical_speed_mps;
    r.fence_radius_m = plan_.geofence_radius_m;
    r.fence_max_alt_m = plan_.geofence_max_altitude_m;
    r.home_W_m = s.home_W_m;
    r.home_yaw_rad = s.home_yaw_rad;
    r.home_from_store = s.home_from_store;
    r.rest_height_m = p_.rest_height_m;
    r.missions_received = s.received;
    r.missions_applied = s.applied;
    r.missions_rejected = s.rejected;
    r.mission_pending = !s.pending_yaml.empty();
    return r;
  }

  MissionModuleParams p_;
  mission::MissionPlan plan_;
  int32_t built_generation_ = 0;
  dmath::LocalTangentPlane enu_;  // deterministic, unlike GeographicLib on libm (issue 22)
  Input<AutopilotRequest> request_;
  Input<io::Command> command_;
  Input<io::HomeRecord> stored_home_;
  Input<AutopilotStatus> pilot_status_;
  Output<ActiveRoute> route_;
  Output<io::HomeRecord> home_;
};

// ---- autonomy.pilots -----------------------------------------------------------------------------

struct PilotsModuleParams {
  PilotParams pilot;
  static constexpr std::string_view kTypeName = "roost.autonomy.PilotsModuleParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) { v(1, "pilot", s.pilot); }
};

struct PilotsModuleState {
  int32_t seq = 0;          // the master request being served
  int32_t pilot = 0;
  TakeoffState takeoff;
  MissionState mission;
  LandingState landing;
  EmergencyState emergency;
  int32_t request_id = 0;   // trajectory request ids
  int32_t motors = 0;       // MotorMode of the last tick
  int32_t result = 0;
  int32_t invalid_before = 0;  // invalid transitions of pilots already reset
  // Event counters for the modules downstream (AutopilotStatus).
  int32_t waypoint_events = 0, event_waypoint = -1;
  int32_t estimator_inits = 0;
  bool init_on_pad = false;
  int32_t home_events = 0;
  Eigen::Vector3d takeoff_W_m = Eigen::Vector3d::Zero();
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
    v(9, "motors", s.motors);
    v(10, "result", s.result);
    v(12, "invalid_before", s.invalid_before);
    v(25, "waypoint_events", s.waypoint_events);
    v(26, "event_waypoint", s.event_waypoint);
    v(27, "estimator_inits", s.estimator_inits);
    v(28, "init_on_pad", s.init_on_pad);
    v(29, "home_events", s.home_events);
    v(30, "takeoff_W_m", s.takeoff_W_m, {.unit = "m"});
  }
};

// ---- autonomy.rotor_monitor ----------------------------------------------------------------------

class RotorMonitorModule final : public Module {
 public:
  explicit RotorMonitorModule(ModuleInit& init) {
    init.Declare("control_status", &control_status_);
    init.Declare("rotors", &rotors_);
    init.Declare("report", &report_);
  }
  void Step(const TickContext& ctx) override {
    const control::ControlStatus& cs = control_status_.Get();
    const io::MotorFeedback& fb = rotors_.Get();
    std::array<double, 4> measured_radps{};
    for (int i = 0; i < 4; ++i) measured_radps[i] = fb.rpm[i] * 2.0 * M_PI / 60.0;
    const RotorFollowing f = CompareRotors(cs.rotor_cmd_radps, measured_radps);
    report_.Write({ctx.t_ns, cs.thrust_n, cs.hover_thrust_n, f.commanded, f.worst_error}, ctx);
  }

 private:
  Input<control::ControlStatus> control_status_;
  Input<io::MotorFeedback> rotors_;
  Output<RotorReport> report_;
};

// ---- autonomy.pilots -----------------------------------------------------------------------------

class PilotsModule final : public StatefulModule<PilotsModuleState> {
 public:
  explicit PilotsModule(ModuleInit& init) : p_(init.Params<PilotsModuleParams>()) {
    init.Declare("request", &request_in_);
    init.Declare("route", &route_in_);
    init.Declare("health", &health_);
    init.Declare("nav", &nav_);
    init.Declare("trajectory_status", &traj_status_);
    init.Declare("rotor_report", &rotor_report_);
    init.Declare("pad", &pad_);
    init.Declare("trajectory_request", &traj_request_);
    init.Declare("mode", &mode_);
    init.Declare("status", &status_);
  }

  void Step(const TickContext& ctx) override {
    PilotsModuleState& s = state_;
    SyncRoute();
    const AutopilotRequest& req = request_in_.Get();
    if (req.seq != s.seq) {
      // Waking a pilot resets it; the one that ran before is aborted (it simply is not stepped,
      // and keeps its last state for the status until it is woken again).
      s.seq = req.seq;
      s.pilot = req.pilot;
      switch (static_cast<Pilot>(s.pilot)) {
        case Pilot::kNone: break;
        case Pilot::kTakeoff: s.invalid_before += s.takeoff.invalid_transitions; s.takeoff = {}; break;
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
    if (out.estimator_init) {
      ++s.estimator_inits;
      s.init_on_pad = out.init_on_pad;
    }
    if (out.store_home) {
      ++s.home_events;
      s.takeoff_W_m = out.home_W_m;
    }
    if (out.capture) {
      ++s.waypoint_events;
      s.event_waypoint = out.capture_waypoint;
    }
    s.motors = static_cast<int32_t>(out.motors);
    control::Motors m = control::Motors::kOff;
    switch (out.motors) {
      case MotorMode::kOff: m = control::Motors::kOff; break;
      case MotorMode::kIdle: m = control::Motors::kIdle; break;
      case MotorMode::kFly: m = control::Motors::kFly; break;
      case MotorMode::kDescend: m = control::Motors::kDescend; break;
    }
    mode_.Write({ctx.t_ns, m, out.level}, ctx);
    status_.Write(Status(ctx, out), ctx);
  }

  bool LoadState(std::string_view bytes) override {
    built_seq_ = -1;  // rebuilt from the restored route channel at the next step
    return StatefulModule::LoadState(bytes);
  }

 private:
  int32_t Invalid() const {
    return state_.takeoff.invalid_transitions + state_.mission.invalid_transitions +
           state_.landing.invalid_transitions + state_.emergency.invalid_transitions;
  }
  // The core's Route from autonomy.mission's message, rebuilt when a new one arrived.
  void SyncRoute() {
    if (route_in_.seq() == built_seq_) return;
    built_seq_ = route_in_.seq();
    const ActiveRoute& a = route_in_.Get();
    route_ = Route{};
    for (const trajectory::WaypointMsg& w : a.waypoints) route_.waypoints.push_back({w.p_W_m, w.yaw_rad, w.hover_s});
    for (const int32_t c : a.capture) route_.capture.push_back(c != 0);
    for (const int32_t c : a.camera) route_.camera.push_back(c != 0);
    route_.continuous = a.continuous;
    route_.takeoff_altitude_m = a.takeoff_altitude_m;
    route_.approach_altitude_m = a.approach_altitude_m;
    route_.descent_speed_mps = a.descent_speed_mps;
    route_.planned_duration_s = a.planned_duration_s;
    route_.home_W_m = a.home_W_m;
    route_.home_yaw_rad = a.home_yaw_rad;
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
    in.z_ref_m = t.z_ref_m;
    const RotorReport& rr = rotor_report_.Get();
    in.thrust_n = rr.thrust_n;
    in.hover_thrust_n = rr.hover_thrust_n > 0 ? rr.hover_thrust_n : 1.0;
    in.rotors_commanded = rr.rotors_commanded;
    in.worst_rotor_error = rr.worst_rotor_error;
    const HealthReport& h = health_.Get();
    in.contact = h.contact;
    in.charge_current_a = h.charge_current_a;
    in.soc = h.soc;
    in.voltage_v = h.voltage_v;
    const vision::PadEstimate& pad = pad_.Get();
    in.pad_valid = pad.valid;
    in.pad_initialised = pad.initialised;
    in.p_WP_m = pad.p_WP_m;
    in.pad_yaw_rad = pad.yaw_rad;
    in.pad_age_s = pad.initialised ? pad.age_s : 1e9;
    const auto last = static_cast<MotorMode>(state_.motors);
    in.airborne = last == MotorMode::kFly || last == MotorMode::kDescend;
    return in;
  }
  void WriteMotion(const PilotOutputs& out, const TickContext& ctx) {
    const ActiveRoute& a = route_in_.Get();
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
    r.max_speed_mps = a.max_speed_mps;
    r.max_accel_mps2 = a.max_accel_mps2;
    r.max_vertical_speed_mps = a.max_vertical_speed_mps;
    traj_request_.Write(r, ctx);
  }

  AutopilotStatus Status(const TickContext& ctx, const PilotOutputs& out) const {
    const PilotsModuleState& s = state_;
    const ActiveRoute& a = route_in_.Get();
    AutopilotStatus st;
    st.t_ns = ctx.t_ns;
    st.seq = s.seq;
    st.pilot = s.pilot;
    st.result = s.result;
    st.airborne = out.motors == MotorMode::kFly || out.motors == MotorMode::kDescend;
    const bool touching = (static_cast<Pilot>(s.pilot) == Pilot::kLanding && TouchdownBeingConfirmed(s.landing)) ||
                          (static_cast<Pilot>(s.pilot) == Pilot::kEmergency && TouchdownBeingConfirmed(s.emergency));
    st.on_ground = !st.airborne || touching;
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
    // The descent on vision lands on the pad: the estimator is told, and vision holds the pad.
    st.precision_landing = static_cast<Pilot>(s.pilot) == Pilot::kLanding &&
                           s.landing.phase == LandingPhase::kDescend && s.landing.on_vision;
    st.descent_paused = s.landing.paused && static_cast<Pilot>(s.pilot) == Pilot::kLanding;
    st.landing_reason = static_cast<int32_t>(s.landing.reason);
    st.passes = s.mission.passes;
    st.home_W_m = route_.home_W_m;
    st.missions_received = a.missions_received;
    st.missions_applied = a.missions_applied;
    st.missions_rejected = a.missions_rejected;
    st.mission_pending = a.mission_pending;
    st.fence_radius_m = a.fence_radius_m;
    st.fence_max_alt_m = a.fence_max_alt_m;
    st.home_from_store = a.home_from_store;
    st.waypoint_events = s.waypoint_events;
    st.event_waypoint = s.event_waypoint;
    st.estimator_inits = s.estimator_inits;
    st.init_on_pad = s.init_on_pad;
    st.home_events = s.home_events;
    st.takeoff_W_m = s.takeoff_W_m;
    st.sortie = request_in_.Get().sortie;
    return st;
  }

  PilotsModuleParams p_;
  Route route_;
  int64_t built_seq_ = -1;
  Input<AutopilotRequest> request_in_;
  Input<ActiveRoute> route_in_;
  Input<HealthReport> health_;
  Input<estimator::NavState> nav_;
  Input<trajectory::TrajectoryStatus> traj_status_;
  Input<RotorReport> rotor_report_;
  Input<vision::PadEstimate> pad_;
  Output<trajectory::TrajectoryRequest> traj_request_;
  Output<control::ControlMode> mode_;
  Output<AutopilotStatus> status_;
};

// ---- autonomy.estimator_control ----------------------------------------------------------------

struct EstimatorControlParams {
  // On the ground with the motors off (charging, paused, alert, done) the estimator is stopped:
  // every take-off re-initialises it from rest (paper §III-A), so filtering the hours between
  // sorties only spends power and CPU on the pad.
  bool standby_landed = true;
  static constexpr std::string_view kTypeName = "roost.autonomy.EstimatorControlParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "standby_landed", s.standby_landed,
      {.doc = "stop the estimator while no pilot runs (landed, motors off); take-off re-initialises it"});
  }
};

class EstimatorControlModule final : public StatefulModule<EstimatorSupervisorState> {
 public:
  explicit EstimatorControlModule(ModuleInit& init) : p_(init.Params<EstimatorControlParams>()) {
    init.Declare("pilot_status", &pilot_status_);
    init.Declare("route", &route_);
    init.Declare("command", &command_);
  }
  void Step(const TickContext& ctx) override {
    const AutopilotStatus& ps = pilot_status_.Get();
    const EstimatorOrder o = SuperviseEstimator(p_.standby_landed, static_cast<Pilot>(ps.pilot) == Pilot::kNone,
                                                ps.estimator_inits, ps.init_on_pad, ps.on_ground, &state_,
                                                ps.precision_landing);
    if (!o.send) return;
    estimator::EstimatorCommand c;
    c.t_ns = ctx.t_ns;
    c.init_counter = o.init_counter;
    c.standby = o.standby;
    c.on_ground = o.on_ground;
    c.precision_landing = o.precision_landing;
    if (!o.standby) {
      // On the pad the heading and position are known better than the sensors give them: the
      // pad is surveyed, and its metal disturbs the magnetometer.
      const ActiveRoute& r = route_.Get();
      c.yaw_hint_valid = true;
      c.yaw_hint_rad = r.home_yaw_rad;
      c.position_hint_valid = o.position_hint;
      c.p_hint_W_m = r.home_W_m + Eigen::Vector3d(0, 0, r.rest_height_m);
    }
    command_.Write(c, ctx);
  }

 private:
  EstimatorControlParams p_;
  Input<AutopilotStatus> pilot_status_;
  Input<ActiveRoute> route_;
  Output<estimator::EstimatorCommand> command_;
};

// ---- autonomy.payload ----------------------------------------------------------------------------

class PayloadModule final : public StatefulModule<PayloadState> {
 public:
  explicit PayloadModule(ModuleInit& init) {
    init.Declare("pilot_status", &pilot_status_);
    init.Declare("route", &route_);
    init.Declare("nav", &nav_);
    init.Declare("trigger", &trigger_);
    init.Declare("camera_control", &camera_);
  }
  void Step(const TickContext& ctx) override {
    if (ctx.tick == 0) trigger_.Write({ctx.t_ns, 0}, ctx);  // capture id 0: none requested yet
    const AutopilotStatus& ps = pilot_status_.Get();
    // The pad camera streams while a pilot asks for it (it runs before this, in the same tick).
    camera_.Write({ctx.t_ns, ps.camera_on}, ctx);
    const uint32_t id = CaptureOnEvent(ps.waypoint_events, ps.event_waypoint, route_.Get().capture, &state_);
    if (id == 0) return;
    // The trigger carries the metadata the onboard store keeps with the image: the estimate
    // on the tick the waypoint was reached.
    const estimator::NavState& n = nav_.Get();
    io::PayloadTrigger t;
    t.t_ns = ctx.t_ns;
    t.capture_id = id;
    t.sortie = ps.sortie;
    t.waypoint = ps.event_waypoint;
    t.p_WB_m = n.p_WB_m;
    t.q_WB = n.q_WB;
    trigger_.Write(t, ctx);
  }

 private:
  Input<AutopilotStatus> pilot_status_;
  Input<ActiveRoute> route_;
  Input<estimator::NavState> nav_;
  Output<io::PayloadTrigger> trigger_;
  Output<io::CameraControl> camera_;
};

}  // namespace

void RegisterPilotModules(ModuleRegistry* r) {
  r->Add({"autonomy.mission",
          "stack: mission manager - the flown mission, new missions taken up between sorties, home and the home store (20 Hz)",
          &Make<MissionModule>});
  r->Add({"autonomy.rotor_monitor",
          "stack: thrust against hover and the rotor speeds against their commands, for the pilots (20 Hz)",
          &Make<RotorMonitorModule>});
  r->Add({"autonomy.pilots", "stack: take-off, mission, landing and emergency-landing autopilots (20 Hz)",
          &Make<PilotsModule>});
  r->Add({"autonomy.estimator_control",
          "stack: estimator standby on the pad and re-initialisation at take-off, from the pilots' status (20 Hz)",
          &Make<EstimatorControlModule>});
  r->Add({"autonomy.payload", "stack: payload capture triggers at the route's capture waypoints, and the pad camera's streaming (20 Hz)",
          &Make<PayloadModule>});
}

}  // namespace roost::autonomy
