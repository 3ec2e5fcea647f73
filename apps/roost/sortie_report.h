// What a 6-DoF flight did, read from the world's truth and the stack's channels after each tick
// (observation only: nothing here feeds back into either graph): sortie events, the touch-down
// point against the pad centre, the estimator's error against truth, and tracking on the
// estimate. `roost report` (issue 8) draws the figures from the logs instead.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "modules/control/msgs.h"
#include "modules/estimator/msgs.h"
#include "modules/mission/msgs.h"
#include "modules/sim/msgs.h"
#include "runtime/system.h"

namespace roost::app {

struct SortieRecord {
  int32_t sortie = 0;
  double takeoff_s = 0, touchdown_s = 0;
  Eigen::Vector2d touchdown_W_m = Eigen::Vector2d::Zero();  // truth, relative to the pad
};

class SortieReport final : public TickObserver {
 public:
  SortieReport(const Graph& world, const Graph& stack, Eigen::Vector2d pad_W_m = {0, 0});
  bool enabled() const { return truth_ && status_ && nav_ && target_; }
  void OnTickEnd(int64_t tick, const Graph& stack) override;
  std::string TakeEvents();
  std::string Summary() const;
  void set_trace_every(int64_t every_ticks) { trace_every_ = every_ticks; }

  const std::vector<SortieRecord>& sorties() const { return sorties_; }
  bool crashed() const { return crashed_; }
  // Airborne (take-off to touch-down) root-mean-square errors of the estimate against truth.
  double est_horizontal_rmse_m() const;
  double est_vertical_rmse_m() const;
  double est_velocity_rmse_mps() const;
  double est_tilt_rmse_rad() const;
  double est_yaw_rmse_rad() const;
  // Reference-model position against the estimate, while flying the mission.
  double tracking_rmse_m() const;
  // Sortie state of the last tick (mission::SortieState).
  int32_t state() const { return last_state_; }

 private:
  const sim::Truth* truth_ = nullptr;
  const mission::SortieStatus* status_ = nullptr;
  const estimator::NavState* nav_ = nullptr;
  const control::AttitudeTarget* target_ = nullptr;
  Eigen::Vector2d pad_;
  int32_t last_state_ = -1;
  bool crashed_ = false;
  std::vector<SortieRecord> sorties_;
  double takeoff_s_ = 0;
  double sq_h_ = 0, sq_v_ = 0, sq_vel_ = 0, sq_tilt_ = 0, sq_yaw_ = 0;
  int64_t n_est_ = 0;
  double sq_track_ = 0;
  int64_t n_track_ = 0;
  std::string events_;
  int64_t trace_every_ = 0;
};

}  // namespace roost::app
