#include "modules/mavlink/core/hil.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "modules/math/core/dmath.h"

namespace roost::mavlink {
namespace {

// ENU → NED: swap x and y, negate z (a rotation: π about the axis (1, 1, 0)/√2).
const Eigen::Quaterniond& QNedEnu() {
  static const Eigen::Quaterniond q(0.0, 0.70710678118654752440, 0.70710678118654752440, 0.0);
  return q;
}
// FRD → FLU: π about x.
const Eigen::Quaterniond& QFluFrd() {
  static const Eigen::Quaterniond q(0.0, 1.0, 0.0, 0.0);
  return q;
}

template <class T>
T Clamped(double v) {
  return static_cast<T>(std::clamp(std::llround(v), static_cast<long long>(std::numeric_limits<T>::min()),
                                   static_cast<long long>(std::numeric_limits<T>::max())));
}

// HIL_SENSOR_UPDATED_FLAGS bits.
constexpr uint32_t kAcc = 0x7, kGyro = 0x38, kMag = 0x1C0, kAbsPressure = 0x200, kPressureAlt = 0x800,
                   kTemperature = 0x1000;

}  // namespace

Eigen::Quaterniond QuatNedFrdFromEnuFlu(const Eigen::Quaterniond& q) { return QNedEnu() * q * QFluFrd(); }
Eigen::Quaterniond QuatEnuFluFromNedFrd(const Eigen::Quaterniond& q) {
  return QNedEnu().conjugate() * q * QFluFrd().conjugate();
}

std::array<float, 4> MavQuatFromEnuFlu(const Eigen::Quaterniond& q_ENU_FLU) {
  const Eigen::Quaterniond q = QuatNedFrdFromEnuFlu(q_ENU_FLU);
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}

Eigen::Quaterniond EnuFluFromMavQuat(const std::array<float, 4>& m) {
  const Eigen::Quaterniond q(m[0], m[1], m[2], m[3]);
  return QuatEnuFluFromNedFrd(q.norm() > 1e-6 ? q.normalized() : Eigen::Quaterniond::Identity());
}

HilSensor ToHilSensor(const SensorReading& r) {
  HilSensor m;
  m.time_usec = r.time_us;
  const Eigen::Vector3d a = FrdFromFlu(r.specific_force_FLU_mps2), w = FrdFromFlu(r.omega_FLU_radps);
  const Eigen::Vector3d b = FrdFromFlu(r.mag_FLU_ut) * 0.01;  // µT → gauss
  m.xacc = static_cast<float>(a.x());
  m.yacc = static_cast<float>(a.y());
  m.zacc = static_cast<float>(a.z());
  m.xgyro = static_cast<float>(w.x());
  m.ygyro = static_cast<float>(w.y());
  m.zgyro = static_cast<float>(w.z());
  m.xmag = static_cast<float>(b.x());
  m.ymag = static_cast<float>(b.y());
  m.zmag = static_cast<float>(b.z());
  m.abs_pressure = static_cast<float>(r.pressure_pa * 0.01);  // hPa
  // ISA pressure altitude, as PX4's simulator fills it.
  m.pressure_alt = static_cast<float>(44330.0 * (1.0 - dmath::Pow(r.pressure_pa / 101325.0, 1.0 / 5.255)));
  m.temperature = static_cast<float>(r.temperature_c);
  m.fields_updated = (r.imu ? kAcc | kGyro : 0u) | (r.mag ? kMag : 0u) |
                     (r.baro ? kAbsPressure | kPressureAlt | kTemperature : 0u);
  return m;
}

SensorReading FromHilSensor(const HilSensor& m) {
  SensorReading r;
  r.time_us = m.time_usec;
  r.specific_force_FLU_mps2 = FrdFromFlu({m.xacc, m.yacc, m.zacc});
  r.omega_FLU_radps = FrdFromFlu({m.xgyro, m.ygyro, m.zgyro});
  r.mag_FLU_ut = FrdFromFlu({m.xmag, m.ymag, m.zmag}) * 100.0;
  r.pressure_pa = m.abs_pressure * 100.0;
  r.temperature_c = m.temperature;
  r.imu = (m.fields_updated & kAcc) != 0;
  r.mag = (m.fields_updated & kMag) != 0;
  r.baro = (m.fields_updated & kAbsPressure) != 0;
  return r;
}

HilGps ToHilGps(const GnssReading& g) {
  HilGps m;
  m.time_usec = g.time_us;
  m.fix_type = g.fix_3d ? 3 : 1;
  m.lat = Clamped<int32_t>(g.lat_deg * 1e7);
  m.lon = Clamped<int32_t>(g.lon_deg * 1e7);
  m.alt = Clamped<int32_t>(g.alt_msl_m * 1e3);
  // eph/epv are dilutions ×100 in the definition; simulators (PX4's) send the accuracy in cm.
  m.eph = Clamped<uint16_t>(g.h_acc_m * 100.0);
  m.epv = Clamped<uint16_t>(g.v_acc_m * 100.0);
  const Eigen::Vector3d v = NedFromEnu(g.v_ENU_mps);
  m.vn = Clamped<int16_t>(v.x() * 100.0);
  m.ve = Clamped<int16_t>(v.y() * 100.0);
  m.vd = Clamped<int16_t>(v.z() * 100.0);
  const double ground = std::sqrt(v.x() * v.x() + v.y() * v.y());
  m.vel = Clamped<uint16_t>(ground * 100.0);
  double cog = dmath::Atan2(v.y(), v.x()) * 180.0 / 3.14159265358979311600e+00;
  if (cog < 0) cog += 360.0;
  m.cog = ground > 0.1 ? Clamped<uint16_t>(cog * 100.0) : 65535;  // unknown when barely moving
  m.satellites_visible = static_cast<uint8_t>(std::clamp(g.satellites, 0, 254));
  return m;
}

GnssReading FromHilGps(const HilGps& m) {
  GnssReading g;
  g.time_us = m.time_usec;
  g.fix_3d = m.fix_type >= 3;
  g.lat_deg = m.lat * 1e-7;
  g.lon_deg = m.lon * 1e-7;
  g.alt_msl_m = m.alt * 1e-3;
  g.v_ENU_mps = NedFromEnu({m.vn * 0.01, m.ve * 0.01, m.vd * 0.01});
  g.h_acc_m = m.eph == 65535 ? 99.99 : m.eph * 0.01;
  g.v_acc_m = m.epv == 65535 ? 99.99 : m.epv * 0.01;
  g.satellites = m.satellites_visible == 255 ? 0 : m.satellites_visible;
  return g;
}

}  // namespace roost::mavlink
