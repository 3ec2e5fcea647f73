#include "modules/math/core/dmath.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

// Only IEEE basic operations, sqrt, ldexp, frexp, nearbyint, fmod and classification here: each
// is exact or correctly rounded, so the same everywhere. No call into libm's transcendental
// functions. The series coefficients are products and quotients evaluated at compile time in
// IEEE double (round to nearest), which gcc and clang do alike; no libm call is folded.
namespace roost::dmath {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ln 2 and π/2 in parts whose products with a small integer are exact (Cody–Waite).
constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3FE62E42FEE00000
constexpr double kLn2Lo = 1.90821492927058770002e-10;
constexpr double kInvLn2 = 1.44269504088896338700e+00;
constexpr double kPio2_1 = 1.57079632673412561417e+00;  // first 33 bits of π/2
constexpr double kPio2_2 = 6.07710050630396597660e-11;  // next 33
constexpr double kPio2_3 = 2.02226624871116645580e-21;  // next 33
constexpr double kPio2_3t = 8.47842766036889956997e-32;
constexpr double kTwoOverPi = 6.36619772367581382433e-01;
constexpr double kPi = 3.14159265358979311600e+00;
constexpr double kPiLo = 1.22464679914735317720e-16;
constexpr double kPio2 = 1.57079632679489655800e+00;
constexpr double kPio2Lo = 6.12323399573676588613e-17;

// n!, for the series' 1/n! (exact up to 18!, then rounded as at run time).
constexpr double Fact(int n) { return n <= 1 ? 1.0 : n * Fact(n - 1); }

// The series coefficients as tables evaluated at compile time (constexpr variables must be):
// a division per term at run time costs more than the whole polynomial.
template <int N, class F>
constexpr std::array<double, N> Table(F f) {
  std::array<double, N> t{};
  for (int i = 0; i < N; ++i) t[i] = f(i);
  return t;
}
constexpr auto kInvFact = Table<22>([](int n) { return 1.0 / Fact(n); });             // 1/n!
constexpr auto kTwoOverOdd = Table<26>([](int n) { return n % 2 ? 2.0 / n : 0.0; });  // 2/n, n odd
constexpr auto kAtanCoef =
    Table<48>([](int n) { return n % 2 ? ((n % 4 == 1) ? 1.0 : -1.0) / n : 0.0; });

// sin r and cos r for |r| ≤ π/4 (+ a tiny tail), Taylor to r^21 / r^20, by Horner in z = r².
double SinKernel(double r) {
  const double z = r * r;
  double p = kInvFact[21];
  for (int n = 19; n >= 3; n -= 2) p = ((n % 4 == 1) ? kInvFact[n] : -kInvFact[n]) + z * p;
  return r + r * (z * p);
}
double CosKernel(double r) {
  const double z = r * r;
  double p = kInvFact[20];
  for (int n = 18; n >= 4; n -= 2) p = ((n % 4 == 0) ? kInvFact[n] : -kInvFact[n]) + z * p;
  // 1 − z/2 + z²·p, with the large first step split off for accuracy (w + error of w).
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + z * (z * p));
}

// Round to the nearest integer (ties to even) for |v| < 2^51: adding and removing 1.5·2^52
// leaves no fraction bits. The same as nearbyint in the default rounding mode, without a call.
inline double RoundNearest(double v) {
  constexpr double kShift = 6755399441055744.0;                        // 1.5 · 2^52
  if (!(std::fabs(v) < 2251799813685248.0)) return std::nearbyint(v);  // |v| ≥ 2^51 (or NaN)
  return (v + kShift) - kShift;
}

