#include "modules/math/core/geodesy.h"

#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::dmath {
namespace {

constexpr double kA = 6378137.0;            // WGS84 semi-major axis [m]
constexpr double kF = 1.0 / 298.257223563;  // flattening
constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
constexpr double kB = kA * (1.0 - kF);      // semi-minor axis
constexpr double kEp2 = kE2 / (1.0 - kE2);  // second eccentricity squared
constexpr double kDeg = 3.14159265358979311600e+00 / 180.0;

void ToEcef(double lat_deg, double lon_deg, double h, double* x, double* y, double* z) {
  double sl, cl, so, co;
  SinCos(lat_deg * kDeg, &sl, &cl);
  SinCos(lon_deg * kDeg, &so, &co);
  const double n = kA / std::sqrt(1.0 - kE2 * sl * sl);
  *x = (n + h) * cl * co;
  *y = (n + h) * cl * so;
  *z = (n * (1.0 - kE2) + h) * sl;
}

}  // namespace

LocalTangentPlane::LocalTangentPlane(double lat0_deg, double lon0_deg, double h0_m) {
  ToEcef(lat0_deg, lon0_deg, h0_m, &x0_, &y0_, &z0_);
  SinCos(lat0_deg * kDeg, &sin_lat0_, &cos_lat0_);
  SinCos(lon0_deg * kDeg, &sin_lon0_, &cos_lon0_);
}

void LocalTangentPlane::Forward(double lat_deg, double lon_deg, double h_m, double* e, double* n,
                                double* u) const {
  double x, y, z;
  ToEcef(lat_deg, lon_deg, h_m, &x, &y, &z);
  const double dx = x - x0_, dy = y - y0_, dz = z - z0_;
  *e = -sin_lon0_ * dx + cos_lon0_ * dy;
  *n = -sin_lat0_ * cos_lon0_ * dx - sin_lat0_ * sin_lon0_ * dy + cos_lat0_ * dz;
  *u = cos_lat0_ * cos_lon0_ * dx + cos_lat0_ * sin_lon0_ * dy + sin_lat0_ * dz;
}

void LocalTangentPlane::Reverse(double e, double n, double u, double* lat_deg, double* lon_deg,
                                double* h_m) const {
  // ENU → ECEF (the transpose of Forward's rotation), then ECEF → geodetic.
  const double x = x0_ - sin_lon0_ * e - sin_lat0_ * cos_lon0_ * n + cos_lat0_ * cos_lon0_ * u;
  const double y = y0_ + cos_lon0_ * e - sin_lat0_ * sin_lon0_ * n + cos_lat0_ * sin_lon0_ * u;
  const double z = z0_ + cos_lat0_ * n + sin_lat0_ * u;
  const double p = Hypot(x, y);
  // Bowring: parametric latitude β, iterated.
  double beta = Atan2(z, p * (1.0 - kF));
  double lat = 0.0, sl = 0.0, cl = 1.0;  // the last iteration's latitude and its sin, cos
  for (int i = 0; i < 3; ++i) {
    double sb, cb;
    SinCos(beta, &sb, &cb);
    lat = Atan2(z + kEp2 * kB * sb * sb * sb, p - kE2 * kA * cb * cb * cb);
    SinCos(lat, &sl, &cl);
    beta = Atan2((1.0 - kF) * sl, cl);
  }
  const double nr = kA / std::sqrt(1.0 - kE2 * sl * sl);
  // Height from whichever of p, z carries it better.
  *h_m = std::fabs(cl) > 0.5 ? p / cl - nr : z / sl - nr * (1.0 - kE2);
  *lat_deg = lat / kDeg;
  *lon_deg = Atan2(y, x) / kDeg;
}

}  // namespace roost::dmath
