#include "modules/trajectory/trajectory_module.h"

#include <algorithm>
#include <cmath>

#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/trajectory/core/trajectory.h"
#include "modules/trajectory/msgs.h"
#include "modules/trajectory/reflection.h"

namespace roost::trajectory {
namespace {

struct GeneratorParams {
  Limits vehicle;                // feasibility limits of the airframe
  double vertical_ramp_s = 1.0;  // velocity ramp of take-off and descent
  static constexpr std::string_view kTypeName = "roost.trajectory.GeneratorParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "vehicle", s.vehicle);
    v(2, "vertical_ramp_s", s.vertical_ramp_s, {.unit = "s", .min = 0.05, .max = 10});
  }
};

struct GeneratorState {
  int32_t request_id = 0;
  int64_t request_seq = 0;
  RequestKind kind = RequestKind::kHold;
  TrajectoryState state = TrajectoryState::kIdle;
  int32_t reject_code = 0;
  int64_t start_t_ns = 0;
  Trajectory traj;
  std::vector<double> waypoint_end_s;  // when each waypoint (hover included) is done
  Eigen::Vector3d hold_p_W_m = Eigen::Vector3d::Zero();
  double hold_yaw_rad = 0.0;
  double v_z_mps = 0.0, z_stop_m = 0.0;
  bool have_setpoint = false;
  Eigen::Vector3d last_p_W_m = Eigen::Vector3d::Zero();
  double last_yaw_rad = 0.0;
  // The estimator's resets since the plan was made, summed: the plan is in the frame it was
  // made in, the setpoint in the estimator's frame of now.
  int32_t nav_reset_counter = -1;  // -1: not yet seen
  Eigen::Vector3d plan_offset_W_m = Eigen::Vector3d::Zero();
  static constexpr std::string_view kTypeName = "roost.trajectory.GeneratorState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "request_id", s.request_id);
    v(2, "request_seq", s.request_seq);
    v(3, "kind", s.kind);
    v(4, "state", s.state);
    v(5, "reject_code", s.reject_code);
    v(6, "start_t_ns", s.start_t_ns, {.unit = "ns"});
    v(7, "traj", s.traj);
    v(8, "waypoint_end_s", s.waypoint_end_s, {.unit = "s"});
    v(9, "hold_p_W_m", s.hold_p_W_m, {.unit = "m"});
    v(10, "hold_yaw_rad", s.hold_yaw_rad, {.unit = "rad"});
    v(11, "v_z_mps", s.v_z_mps, {.unit = "m/s"});
    v(12, "z_stop_m", s.z_stop_m, {.unit = "m"});
    v(13, "have_setpoint", s.have_setpoint);
    v(14, "last_p_W_m", s.last_p_W_m, {.unit = "m"});
    v(15, "last_yaw_rad", s.last_yaw_rad, {.unit = "rad"});
    v(16, "nav_reset_counter", s.nav_reset_counter);
    v(17, "plan_offset_W_m", s.plan_offset_W_m, {.unit = "m"});
  }
};

class GeneratorModule final : public StatefulModule<GeneratorState> {
 public:
  explicit GeneratorModule(ModuleInit& init) : p_(init.Params<GeneratorParams>()) {
    init.Declare("request", &request_);
    init.Declare("nav", &nav_);
    init.Declare("setpoint", &setpoint_);
    init.Declare("status", &status_);
  }