// 2^k for the exponents of normal doubles, built from its bits (exact, no call).
inline double Pow2(int k) {
  const uint64_t bits = static_cast<uint64_t>(k + 1023) << 52;
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// x = k·π/2 + r, |r| ≤ π/4 (a little more from rounding); returns k mod 4.
int ReducePio2(double x, double* r) {
  const double k = RoundNearest(x * kTwoOverPi);
  double y = x - k * kPio2_1;
  y -= k * kPio2_2;
  y -= k * kPio2_3;
  y -= k * kPio2_3t;
  *r = y;
  if (std::fabs(k) < 4503599627370496.0) return static_cast<int>(static_cast<int64_t>(k) & 3);
  return static_cast<int>(k - 4.0 * std::floor(k * 0.25));
}

// atan t for |t| ≤ 7/16: Taylor to t^47 (z^22/45 < 1e-18 there).
double AtanSeries(double t) {
  const double z = t * t;
  double p = kAtanCoef[47];
  for (int n = 45; n >= 3; n -= 2) p = kAtanCoef[n] + z * p;
  return t + t * (z * p);  // p = −1/3 + z/5 − z²/7 + …
}

// atan a for a ≥ 0, about a breakpoint c ∈ {0, 1/2, 1, 3/2, ∞}:
// atan a = atan c + atan((a − c)/(1 + a·c)), the second argument within ±7/16.
double AtanPos(double a) {
  // atan c in two parts (hi + lo = atan c to about 2^-110).
  constexpr double kHi[] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                            9.82793723247329054082e-01, 1.57079632679489655800e+00};
  constexpr double kLo[] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                            1.39033110312309984516e-17, 6.12323399573676588613e-17};
  if (a <= 0.4375) return AtanSeries(a);
  int i;
  double t;
  if (a <= 0.6875) {
    i = 0;
    t = (2.0 * a - 1.0) / (2.0 + a);
  } else if (a <= 1.1875) {
    i = 1;
    t = (a - 1.0) / (a + 1.0);
  } else if (a <= 2.4375) {
    i = 2;
    t = (a - 1.5) / (1.0 + 1.5 * a);
  } else {
    i = 3;
    t = -1.0 / a;
  }
  return kHi[i] + (AtanSeries(t) + kLo[i]);
}

}  // namespace

double Exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.782712893383973096) return kInf;
  if (x < -745.133219101941108420) return 0.0;
  const double k = RoundNearest(x * kInvLn2);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;  // |r| ≤ 0.3466
  double p = kInvFact[14];
  for (int n = 13; n >= 2; --n) p = kInvFact[n] + r * p;
  const double e = 1.0 + (r + r * (r * p));
  const int ki = static_cast<int>(k);
  // e·2^k is exact while the result is normal; near the ends, ldexp rounds it as IEEE says.
  if (ki > -1021 && ki < 1023) return e * Pow2(ki);
  return std::ldexp(e, ki);
}

double Log(double x) {
  if (std::isnan(x) || x < 0.0) return kNaN;
  if (x == 0.0) return -kInf;
  if (std::isinf(x)) return x;
  int e = 0;
  double m;  // x = m·2^e, m ∈ [0.5, 1)
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7FF);
  if (biased != 0) {  // normal: read the exponent, set it to that of [0.5, 1)
    e = biased - 1022;
    bits = (bits & 0x800FFFFFFFFFFFFFULL) | (static_cast<uint64_t>(1022) << 52);
    std::memcpy(&m, &bits, sizeof m);
  } else {
    m = std::frexp(x, &e);  // subnormal
  }
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  const double f = m - 1.0;  // [−0.293, 0.414]
  const double s = f / (2.0 + f);
  const double z = s * s;
  // R = 2z/3 + 2z²/5 + … ; log(1+f) = 2·atanh(s) = 2s + s·R, written as
  // f − (f²/2 − s·(f²/2 + R)) (exact in reals) to keep f's bits.
  double p = kTwoOverOdd[25];
  for (int n = 23; n >= 3; n -= 2) p = kTwoOverOdd[n] + z * p;
  const double R = z * p;
  const double hfsq = 0.5 * f * f;
  const double k = static_cast<double>(e);
  return k * kLn2Hi - ((hfsq - (s * (hfsq + R) + k * kLn2Lo)) - f);
}

double Pow(double x, double y) {
  if (y == 0.0 || x == 1.0) return 1.0;
  if (std::isnan(x) || std::isnan(y)) return kNaN;
  const bool y_int = std::nearbyint(y) == y;
  const bool y_odd = y_int && std::fabs(y) < 9007199254740992.0 && std::fmod(y, 2.0) != 0.0;
  if (x == 0.0) {
    if (y > 0) return y_odd ? x : 0.0;
    return y_odd ? std::copysign(kInf, x) : kInf;
  }
  if (x < 0.0) {
    if (!y_int) return kNaN;
    const double a = Pow(-x, y);
    return y_odd ? -a : a;
  }
  // Small integer powers by multiplication: exact where the product is.
  if (y_int && std::fabs(y) <= 16.0) {
    double r = 1.0, b = x;
    for (int n = static_cast<int>(std::fabs(y)); n > 0; n >>= 1) {
      if (n & 1) r *= b;
      b *= b;
    }
    return y < 0 ? 1.0 / r : r;
  }
  return Exp(y * Log(x));
}

