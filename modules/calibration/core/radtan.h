// vision.pad's radial-tangential lens model (vision::DistortPixel) on a normalised point, for
// the calibrations' cost functors (plain or autodiff scalars): (x, y) → (x_d, y_d).
#pragma once

namespace roost::calibration {

template <typename T>
void DistortRadTan(const T& x, const T& y, const T& k1, const T& k2, const T& p1, const T& p2, T* xd,
                   T* yd) {
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + k1 * r2 + k2 * r2 * r2;
  *xd = x * radial + T(2.0) * p1 * x * y + p2 * (r2 + T(2.0) * x * x);
  *yd = y * radial + p1 * (r2 + T(2.0) * y * y) + T(2.0) * p2 * x * y;
}

}  // namespace roost::calibration
