#include "modules/mission/sortie_module.h"

#include <cmath>

#include "modules/control/msgs.h"
#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "modules/mission/mission_file.h"
#include "modules/mission/msgs.h"
#include "modules/trajectory/msgs.h"
#include "modules/trajectory/reflection.h"
#include "modules/vision/msgs.h"

namespace roost::mission {
namespace {

using control::Motors;
using trajectory::RequestKind;
using trajectory::TrajectoryState;

struct SortieParams {
  std::string mission_yaml = kDefaultMissionYaml;
  std::string mission_file = "(built-in default mission)";
  int32_t sorties = 1;
  double rest_s = 20.0;              // on the pad between sorties
  double origin_lat_deg = 47.3769;   // site frame origin (landing point)
  double origin_lon_deg = 8.5417;
  double origin_alt_m = 408.0;
  Eigen::Vector3d pad_W_m = Eigen::Vector3d::Zero();
  double pad_yaw_rad = 0.0;
  double rest_height_m = 0.1187;     // IMU height above the pad when resting on the legs
  double spinup_s = 2.0;
  double spinup_tolerance = 0.15;    // measured rotor speed within this fraction of the command
  double climb_speed_mps = 1.0;
  double touchdown_speed_mps = 0.15;  // |v_z| below this ...
  double touchdown_ref_below_m = 0.25;  // ... while the reference is this far below the estimate
  double touchdown_thrust_ratio = 0.8;  // ... and the thrust under this fraction of hover
  double touchdown_hold_s = 0.5;
  trajectory::Limits vehicle;
  double max_flight_s = 300.0;  // continuous missions end here (battery judgement: issue 8)
  bool vision_landing = true;     // land on the pad estimate (else on GPS alone)
  double approach_timeout_s = 20.0;  // no valid pad estimate by then: land on GPS, report it
  static constexpr std::string_view kTypeName = "roost.mission.SortieParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "mission_yaml", s.mission_yaml, {.doc = "mission file text (roost sim --mission puts it here)"});
    v(2, "mission_file", s.mission_file, {.doc = "name for messages"});
    v(3, "sorties", s.sorties, {.min = 1, .max = 100000});
    v(4, "rest_s", s.rest_s, {.unit = "s", .min = 0, .max = 1e6});
    v(5, "origin_lat_deg", s.origin_lat_deg, {.unit = "deg", .min = -90, .max = 90});
    v(6, "origin_lon_deg", s.origin_lon_deg, {.unit = "deg", .min = -180, .max = 180});
    v(7, "origin_alt_m", s.origin_alt_m, {.unit = "m", .min = -500, .max = 9000});
    v(8, "pad_W_m", s.pad_W_m, {.unit = "m", .min = -1e4, .max = 1e4});
    v(9, "pad_yaw_rad", s.pad_yaw_rad, {.unit = "rad", .min = -7, .max = 7});
    v(10, "rest_height_m", s.rest_height_m, {.unit = "m", .min = 0, .max = 2});
    v(11, "spinup_s", s.spinup_s, {.unit = "s", .min = 0.2, .max = 30});
    v(12, "spinup_tolerance", s.spinup_tolerance, {.min = 0.01, .max = 1});
    v(13, "climb_speed_mps", s.climb_speed_mps, {.unit = "m/s", .min = 0.1, .max = 5});
    v(14, "touchdown_speed_mps", s.touchdown_speed_mps, {.unit = "m/s", .min = 0.01, .max = 1});
    v(15, "touchdown_ref_below_m", s.touchdown_ref_below_m, {.unit = "m", .min = 0.05, .max = 2});
    v(16, "touchdown_thrust_ratio", s.touchdown_thrust_ratio, {.min = 0.1, .max = 1});
    v(17, "touchdown_hold_s", s.touchdown_hold_s, {.unit = "s", .min = 0.05, .max = 10});
    v(18, "vehicle", s.vehicle);
    v(19, "max_flight_s", s.max_flight_s, {.unit = "s", .min = 10, .max = 1e5,
                                           .doc = "a continuous mission returns before this"});
    v(20, "vision_landing", s.vision_landing, {.doc = "false: descend on GPS alone"});
    v(21, "approach_timeout_s", s.approach_timeout_s, {.unit = "s", .min = 1, .max = 600});
  }
};

struct SortieModuleState {
  SortieStatus status;
  int64_t state_since_ns = 0;
  int64_t takeoff_t_ns = 0;
  int32_t request_id = 0;
  int32_t init_counter = 0;
  int64_t touchdown_since_ns = -1;
  bool spinup_ok = false;
  bool nav_lost = false;
  Eigen::Vector2d descent_target_W_m = Eigen::Vector2d::Zero();
  trajectory::TrajectoryRequest descent_request;
  static constexpr std::string_view kTypeName = "roost.mission.SortieModuleState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "status", s.status);
    v(2, "state_since_ns", s.state_since_ns, {.unit = "ns"});
    v(3, "takeoff_t_ns", s.takeoff_t_ns, {.unit = "ns"});
    v(4, "request_id", s.request_id);
    v(5, "init_counter", s.init_counter);
    v(6, "touchdown_since_ns", s.touchdown_since_ns, {.unit = "ns"});
    v(7, "spinup_ok", s.spinup_ok);
    v(8, "nav_lost", s.nav_lost);
    v(9, "descent_target_W_m", s.descent_target_W_m, {.unit = "m"});
    v(10, "descent_request", s.descent_request);
  }
};

