// Every Jacobian of the filter against central finite differences taken through the same
// retraction (x ⊕ δx), at attitudes including pitch ±90° (Euler singular), roll 180° and yaw ±180°.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "modules/estimator/core/eskf.h"

namespace roost::estimator {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

double U(std::mt19937_64& g, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(g() >> 11) * 0x1.0p-53);
}
Vector3d U3(std::mt19937_64& g, double a) { return {U(g, -a, a), U(g, -a, a), U(g, -a, a)}; }

Quaterniond Rpy(double r, double p, double y) {
  return Quaterniond(Eigen::AngleAxisd(y, Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Vector3d::UnitY()) *
                     Eigen::AngleAxisd(r, Vector3d::UnitX()));
}

std::vector<Quaterniond> Attitudes() {
  const double d = M_PI / 180.0;
  return {Quaterniond::Identity(), Rpy(90 * d, 0, 0),       Rpy(0, 90 * d, 0),
          Rpy(0, -90 * d, 30 * d), Rpy(0, 89.99 * d, 0),   Rpy(180 * d, 0, 0),
          Rpy(0, 0, 179.99 * d),   Rpy(0, 0, -180 * d),    Rpy(35 * d, -50 * d, 120 * d),
          Rpy(-170 * d, 80 * d, -90 * d)};
}

Nominal RandomState(std::mt19937_64& g, const Quaterniond& q) {
  Nominal x;
  x.p_WI_m = U3(g, 50);
  x.v_W_mps = U3(g, 8);
  x.q_WI = q;
  x.b_g_radps = U3(g, 0.05);
  x.b_a_mps2 = U3(g, 0.3);
  x.p_IG_m = U3(g, 0.3);
  x.q_IM = Rpy(U(g, -0.2, 0.2), U(g, -0.2, 0.2), U(g, -3, 3));
  x.m_W_ut = Vector3d(0.8, 21.5, -42.8) + U3(g, 2);
  x.b_p_m = U(g, -5, 5);
  x.p_IP_m = U3(g, 0.2);
  x.b_gps_W_m = U3(g, 1.5);
  x.w_W_mps = U3(g, 8).head<2>();
  x.g_W_mps = U3(g, 2).head<2>();
  x.k_drag_per_s = U(g, 0.2, 0.8);
  return x;
}

template <int M, class F>
Eigen::Matrix<double, M, kN> NumericJacobian(const Nominal& x, F h) {
  constexpr double kEps = 1e-6;
  Eigen::Matrix<double, M, kN> J;
  for (int j = 0; j < kN; ++j) {
    ErrVec d = ErrVec::Zero();
    d(j) = kEps;
    J.col(j) = (h(BoxPlus(x, d)) - h(BoxPlus(x, -d))) / (2 * kEps);
  }
  return J;
}

template <class A, class B>
void ExpectClose(const A& analytic, const B& numeric, double tol, const char* what, int case_id) {
  const double err = (analytic - numeric).cwiseAbs().maxCoeff();
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  EXPECT_LT(err / scale, tol) << what << " case " << case_id << "\nanalytic\n"
                              << analytic << "\nnumeric\n" << numeric;
}

