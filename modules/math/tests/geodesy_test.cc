// The deterministic local tangent plane against GeographicLib's LocalCartesian (the reference
// it replaces on the tick path), and Forward ∘ Reverse round trips.
#include "modules/math/core/geodesy.h"

#include <gtest/gtest.h>
#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>

namespace roost::dmath {
namespace {

TEST(Geodesy, AgreesWithGeographicLibWithinAMicrometre) {
  const double origins[][3] = {
      {47.3769, 8.5417, 408.0}, {-33.9, 151.2, 10.0}, {0.0, 0.0, 0.0}, {78.2, 15.6, 5.0}};
  double worst_f = 0, worst_r = 0;
  for (const auto& o : origins) {
    const LocalTangentPlane mine(o[0], o[1], o[2]);
    const GeographicLib::LocalCartesian ref(o[0], o[1], o[2]);
    for (int i = -10; i <= 10; ++i) {
      for (int j = -10; j <= 10; ++j) {
        const double lat = o[0] + i * 0.003, lon = o[1] + j * 0.004, h = o[2] + 7.0 * (i + j);
        double e, n, u, e2, n2, u2;
        mine.Forward(lat, lon, h, &e, &n, &u);
        ref.Forward(lat, lon, h, e2, n2, u2);
        worst_f = std::max({worst_f, std::fabs(e - e2), std::fabs(n - n2), std::fabs(u - u2)});
        double la, lo, hh, la2, lo2, hh2;
        mine.Reverse(e2, n2, u2, &la, &lo, &hh);
        ref.Reverse(e2, n2, u2, la2, lo2, hh2);
        worst_r = std::max({worst_r, std::fabs(la - la2) * 111e3, std::fabs(lo - lo2) * 111e3,
                            std::fabs(hh - hh2)});
      }
    }
  }
  std::printf("forward: worst %.3g m; reverse: worst %.3g m (±3 km, ±150 m about 4 origins)\n",
              worst_f, worst_r);
  EXPECT_LT(worst_f, 1e-6);
  EXPECT_LT(worst_r, 1e-6);
}

TEST(Geodesy, RoundTrip) {
  const LocalTangentPlane p(47.3769, 8.5417, 408.0);
  for (double e : {-2000.0, -10.0, 0.0, 3.5, 1500.0}) {
    for (double u : {-50.0, 0.0, 120.0}) {
      double lat, lon, h, e2, n2, u2;
      p.Reverse(e, 0.7 * e, u, &lat, &lon, &h);
      p.Forward(lat, lon, h, &e2, &n2, &u2);
      EXPECT_NEAR(e2, e, 1e-6);
      EXPECT_NEAR(n2, 0.7 * e, 1e-6);
      EXPECT_NEAR(u2, u, 1e-6);
    }
  }
}

}  // namespace
}  // namespace roost::dmath
