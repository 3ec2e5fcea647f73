// Deterministic elementary functions: the same bits for the same input on every x86-64 or
// aarch64 CPU, from gcc or clang, at any optimisation level (issue 22). Built from IEEE basic
// operations only (+ − × ÷ and sqrt, all correctly rounded), exact scaling (ldexp, frexp) and
// fixed Taylor series after Cody–Waite range reduction; compiled, like all of Roost, with
// -ffp-contract=off. glibc's libm, by contrast, picks FMA variants of exp, log, sin, cos, pow, …
// at run time by CPU (ifunc), and compilers fold constant calls with their own arithmetic (gcc
// with MPFR): both change the last bits between machines.
//
// Accuracy, measured against MPFR (tests/dmath_test.cc, the ranges the stack uses): within
// 1–2 ulp for exp, log, sin, cos, atan, atan2, asin, acos, cbrt; tan within 3; pow within a few
// ulp times |y·log x| (it is exp(y·log x)). Not correctly rounded; never faster than libm. Sin,
// cos and tan reduce by π/2 in three parts, accurate for |x| < 1e6 rad.
#pragma once

namespace roost::dmath {

double Exp(double x);
double Log(double x);
double Pow(double x, double y);
double Cbrt(double x);
double Sin(double x);
double Cos(double x);
void SinCos(double x, double* sin_x, double* cos_x);
double Tan(double x);
double Atan(double x);
double Atan2(double y, double x);
double Asin(double x);
double Acos(double x);
double Hypot(double x, double y);
double Hypot(double x, double y, double z);

}  // namespace roost::dmath