class SortieModule final : public StatefulModule<SortieModuleState> {
 public:
  explicit SortieModule(ModuleInit& init)
      : p_(init.Params<SortieParams>()),
        plan_(ParseMission(p_.mission_yaml, p_.mission_file,
                           {p_.origin_lat_deg, p_.origin_lon_deg, p_.origin_alt_m}, p_.vehicle)) {
    init.Declare("nav", &nav_);
    init.Declare("trajectory_status", &traj_status_);
    init.Declare("control_status", &control_status_);
    init.Declare("rotors", &rotors_);
    init.Declare("charger", &charger_);
    init.Declare("setpoint", &setpoint_);
    init.Declare("pad", &pad_);
    init.Declare("estimator_command", &est_cmd_);
    init.Declare("trajectory_request", &request_);
    init.Declare("mode", &mode_);
    init.Declare("camera_control", &camera_);
    init.Declare("payload_trigger", &payload_);
    init.Declare("status", &status_out_);
  }

  void Step(const TickContext& ctx) override {
    SortieStatus& st = state_.status;
    const estimator::NavState& nav = nav_.Get();
    const bool nav_ok = nav.status == 2 || nav.status == 3;
    const double in_state_s = static_cast<double>(ctx.t_ns - state_.state_since_ns) * 1e-9;
    Motors motors = Motors::kOff;
    if (ctx.tick == 0 || (st.state == SortieState::kWaitEstimator && state_.init_counter == 0)) {
      RequestInit(ctx);
    }
    switch (st.state) {
      case SortieState::kWaitEstimator:
        if (nav_ok) Enter(SortieState::kSpinUp, ctx);
        break;
      case SortieState::kSpinUp: {
        motors = Motors::kIdle;
        const control::ControlStatus& cs = control_status_.Get();
        const io::MotorFeedback& fb = rotors_.Get();
        // Pre-flight: every rotor must follow its idle command within tolerance.
        if (in_state_s > 0.75 * p_.spinup_s) {
          bool ok = true;
          for (int i = 0; i < 4; ++i) {
            const double want = cs.rotor_cmd_radps[i];
            const double have = fb.rpm[i] * 2.0 * M_PI / 60.0;
            ok = ok && want > 0 && std::abs(have - want) <= p_.spinup_tolerance * want;
          }
          state_.spinup_ok = ok;
        }
        if (in_state_s >= p_.spinup_s) {
          if (!state_.spinup_ok) {
            Event(SortieEvent::kSpinUpFailed, ctx);
            Enter(SortieState::kAborted, ctx);
          } else {
            state_.takeoff_t_ns = ctx.t_ns;
            ++st.sortie;
            trajectory::TrajectoryRequest r = BaseRequest(ctx, RequestKind::kVertical);
            r.v_z_mps = p_.climb_speed_mps;
            r.z_stop_m = p_.pad_W_m.z() + plan_.takeoff_altitude_m;
            request_.Write(r, ctx);
            Enter(SortieState::kTakeoff, ctx);
            motors = Motors::kFly;
          }
        }
        break;
      }
      case SortieState::kTakeoff:
        motors = Motors::kFly;
        if (Done()) {
          RequestWaypoints(ctx);
          Enter(SortieState::kMission, ctx);
        }
        break;
      case SortieState::kMission: {
        motors = Motors::kFly;
        if (Rejected()) Event(SortieEvent::kMissionRejected, ctx);
        const double flown_s = static_cast<double>(ctx.t_ns - state_.takeoff_t_ns) * 1e-9;
        if (Done() && plan_.continuous && flown_s + plan_.planned_duration_s <= p_.max_flight_s) {
          ++state_.status.passes;  // continuous: fly the pattern again while time remains
          RequestWaypoints(ctx);
        } else if (Done() || Rejected()) {
          StartReturn(ctx);
        }
        break;
      }
      case SortieState::kReturn:
        motors = Motors::kFly;
        if (Done() || Rejected()) {
          if (p_.vision_landing) {
            Enter(SortieState::kApproach, ctx);  // hover at the approach height, camera on
          } else {
            StartDescent(ctx, false);
          }
        }
        break;
      case SortieState::kApproach: {
        motors = Motors::kFly;
        const vision::PadEstimate& pad = pad_.Get();
        if (pad.valid) {
          // Align: over the landing point at the approach height, heading along the pad.
          trajectory::TrajectoryRequest r = BaseRequest(ctx, RequestKind::kWaypoints);
          r.waypoints.push_back({Eigen::Vector3d(pad.p_WP_m.x(), pad.p_WP_m.y(),
                                                 p_.pad_W_m.z() + plan_.approach_altitude_m),
                                 pad.yaw_rad, 1.0});
          request_.Write(r, ctx);
          Enter(SortieState::kAlign, ctx);
        } else if (in_state_s >= p_.approach_timeout_s) {
          Event(SortieEvent::kPadNotFound, ctx);
          StartDescent(ctx, false);
        }
        break;
      }
      case SortieState::kAlign:
        motors = Motors::kFly;
        if (Done() || Rejected()) {
          Event(SortieEvent::kVisionLanding, ctx);
          StartDescent(ctx, true);
        }
        break;
      case SortieState::kDescend: {
        motors = Motors::kFly;
        const vision::PadEstimate& pad = pad_.Get();
        if (st.vision_landing && pad.initialised &&
            (pad.p_WP_m.head<2>() - state_.descent_target_W_m).norm() > 0.005) {
          // The pad estimate moved (converging, or drifting with the GPS): follow it down.
          state_.descent_target_W_m = pad.p_WP_m.head<2>();
          trajectory::TrajectoryRequest r = state_.descent_request;
          r.t_ns = ctx.t_ns;
          r.hold_p_W_m.head<2>() = state_.descent_target_W_m;
          r.hold_yaw_rad = pad.yaw_rad;
          request_.Write(r, ctx);
        }
        if (Touchdown(ctx)) {
          motors = Motors::kOff;
          st.touchdown_p_W_m = nav.p_WB_m;
          st.last_flight_s = static_cast<double>(ctx.t_ns - state_.takeoff_t_ns) * 1e-9;
          Event(SortieEvent::kTouchdown, ctx);
          Enter(SortieState::kLanded, ctx);
        }
        break;
      }
      case SortieState::kLanded:
        if (in_state_s >= p_.rest_s) {
          ++st.sorties_done;
          Event(SortieEvent::kSortieDone, ctx);
          if (st.sorties_done >= p_.sorties) {
            Enter(SortieState::kDone, ctx);
          } else {
            RequestInit(ctx);  // the paper resets the filter before every take-off
            Enter(SortieState::kWaitEstimator, ctx);
          }
        }
        break;
      case SortieState::kDone:
      case SortieState::kAborted:
        break;
    }
    // In the air without an estimate: reported once per loss; the emergency landing of the
    // autonomy engine (issue 8) is what acts on it.
    const bool lost = motors == Motors::kFly && !nav_ok;
    if (lost && !state_.nav_lost) Event(SortieEvent::kEstimatorLost, ctx);
    state_.nav_lost = lost;
    st.t_ns = ctx.t_ns;
    st.flight_time_s = Airborne(st.state)
                           ? static_cast<double>(ctx.t_ns - state_.takeoff_t_ns) * 1e-9
                           : 0.0;
    status_out_.Write(st, ctx);
    mode_.Write({ctx.t_ns, motors}, ctx);
    // The downward camera streams from the approach to touch-down (logs carry frames only then).
    const bool stream = p_.vision_landing &&
                        (st.state == SortieState::kApproach ||
                         st.state == SortieState::kAlign || st.state == SortieState::kDescend);
    camera_.Write({ctx.t_ns, stream}, ctx);
    if (ctx.tick == 0) payload_.Write({ctx.t_ns, 0}, ctx);  // no capture requested (issue 10)
  }

