#include "modules/sim/core/sensors.h"


#include <algorithm>
#include <cmath>

#include "modules/math/core/geodesy.h"
#include "modules/math/core/rotation.h"

namespace roost::sim {
namespace {

Eigen::Vector3d Normal3(Rng& r, double sigma) {
  // Fixed evaluation order (x, y, z): no unspecified argument evaluation order.
  const double x = r.Normal(sigma);
  const double y = r.Normal(sigma);
  const double z = r.Normal(sigma);
  return {x, y, z};
}

int32_t Quantise(double v, double scale, int32_t bits) {
  const double lim = std::ldexp(1.0, bits - 1);
  return static_cast<int32_t>(std::clamp(std::nearbyint(v / scale), -lim, lim - 1));
}

}  // namespace

ImuConstants ImuConstantsFor(const ImuParams& p, double dt) {
  ImuConstants k;
  k.dt_s = dt;
  k.gyro_bias_phi = dmath::Exp(-dt / p.gyro_bias_tau_s);
  k.gyro_bias_sd = p.gyro_bias_walk * std::sqrt(p.gyro_bias_tau_s / 2.0 * (1.0 - k.gyro_bias_phi * k.gyro_bias_phi));
  k.accel_bias_phi = dmath::Exp(-dt / p.accel_bias_tau_s);
  k.accel_bias_sd =
      p.accel_bias_walk * std::sqrt(p.accel_bias_tau_s / 2.0 * (1.0 - k.accel_bias_phi * k.accel_bias_phi));
  k.gyro_noise_sd = p.gyro_noise_density / std::sqrt(dt);
  k.accel_noise_sd = p.accel_noise_density / std::sqrt(dt);
  k.mounted = !p.misalignment_rpy_rad.isZero() || !p.gyro_scale_error.isZero() || !p.accel_scale_error.isZero();
  if (k.mounted) k.R_BI = RotationZYX(p.misalignment_rpy_rad);
  return k;
}

ImuCounts SampleImu(const ImuParams& p, const ImuConstants& k, const Eigen::Vector3d& f_B,
                    const Eigen::Vector3d& w_B, uint64_t seed, ImuState* s) {
  Rng r = ResumeRng(seed, s->initialised, s->rng);
  if (!s->initialised) {
    s->gyro_bias = Normal3(r, p.gyro_turn_on_sigma);
    s->accel_bias = Normal3(r, p.accel_turn_on_sigma);
    s->initialised = true;
  }
  s->gyro_bias = k.gyro_bias_phi * s->gyro_bias + Normal3(r, k.gyro_bias_sd);
  s->accel_bias = k.accel_bias_phi * s->accel_bias + Normal3(r, k.accel_bias_sd);
  Eigen::Vector3d w_I = w_B, f_I = f_B;
  if (k.mounted) {
    // The sensor's axes as mounted and its scale errors (skipped when ideal, so an ideal IMU's
    // samples are bit-identical to the model without them).
    w_I = (Eigen::Vector3d::Ones() + p.gyro_scale_error).asDiagonal() * (k.R_BI.transpose() * w_B);
    f_I = (Eigen::Vector3d::Ones() + p.accel_scale_error).asDiagonal() * (k.R_BI.transpose() * f_B);
  }
  const Eigen::Vector3d g = w_I + s->gyro_bias + Normal3(r, k.gyro_noise_sd);
  const Eigen::Vector3d a = f_I + s->accel_bias + Normal3(r, k.accel_noise_sd);
  ImuCounts c;
  c.gyro_scale = p.gyro_range_radps / std::ldexp(1.0, p.bits - 1);
  c.accel_scale = p.accel_range_mps2 / std::ldexp(1.0, p.bits - 1);
  for (int i = 0; i < 3; ++i) {
    c.gyro[i] = Quantise(g[i], c.gyro_scale, p.bits);
    c.accel[i] = Quantise(a[i], c.accel_scale, p.bits);
  }
  s->rng = r.state();
  return c;
}

Eigen::Matrix3d RotationZYX(const Eigen::Vector3d& e) {
  return dmath::QuatRpy(e).toRotationMatrix();
}

double StandardPressure(double h) {
  // ISA troposphere: T = T0 − L h, p = p0 (T/T0)^(g M / (R L)).
  constexpr double kP0 = 101325.0, kT0 = 288.15, kL = 0.0065, kExp = 5.255877;
  return kP0 * dmath::Pow(1.0 - kL * h / kT0, kExp);
}

int32_t SampleBaro(const BaroParams& p, double dt, double h_site, uint64_t seed, BaroState* s) {
  Rng r = ResumeRng(seed, s->initialised, s->rng);
  if (!s->initialised) {
    s->drift_pa = r.Normal(p.drift_sigma_pa);
    s->initialised = true;
  }
  const double phi = dmath::Exp(-dt / p.drift_tau_s);
  s->drift_pa = phi * s->drift_pa + r.Normal(p.drift_sigma_pa * std::sqrt(1.0 - phi * phi));
  // Pressure difference from the site by the standard atmosphere, around the site's pressure.
  const double dp = StandardPressure(p.site_altitude_m + h_site) - StandardPressure(p.site_altitude_m);
  const double pa = p.ground_pressure_pa + dp + s->drift_pa + r.Normal(p.white_sigma_pa);
  s->rng = r.state();
  return static_cast<int32_t>(std::nearbyint(pa / p.scale_pa));
}

Eigen::Vector3d MagFieldAt(const MagParams& p, const Eigen::Vector3d& x) {
  const double d = std::max((x - p.pad_W_m).norm(), 0.05);
  return p.field_W_t + p.pad_disturbance_t * dmath::Pow(p.pad_reference_m / d, 3);
}

std::array<int32_t, 3> SampleMag(const MagParams& p, const Eigen::Quaterniond& q_WB,
                                 const Eigen::Vector3d& x, uint64_t seed, MagState* s) {
  Rng r = ResumeRng(seed, s->initialised, s->rng);
  s->initialised = true;
  const Eigen::Matrix3d mis = RotationZYX(p.misalignment_rpy_rad);
  const Eigen::Vector3d m_B = q_WB.conjugate() * MagFieldAt(p, x);
  const Eigen::Vector3d m = p.soft_iron * (mis.transpose() * m_B) + p.hard_iron_t + Normal3(r, p.noise_sigma_t);
  s->rng = r.state();
  return {Quantise(m.x(), p.scale_t, 16), Quantise(m.y(), p.scale_t, 16), Quantise(m.z(), p.scale_t, 16)};
}

void EnuToGeodetic(const GpsParams& p, const Eigen::Vector3d& enu, double* lat, double* lon,
                   double* alt) {
  const dmath::LocalTangentPlane lc(p.origin_lat_deg, p.origin_lon_deg, p.origin_alt_m);
  lc.Reverse(enu.x(), enu.y(), enu.z(), lat, lon, alt);
}

void MeasureGps(const GpsParams& p, double dt, int64_t t_ns, const Eigen::Vector3d& x,
                const Eigen::Vector3d& v, bool outage, uint64_t seed, GpsState* s) {
  Rng r = ResumeRng(seed, s->initialised, s->rng);
  if (!s->initialised) {
    s->gm_error_m = {r.Normal(p.gm_sigma_h_m), r.Normal(p.gm_sigma_h_m), r.Normal(p.gm_sigma_v_m)};
    s->initialised = true;
  }
  const double phi = dmath::Exp(-dt / p.gm_tau_s), k = std::sqrt(1.0 - phi * phi);
  const double ex = r.Normal(p.gm_sigma_h_m * k), ey = r.Normal(p.gm_sigma_h_m * k),
               ez = r.Normal(p.gm_sigma_v_m * k);
  s->gm_error_m = phi * s->gm_error_m + Eigen::Vector3d(ex, ey, ez);
  const double wx = r.Normal(p.white_sigma_h_m), wy = r.Normal(p.white_sigma_h_m),
               wz = r.Normal(p.white_sigma_v_m);
  const double vx = r.Normal(p.vel_sigma_mps), vy = r.Normal(p.vel_sigma_mps),
               vz = r.Normal(p.vel_sigma_mps);
  s->rng = r.state();
  if (outage) return;
  const Eigen::Vector3d meas = x + s->gm_error_m + Eigen::Vector3d(wx, wy, wz);
  double lat, lon, alt;
  EnuToGeodetic(p, meas, &lat, &lon, &alt);
  GpsFixOut f;
  f.fix_t_ns = t_ns;
  f.lat_e7 = static_cast<int32_t>(std::nearbyint(lat * 1e7));
  f.lon_e7 = static_cast<int32_t>(std::nearbyint(lon * 1e7));
  f.alt_mm = static_cast<int32_t>(std::nearbyint(alt * 1e3));
  // NED velocity from ENU: north = y, east = x, down = −z.
  f.vel_ned_mm_s = {static_cast<int32_t>(std::nearbyint((v.y() + vy) * 1e3)),
                    static_cast<int32_t>(std::nearbyint((v.x() + vx) * 1e3)),
                    static_cast<int32_t>(std::nearbyint(-(v.z() + vz) * 1e3))};
  const double h_acc = dmath::Hypot(p.gm_sigma_h_m, p.white_sigma_h_m);
  f.h_acc_mm = static_cast<uint32_t>(h_acc * 1e3);
  f.v_acc_mm = static_cast<uint32_t>(dmath::Hypot(p.gm_sigma_v_m, p.white_sigma_v_m) * 1e3);
  f.s_acc_mm_s = static_cast<uint32_t>(p.vel_sigma_mps * 1e3);
  f.fix_type = 3;
  f.satellites = p.satellites;
  const int32_t cap = static_cast<int32_t>(s->pending.size());
  if (s->count == cap) {  // queue full: the oldest fix is lost, as a receiver buffer would
    s->head = (s->head + 1) % cap;
    --s->count;
  }
  s->pending[(s->head + s->count) % cap] = f;
  ++s->count;
}

bool DeliverGps(const GpsParams& p, int64_t now_ns, GpsState* s, GpsFixOut* out) {
  if (s->count == 0) return false;
  const GpsFixOut& f = s->pending[s->head];
  if (f.fix_t_ns + p.latency_ns > now_ns) return false;
  *out = f;
  s->head = (s->head + 1) % static_cast<int32_t>(s->pending.size());
  --s->count;
  return true;
}

}  // namespace roost::sim
