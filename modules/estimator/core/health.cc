// Filter health: ok, degraded, failed, from the sensors' ages and the covariance.
#include "modules/estimator/core/eskf_internal.h"

#include <algorithm>
#include <cmath>

namespace roost::estimator {

void UpdateHealth(const EskfParams& p, int64_t now_ns, EskfState* s) {
  if (!Running(*s)) return;
  // A negative variance means the covariance lost positive definiteness: a filter failure,
  // reported, never silently clamped. One NaN or infinity anywhere in P makes its sum non-finite
  // (a sum is a tenth of the cost of testing 961 entries, at 1 kHz).
  const bool finite = std::isfinite(s->P.sum()) && s->x.p_WI_m.allFinite() && s->x.v_W_mps.allFinite() &&
                      s->x.q_WI.coeffs().allFinite() && s->P.diagonal().minCoeff() >= 0.0;
  const double pos_sigma = std::sqrt(std::max(
      {s->P(kP, kP), s->P(kP + 1, kP + 1), s->P(kP + 2, kP + 2)}));
  if (!finite || pos_sigma > p.fail_position_sigma_m ||
      (s->last_imu_t_ns >= 0 && now_ns - s->last_imu_t_ns > p.imu_timeout_ns)) {
    s->status = Status::kFailed;
    return;
  }
  auto stale = [&](Sensor k, int64_t timeout) {
    const SensorHealth& h = s->health[static_cast<int>(k)];
    return h.last_t_ns < 0 || now_ns - h.last_t_ns > timeout ||
           (h.rejecting_since_ns >= 0 && now_ns - h.rejecting_since_ns > 1'000'000'000);
  };
  const bool degraded = stale(Sensor::kGpsPos, p.gps_timeout_ns) ||
                        stale(Sensor::kGpsVel, p.gps_timeout_ns) ||
                        stale(Sensor::kBaro, p.baro_timeout_ns) ||
                        stale(Sensor::kMag, p.mag_timeout_ns);
  s->status = degraded ? Status::kDegraded : Status::kOk;
}
}  // namespace roost::estimator
