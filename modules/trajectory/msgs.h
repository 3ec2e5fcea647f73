// Trajectory requests (from the sequencer or the autopilots), status and the 20 Hz setpoint
// the position controller interpolates. Schemas: logs/proto (generated).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/reflect.h"

namespace roost::trajectory {

struct WaypointMsg {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double hover_s = 0.0;
  static constexpr std::string_view kTypeName = "roost.trajectory.WaypointMsg";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "p_W_m", s.p_W_m, {.unit = "m", .doc = "site ENU"});
    v(2, "yaw_rad", s.yaw_rad, {.unit = "rad"});
    v(3, "hover_s", s.hover_s, {.unit = "s", .doc = "> 0: stop and hover this long"});
  }
};

enum class RequestKind : int32_t { kHold = 0, kWaypoints = 1, kVertical = 2 };

// A new id replaces whatever is running. kWaypoints plans from the current reference (or the
// estimate when none runs) through the waypoints; kVertical climbs or descends at v_z_mps from
// the current reference until z_stop_m (velocity-controlled take-off, constant-speed descent).
struct TrajectoryRequest {
  int64_t t_ns = 0;
  int32_t id = 0;
  RequestKind kind = RequestKind::kHold;
  std::vector<WaypointMsg> waypoints;
  Eigen::Vector3d hold_p_W_m = Eigen::Vector3d::Zero();
  double hold_yaw_rad = 0.0;
  double v_z_mps = 0.0;
  double z_stop_m = 0.0;
  double max_speed_mps = 3.0;
  double max_accel_mps2 = 2.0;
  double max_vertical_speed_mps = 1.5;
  // Vertical only: fly the profile over hold_p_W_m's x, y and hold_yaw_rad; the same id written
  // again moves that point without restarting the profile (a landing following the pad).
  bool track_xy = false;
  // Start at the current estimate, not where the last reference ended: a take-off from the
  // ground, where the last reference is the previous landing's (it ran below the ground, and in
  // the frame of an estimate that has since been re-initialised).
  bool from_estimate = false;
  static constexpr std::string_view kTypeName = "roost.trajectory.TrajectoryRequest";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "id", s.id, {.doc = "a new value starts this request"});
    v(3, "kind", s.kind, {.doc = "0 hold, 1 waypoints, 2 vertical"});
    v(4, "waypoints", s.waypoints);
    v(5, "hold_p_W_m", s.hold_p_W_m, {.unit = "m"});
    v(6, "hold_yaw_rad", s.hold_yaw_rad, {.unit = "rad"});
    v(7, "v_z_mps", s.v_z_mps, {.unit = "m/s"});
    v(8, "z_stop_m", s.z_stop_m, {.unit = "m", .doc = "vertical: stop (hold) at this height"});
    v(9, "max_speed_mps", s.max_speed_mps, {.unit = "m/s"});
    v(10, "max_accel_mps2", s.max_accel_mps2, {.unit = "m/s^2"});
    v(11, "max_vertical_speed_mps", s.max_vertical_speed_mps, {.unit = "m/s"});
    v(12, "track_xy", s.track_xy, {.doc = "vertical: over hold_p_W_m (x, y), updatable"});
    v(13, "from_estimate", s.from_estimate, {.doc = "start at the estimate, not the last reference (take-off)"});
  }
};

enum class TrajectoryState : int32_t { kIdle = 0, kActive = 1, kDone = 2, kRejected = 3 };

struct TrajectoryStatus {
  int64_t t_ns = 0;
  int32_t request_id = 0;
  TrajectoryState state = TrajectoryState::kIdle;
  double elapsed_s = 0.0;
  double duration_s = 0.0;
  int32_t waypoint_index = -1;  // last waypoint reached
  int32_t reject_code = 0;      // 1 no waypoints, 2 thrust limits, 3 no feasible timing
  double z_ref_m = 0.0;         // the setpoint's height on this tick
  static constexpr std::string_view kTypeName = "roost.trajectory.TrajectoryStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "request_id", s.request_id);
    v(3, "state", s.state, {.doc = "0 idle, 1 active, 2 done, 3 rejected"});
    v(4, "elapsed_s", s.elapsed_s, {.unit = "s"});
    v(5, "duration_s", s.duration_s, {.unit = "s"});
    v(6, "waypoint_index", s.waypoint_index);
    v(7, "reject_code", s.reject_code);
    v(8, "z_ref_m", s.z_ref_m, {.unit = "m", .doc = "the setpoint's height on this tick"});
  }
};

// One 20 Hz sample; the 200 Hz loop extrapolates it along v, a and j to its own time.
struct TrajectorySetpoint {
  int64_t t_ns = 0;
  bool valid = false;
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_W_mps3 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  Eigen::Vector3d omega_ff_B_radps = Eigen::Vector3d::Zero();
  static constexpr std::string_view kTypeName = "roost.trajectory.TrajectorySetpoint";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "time the sample is valid at"});
    v(2, "valid", s.valid);
    v(3, "p_W_m", s.p_W_m, {.unit = "m"});
    v(4, "v_W_mps", s.v_W_mps, {.unit = "m/s"});
    v(5, "a_W_mps2", s.a_W_mps2, {.unit = "m/s^2"});
    v(6, "j_W_mps3", s.j_W_mps3, {.unit = "m/s^3"});
    v(7, "yaw_rad", s.yaw_rad, {.unit = "rad"});
    v(8, "yaw_rate_radps", s.yaw_rate_radps, {.unit = "rad/s"});
    v(9, "omega_ff_B_radps", s.omega_ff_B_radps, {.unit = "rad/s", .doc = "flatness feed-forward"});
  }
};

}  // namespace roost::trajectory
