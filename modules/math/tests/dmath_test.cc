// The deterministic math layer against MPFR (correctly rounded references at 256 bits): the
// largest error in ulp of each function over the ranges the stack uses and beyond, printed and
// bounded; IEEE special values; and one golden bit pattern per function, so a change of the
// code's bits (not just its accuracy) is seen.
#include "modules/math/core/dmath.h"
#include "modules/math/core/rotation.h"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

namespace roost::dmath {
namespace {

using MpfrFn1 = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t);

double Ref1(MpfrFn1 f, double x) {
  mpfr_t a, r;
  mpfr_init2(a, 256);
  mpfr_init2(r, 256);
  mpfr_set_d(a, x, MPFR_RNDN);
  f(r, a, MPFR_RNDN);
  const double d = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clear(a);
  mpfr_clear(r);
  return d;
}

using MpfrFn2 = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);

double Ref2(MpfrFn2 f, double x, double y) {
  mpfr_t a, b, r;
  mpfr_inits2(256, a, b, r, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_d(a, x, MPFR_RNDN);
  mpfr_set_d(b, y, MPFR_RNDN);
  f(r, a, b, MPFR_RNDN);
  const double d = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clears(a, b, r, static_cast<mpfr_ptr>(nullptr));
  return d;
}
double RefAtan2(double y, double x) { return Ref2(mpfr_atan2, y, x); }
double RefPow(double x, double y) { return Ref2(mpfr_pow, x, y); }
double RefHypot(double x, double y) { return Ref2(mpfr_hypot, x, y); }

double Ulps(double got, double want) {
  if (got == want) return 0;
  if (std::isnan(got) && std::isnan(want)) return 0;
  const double ulp =
      std::nextafter(std::fabs(want), std::numeric_limits<double>::infinity()) - std::fabs(want);
  return std::fabs(got - want) / (ulp > 0 ? ulp : std::numeric_limits<double>::denorm_min());
}

// A fixed xorshift stream: the same samples on every run and machine.
struct Samples {
  uint64_t s = 0x2545F4914F6CDD1DULL;
  double Uniform(double lo, double hi) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return lo + (hi - lo) * (static_cast<double>(s >> 11) * 0x1.0p-53);
  }
  // Log-uniform magnitude over [10^a, 10^b].
  double LogUniform(double a, double b) { return std::pow(10.0, Uniform(a, b)); }
};

constexpr int kN = 40000;

struct Worst {
  double ulps = 0, x = 0, y = 0;
  void See(double u, double xx, double yy = 0) {
    if (u > ulps) *this = {u, xx, yy};
  }
};

void Report(const char* name, const Worst& w, double bound) {
  std::printf("  %-6s max %.2f ulp (at %.17g, %.17g)  bound %.1f\n", name, w.ulps, w.x, w.y, bound);
  EXPECT_LE(w.ulps, bound) << name << " at " << w.x << ", " << w.y;
}

TEST(Dmath, AccuracyAgainstMpfr) {
  Samples r;
  Worst exp_w, log_w, sin_w, cos_w, tan_w, atan_w, atan2_w, asin_w, acos_w, cbrt_w, pow_w, hyp_w;
  for (int i = 0; i < kN; ++i) {
    double x = r.Uniform(-700, 700);
    exp_w.See(Ulps(Exp(x), Ref1(mpfr_exp, x)), x);
    x = r.Uniform(-2, 2);
    exp_w.See(Ulps(Exp(x), Ref1(mpfr_exp, x)), x);
    x = r.LogUniform(-300, 300);
    log_w.See(Ulps(Log(x), Ref1(mpfr_log, x)), x);
    x = r.Uniform(0.5, 2.0);
    log_w.See(Ulps(Log(x), Ref1(mpfr_log, x)), x);
    x = r.Uniform(-100, 100);  // angles, and then some
    sin_w.See(Ulps(Sin(x), Ref1(mpfr_sin, x)), x);
    cos_w.See(Ulps(Cos(x), Ref1(mpfr_cos, x)), x);
    x = r.Uniform(-1.5, 1.5);
    tan_w.See(Ulps(Tan(x), Ref1(mpfr_tan, x)), x);
    x = (i % 2 ? 1 : -1) * r.LogUniform(-8, 8);
    atan_w.See(Ulps(Atan(x), Ref1(mpfr_atan, x)), x);
    const double y = r.Uniform(-10, 10), xx = r.Uniform(-10, 10);
    atan2_w.See(Ulps(Atan2(y, xx), RefAtan2(y, xx)), y, xx);
    x = r.Uniform(-1, 1);
    asin_w.See(Ulps(Asin(x), Ref1(mpfr_asin, x)), x);
    acos_w.See(Ulps(Acos(x), Ref1(mpfr_acos, x)), x);
    x = (i % 2 ? 1 : -1) * r.LogUniform(-30, 30);
    cbrt_w.See(Ulps(Cbrt(x), Ref1(mpfr_cbrt, x)), x);
    // The stack's pow: the barometric formula (x near 1, y ≈ 0.19) and small real powers.
    const double px = r.Uniform(0.5, 1.5), py = r.Uniform(-3, 3);
    pow_w.See(Ulps(Pow(px, py), RefPow(px, py)), px, py);
    const double hx = r.Uniform(-1e3, 1e3), hy = r.Uniform(-1e3, 1e3);
    hyp_w.See(Ulps(Hypot(hx, hy), RefHypot(hx, hy)), hx, hy);
  }
  std::printf("dmath against MPFR, %d samples per range:\n", kN);
  Report("exp", exp_w, 1.0);
  Report("log", log_w, 1.0);
  Report("sin", sin_w, 1.0);
  Report("cos", cos_w, 1.0);
  Report("tan", tan_w, 2.0);
  Report("atan", atan_w, 2.0);
  Report("atan2", atan2_w, 2.0);
  Report("asin", asin_w, 2.0);
  Report("acos", acos_w, 2.0);
  Report("cbrt", cbrt_w, 1.0);
  Report("pow", pow_w, 2.0);
  Report("hypot", hyp_w, 1.0);
}