TEST(EskfJacobian, MeasurementModelsMatchFiniteDifferences) {
  std::mt19937_64 g(7);
  int id = 0;
  for (const Quaterniond& q : Attitudes()) {
    for (int rep = 0; rep < 3; ++rep, ++id) {
      const Nominal x = RandomState(g, q);
      const Vector3d gyro = U3(g, 3.0);
      ExpectClose(JacobianGpsPos(x),
                  NumericJacobian<3>(x, [](const Nominal& y) { return PredictGpsPos(y); }), 1e-7,
                  "gps position (2a)", id);
      ExpectClose(JacobianGpsVel(x, gyro),
                  NumericJacobian<3>(x, [&](const Nominal& y) { return PredictGpsVel(y, gyro); }),
                  1e-7, "gps velocity (2b)", id);
      ExpectClose(JacobianBaro(x), NumericJacobian<1>(x, [](const Nominal& y) {
                    return Eigen::Matrix<double, 1, 1>(PredictBaro(y));
                  }),
                  1e-7, "pressure height (2c)", id);
      ExpectClose(JacobianMag(x),
                  NumericJacobian<3>(x, [](const Nominal& y) { return PredictMag(y); }), 1e-7,
                  "magnetometer (2d)", id);
      ExpectClose(JacobianPadFix(x),
                  NumericJacobian<3>(x, [](const Nominal& y) { return PredictPadFix(y); }), 1e-7,
                  "pad fix", id);
      ExpectClose(JacobianFlow(x),
                  NumericJacobian<2>(x, [](const Nominal& y) { return PredictFlow(y); }), 1e-7,
                  "camera ground velocity (flow)", id);
      EskfParams p;
      const double f_z = U(g, 5.0, 15.0);
      ExpectClose(JacobianDrag(p, x, f_z),
                  NumericJacobian<2>(x, [&](const Nominal& y) { return PredictDrag(p, y, f_z); }),
                  1e-7, "rotor drag", id);
    }
  }
}

TEST(EskfJacobian, TransitionMatchesFiniteDifferencesOfTheNominalStep) {
  std::mt19937_64 g(11);
  EskfParams p;
  int id = 0;
  for (const Quaterniond& q : Attitudes()) {
    for (double dt : {0.001, 0.005}) {
      const Nominal x = RandomState(g, q);
      ImuMeas m;
      m.accel_mps2 = Vector3d(0, 0, 9.8) + U3(g, 5);
      m.gyro_radps = U3(g, 4);
      const Cov F = DenseTransition(MakeTransition(p, x, m.accel_mps2, m.gyro_radps, dt));
      Nominal x1 = x;
      PropagateNominal(p, m, dt, &x1);
      constexpr double kEps = 1e-6;
      Cov Fn;
      for (int j = 0; j < kN; ++j) {
        ErrVec d = ErrVec::Zero();
        d(j) = kEps;
        Nominal a = BoxPlus(x, d), b = BoxPlus(x, -d);
        PropagateNominal(p, m, dt, &a);
        PropagateNominal(p, m, dt, &b);
        Fn.col(j) = (BoxMinus(a, x1) - BoxMinus(b, x1)) / (2 * kEps);
      }
      ExpectClose(F, Fn, 1e-6, "transition F", id++);
    }
  }
}

TEST(EskfJacobian, BlockCovariancePropagationEqualsTheDenseProduct) {
  std::mt19937_64 g(3);
  EskfParams p;
  for (const Quaterniond& q : Attitudes()) {
    const Nominal x = RandomState(g, q);
    Eigen::Matrix<double, kN, kN> A;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) A(i, j) = U(g, -1, 1);
    const Cov P0 = A * A.transpose();
    const Transition t = MakeTransition(p, x, U3(g, 10), U3(g, 3), 0.005);
    const ErrVec qd = ProcessNoiseDiagonal(p, 0.005, p.gust_sigma_mps);
    const Cov F = DenseTransition(t);
    const Cov expected = F * P0 * F.transpose() + Cov(qd.asDiagonal());
    Cov P = P0;
    PropagateCovariance(t, qd, &P);
    EXPECT_LT((P - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
  }
}

TEST(EskfJacobian, BoxPlusAndBoxMinusAreInverse) {
  std::mt19937_64 g(5);
  for (const Quaterniond& q : Attitudes()) {
    const Nominal x = RandomState(g, q);
    ErrVec d;
    for (int i = 0; i < kN; ++i) d(i) = U(g, -0.5, 0.5);
    EXPECT_LT((BoxMinus(BoxPlus(x, d), x) - d).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(EskfJacobian, ExpAndLogAreInverseUpToPi) {
  std::mt19937_64 g(9);
  for (int i = 0; i < 200; ++i) {
    Vector3d th = U3(g, 1.0).normalized() * U(g, 0.0, M_PI - 1e-6);
    if (i == 0) th = Vector3d(1e-14, 0, 0);
    EXPECT_LT((LogQ(ExpQ(th)) - th).norm(), 1e-9) << th.transpose();
  }
}

}  // namespace
}  // namespace roost::estimator
