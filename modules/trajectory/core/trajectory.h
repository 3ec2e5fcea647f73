// Waypoints and hover times → smooth polynomial trajectories (Richter, Bry, Roy 2013: minimum
// snap, unconstrained formulation), time allocation from velocity and acceleration limits, an
// input-feasibility check, and differential flatness for feed-forward (Mellinger & Kumar 2011).
// Pure library (Eigen only).
//
// Each segment is a degree-9 polynomial per axis (x, y, z, yaw) in normalised time τ = t/T,
// fully determined by position and derivatives 1–4 at both ends. A waypoint with a hover time,
// and the first and last, is a stop (derivatives 1–4 zero); between stops, the derivatives at
// fly-through waypoints are the free variables that minimise Σ ∫ snap² dt. Shared end values make
// the trajectory continuous up to snap everywhere.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace roost::trajectory {

struct Waypoint {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double hover_s = 0.0;
};

struct Limits {
  double max_speed_mps = 5.0;
  double max_accel_mps2 = 3.0;
  double max_vertical_speed_mps = 1.5;
  // Feasibility (vehicle): collective thrust per mass, tilt, body rates.
  double min_thrust_accel_mps2 = 3.0;
  double max_thrust_accel_mps2 = 15.0;
  double max_tilt_rad = 0.6;
  double max_rate_xy_radps = 3.0;
  double max_rate_z_radps = 1.5;
  double gravity_mps2 = 9.80665;
  // Corridor (Richter 2013, §IV): a segment that strays further than this from the straight
  // line between its waypoints gets a waypoint at its middle, and the run is re-planned.
  double corridor_m = 1.0;
};

struct Segment {
  double t0_s = 0.0;
  double T_s = 1.0;
  std::array<double, 10> cx{}, cy{}, cz{}, cyaw{};  // coefficients in τ, lowest order first
};

struct Sample {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_W_mps3 = Eigen::Vector3d::Zero();
  Eigen::Vector3d s_W_mps4 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();  // flatness feed-forward
  double thrust_accel_mps2 = 0.0;                           // ‖a + g e_z‖
};

struct Feasibility {
  bool ok = true;
  std::string reason;  // the first violated limit, with where and by how much
  double peak_speed_mps = 0, peak_accel_mps2 = 0, peak_tilt_rad = 0, peak_rate_radps = 0;
  double min_thrust_accel = 0, max_thrust_accel = 0;
};

struct Trajectory {
  std::vector<Segment> segments;
  double duration_s = 0.0;
  std::vector<double> waypoint_done_s;  // per requested waypoint: reached (and hovered) at
};

// Builds a trajectory from `start` through the waypoints (start is a stop). Times are allocated
// from the limits and scaled until the sampled speed and acceleration respect them; segments
// that leave the corridor are split (at most 64 extra waypoints). Returns false with the reason
// when the waypoints cannot be flown within the limits.
bool Plan(const Waypoint& start, const std::vector<Waypoint>& waypoints, const Limits& limits,
          Trajectory* out, Feasibility* feasibility);

// Position/yaw derivatives and flatness outputs at t (clamped to [0, duration]).
Sample Evaluate(const Trajectory& traj, double t_s, double gravity_mps2);

// Flatness: body rates of the attitude that points thrust along a + g e_z with heading yaw
// (y_B = z_B × x_C / ‖·‖, x_C the heading; r follows from keeping y_B ⟂ x_C).
Eigen::Vector3d FlatBodyRates(const Eigen::Vector3d& a, const Eigen::Vector3d& j, double yaw,
                              double yaw_rate, double gravity_mps2);

// Checks sampled speed, acceleration, thrust, tilt and body rates against the limits.
Feasibility CheckFeasibility(const Trajectory& traj, const Limits& limits);

}  // namespace roost::trajectory
