// Field lists of the trajectory core's structs (snapshots of a running trajectory).
#pragma once

#include "modules/trajectory/core/trajectory.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<trajectory::Segment> {
  static constexpr std::string_view kTypeName = "roost.trajectory.Segment";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t0_s", s.t0_s, {.unit = "s"});
    v(2, "T_s", s.T_s, {.unit = "s"});
    v(3, "cx", s.cx);
    v(4, "cy", s.cy);
    v(5, "cz", s.cz);
    v(6, "cyaw", s.cyaw);
  }
};

template <>
struct Reflection<trajectory::Trajectory> {
  static constexpr std::string_view kTypeName = "roost.trajectory.Trajectory";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "segments", s.segments);
    v(2, "duration_s", s.duration_s, {.unit = "s"});
    v(3, "waypoint_done_s", s.waypoint_done_s, {.unit = "s"});
  }
};

template <>
struct Reflection<trajectory::Limits> {
  static constexpr std::string_view kTypeName = "roost.trajectory.Limits";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "max_speed_mps", s.max_speed_mps, {.unit = "m/s", .min = 0.1, .max = 30});
    v(2, "max_accel_mps2", s.max_accel_mps2, {.unit = "m/s^2", .min = 0.1, .max = 30});
    v(3, "max_vertical_speed_mps", s.max_vertical_speed_mps, {.unit = "m/s", .min = 0.1, .max = 10});
    v(4, "min_thrust_accel_mps2", s.min_thrust_accel_mps2, {.unit = "m/s^2", .min = 0, .max = 9.8});
    v(5, "max_thrust_accel_mps2", s.max_thrust_accel_mps2, {.unit = "m/s^2", .min = 9.8, .max = 100});
    v(6, "max_tilt_rad", s.max_tilt_rad, {.unit = "rad", .min = 0.05, .max = 1.2});
    v(7, "max_rate_xy_radps", s.max_rate_xy_radps, {.unit = "rad/s", .min = 0.1, .max = 20});
    v(8, "max_rate_z_radps", s.max_rate_z_radps, {.unit = "rad/s", .min = 0.1, .max = 10});
    v(9, "gravity_mps2", s.gravity_mps2, {.unit = "m/s^2", .min = 9.7, .max = 9.9});
    v(10, "corridor_m", s.corridor_m, {.unit = "m", .min = 0.05, .max = 100,
                                       .doc = "largest allowed deviation from the straight legs"});
  }
};

}  // namespace roost
