#include "modules/autonomy/core/autopilots.h"

#include <cmath>

namespace roost::autonomy {
namespace {

double Since(int64_t since_ns, int64_t t_ns) { return static_cast<double>(t_ns - since_ns) * 1e-9; }

// Takes a transition if the pilot's table has it; otherwise counts the defect and stays.
template <class Phase, class State>
bool Go(const MachineSpec& m, Phase to, int64_t t_ns, State* s) {
  if (!Allowed(m, static_cast<int32_t>(s->phase), static_cast<int32_t>(to))) {
    ++s->invalid_transitions;
    return false;
  }
  s->phase = to;
  s->since_ns = t_ns;
  return true;
}

bool NavUsable(const PilotInputs& in) {
  return in.nav_status == estimator::Status::kOk || in.nav_status == estimator::Status::kDegraded;
}

Motion Vertical(double v_z_mps, double z_stop_m) {
  Motion m;
  m.kind = Motion::kVertical;
  m.v_z_mps = v_z_mps;
  m.z_stop_m = z_stop_m;
  return m;
}

Motion FromGround(Motion m) {
  m.from_estimate = true;
  return m;
}

Motion To(const Eigen::Vector3d& p_W_m, double yaw_rad, double hover_s) {
  Motion m;
  m.kind = Motion::kWaypoints;
  m.waypoints.push_back({p_W_m, yaw_rad, hover_s});
  return m;
}

void Emit(const Motion& m, PilotOutputs* out) {
  out->motion = m;
  out->new_motion = true;
}

constexpr const char* kTakeoffNames[] = {"preflight", "init_estimator", "spin_up", "climb", "done", "failed"};
constexpr Transition kTakeoffTable[] = {
    {0, 1, "battery ok"},         {0, 5, "battery low"},
    {1, 2, "estimator ready"},    {1, 5, "init timeout"},
    {2, 3, "rotors follow"},      {2, 5, "rotor mismatch"},
    {3, 4, "at take-off height"}, {3, 5, "rejected / timeout"},
};

constexpr const char* kMissionNames[] = {"start", "flying", "holding", "done", "failed"};
constexpr Transition kMissionTable[] = {
    {0, 1, "plan sent"},       {0, 3, "no waypoints"},
    {1, 1, "next pass (continuous)"}, {1, 2, "hold requested"}, {1, 3, "pattern flown"},
    {1, 4, "rejected / timeout"},
    {2, 1, "hold cleared"},    {2, 4, "hold expired"},
};

constexpr const char* kLandingNames[] = {"start", "return", "approach", "align", "descend", "retry_climb",
                                         "wait_charge", "lift_off", "done", "failed"};
constexpr Transition kLandingTable[] = {
    {0, 1, "airborne"},           {0, 6, "already on the ground"},
    {1, 2, "home reached, vision"}, {1, 4, "home reached, GPS only"},
    {2, 3, "pad valid"},           {2, 4, "pad not found: GPS fallback"},
    {3, 4, "over the pad"},
    {4, 5, "tag loss above blind height"}, {4, 6, "touch-down"}, {4, 9, "timeout"},
    {5, 2, "back at approach height"},
    {6, 8, "charge current"},      {6, 7, "no current, re-land"}, {6, 9, "no current after re-lands"},
    {7, 2, "lifted, vision"},      {7, 4, "lifted, GPS only"},
    {1, 9, "timeout"}, {2, 9, "timeout"}, {3, 9, "timeout"}, {5, 9, "timeout"}, {7, 9, "timeout"},
};

constexpr const char* kEmergencyNames[] = {"start", "descend", "done"};
constexpr Transition kEmergencyTable[] = {
    {0, 1, "descend in place"}, {0, 2, "already on the ground"}, {1, 2, "touch-down (near-zero velocity)"},
};

template <size_t N, size_t M>
constexpr MachineSpec Spec(const char* name, const char* const (&names)[N], const Transition (&t)[M]) {
  return {name, names, static_cast<int32_t>(N), t, static_cast<int32_t>(M)};
}

}  // namespace

const MachineSpec kTakeoffSpec = Spec("takeoff", kTakeoffNames, kTakeoffTable);
const MachineSpec kMissionSpec = Spec("mission", kMissionNames, kMissionTable);
const MachineSpec kLandingSpec = Spec("landing", kLandingNames, kLandingTable);
const MachineSpec kEmergencySpec = Spec("emergency", kEmergencyNames, kEmergencyTable);

const char* ReasonName(Reason r) {
  switch (r) {
    case Reason::kNone: return "none";
    case Reason::kBatteryPreflight: return "battery below the pre-flight limit";
    case Reason::kEstimatorInitTimeout: return "estimator did not initialise";
    case Reason::kSpinUpFailed: return "rotor spin-up check failed";
    case Reason::kTrajectoryRejected: return "trajectory rejected";
    case Reason::kHoldExpired: return "hold expired";
    case Reason::kNoChargeCurrent: return "no charge current after re-landing";
    case Reason::kPadNotFound: return "pad not found, landed on GPS";
    case Reason::kTagLossRetriesExhausted: return "tags lost in every retry, landed on the last estimate";
    case Reason::kTimeout: return "phase timeout";
    case Reason::kCrashDetected: return "crash detected, motors cut";
  }
  return "?";
}

bool TouchdownBeingConfirmed(const LandingState& s) {
  return s.phase == LandingPhase::kDescend && s.touchdown_since_ns >= 0;
}

bool TouchdownBeingConfirmed(const EmergencyState& s) {
  return s.phase == EmergencyPhase::kDescend && s.touchdown_since_ns >= 0;
}

bool SinkStopped(double speed_mps, double ref_below_m, const PilotInputs& in) {
  const bool still = std::abs(in.v_W_mps.z()) < speed_mps;
  const bool blocked = in.z_ref_m < in.p_W_m.z() - ref_below_m;
  return still && blocked;
}

bool TouchdownNow(double speed_mps, double ref_below_m, double thrust_ratio, const PilotInputs& in) {
  const bool light = in.thrust_n < thrust_ratio * in.hover_thrust_n;
  return SinkStopped(speed_mps, ref_below_m, in) && light;
}

// ---- take-off ---------------------------------------------------------------------------------

PilotResult StepTakeoff(const PilotParams& p, const Route& r, const PilotInputs& in, bool battery_ok,
                        TakeoffState* s, PilotOutputs* out) {
  const MachineSpec& m = kTakeoffSpec;
  if (s->since_ns == kNotStepped) s->since_ns = in.t_ns;
  const double dt = Since(s->since_ns, in.t_ns);
  switch (s->phase) {
    case TakeoffPhase::kPreflight:
      if (battery_ok) {
        out->estimator_init = true;  // the paper re-initialises the filter before every take-off
        out->init_on_pad = in.contact;
        Go(m, TakeoffPhase::kInitEstimator, in.t_ns, s);
      } else {
        s->reason = Reason::kBatteryPreflight;
        Go(m, TakeoffPhase::kFailed, in.t_ns, s);
      }
      break;
    case TakeoffPhase::kInitEstimator:
      // Ready only after the filter has left its old state (status 1) and come back: the
      // command reaches it one tick later, so the first status seen may still be the old "ok".
      if (in.nav_status == estimator::Status::kInitialising ||
          in.nav_status == estimator::Status::kUninitialised) {
        s->init_started = true;
      }
      if (s->init_started && in.nav_status == estimator::Status::kOk) {
        Go(m, TakeoffPhase::kSpinUp, in.t_ns, s);
      } else if (dt > p.estimator_init_timeout_s) {
        s->reason = Reason::kEstimatorInitTimeout;
        Go(m, TakeoffPhase::kFailed, in.t_ns, s);
      }
      break;
    case TakeoffPhase::kSpinUp:
      out->motors = MotorMode::kIdle;
      if (dt > 0.75 * p.spinup_s) {
        s->spinup_ok = in.rotors_commanded && in.worst_rotor_error <= p.spinup_tolerance;
      }
      if (dt >= p.spinup_s) {
        if (s->spinup_ok && NavUsable(in)) {
          out->motors = MotorMode::kFly;
          out->store_home = true;
          out->home_W_m = in.p_W_m;
          // From the estimate: the last reference is the previous landing's, below the ground
          // and in the frame of the estimate before this take-off re-initialised it (an 11 h
          // survey campaign tipped over on a 0.73 m jump between the two).
          Emit(FromGround(Vertical(p.climb_speed_mps, r.home_W_m.z() + r.takeoff_altitude_m)), out);
          Go(m, TakeoffPhase::kClimb, in.t_ns, s);
        } else {
          s->reason = Reason::kSpinUpFailed;
          out->motors = MotorMode::kOff;
          Go(m, TakeoffPhase::kFailed, in.t_ns, s);
        }
      }
      break;
    case TakeoffPhase::kClimb:
      out->motors = MotorMode::kFly;
      if (in.traj_done) {
        Go(m, TakeoffPhase::kDone, in.t_ns, s);
      } else if (in.traj_rejected || dt > p.timeout_s) {
        s->reason = in.traj_rejected ? Reason::kTrajectoryRejected : Reason::kTimeout;
        Go(m, TakeoffPhase::kFailed, in.t_ns, s);
      }
      break;
    case TakeoffPhase::kDone:
      out->motors = MotorMode::kFly;
      return PilotResult::kDone;
    case TakeoffPhase::kFailed:
      out->motors = in.airborne ? MotorMode::kFly : MotorMode::kOff;  // the master decides next
      return PilotResult::kFailed;
  }
  if (s->phase == TakeoffPhase::kDone) return PilotResult::kDone;
  if (s->phase == TakeoffPhase::kFailed) return PilotResult::kFailed;
  return PilotResult::kRunning;
}

// ---- mission ------------------------------------------------------------------------------------

namespace {
Motion RouteFrom(const Route& r, int32_t first) {
  Motion m;
  m.kind = Motion::kWaypoints;
  for (size_t i = static_cast<size_t>(first); i < r.waypoints.size(); ++i) m.waypoints.push_back(r.waypoints[i]);
  return m;
}
}  // namespace

PilotResult StepMission(const PilotParams& p, const Route& r, const PilotInputs& in, bool hold,
                        MissionState* s, PilotOutputs* out) {
  const MachineSpec& m = kMissionSpec;
  if (s->since_ns == kNotStepped) s->since_ns = s->started_ns = in.t_ns;
  const double dt = Since(s->since_ns, in.t_ns);
  out->motors = MotorMode::kFly;
  switch (s->phase) {
    case MissionPhase::kStart:
      s->next_waypoint = s->first_waypoint = 0;
      if (r.waypoints.empty()) {
        Go(m, MissionPhase::kDone, in.t_ns, s);
      } else {
        Emit(RouteFrom(r, 0), out);
        Go(m, MissionPhase::kFlying, in.t_ns, s);
      }
      break;
    case MissionPhase::kFlying: {
      const int32_t reached = s->first_waypoint + in.traj_waypoint + 1;
      if (in.traj_waypoint >= 0 && reached > s->next_waypoint) {
        s->next_waypoint = reached;
        out->capture = true;  // a waypoint reached
        out->capture_waypoint = reached - 1;
      }
      const double flown_s = Since(s->started_ns, in.t_ns);
      if (hold) {
        Motion h;
        h.kind = Motion::kHold;
        h.hold_p_W_m = in.p_W_m;
        h.hold_yaw_rad = in.yaw_rad;
        Emit(h, out);
        Go(m, MissionPhase::kHolding, in.t_ns, s);
      } else if (in.traj_done) {
        ++s->passes;
        if (r.continuous && flown_s + r.planned_duration_s <= p.max_flight_s) {
          s->next_waypoint = s->first_waypoint = 0;
          Emit(RouteFrom(r, 0), out);
          Go(m, MissionPhase::kFlying, in.t_ns, s);
        } else {
          Go(m, MissionPhase::kDone, in.t_ns, s);
        }
      } else if (in.traj_rejected || flown_s > p.max_flight_s + r.planned_duration_s) {
        s->reason = in.traj_rejected ? Reason::kTrajectoryRejected : Reason::kTimeout;
        Go(m, MissionPhase::kFailed, in.t_ns, s);
      }
      break;
    }
    case MissionPhase::kHolding:
      if (!hold) {
        const int32_t from = s->next_waypoint < static_cast<int32_t>(r.waypoints.size()) ? s->next_waypoint : 0;
        s->first_waypoint = from;
        Emit(RouteFrom(r, from), out);
        Go(m, MissionPhase::kFlying, in.t_ns, s);
      } else if (dt > p.hold_timeout_s) {
        s->reason = Reason::kHoldExpired;
        Go(m, MissionPhase::kFailed, in.t_ns, s);
      }
      break;
    case MissionPhase::kDone:
    case MissionPhase::kFailed:
      break;
  }
  // The camera streams on the leg to a `camera` waypoint and while at it (its hover included:
  // by then it counts as reached).
  if (s->phase == MissionPhase::kFlying || s->phase == MissionPhase::kHolding) {
    const auto cam = [&](int32_t i) { return i >= 0 && i < static_cast<int32_t>(r.camera.size()) && r.camera[i]; };
    out->camera_on = cam(s->next_waypoint) || cam(s->next_waypoint - 1);
  }
  if (s->phase == MissionPhase::kDone) return PilotResult::kDone;
  if (s->phase == MissionPhase::kFailed) return PilotResult::kFailed;
  return PilotResult::kRunning;
}

// ---- landing ------------------------------------------------------------------------------------

namespace {

// Constant-speed descent over `target` (only the ground stops it), updatable as the target moves.
Motion DescentMotion(const Route& r, const Eigen::Vector2d& target_W_m, double yaw_rad) {
  Motion d = Vertical(-r.descent_speed_mps, r.home_W_m.z() - 5.0);
  d.track_xy = true;
  d.hold_p_W_m << target_W_m, r.home_W_m.z();
  d.hold_yaw_rad = yaw_rad;
  return d;
}

void StartDescent(const Route& r, const PilotInputs& in, bool on_vision, LandingState* s, PilotOutputs* out) {
  if (on_vision) {
    s->target_W_m = in.p_WP_m.head<2>();
    s->target_yaw_rad = in.pad_yaw_rad;
  } else if (!s->fallback || s->tag_retries == 0) {
    s->target_W_m = r.home_W_m.head<2>();  // GPS only: straight down over home
    s->target_yaw_rad = r.home_yaw_rad;
  }  // (retries used up: keep the last pad estimate as the target)
  s->on_vision = on_vision;
  s->touchdown_since_ns = -1;
  s->level_since_ns = -1;
  s->level_on_legs = false;
  s->paused = false;
  Emit(DescentMotion(r, s->target_W_m, s->target_yaw_rad), out);
}

// The descent goes down only while the vehicle is still over its target: it holds height while
// the lateral speed or the distance to the target is too large, and goes on once both settle.
void PaceDescent(const PilotParams& p, const Route& r, const PilotInputs& in, LandingState* s,
                 PilotOutputs* out) {
  const double v_xy = in.v_W_mps.head<2>().norm();
  const double e_xy = (in.p_W_m.head<2>() - s->target_W_m).norm();
  if (!s->paused) {
    if (s->descent_pauses >= p.max_descent_pauses ||
        (v_xy <= p.descent_max_lateral_mps && e_xy <= p.descent_max_error_m)) {
      return;
    }
    s->paused = true;
    ++s->descent_pauses;
    s->pause_since_ns = in.t_ns;
    s->settled_since_ns = -1;
    s->touchdown_since_ns = -1;
    Motion h;
    h.kind = Motion::kHold;
    h.hold_p_W_m << s->target_W_m, std::max(in.p_W_m.z(), r.home_W_m.z() + p.descent_pause_floor_m);
    h.hold_yaw_rad = s->target_yaw_rad;
    Emit(h, out);
    return;
  }
  const bool settled = v_xy < p.descent_resume_lateral_mps && e_xy < p.descent_resume_error_m;
  if (!settled) {
    s->settled_since_ns = -1;
  } else if (s->settled_since_ns < 0) {
    s->settled_since_ns = in.t_ns;
  }
  const bool resume = (settled && Since(s->settled_since_ns, in.t_ns) >= p.descent_resume_s) ||
                      Since(s->pause_since_ns, in.t_ns) >= p.descent_pause_max_s;
  if (!resume) return;
  s->paused = false;
  s->touchdown_since_ns = -1;
  Emit(DescentMotion(r, s->target_W_m, s->target_yaw_rad), out);
}

// The last centimetres of the descent on vision are flown level. Leaning into the wind, the
// vehicle touched with its upwind leg first; the impact swung it level about that leg and
// kicked it downwind (seed 778, 5 m/s: +0.19 m/s in 30 ms, +0.026 m), and the wind, no longer
// leaned against, pushed it further while it settled. Level from just above the legs' contact
// the wind drifts it a few millimetres before they touch. Only while GPS aids: then the height
// over the pad is the tags' (in an outage it is the baro's against an old anchor: campaign
// 4100000 run 176 read 0.17 m low, flew level from 0.43 m in gusts σ 1.85 m/s, was blown 4.9 m
// off the pad and tipped over). Never in a pause (holding height level, the wind carried it
// away: seed 9510, airframe 362). For at most touchdown_level_max_s unless the legs are down,
// then until the motors stop, since a horizontal loop re-engaged there tilts the vehicle about
// a leg (a 0.5 s cap with this latch: 2σ about the pad 0.151 m against 0.137 m at 2 s).
void FlyLevelAtTheEnd(const PilotParams& p, const PilotInputs& in, double height_m, LandingState* s,
                      PilotOutputs* out) {
  const bool low = s->on_vision && in.pad_initialised && in.gps_aiding && height_m < p.touchdown_level_height_m;
  if (!low || s->paused) {
    s->level_since_ns = -1;
    s->level_on_legs = false;
    return;
  }
  if (s->level_since_ns < 0) s->level_since_ns = in.t_ns;
  // On the legs: the sink stopped although the reference descends (the touch-down's test
  // without its thrust condition, which the controller takes a few tenths to meet). Latched:
  // the legs' bounces flicker the estimated sink, and a loop re-engaged between them tilted
  // the vehicle about a leg (2σ about the pad 0.184 m unlatched against 0.137 m).
  if (!s->level_on_legs) {
    s->level_on_legs = s->touchdown_since_ns >= 0 ||
                       (Since(s->level_since_ns, in.t_ns) < p.touchdown_level_max_s &&
                        SinkStopped(p.touchdown_speed_mps, p.touchdown_ref_below_m, in));
  }
  out->level = s->level_on_legs || Since(s->level_since_ns, in.t_ns) < p.touchdown_level_max_s;
}

// Hover where the pad estimate (or home) is, at the approach height.
void ClimbToApproach(const Route& r, const LandingState& s, PilotOutputs* out) {
  Motion c;
  c.kind = Motion::kVertical;
  c.v_z_mps = 0.5 * r.descent_speed_mps + 0.5;
  c.z_stop_m = r.home_W_m.z() + r.approach_altitude_m;
  c.track_xy = true;
  c.hold_p_W_m << s.target_W_m, r.home_W_m.z();
  c.hold_yaw_rad = s.target_yaw_rad;
  Emit(c, out);
}

}  // namespace

PilotResult StepLanding(const PilotParams& p, const Route& r, const PilotInputs& in, LandingState* s,
                        PilotOutputs* out) {
  const MachineSpec& m = kLandingSpec;
  if (s->since_ns == kNotStepped) s->since_ns = in.t_ns;
  const double dt = Since(s->since_ns, in.t_ns);
  out->motors = MotorMode::kFly;
  const bool airborne_phase = s->phase != LandingPhase::kStart && s->phase != LandingPhase::kWaitCharge &&
                              s->phase != LandingPhase::kDone && s->phase != LandingPhase::kFailed;
  if (airborne_phase && dt > p.timeout_s) {
    s->reason = Reason::kTimeout;
    Go(m, LandingPhase::kFailed, in.t_ns, s);
  }
  switch (s->phase) {
    case LandingPhase::kStart:
      s->target_W_m = r.home_W_m.head<2>();
      s->target_yaw_rad = r.home_yaw_rad;
      if (!in.airborne) {
        out->motors = MotorMode::kOff;
        Go(m, LandingPhase::kWaitCharge, in.t_ns, s);
      } else {
        Emit(To(r.home_W_m + Eigen::Vector3d(0, 0, r.approach_altitude_m), r.home_yaw_rad, 2.0), out);
        Go(m, LandingPhase::kReturn, in.t_ns, s);
      }
      break;
    case LandingPhase::kReturn:
      // GPS lost: the camera streams on the way home, for its ground velocity (vision's flow).
      out->camera_on = !in.gps_aiding;
      if (in.traj_done || in.traj_rejected) {
        if (p.vision_landing) {
          Go(m, LandingPhase::kApproach, in.t_ns, s);
        } else {
          StartDescent(r, in, false, s, out);
          Go(m, LandingPhase::kDescend, in.t_ns, s);
        }
      }
      break;
    case LandingPhase::kApproach:
      out->camera_on = true;
      if (in.pad_valid) {
        s->search_climb = false;  // Align brings it down to the approach height over the pad
        s->target_W_m = in.p_WP_m.head<2>();
        s->target_yaw_rad = in.pad_yaw_rad;
        Emit(To(Eigen::Vector3d(in.p_WP_m.x(), in.p_WP_m.y(), r.home_W_m.z() + r.approach_altitude_m),
                in.pad_yaw_rad, 1.0),
             out);
        Go(m, LandingPhase::kAlign, in.t_ns, s);
      } else if (!in.gps_aiding) {
        s->gps_lost = true;
        if (!s->search_climb && p.search_height_m > r.approach_altitude_m &&
            Since(s->since_ns, in.t_ns) >= p.search_after_s) {
          s->search_climb = true;
          Emit(To(r.home_W_m + Eigen::Vector3d(0, 0, p.search_height_m), r.home_yaw_rad, 1.0), out);
        }
      } else if (s->gps_lost) {
        // GPS is back (the estimator reset onto it): the search so far was somewhere else.
        s->gps_lost = false;
        s->since_ns = in.t_ns;
        if (s->search_climb) {
          s->search_climb = false;
          Emit(To(r.home_W_m + Eigen::Vector3d(0, 0, r.approach_altitude_m), r.home_yaw_rad, 1.0), out);
        }
      }
      if (s->phase == LandingPhase::kApproach && !in.pad_valid &&
          Since(s->since_ns, in.t_ns) >= p.approach_timeout_s + (s->gps_lost ? p.approach_gps_wait_s : 0.0)) {
        s->fallback = true;
        s->reason = Reason::kPadNotFound;
        StartDescent(r, in, false, s, out);
        Go(m, LandingPhase::kDescend, in.t_ns, s);
      }
      break;
    case LandingPhase::kAlign:
      out->camera_on = true;
      if (in.traj_done || in.traj_rejected) {
        StartDescent(r, in, true, s, out);
        Go(m, LandingPhase::kDescend, in.t_ns, s);
      }
      break;
    case LandingPhase::kDescend: {
      // Over the pad the camera has measured the landing point in the estimator's frame: the
      // height over it, not over the home stored at take-off. The estimator's vertical wanders
      // with GPS and baro over a sortie (0.76 m after a 10 min survey, seed 48001 sortie 21:
      // on the ground it read 0.88 m, called the tags lost, climbed and retried twice).
      const double height_m =
          s->on_vision && in.pad_initialised ? in.p_W_m.z() - in.p_WP_m.z() : in.p_W_m.z() - r.home_W_m.z();
      out->camera_on = s->on_vision && height_m > p.camera_off_height_m;
      if (s->on_vision && in.pad_initialised && (in.p_WP_m.head<2>() - s->target_W_m).norm() > 0.005) {
        // The estimate moved (converging, or the vehicle's own position drifting): follow it.
        s->target_W_m = in.p_WP_m.head<2>();
        s->target_yaw_rad = in.pad_yaw_rad;
        out->update_motion = true;
        out->motion = DescentMotion(r, s->target_W_m, s->target_yaw_rad);
      }
      const bool tags_gone = in.pad_age_s > p.tag_loss_s;
      if (s->on_vision && tags_gone && height_m > p.blind_height_m) {
        if (s->tag_retries < p.max_tag_retries) {
          ++s->tag_retries;
          ClimbToApproach(r, *s, out);
          Go(m, LandingPhase::kRetryClimb, in.t_ns, s);
          break;
        }
        // Out of retries: the defined fallback lands on the last pad estimate, camera off.
        s->fallback = true;
        s->reason = Reason::kTagLossRetriesExhausted;
        StartDescent(r, in, false, s, out);
      }
      if (s->phase == LandingPhase::kDescend) PaceDescent(p, r, in, s, out);
      if (s->phase == LandingPhase::kDescend) FlyLevelAtTheEnd(p, in, height_m, s, out);
      if (!s->paused &&
          TouchdownNow(p.touchdown_speed_mps, p.touchdown_ref_below_m, p.touchdown_thrust_ratio, in)) {
        if (s->touchdown_since_ns < 0) s->touchdown_since_ns = in.t_ns;
        if (Since(s->touchdown_since_ns, in.t_ns) >= p.touchdown_hold_s) {
          out->motors = MotorMode::kOff;
          s->touchdown_W_m = in.p_W_m;
          s->charge_since_ns = -1;
          Go(m, LandingPhase::kWaitCharge, in.t_ns, s);
        }
      } else {
        s->touchdown_since_ns = -1;
      }
      break;
    }
    case LandingPhase::kRetryClimb:
      out->camera_on = true;
      if (in.traj_done || in.traj_rejected) Go(m, LandingPhase::kApproach, in.t_ns, s);
      break;
    case LandingPhase::kWaitCharge:
      out->motors = MotorMode::kOff;
      if (in.contact && in.charge_current_a > 0.3) {
        if (s->charge_since_ns < 0) s->charge_since_ns = in.t_ns;
        if (Since(s->charge_since_ns, in.t_ns) >= 1.0) Go(m, LandingPhase::kDone, in.t_ns, s);
      } else {
        s->charge_since_ns = -1;
        if (dt > p.charge_wait_s) {
          if (s->relands < p.max_relands) {
            ++s->relands;
            s->climb_sent = false;
            Go(m, LandingPhase::kLiftOff, in.t_ns, s);
          } else {
            s->reason = Reason::kNoChargeCurrent;
            Go(m, LandingPhase::kFailed, in.t_ns, s);
          }
        }
      }
      break;
    case LandingPhase::kLiftOff:
      // One second at idle (the rotors spin up), then climb off the contacts and land again.
      if (dt < 1.0) {
        out->motors = MotorMode::kIdle;
      } else if (!s->climb_sent) {
        s->climb_sent = true;
        Emit(FromGround(Vertical(p.climb_speed_mps, r.home_W_m.z() + p.reland_height_m)), out);
      } else if (in.traj_done || in.traj_rejected) {
        if (p.vision_landing) {
          Go(m, LandingPhase::kApproach, in.t_ns, s);
        } else {
          StartDescent(r, in, false, s, out);
          Go(m, LandingPhase::kDescend, in.t_ns, s);
        }
      }
      break;
    case LandingPhase::kDone:
    case LandingPhase::kFailed:
      out->motors = MotorMode::kOff;
      break;
  }
  if (s->phase == LandingPhase::kDone) return PilotResult::kDone;
  if (s->phase == LandingPhase::kFailed) return PilotResult::kFailed;
  return PilotResult::kRunning;
}

// ---- emergency landing ------------------------------------------------------------------------------

PilotResult StepEmergency(const PilotParams& p, const PilotInputs& in, EmergencyState* s, PilotOutputs* out) {
  const MachineSpec& m = kEmergencySpec;
  if (s->since_ns == kNotStepped) s->since_ns = in.t_ns;
  switch (s->phase) {
    case EmergencyPhase::kStart:
      if (!in.airborne) {
        Go(m, EmergencyPhase::kDone, in.t_ns, s);
        break;
      }
      s->on_nav = NavUsable(in);
      if (s->on_nav) {
        Motion d = Vertical(-p.emergency_descent_mps, in.p_W_m.z() - 1000.0);
        d.track_xy = true;
        d.hold_p_W_m = in.p_W_m;
        d.hold_yaw_rad = in.yaw_rad;
        Emit(d, out);
      }
      Go(m, EmergencyPhase::kDescend, in.t_ns, s);
      [[fallthrough]];
    case EmergencyPhase::kDescend: {
      if (s->on_nav && !NavUsable(in)) s->on_nav = false;  // the estimate failed on the way down
      out->motors = s->on_nav ? MotorMode::kFly : MotorMode::kDescend;
      // Near-zero velocity with the thrust backed off: on the nav path the reference is also
      // below (it cannot fire while hovering); the attitude-level descent has no reference.
      const bool down = s->on_nav ? TouchdownNow(p.emergency_touchdown_speed_mps, p.touchdown_ref_below_m,
                                                 p.touchdown_thrust_ratio, in)
                                  : in.v_W_mps.norm() < p.emergency_touchdown_speed_mps &&
                                        in.thrust_n < p.touchdown_thrust_ratio * in.hover_thrust_n;
      if (!s->on_nav && Since(s->since_ns, in.t_ns) >= p.emergency_blind_max_s) {
        out->motors = MotorMode::kOff;  // the blind descent has had time to reach the ground
        Go(m, EmergencyPhase::kDone, in.t_ns, s);
        break;
      }
      if (down) {
        if (s->touchdown_since_ns < 0) s->touchdown_since_ns = in.t_ns;
        if (Since(s->touchdown_since_ns, in.t_ns) >= p.emergency_touchdown_hold_s) {
          out->motors = MotorMode::kOff;
          Go(m, EmergencyPhase::kDone, in.t_ns, s);
        }
      } else {
        s->touchdown_since_ns = -1;
      }
      break;
    }
    case EmergencyPhase::kDone:
      out->motors = MotorMode::kOff;
      break;
  }
  return s->phase == EmergencyPhase::kDone ? PilotResult::kDone : PilotResult::kRunning;
}

}  // namespace roost::autonomy