double Cbrt(double x) {
  if (x == 0.0 || std::isnan(x) || std::isinf(x)) return x;
  const double a = std::fabs(x);
  double y = Exp(Log(a) / 3.0);
  y -= (y - a / (y * y)) / 3.0;  // one Newton step on y³ = a
  return std::copysign(y, x);
}

void SinCos(double x, double* s, double* c) {
  if (std::isnan(x) || std::isinf(x)) {
    *s = *c = kNaN;
    return;
  }
  if (x == 0.0) {  // keeps the sign of −0
    *s = x;
    *c = 1.0;
    return;
  }
  double r = 0.0;
  const int q = ReducePio2(x, &r);
  const double sr = SinKernel(r), cr = CosKernel(r);
  switch (q) {
    case 0:
      *s = sr;
      *c = cr;
      break;
    case 1:
      *s = cr;
      *c = -sr;
      break;
    case 2:
      *s = -sr;
      *c = -cr;
      break;
    default:
      *s = -cr;
      *c = sr;
      break;
  }
}

double Sin(double x) {
  double s, c;
  SinCos(x, &s, &c);
  return s;
}

double Cos(double x) {
  double s, c;
  SinCos(x, &s, &c);
  return c;
}

double Tan(double x) {
  if (std::isnan(x) || std::isinf(x)) return kNaN;
  if (x == 0.0) return x;
  double r = 0.0;
  const int q = ReducePio2(x, &r);
  const double sr = SinKernel(r), cr = CosKernel(r);
  return (q & 1) ? -cr / sr : sr / cr;
}

double Atan(double x) {
  if (std::isnan(x)) return x;
  const double a = std::fabs(x);
  const double t = std::isinf(a) ? kPio2 : AtanPos(a);
  return std::copysign(t, x);
}

double Atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return kNaN;
  if (y == 0.0) {
    // atan2(±0, +x) = ±0, atan2(±0, −x) = ±π (−0 counts as negative).
    if (x > 0.0 || (x == 0.0 && !std::signbit(x))) return y;
    return std::copysign(kPi, y);
  }
  if (x == 0.0) return std::copysign(kPio2, y);
  if (std::isinf(x) || std::isinf(y)) {
    const double t =
        std::isinf(x) ? (std::isinf(y) ? (x > 0 ? kPio2 / 2 : 3 * kPio2 / 2) : (x > 0 ? 0.0 : kPi))
                      : kPio2;
    return std::copysign(t, y);
  }
  const double ay = std::fabs(y), ax = std::fabs(x);
  double t = ay <= ax ? AtanPos(ay / ax) : kPio2 - (AtanPos(ax / ay) - kPio2Lo);
  if (x < 0.0) t = kPi - (t - kPiLo);
  return std::copysign(t, y);
}

double Asin(double x) {
  if (std::isnan(x) || std::fabs(x) > 1.0) return kNaN;
  return Atan2(x, std::sqrt((1.0 - x) * (1.0 + x)));
}

double Acos(double x) {
  if (std::isnan(x) || std::fabs(x) > 1.0) return kNaN;
  return Atan2(std::sqrt((1.0 - x) * (1.0 + x)), x);
}

double Hypot(double x, double y) {
  x = std::fabs(x);
  y = std::fabs(y);
  if (std::isinf(x) || std::isinf(y)) return kInf;
  const double m = x > y ? x : y;
  if (m == 0.0 || std::isnan(m)) return x + y;
  // Scaled by a power of two (exact) so the squares neither overflow nor underflow.
  int e = 0;
  std::frexp(m, &e);
  const double a = std::ldexp(x, -e), b = std::ldexp(y, -e);
  return std::ldexp(std::sqrt(a * a + b * b), e);
}

double Hypot(double x, double y, double z) { return Hypot(Hypot(x, y), z); }

}  // namespace roost::dmath
