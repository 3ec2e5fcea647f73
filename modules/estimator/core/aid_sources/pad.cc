// Pad fixes: the vehicle's position from the tag bundle while GPS is lost (not in the paper).
#include "modules/estimator/core/eskf_internal.h"

namespace roost::estimator {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void FusePad(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kPad);
  const Vector3d r = m.a - PredictPadFix(s->x);
  const Eigen::Matrix3d R = m.b.cwiseProduct(m.b).asDiagonal();
  if (!Fuse<3>(r, JacobianPadFix(s->x), R, p.gate_pad, &h, m.t_ns, s) && SustainedRejection(p, h, m.t_ns)) {
    // The tags keep disagreeing with a drifted estimate: the pad is where it was, the vehicle
    // is not where the filter thinks.
    const Vector3d p_old = s->x.p_WI_m;
    s->x.p_WI_m = m.a;
    ZeroCrossCovariance(kP, 3, &s->P);
    for (int i = 0; i < 3; ++i) s->P(kP + i, kP + i) = m.b[i] * m.b[i];
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, s->x.p_WI_m - p_old, Vector3d::Zero(), 0.0, 0.0);
    s->reset.onto_pad = true;
  }
}

Vector3d PredictPadFix(const Nominal& x) { return x.p_WI_m; }

Eigen::Matrix<double, 3, kN> JacobianPadFix(const Nominal& /*x*/) {
  Eigen::Matrix<double, 3, kN> Hm = Eigen::Matrix<double, 3, kN>::Zero();
  Hm.block<3, 3>(0, kP).setIdentity();
  return Hm;
}

void AddPadFix(const EskfParams& /*p*/, const PadFixMeas& m, EskfState* s) {
  SensorHealth& h = H(s, Sensor::kPad);
  if (!Finite(m.p_WI_m) || !Finite(m.sigma_m) || m.sigma_m.minCoeff() <= 0.0 || m.p_WI_m.norm() > 1e6) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  if (Running(*s)) QueueMeasurement({kKindPad, m.t_ns, m.p_WI_m, m.sigma_m}, Sensor::kPad, s);
}
}  // namespace roost::estimator
