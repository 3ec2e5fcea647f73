// A wind estimate from the navigation state alone (no airspeed sensor): the horizontal force
// the tilted thrust vector does not explain is air drag, and linear drag gives the air-relative
// velocity, hence the wind. A plugin example (README.md), in the shape of a Roost module core:
// no runtime includes, a pure step function over a state struct.
//
//   a_W = (T/m) z_B + g_W - c (v_W - w_W)          (rotor drag, linear in air-relative speed)
//   T/m = (a_z + g) / z_Bz                          (vertical balance)
//   w_h = v_h + (a_h - (T/m) z_Bh) / c              (horizontal balance, solved for the wind)
// then a first-order low-pass of time constant tau_s, and only while flying near level.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost_example::wind {

struct WindParams {
  double drag_per_s = 0.35;    // c: horizontal drag acceleration per m/s of airspeed [1/s]
  double tau_s = 4.0;          // low-pass time constant [s]
  double min_cos_tilt = 0.88;  // cos of the largest tilt the linear drag model is trusted at (28°)
  double min_height_m = 1.0;   // on or near the pad there is ground effect and contact [m]
  double g_mps2 = 9.80665;
};

struct WindState {
  Eigen::Vector2d w_W_mps = Eigen::Vector2d::Zero();  // filtered horizontal wind, site ENU
  double samples = 0.0;  // accepted samples so far (a count, double for the reflection)
  int64_t last_t_ns = -1;
};

struct WindInput {
  int64_t t_ns = 0;
  bool nav_ok = false;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_W_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
};

// "" when consistent, else the problem.
const char* CheckWindParams(const WindParams& p);

// One step; returns whether the sample was used (level flight above min_height_m).
bool StepWind(const WindParams& p, const WindInput& in, WindState* s);

}  // namespace roost_example::wind
