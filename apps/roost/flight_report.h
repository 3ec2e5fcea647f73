// A flight summary of the hover1d system, read from its channels after each tick (the app
// observes; nothing here feeds back into the graph). Replaced by `roost report` once the 6-DoF
// stack and logs exist.
#pragma once

#include <cstdint>
#include <string>

#include "modules/hover1d/msgs.h"
#include "runtime/system.h"

namespace roost::app {

class Hover1dReport final : public TickObserver {
 public:
  // Returns nullptr-equivalent (enabled() false) when the graphs are not hover1d graphs.
  Hover1dReport(const Graph& world, const Graph& stack);
  bool enabled() const { return truth_ && setpoint_ && estimate_; }
  void OnTickEnd(int64_t tick, const Graph& stack) override;
  std::string Summary() const;
  // Events printed as they happen (take-off, touch-down), drained by the caller.
  std::string TakeEvents();
  // Adds a line of truth, estimate and reference every `every_ticks` ticks (0: never).
  void set_trace_every(int64_t every_ticks) { trace_every_ = every_ticks; }
  int32_t sorties_done() const { return sorties_; }
  double height_error_rms_m() const;
  double estimate_error_rms_m() const;

 private:
  const hover1d::Truth* truth_ = nullptr;
  const hover1d::Setpoint* setpoint_ = nullptr;
  const hover1d::HeightEstimate* estimate_ = nullptr;
  int32_t sorties_ = 0;
  int32_t last_phase_ = 0;
  bool was_on_ground_ = true;
  double max_height_m_ = 0.0;
  double sum_sq_track_ = 0.0;
  int64_t n_track_ = 0;
  double sum_sq_est_ = 0.0;
  int64_t n_est_ = 0;
  double max_touchdown_speed_mps_ = 0.0;
  double last_vz_ = 0.0;
  int64_t airborne_ticks_ = 0;
  std::string events_;
  int64_t trace_every_ = 0;
};

}  // namespace roost::app
