// Barometer aiding: ISA pressure height with its bias and the port offset (Eq. 2c).
#include "modules/estimator/core/eskf_internal.h"

#include <cmath>

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void FuseBaro(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kBaro);
  const Eigen::Matrix<double, 1, 1> r(m.a.x() - PredictBaro(s->x));
  const Eigen::Matrix<double, 1, 1> R(p.baro_sigma_m * p.baro_sigma_m);
  if (!Fuse<1>(r, JacobianBaro(s->x), R, p.gate_baro, &h, m.t_ns, s) &&
      SustainedRejection(p, h, m.t_ns)) {
    const double old = s->x.b_p_m;
    s->x.b_p_m += r(0);
    SetBlockVariance(kBp, 1, p.baro_sigma_m * p.baro_sigma_m + s->P(kP + 2, kP + 2), &s->P);
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, Vector3d::Zero(), Vector3d::Zero(), 0.0, s->x.b_p_m - old);
  }
}

double PredictBaro(const Nominal& x) { return x.p_WI_m.z() + (x.q_WI * x.p_IP_m).z() + x.b_p_m; }

Eigen::Matrix<double, 1, kN> JacobianBaro(const Nominal& x) {
  Eigen::Matrix<double, 1, kN> Hm = Eigen::Matrix<double, 1, kN>::Zero();
  const Matrix3d R = x.q_WI.toRotationMatrix();
  Hm(0, kP + 2) = 1.0;
  Hm.block<1, 3>(0, kTh) = -(R * Skew(x.p_IP_m)).row(2);
  Hm.block<1, 3>(0, kPip) = R.row(2);
  Hm(0, kBp) = 1.0;
  return Hm;
}

void AddBaro(const EskfParams& /*p*/, const BaroMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kBaro);
  if (!std::isfinite(m.height_m) || m.height_m < -1000.0 || m.height_m > 12000.0) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  if (s->status == Status::kInitialising) {
    s->init_baro_sum += m.height_m;
    ++s->init_baro_n;
    return;
  }
  if (Running(*s)) {
    QueueMeasurement({kKindBaro, m.t_ns, Vector3d(m.height_m, 0, 0), Vector3d::Zero()},
                     Sensor::kBaro, s);
  }
}
}  // namespace roost::estimator