  void Step(const TickContext& ctx) override {
    FollowNavReset();
    if (request_.seq() != state_.request_seq) {
      state_.request_seq = request_.seq();
      const TrajectoryRequest& r = request_.Get();
      if (r.id != state_.request_id) {
        Start(r, ctx.t_ns);
      } else if (r.kind == RequestKind::kVertical && r.track_xy && state_.kind == RequestKind::kVertical) {
        state_.hold_p_W_m.head<2>() = r.hold_p_W_m.head<2>();  // the point moved: follow it
        state_.hold_yaw_rad = r.hold_yaw_rad;
      }
    }
    const double t = static_cast<double>(ctx.t_ns - state_.start_t_ns) * 1e-9;
    TrajectorySetpoint& sp = setpoint_.Mutable();
    sp = TrajectorySetpoint{};
    sp.t_ns = ctx.t_ns;
    sp.valid = state_.have_setpoint;
    int32_t wp_index = -1;
    if (state_.kind == RequestKind::kWaypoints && state_.state == TrajectoryState::kActive) {
      const Sample s = Evaluate(state_.traj, t, p_.vehicle.gravity_mps2);
      sp.p_W_m = s.p_W_m + state_.plan_offset_W_m;
      sp.v_W_mps = s.v_W_mps;
      sp.a_W_mps2 = s.a_W_mps2;
      sp.j_W_mps3 = s.j_W_mps3;
      sp.yaw_rad = s.yaw_rad;
      sp.yaw_rate_radps = s.yaw_rate_radps;
      sp.omega_ff_B_radps = s.omega_B_radps;
      for (size_t i = 0; i < state_.waypoint_end_s.size(); ++i) {
        if (t >= state_.waypoint_end_s[i]) wp_index = static_cast<int32_t>(i);
      }
      if (t >= state_.traj.duration_s) {
        state_.state = TrajectoryState::kDone;
        state_.hold_p_W_m = sp.p_W_m;
        state_.hold_yaw_rad = s.yaw_rad;
      }
    } else if (state_.kind == RequestKind::kVertical && state_.state == TrajectoryState::kActive) {
      SampleVertical(t, &sp);
    } else {
      sp.p_W_m = state_.hold_p_W_m;
      sp.yaw_rad = state_.hold_yaw_rad;
    }
    state_.last_p_W_m = sp.p_W_m;
    state_.last_yaw_rad = sp.yaw_rad;
    setpoint_.Commit(ctx);
    TrajectoryStatus& st = status_.Mutable();
    st.t_ns = ctx.t_ns;
    st.request_id = state_.request_id;
    st.state = state_.state;
    st.elapsed_s = t;
    st.duration_s = state_.traj.duration_s;
    st.waypoint_index = wp_index;
    st.reject_code = state_.reject_code;
    st.z_ref_m = state_.last_p_W_m.z();
    status_.Commit(ctx);
  }

 private:
  // A deliberate step of the estimate (estimator.nav reset_dp_W_m) steps every point of the
  // plan and the hold with it: a point in the estimator's frame stays on the same spot of the
  // world. (The position controller's reference model steps too, control_modules.cc.) Without
  // it a GPS jump accepted in the final descent left the setpoint metres off: campaign 3700000
  // run 17, a 33° lunge at 0.9 m and a crash.
  void FollowNavReset() {
    const estimator::NavState& n = nav_.Get();
    if (state_.nav_reset_counter < 0 || n.reset_counter < state_.nav_reset_counter) {
      state_.nav_reset_counter = n.reset_counter;
      return;
    }
    if (n.reset_counter == state_.nav_reset_counter) return;
    state_.nav_reset_counter = n.reset_counter;
    // A reset onto a pad fix moved the vehicle, not the frame: the plan (over the pad) stays, and
    // the position loop's reference model carries the vehicle over to it.
    if (n.reset_onto_pad) return;
    const Eigen::Vector3d& dp = n.reset_dp_W_m;
    state_.plan_offset_W_m += dp;
    state_.hold_p_W_m += dp;
    state_.last_p_W_m += dp;
    state_.z_stop_m += dp.z();
  }

