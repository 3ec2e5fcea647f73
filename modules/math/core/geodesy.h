// WGS84 geodetic ↔ local ENU (east, north, up) about an origin, through the deterministic
// functions (dmath.h): the same bits on every CPU, unlike GeographicLib built by Debian against
// glibc's libm. The same formulas as GeographicLib's LocalCartesian (geodetic → ECEF, rotation
// into the origin's tangent plane); Reverse by Bowring's iteration (three steps: below 1e-12 rad
// and 1e-6 m within 10 km of the surface). Agrees with GeographicLib to about 1e-9 m
// (tests/geodesy_test.cc).
#pragma once

namespace roost::dmath {

class LocalTangentPlane {
 public:
  LocalTangentPlane(double lat0_deg, double lon0_deg, double h0_m);
  void Forward(double lat_deg, double lon_deg, double h_m, double* e_m, double* n_m,
               double* u_m) const;
  void Reverse(double e_m, double n_m, double u_m, double* lat_deg, double* lon_deg,
               double* h_m) const;

 private:
  double x0_, y0_, z0_;  // origin, ECEF [m]
  double sin_lat0_, cos_lat0_, sin_lon0_, cos_lon0_;
};

}  // namespace roost::dmath