 private:
  bool Done() const {
    const trajectory::TrajectoryStatus& t = traj_status_.Get();
    return t.request_id == state_.request_id && t.state == TrajectoryState::kDone;
  }
  bool Rejected() const {
    const trajectory::TrajectoryStatus& t = traj_status_.Get();
    return t.request_id == state_.request_id && t.state == TrajectoryState::kRejected;
  }
  trajectory::TrajectoryRequest BaseRequest(const TickContext& ctx, RequestKind kind) {
    trajectory::TrajectoryRequest r;
    r.t_ns = ctx.t_ns;
    r.id = ++state_.request_id;
    r.kind = kind;
    r.max_speed_mps = plan_.max_speed_mps;
    r.max_accel_mps2 = plan_.max_accel_mps2;
    r.max_vertical_speed_mps = plan_.max_vertical_speed_mps;
    return r;
  }
  void RequestWaypoints(const TickContext& ctx) {
    trajectory::TrajectoryRequest r = BaseRequest(ctx, RequestKind::kWaypoints);
    for (const trajectory::Waypoint& w : plan_.waypoints) r.waypoints.push_back({w.p_W_m, w.yaw_rad, w.hover_s});
    request_.Write(r, ctx);
  }
  // Constant-speed descent, over the pad estimate (vision) or straight down (GPS alone).
  void StartDescent(const TickContext& ctx, bool on_vision) {
    trajectory::TrajectoryRequest r = BaseRequest(ctx, RequestKind::kVertical);
    r.v_z_mps = -plan_.descent_speed_mps;
    r.z_stop_m = p_.pad_W_m.z() - 5.0;  // below the pad: only the ground stops it
    if (on_vision) {
      const vision::PadEstimate& pad = pad_.Get();
      r.track_xy = true;
      r.hold_p_W_m = pad.p_WP_m;
      r.hold_yaw_rad = pad.yaw_rad;
      state_.descent_target_W_m = pad.p_WP_m.head<2>();
    }
    state_.descent_request = r;
    state_.status.vision_landing = on_vision;
    request_.Write(r, ctx);
    state_.touchdown_since_ns = -1;
    Enter(SortieState::kDescend, ctx);
  }
  void StartReturn(const TickContext& ctx) {
    trajectory::TrajectoryRequest r = BaseRequest(ctx, RequestKind::kWaypoints);
    r.waypoints.push_back({p_.pad_W_m + Eigen::Vector3d(0, 0, plan_.approach_altitude_m), p_.pad_yaw_rad, 2.0});
    request_.Write(r, ctx);
    Enter(SortieState::kReturn, ctx);
  }
  // Ground contact, judged so that it cannot fire in the air: the vehicle has stopped sinking
  // although its reference keeps descending, and the controller has backed off its thrust.
  bool Touchdown(const TickContext& ctx) {
    const estimator::NavState& n = nav_.Get();
    const control::ControlStatus& cs = control_status_.Get();
    const double z_ref = setpoint_.Get().p_W_m.z();
    const bool still = std::abs(n.v_W_mps.z()) < p_.touchdown_speed_mps;
    const bool blocked = z_ref < n.p_WB_m.z() - p_.touchdown_ref_below_m;
    const bool light = cs.thrust_n < p_.touchdown_thrust_ratio * cs.hover_thrust_n;
    if (still && blocked && light) {
      if (state_.touchdown_since_ns < 0) state_.touchdown_since_ns = ctx.t_ns;
      return static_cast<double>(ctx.t_ns - state_.touchdown_since_ns) * 1e-9 >= p_.touchdown_hold_s;
    }
    state_.touchdown_since_ns = -1;
    return false;
  }
  void RequestInit(const TickContext& ctx) {
    estimator::EstimatorCommand c;
    c.t_ns = ctx.t_ns;
    c.init_counter = ++state_.init_counter;
    // On the pad the heading and position are known better than the sensors give them: the
    // pad is surveyed, and its metal disturbs the magnetometer.
    const bool on_pad = charger_.Get().contact;
    c.yaw_hint_valid = true;
    c.yaw_hint_rad = p_.pad_yaw_rad;
    c.position_hint_valid = on_pad;
    c.p_hint_W_m = p_.pad_W_m + Eigen::Vector3d(0, 0, p_.rest_height_m);
    est_cmd_.Write(c, ctx);
  }
  void Enter(SortieState s, const TickContext& ctx) {
    state_.status.state = s;
    state_.state_since_ns = ctx.t_ns;
  }
  void Event(SortieEvent e, const TickContext& ctx) {
    ++state_.status.events;
    state_.status.last_event = e;
    state_.status.last_event_t_ns = ctx.t_ns;
  }

  SortieParams p_;
  MissionPlan plan_;
  Input<estimator::NavState> nav_;
  Input<trajectory::TrajectoryStatus> traj_status_;
  Input<control::ControlStatus> control_status_;
  Input<io::MotorFeedback> rotors_;
  Input<io::ChargerStatus> charger_;
  Input<trajectory::TrajectorySetpoint> setpoint_;
  Input<vision::PadEstimate> pad_;
  Output<estimator::EstimatorCommand> est_cmd_;
  Output<trajectory::TrajectoryRequest> request_;
  Output<control::ControlMode> mode_;
  Output<io::CameraControl> camera_;
  Output<io::PayloadTrigger> payload_;
  Output<SortieStatus> status_out_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"mission.sortie",
          "stack: sortie sequencer on GPS alone (init, spin-up, climb, mission, return, descend, touch-down)",
          &Make<SortieModule>});
}

}  // namespace roost::mission
