// A kinematic test flight for the filter alone: an analytic trajectory (rest, then a Lissajous
// path with yaw turns, roll and pitch) sampled through the simulator's own sensor models (IMU,
// GPS with Gauss–Markov error and latency, ISA barometer with drift, magnetometer with
// misalignment and hard iron), so the filter is tested on the noise it will fly with.
#pragma once

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <functional>

#include "modules/estimator/core/eskf.h"
#include "modules/sim/core/sensors.h"

namespace roost::estimator::testing {

struct TruthAt {
  Eigen::Vector3d p_W_m, v_W_mps, a_W_mps2, omega_B_radps;
  Eigen::Quaterniond q_WB;
};

struct FlightProfile {
  double rest_s = 11.0;        // on the ground, then the motion ramps in over ramp_s
  double ramp_s = 4.0;
  double amplitude_m = 15.0;
  double omega_radps = 0.25;
  double height_m = 8.0;
  double yaw_rate_radps = 0.3;
  double tilt_rad = 0.2;
  Eigen::Vector3d rest_p_W_m{0.0, 0.0, 0.12};
};

inline double Smooth(double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  return x * x * x * (10 - 15 * x + 6 * x * x);
}

inline Eigen::Vector3d ProfilePosition(const FlightProfile& f, double t) {
  const double e = Smooth((t - f.rest_s) / f.ramp_s);
  const double u = t - f.rest_s;
  return f.rest_p_W_m + e * Eigen::Vector3d(f.amplitude_m * std::sin(f.omega_radps * u),
                                            0.5 * f.amplitude_m * std::sin(2 * f.omega_radps * u),
                                            f.height_m + 1.5 * std::sin(0.7 * f.omega_radps * u));
}

inline Eigen::Quaterniond ProfileAttitude(const FlightProfile& f, double t) {
  const double e = Smooth((t - f.rest_s) / f.ramp_s);
  const double u = std::max(0.0, t - f.rest_s);
  const double yaw = 0.4 + e * f.yaw_rate_radps * 3.0 * std::sin(0.2 * u);
  const double roll = e * f.tilt_rad * std::sin(0.9 * u);
  const double pitch = e * f.tilt_rad * std::cos(0.6 * u);
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

inline TruthAt Truth(const FlightProfile& f, double t) {
  constexpr double h = 1e-4;
  TruthAt x;
  const Eigen::Vector3d p0 = ProfilePosition(f, t - h), p1 = ProfilePosition(f, t),
                        p2 = ProfilePosition(f, t + h);
  x.p_W_m = p1;
  x.v_W_mps = (p2 - p0) / (2 * h);
  x.a_W_mps2 = (p2 - 2 * p1 + p0) / (h * h);
  x.q_WB = ProfileAttitude(f, t);
  x.omega_B_radps = LogQ(ProfileAttitude(f, t - h).conjugate() * ProfileAttitude(f, t + h)) / (2 * h);
  return x;
}

// The world's sensors, sampled on the 1 kHz grid exactly as the simulator modules do.
struct SensorWorld {
  sim::ImuParams imu;
  sim::GpsParams gps;
  sim::BaroParams baro;
  sim::MagParams mag;
  sim::ImuState imu_s;
  sim::GpsState gps_s;
  sim::BaroState baro_s;
  sim::MagState mag_s;
  uint64_t seed = 1;
  bool gps_outage = false;
  bool report_accuracy = true;  // pass the receiver's reported accuracy to the filter
  bool feed_aiding = true;  // false: the filter gets only the IMU (benchmark baseline)
  Eigen::Vector3d gps_offset_m = Eigen::Vector3d::Zero();
  GeographicLib::LocalCartesian enu{47.3769, 8.5417, 408.0};

  SensorWorld() { mag.pad_disturbance_t.setZero(); }

  // Calibration as a perfect calibration file would state it.
  Calibration TrueCalibration() const {
    Calibration c;
    c.p_IG_m = gps.antenna_B_m;
    c.rpy_IM_rad = mag.misalignment_rpy_rad;
    c.m_W_ut = mag.field_W_t * 1e6;
    c.hard_iron_M_ut = mag.hard_iron_t * 1e6;
    c.soft_iron_M = mag.soft_iron;
    return c;
  }

  // One tick at t_ns: feeds the filter what the hardware would deliver at this tick.
  void Tick(const FlightProfile& f, int64_t tick, const EskfParams& p, EskfState* s) {
    const int64_t t_ns = tick * 1'000'000;
    const double t = static_cast<double>(t_ns) * 1e-9;
    const TruthAt x = Truth(f, t);
    const Eigen::Vector3d sf_B = x.q_WB.conjugate() * (x.a_W_mps2 + Eigen::Vector3d(0, 0, 9.80665));
    const sim::ImuCounts c = sim::SampleImu(imu, 1e-3, sf_B, x.omega_B_radps, seed * 11 + 1, &imu_s);
    ImuMeas m;
    m.t_ns = t_ns;
    for (int i = 0; i < 3; ++i) {
      m.accel_mps2[i] = c.accel[i] * c.accel_scale;
      m.gyro_radps[i] = c.gyro[i] * c.gyro_scale;
    }
    if (tick % 50 == 0) {
      const Eigen::Vector3d p_ant = x.p_W_m + x.q_WB * gps.antenna_B_m;
      const Eigen::Vector3d v_ant = x.v_W_mps + x.q_WB * x.omega_B_radps.cross(gps.antenna_B_m);
      sim::MeasureGps(gps, 0.05, t_ns, p_ant + gps_offset_m, v_ant, gps_outage, seed * 11 + 2,
                      &gps_s);
    }
    sim::GpsFixOut fix;
    while (sim::DeliverGps(gps, t_ns, &gps_s, &fix)) {
      GpsMeas g;
      g.t_ns = fix.fix_t_ns;
      double e, n, u;
      enu.Forward(fix.lat_e7 * 1e-7, fix.lon_e7 * 1e-7, fix.alt_mm * 1e-3, e, n, u);
      g.p_W_m = {e, n, u};
      g.v_W_mps = {fix.vel_ned_mm_s[1] * 1e-3, fix.vel_ned_mm_s[0] * 1e-3,
                   -fix.vel_ned_mm_s[2] * 1e-3};
      if (report_accuracy) {
        g.h_acc_m = fix.h_acc_mm * 1e-3;
        g.v_acc_m = fix.v_acc_mm * 1e-3;
        g.s_acc_mps = fix.s_acc_mm_s * 1e-3;
      }
      if (feed_aiding) AddGps(p, g, s);
    }
    if (tick % 50 == 4) {
      const int32_t counts = sim::SampleBaro(baro, 0.05, x.p_W_m.z(), seed * 11 + 3, &baro_s);
      if (feed_aiding) AddBaro(p, {t_ns, PressureHeight(counts * baro.scale_pa)}, s);
    }
    if ((tick * 3) % 50 < 3) {  // 60 Hz
      const std::array<int32_t, 3> mc = sim::SampleMag(mag, x.q_WB, x.p_W_m, seed * 11 + 4, &mag_s);
      if (feed_aiding) AddMag(p, {t_ns, Eigen::Vector3d(mc[0], mc[1], mc[2]) * mag.scale_t * 1e6}, s);
    }
    AddImu(p, m, s);
    if (tick % 50 == 0) UpdateHealth(p, t_ns, s);
  }
};

// Navigation error (p, v, θ) of the filter's delayed-horizon state against truth at its time.
inline Eigen::Matrix<double, 9, 1> NavError(const FlightProfile& f, const EskfState& s) {
  const TruthAt x = Truth(f, static_cast<double>(s.t_ns) * 1e-9);
  Eigen::Matrix<double, 9, 1> e;
  e.segment<3>(0) = x.p_W_m - s.x.p_WI_m;
  e.segment<3>(3) = x.v_W_mps - s.x.v_W_mps;
  e.segment<3>(6) = LogQ(s.x.q_WI.conjugate() * x.q_WB);
  return e;
}

inline double NavNees(const FlightProfile& f, const EskfState& s) {
  const Eigen::Matrix<double, 9, 1> e = NavError(f, s);
  const Eigen::Matrix<double, 9, 9> P = s.P.topLeftCorner<9, 9>();
  return e.dot(P.ldlt().solve(e));
}

}  // namespace roost::estimator::testing
