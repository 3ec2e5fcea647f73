#include "apps/roost/flight_report.h"

#include <cmath>
#include <cstdio>

#include "modules/hover1d/msgs.h"

namespace roost::app {
Hover1dReport::Hover1dReport(const Graph& world, const Graph& stack)
    : truth_(world.FindValue<hover1d::Truth>("plant.truth")),
      setpoint_(stack.FindValue<hover1d::Setpoint>("sequencer.setpoint")),
      estimate_(stack.FindValue<hover1d::HeightEstimate>("estimator.estimate")) {}

void Hover1dReport::OnTickEnd(int64_t tick, const Graph&) {
  const auto& truth = *truth_;
  const auto& sp = *setpoint_;
  const auto& est = *estimate_;
  char line[200];
  if (truth.on_ground != was_on_ground_) {
    if (truth.on_ground) {
      max_touchdown_speed_mps_ = std::max(max_touchdown_speed_mps_, std::abs(last_vz_));
      std::snprintf(line, sizeof line, "  t=%8.3f s  touch-down at %.2f m/s\n", tick * 1e-3,
                    std::abs(last_vz_));
    } else if (sp.phase == 3) {  // descending: a bounce off the ground, not a take-off
      std::snprintf(line, sizeof line, "  t=%8.3f s  bounce (left the ground while landing)\n",
                    tick * 1e-3);
    } else {
      std::snprintf(line, sizeof line, "  t=%8.3f s  take-off (sortie %d)\n", tick * 1e-3,
                    sp.sorties_done + 1);
    }
    events_ += line;
    was_on_ground_ = truth.on_ground;
  }
  if (sp.sorties_done != sorties_) {
    sorties_ = sp.sorties_done;
    std::snprintf(line, sizeof line, "  t=%8.3f s  sortie %d complete, motors off\n", tick * 1e-3,
                  sorties_);
    events_ += line;
  }
  if (trace_every_ > 0 && tick % trace_every_ == 0) {
    std::snprintf(line, sizeof line,
                  "  t=%8.3f s  phase %d  z %.3f m (est %.3f, ref %.3f)  vz %.3f m/s (est %.3f)  "
                  "thrust %.2f N\n",
                  tick * 1e-3, sp.phase, truth.z_m, est.z_m, sp.z_m, truth.vz_mps, est.vz_mps,
                  truth.thrust_n);
    events_ += line;
  }
  last_vz_ = truth.vz_mps;
  if (!truth.on_ground) {
    ++airborne_ticks_;
    max_height_m_ = std::max(max_height_m_, truth.z_m);
  }
  if (sp.phase == 2 && tick % 10 == 0) {  // hovering: how well is the reference held?
    const double e = truth.z_m - sp.z_m;
    sum_sq_track_ += e * e;
    ++n_track_;
  }
  if (est.initialised && !truth.on_ground && tick % 10 == 0) {
    const double e = est.z_m - truth.z_m;
    sum_sq_est_ += e * e;
    ++n_est_;
  }
  last_phase_ = sp.phase;
}

double Hover1dReport::height_error_rms_m() const {
  return n_track_ ? std::sqrt(sum_sq_track_ / n_track_) : 0.0;
}
double Hover1dReport::estimate_error_rms_m() const {
  return n_est_ ? std::sqrt(sum_sq_est_ / n_est_) : 0.0;
}

std::string Hover1dReport::TakeEvents() {
  std::string e;
  e.swap(events_);
  return e;
}

std::string Hover1dReport::Summary() const {
  char b[512];
  std::snprintf(b, sizeof b,
                "flight (hover1d): sorties completed %d, airborne %.1f s, max height %.2f m\n"
                "  hover height error vs reference (truth, RMS)   %.3f m\n"
                "  height estimate error vs truth (airborne, RMS) %.3f m\n"
                "  hardest touch-down                             %.2f m/s\n",
                sorties_, airborne_ticks_ * 1e-3, max_height_m_, height_error_rms_m(),
                estimate_error_rms_m(), max_touchdown_speed_mps_);
  return b;
}


}  // namespace roost::app
