#include "modules/autonomy/core/failure_detector.h"

#include <algorithm>
#include <cmath>

#include "modules/math/core/dmath.h"

namespace roost::autonomy {

const char* FailureReasonName(FailureReason r) {
  switch (r) {
    case FailureReason::kNone: return "none";
    case FailureReason::kFlip: return "flip";
    case FailureReason::kTipOver: return "tip_over";
    case FailureReason::kImpact: return "impact";
    case FailureReason::kKill: return "kill";
  }
  return "?";
}

const char* CheckFailureDetectorParams(const FailureDetectorParams& p) {
  if (!(p.tip_tilt_rad < p.flip_tilt_rad)) return "need tip_tilt_rad < flip_tilt_rad";
  if (!(p.impact_tilt_rad <= p.tip_tilt_rad)) return "need impact_tilt_rad <= tip_tilt_rad";
  return "";
}

bool StepFailureDetector(const FailureDetectorParams& p, const FailureInputs& in, FailureDetectorState* s) {
  if (!in.armed) {
    // Disarmed: the pilots acknowledged (or never armed); a latched failure clears here.
    s->reason = 0;
    s->flip_since_ns = s->tip_since_ns = s->impact_t_ns = s->raw_flip_since_ns = s->raw_tip_since_ns = -1;
    s->ground_tip_since_ns = -1;
    return false;
  }
  if (s->reason != 0) return false;
  if (in.kill) {
    // The motors stop now, in flight too: the operator decided the vehicle falls.
    s->reason = static_cast<int32_t>(FailureReason::kKill);
    s->detected_t_ns = in.t_ns;
    ++s->detections;
    ++s->kills;
    return true;
  }
  const int64_t persist_ns = static_cast<int64_t>(std::llround(p.persist_s * 1e9));
  auto held_for = [&](bool cond, int64_t* since, int64_t ns) {
    if (!cond) {
      *since = -1;
      return false;
    }
    if (*since < 0) *since = in.t_ns;
    return in.t_ns - *since >= ns;
  };
  constexpr double kG = 9.80665;
  if (in.f_B_mps2.allFinite()) {
    const double f = in.f_B_mps2.norm();
    s->peak_force_mps2 = std::max(s->peak_force_mps2, f);
    if (f > p.impact_mps2) s->impact_t_ns = in.t_ns;
    const bool inverted = in.f_B_mps2.z() < -p.raw_flip_g * kG;
    const bool at_rest = std::abs(f - kG) < p.rest_band_g * kG;
    const bool tilted = f > 0 && in.f_B_mps2.z() < dmath::Cos(p.tip_tilt_rad) * f;
    FailureReason raw = FailureReason::kNone;
    if (held_for(inverted, &s->raw_flip_since_ns, persist_ns)) raw = FailureReason::kFlip;
    const int64_t tip_ns = static_cast<int64_t>(std::llround(p.raw_tip_persist_s * 1e9));
    if (held_for(at_rest && tilted, &s->raw_tip_since_ns, tip_ns) && raw == FailureReason::kNone) {
      raw = FailureReason::kTipOver;
    }
    if (raw != FailureReason::kNone) {
      s->reason = static_cast<int32_t>(raw);
      s->detected_t_ns = in.t_ns;
      ++s->detections;
      return true;
    }
  }
  if (!in.attitude_valid || !in.q_WB.coeffs().allFinite()) {
    s->flip_since_ns = s->tip_since_ns = s->ground_tip_since_ns = -1;
    return false;
  }
  // The body z axis against the world's: R_WB(2,2) = 1 - 2(x² + y²) for a unit quaternion.
  const Eigen::Quaterniond q = in.q_WB.normalized();
  const double cos_tilt = std::clamp(1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y()), -1.0, 1.0);
  s->tilt_rad = dmath::Acos(cos_tilt);
  const bool near_ground = std::isfinite(in.height_m) && in.height_m < p.near_ground_m;
  auto held = [&](bool cond, int64_t* since) { return held_for(cond, since, persist_ns); };
  FailureReason r = FailureReason::kNone;
  if (held(s->tilt_rad > p.flip_tilt_rad, &s->flip_since_ns)) r = FailureReason::kFlip;
  if (held(near_ground && s->tilt_rad > p.tip_tilt_rad, &s->tip_since_ns) && r == FailureReason::kNone) {
    r = FailureReason::kTipOver;
  }
  const bool on_legs = std::isfinite(in.height_m) && in.height_m < p.ground_height_m;
  const int64_t ground_ns = static_cast<int64_t>(std::llround(p.ground_persist_s * 1e9));
  if (held_for(on_legs && s->tilt_rad > p.ground_tilt_rad, &s->ground_tip_since_ns, ground_ns) &&
      r == FailureReason::kNone) {
    r = FailureReason::kTipOver;
  }
  const int64_t window_ns = static_cast<int64_t>(std::llround(p.impact_window_s * 1e9));
  if (r == FailureReason::kNone && s->impact_t_ns >= 0 && in.t_ns - s->impact_t_ns <= window_ns && near_ground &&
      s->tilt_rad > p.impact_tilt_rad) {
    r = FailureReason::kImpact;
  }
  if (r == FailureReason::kNone) return false;
  s->reason = static_cast<int32_t>(r);
  s->detected_t_ns = in.t_ns;
  ++s->detections;
  return true;
}

}  // namespace roost::autonomy
