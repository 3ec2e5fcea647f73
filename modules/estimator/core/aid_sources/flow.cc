// The downward camera's ground velocity (vision.pad's flow) while GPS is lost: it bounds the
// velocity error that rotor drag alone leaves in gusts (drag measures the air-relative
// velocity, and a gust is wind the filter cannot see). Not in the paper.
#include <cmath>

#include "modules/estimator/core/eskf_internal.h"

namespace roost::estimator {

void FuseFlow(const EskfParams& p, const Pending& m, EskfState* s) {
  SensorHealth& h = s->flow;
  // With GPS the flow adds little and its flat-ground assumption could only pull; on the legs
  // the zero-velocity update holds the velocity.
  if (GpsAiding(p, *s, m.t_ns) || s->on_ground) {
    ++h.excluded;
    return;
  }
  const Eigen::Vector2d r = m.a.head<2>() - PredictFlow(s->x);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * (m.a.z() * m.a.z());
  if (!Fuse<2>(r, JacobianFlow(s->x), R, p.gate_flow, &h, m.t_ns, s) &&
      SustainedRejection(p, h, m.t_ns)) {
    // The ground keeps disagreeing with a velocity that ran off while GPS was lost (a gate
    // rejects the one measurement that could bring it back): the camera's velocity is taken.
    const Eigen::Vector3d v_old = s->x.v_W_mps;
    s->x.v_W_mps.head<2>() = m.a.head<2>();
    ZeroCrossCovariance(kV, 2, &s->P);
    for (int i = 0; i < 2; ++i) s->P(kV + i, kV + i) = m.a.z() * m.a.z();
    ++h.resets;
    h.rejecting_since_ns = -1;
    ReportReset(s, Eigen::Vector3d::Zero(), s->x.v_W_mps - v_old, 0.0, 0.0);
  }
}

Eigen::Vector2d PredictFlow(const Nominal& x) { return x.v_W_mps.head<2>(); }

Eigen::Matrix<double, 2, kN> JacobianFlow(const Nominal& /*x*/) {
  Eigen::Matrix<double, 2, kN> Hm = Eigen::Matrix<double, 2, kN>::Zero();
  Hm(0, kV) = 1.0;
  Hm(1, kV + 1) = 1.0;
  return Hm;
}

void AddFlow(const EskfParams& /*p*/, const FlowMeas& m, EskfState* s) {
  SensorHealth& h = s->flow;
  if (!m.v_W_mps.allFinite() || !std::isfinite(m.sigma_mps) || m.sigma_mps <= 0.0 ||
      m.v_W_mps.norm() > 50.0) {
    ++h.invalid;
    return;
  }
  h.last_t_ns = m.t_ns;
  if (Running(*s))
    QueueMeasurement(
        {kKindFlow, m.t_ns, Eigen::Vector3d(m.v_W_mps.x(), m.v_W_mps.y(), m.sigma_mps)}, &h, s);
}

}  // namespace roost::estimator
