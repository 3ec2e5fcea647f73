// hover1d messages: the one definition of each (reflect.h derives digest, wire and schema).
#pragma once

#include <cstdint>
#include <string_view>

#include "runtime/reflect.h"

namespace roost::hover1d {

// Accelerometer z-axis sample as the hardware gives it.
struct AccelSample {
  int64_t t_ns = 0;
  int32_t counts = 0;
  double scale_mps2 = 0.0;
  static constexpr std::string_view kTypeName = "roost.hover1d.AccelSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "sample time"});
    v(2, "counts", s.counts, {.unit = "count", .doc = "specific force along body z, up"});
    v(3, "scale_mps2", s.scale_mps2, {.unit = "m/s^2/count"});
  }
};

struct AltimeterSample {
  int64_t t_ns = 0;
  int32_t height_mm = 0;
  static constexpr std::string_view kTypeName = "roost.hover1d.AltimeterSample";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "height_mm", s.height_mm, {.unit = "mm", .doc = "height above the take-off point"});
  }
};

struct ThrustCmd {
  int64_t t_ns = 0;
  double thrust_n = 0.0;
  static constexpr std::string_view kTypeName = "roost.hover1d.ThrustCmd";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "thrust_n", s.thrust_n, {.unit = "N", .doc = "collective thrust command"});
  }
};

struct HeightEstimate {
  int64_t t_ns = 0;
  double z_m = 0.0;
  double vz_mps = 0.0;
  double accel_bias_mps2 = 0.0;
  double sigma_z_m = 0.0;
  bool initialised = false;
  int64_t last_altimeter_t_ns = -1;
  int64_t altimeter_rejected = 0;
  static constexpr std::string_view kTypeName = "roost.hover1d.HeightEstimate";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "z_m", s.z_m, {.unit = "m"});
    v(3, "vz_mps", s.vz_mps, {.unit = "m/s"});
    v(4, "accel_bias_mps2", s.accel_bias_mps2, {.unit = "m/s^2"});
    v(5, "sigma_z_m", s.sigma_z_m, {.unit = "m"});
    v(6, "initialised", s.initialised);
    v(7, "last_altimeter_t_ns", s.last_altimeter_t_ns, {.unit = "ns", .doc = "-1: none yet"});
    v(8, "altimeter_rejected", s.altimeter_rejected, {.unit = "count"});
  }
};

struct Health {
  int64_t t_ns = 0;
  bool failsafe = false;
  double altimeter_age_s = 0.0;
  static constexpr std::string_view kTypeName = "roost.hover1d.Health";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "failsafe", s.failsafe, {.doc = "altimeter lost: descend now"});
    v(3, "altimeter_age_s", s.altimeter_age_s, {.unit = "s"});
  }
};

struct Setpoint {
  int64_t t_ns = 0;
  double z_m = 0.0;
  double vz_mps = 0.0;
  bool motors_on = false;
  int32_t phase = 0;
  int32_t sorties_done = 0;
  static constexpr std::string_view kTypeName = "roost.hover1d.Setpoint";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns", .doc = "time the reference is valid at"});
    v(2, "z_m", s.z_m, {.unit = "m"});
    v(3, "vz_mps", s.vz_mps, {.unit = "m/s", .doc = "reference velocity, for interpolation"});
    v(4, "motors_on", s.motors_on);
    v(5, "phase", s.phase, {.doc = "0 ground, 1 climb, 2 hover, 3 descend, 4 done"});
    v(6, "sorties_done", s.sorties_done, {.unit = "count"});
  }
};

// World ground truth: never connected to the stack.
struct Truth {
  int64_t t_ns = 0;
  double z_m = 0.0;
  double vz_mps = 0.0;
  double thrust_n = 0.0;
  bool on_ground = true;
  static constexpr std::string_view kTypeName = "roost.hover1d.Truth";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "z_m", s.z_m, {.unit = "m"});
    v(3, "vz_mps", s.vz_mps, {.unit = "m/s"});
    v(4, "thrust_n", s.thrust_n, {.unit = "N"});
    v(5, "on_ground", s.on_ground);
  }
};

}  // namespace roost::hover1d