  void Start(const TrajectoryRequest& r, int64_t t_ns) {
    state_.request_id = r.id;
    state_.plan_offset_W_m.setZero();  // planned from now, in the frame of now
    state_.start_t_ns = t_ns;
    state_.reject_code = 0;
    // Continue from where the reference is, or from the estimate when there is none yet or the
    // request says so (a take-off: the last reference belongs to the previous landing).
    const estimator::NavState& n = nav_.Get();
    const bool continue_reference = state_.have_setpoint && !r.from_estimate;
    const Eigen::Vector3d from_p = continue_reference ? state_.last_p_W_m : n.p_WB_m;
    const double from_yaw = continue_reference ? state_.last_yaw_rad : estimator::Yaw(n.q_WB);
    state_.have_setpoint = true;
    state_.traj = Trajectory{};
    state_.waypoint_end_s.clear();
    state_.kind = r.kind;
    if (r.kind == RequestKind::kHold) {
      state_.hold_p_W_m = r.hold_p_W_m;
      state_.hold_yaw_rad = r.hold_yaw_rad;
      state_.state = TrajectoryState::kDone;
      return;
    }
    state_.hold_p_W_m = from_p;
    state_.hold_yaw_rad = from_yaw;
    if (r.kind == RequestKind::kVertical) {
      if (r.track_xy) {
        state_.hold_p_W_m.head<2>() = r.hold_p_W_m.head<2>();
        state_.hold_yaw_rad = r.hold_yaw_rad;
      }
      state_.v_z_mps = r.v_z_mps;
      state_.z_stop_m = r.z_stop_m;
      state_.state = TrajectoryState::kActive;
      return;
    }
    Limits l = p_.vehicle;
    l.max_speed_mps = std::min(l.max_speed_mps, r.max_speed_mps);
    l.max_accel_mps2 = std::min(l.max_accel_mps2, r.max_accel_mps2);
    l.max_vertical_speed_mps = std::min(l.max_vertical_speed_mps, r.max_vertical_speed_mps);
    std::vector<Waypoint> wps;
    for (const WaypointMsg& w : r.waypoints) wps.push_back({w.p_W_m, w.yaw_rad, w.hover_s});
    Feasibility f;
    if (!Plan({from_p, from_yaw, 0.0}, wps, l, &state_.traj, &f)) {
      state_.state = TrajectoryState::kRejected;
      state_.reject_code = wps.empty() ? 1 : (f.reason.find("hover") != std::string::npos ? 2 : 3);
      state_.kind = RequestKind::kHold;
      return;
    }
    state_.waypoint_end_s = state_.traj.waypoint_done_s;
    state_.state = TrajectoryState::kActive;
  }

  // Trapezoidal vertical speed: ramp to v_z, cruise, ramp down to stop at z_stop_m.
  void SampleVertical(double t, TrajectorySetpoint* sp) {
    const double z0 = state_.hold_p_W_m.z();
    const double dir = state_.v_z_mps >= 0 ? 1.0 : -1.0;
    const double D = std::max(0.0, dir * (state_.z_stop_m - z0));
    double v = std::abs(state_.v_z_mps);
    const double a = v / p_.vertical_ramp_s;
    double t_acc = p_.vertical_ramp_s;
    if (v * t_acc > D) {  // too short to reach full speed
      v = std::sqrt(D * a);
      t_acc = v / a;
    }
    const double d_acc = 0.5 * v * t_acc;
    const double t_cruise = v > 0 ? (D - 2 * d_acc) / v : 0.0;
    const double t_end = 2 * t_acc + t_cruise;
    double s, sv, sa;
    if (t < t_acc) {
      s = 0.5 * a * t * t, sv = a * t, sa = a;
    } else if (t < t_acc + t_cruise) {
      s = d_acc + v * (t - t_acc), sv = v, sa = 0;
    } else if (t < t_end) {
      const double u = t_end - t;
      s = D - 0.5 * a * u * u, sv = a * u, sa = -a;
    } else {
      s = D, sv = 0, sa = 0;
      state_.state = TrajectoryState::kDone;
    }
    sp->p_W_m = state_.hold_p_W_m + Eigen::Vector3d(0, 0, dir * s);
    sp->v_W_mps = Eigen::Vector3d(0, 0, dir * sv);
    sp->a_W_mps2 = Eigen::Vector3d(0, 0, dir * sa);
    sp->yaw_rad = state_.hold_yaw_rad;
    if (state_.state == TrajectoryState::kDone) {
      state_.hold_p_W_m = sp->p_W_m;
      state_.kind = RequestKind::kHold;
    }
  }

  GeneratorParams p_;
  Input<TrajectoryRequest> request_;
  Input<estimator::NavState> nav_;
  Output<TrajectorySetpoint> setpoint_;
  Output<TrajectoryStatus> status_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"trajectory.generator",
          "stack: minimum-snap waypoint trajectories and vertical profiles, sampled at 20 Hz",
          &Make<GeneratorModule>});
}

}  // namespace roost::trajectory