TEST(Dmath, SpecialValues) {
  const double inf = std::numeric_limits<double>::infinity(),
               nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Exp(0.0), 1.0);
  EXPECT_EQ(Exp(-inf), 0.0);
  EXPECT_EQ(Exp(inf), inf);
  EXPECT_EQ(Exp(1000.0), inf);
  EXPECT_TRUE(std::isnan(Exp(nan)));
  EXPECT_EQ(Log(1.0), 0.0);
  EXPECT_EQ(Log(0.0), -inf);
  EXPECT_TRUE(std::isnan(Log(-1.0)));
  EXPECT_EQ(Log(inf), inf);
  EXPECT_EQ(Sin(0.0), 0.0);
  EXPECT_TRUE(std::signbit(Sin(-0.0)));
  EXPECT_EQ(Cos(0.0), 1.0);
  EXPECT_TRUE(std::isnan(Sin(inf)));
  EXPECT_EQ(Atan2(0.0, -1.0), 3.14159265358979311600e+00);
  EXPECT_EQ(Atan2(-0.0, 1.0), -0.0);
  EXPECT_TRUE(std::signbit(Atan2(-0.0, 1.0)));
  EXPECT_EQ(Atan2(1.0, 0.0), Atan(inf));
  EXPECT_EQ(Pow(2.0, 10.0), 1024.0);
  EXPECT_EQ(Pow(-2.0, 3.0), -8.0);
  EXPECT_TRUE(std::isnan(Pow(-2.0, 0.5)));
  EXPECT_EQ(Pow(0.0, -1.0), inf);
  EXPECT_EQ(Cbrt(-27.0), -3.0);
  EXPECT_EQ(Cbrt(8.0), 2.0);
  EXPECT_TRUE(std::isnan(Asin(1.5)));
  EXPECT_EQ(Hypot(3.0, 4.0), 5.0);
  EXPECT_EQ(Hypot(0.0, 0.0), 0.0);
}

uint64_t Bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  return u;
}

// The bits themselves: what a replay on another machine must reproduce. Recorded from this code;
// a change here is a change of every replayed flight, to be made on purpose.
TEST(Dmath, GoldenBits) {
  EXPECT_EQ(Bits(Exp(0.1234567)), Bits(0x1.21a37f3101f06p+0)) << std::hexfloat << Exp(0.1234567);
  EXPECT_EQ(Bits(Log(9.87654321)), Bits(0x1.25240c14cbd7dp+1)) << std::hexfloat << Log(9.87654321);
  EXPECT_EQ(Bits(Sin(1.2345)), Bits(0x1.e351c8409f41dp-1)) << std::hexfloat << Sin(1.2345);
  EXPECT_EQ(Bits(Cos(-2.5)), Bits(-0.80114361554693369)) << std::hexfloat << Cos(-2.5);
  EXPECT_EQ(Bits(Atan2(0.3, -0.7)), Bits(2.7367008673047097)) << std::hexfloat << Atan2(0.3, -0.7);
  EXPECT_EQ(Bits(Pow(0.93, 0.190263)), Bits(0x1.f8faa8731d7d1p-1))
      << std::hexfloat << Pow(0.93, 0.190263);
}

}  // namespace
}  // namespace roost::dmath

// rotation.h against Eigen's own constructions (libm inside; tests may use it): the same
// rotations to within a few ulps, at angles over the whole circle and past it.
TEST(Rotation, AgreesWithEigenAngleAxisAndRotation2D) {
  for (int i = -40; i <= 40; ++i) {
    const double a = 0.173 * i;
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    EXPECT_LT((roost::dmath::QuatAxisAngle(a, axis).coeffs() -
               Eigen::Quaterniond(Eigen::AngleAxisd(a, axis)).coeffs()).norm(), 1e-15) << a;
    EXPECT_LT((roost::dmath::RotYaw(a) - Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm(),
              1e-15) << a;
    EXPECT_LT((roost::dmath::Rot2(a) - Eigen::Rotation2Dd(a).toRotationMatrix()).norm(), 1e-15) << a;
    const Eigen::Vector3d rpy(0.3 * a, -0.2 * a, a);
    const Eigen::Quaterniond ref = Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
    EXPECT_LT(roost::dmath::QuatRpy(rpy).angularDistance(ref), 1e-14) << a;
    EXPECT_LT(roost::dmath::QuatRotationVector(a * axis).angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(a, axis))),
              1e-14) << a;
  }
  EXPECT_TRUE(roost::dmath::QuatRotationVector(Eigen::Vector3d::Zero()).isApprox(Eigen::Quaterniond::Identity()));
}
