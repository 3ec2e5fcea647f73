#include "core/wind_estimator.h"

namespace roost_example::wind {

const char* CheckWindParams(const WindParams& p) {
  if (!(p.drag_per_s > 0)) return "drag_per_s must be > 0";
  if (!(p.tau_s > 0)) return "tau_s must be > 0";
  if (!(p.min_cos_tilt > 0 && p.min_cos_tilt < 1)) return "min_cos_tilt must be in (0, 1)";
  return "";
}

bool StepWind(const WindParams& p, const WindInput& in, WindState* s) {
  const int64_t last = s->last_t_ns;
  s->last_t_ns = in.t_ns;
  if (!in.nav_ok || in.p_WB_m.z() < p.min_height_m) return false;
  const Eigen::Vector3d z_B = in.q_WB * Eigen::Vector3d::UnitZ();
  // z_Bz is the cosine of the tilt: no trigonometry in the tick.
  if (z_B.z() < p.min_cos_tilt) return false;
  const double thrust_per_kg = (in.accel_W_mps2.z() + p.g_mps2) / z_B.z();
  const Eigen::Vector2d unexplained = in.accel_W_mps2.head<2>() - thrust_per_kg * z_B.head<2>();
  const Eigen::Vector2d w = in.v_W_mps.head<2>() + unexplained / p.drag_per_s;
  if (s->samples == 0.0 || last < 0) {
    s->w_W_mps = w;
  } else {
    const double dt_s = static_cast<double>(in.t_ns - last) * 1e-9;
    const double alpha = dt_s / (p.tau_s + dt_s);
    s->w_W_mps += alpha * (w - s->w_W_mps);
  }
  s->samples += 1.0;
  return true;
}

}  // namespace roost_example::wind
