// Frames and units between Roost and MAVLink's HIL messages (issue 21). Roost's body frame is
// FLU (x forward, y left, z up) and its world frame is the site's ENU; MAVLink's are FRD and
// NED. Units: MAVLink's (gauss, hPa, degE7, mm, cm/s, cdeg) against Roost's SI.
// Pure functions (Eigen and modules/math); the drivers that bind them to ports come with the
// HIL transport.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "modules/mavlink/core/messages.h"

namespace roost::mavlink {

// A vector in FLU as FRD (and back: the map is its own inverse).
inline Eigen::Vector3d FrdFromFlu(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }
// A vector in ENU as NED (and back).
inline Eigen::Vector3d NedFromEnu(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
// Attitude body FLU → ENU as body FRD → NED, and back.
Eigen::Quaterniond QuatNedFrdFromEnuFlu(const Eigen::Quaterniond& q_ENU_FLU);
Eigen::Quaterniond QuatEnuFluFromNedFrd(const Eigen::Quaterniond& q_NED_FRD);
// The same, as MAVLink carries an attitude (float w, x, y, z; SET_ATTITUDE_TARGET.q and the
// like). Reading, a zero-length quaternion is the identity; the result is normalised.
std::array<float, 4> MavQuatFromEnuFlu(const Eigen::Quaterniond& q_ENU_FLU);
Eigen::Quaterniond EnuFluFromMavQuat(const std::array<float, 4>& q_NED_FRD);

// What a HIL simulator measures, in Roost's frames and SI units.
struct SensorReading {
  uint64_t time_us = 0;
  Eigen::Vector3d specific_force_FLU_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_FLU_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag_FLU_ut = Eigen::Vector3d::Zero();  // µT
  double pressure_pa = 101325.0;
  double temperature_c = 15.0;
  bool imu = true, mag = true, baro = true;  // which of them are new
};

HilSensor ToHilSensor(const SensorReading& r);
SensorReading FromHilSensor(const HilSensor& m);

struct GnssReading {
  uint64_t time_us = 0;
  bool fix_3d = false;
  double lat_deg = 0, lon_deg = 0, alt_msl_m = 0;
  Eigen::Vector3d v_ENU_mps = Eigen::Vector3d::Zero();
  double h_acc_m = 99.99, v_acc_m = 99.99;  // reported 1σ accuracies
  int satellites = 0;
};

HilGps ToHilGps(const GnssReading& g);
GnssReading FromHilGps(const HilGps& m);

}  // namespace roost::mavlink
