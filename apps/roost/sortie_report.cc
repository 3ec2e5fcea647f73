#include "apps/roost/sortie_report.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

#include "modules/control/msgs.h"
#include "modules/estimator/core/eskf.h"
#include "modules/estimator/msgs.h"
#include "modules/mission/msgs.h"
#include "modules/sim/msgs.h"

namespace roost::app {
namespace {

const char* StateName(int32_t s) {
  static const char* kNames[] = {"wait estimator", "spin-up", "take-off", "mission", "return",
                                 "descend", "landed", "done", "aborted", "approach", "align"};
  return s >= 0 && s < 11 ? kNames[s] : "?";
}

double Rms(double sq, int64_t n) { return n > 0 ? std::sqrt(sq / static_cast<double>(n)) : 0.0; }

}  // namespace

SortieReport::SortieReport(const Graph& world, const Graph& stack, Eigen::Vector2d pad)
    : truth_(world.FindValue<sim::Truth>("vehicle.truth")),
      status_(stack.FindValue<mission::SortieStatus>("sortie.status")),
      nav_(stack.FindValue<estimator::NavState>("estimator.nav")),
      target_(stack.FindValue<control::AttitudeTarget>("position.target")),
      pad_(pad) {}

void SortieReport::OnTickEnd(int64_t tick, const Graph&) {
  const auto& truth = *truth_;
  const auto& st = *status_;
  const auto& nav = *nav_;
  const auto& target = *target_;
  const double t = static_cast<double>(tick) * 1e-3;
  const int32_t s = static_cast<int32_t>(st.state);
  char line[256];
  if (s != last_state_) {
    if (s == static_cast<int32_t>(mission::SortieState::kTakeoff)) takeoff_s_ = t;
    if (s == static_cast<int32_t>(mission::SortieState::kLanded)) {
      SortieRecord r;
      r.sortie = st.sortie;
      r.takeoff_s = takeoff_s_;
      r.touchdown_s = t;
      r.touchdown_W_m = truth.p_WB_m.head<2>() - pad_;
      sorties_.push_back(r);
      std::snprintf(line, sizeof line,
                    "  t=%8.2f s  sortie %d touch-down: %.2f m from the pad centre (%.2f, %.2f), "
                    "flight %.1f s\n",
                    t, r.sortie, r.touchdown_W_m.norm(), r.touchdown_W_m.x(), r.touchdown_W_m.y(),
                    t - takeoff_s_);
    } else {
      std::snprintf(line, sizeof line, "  t=%8.2f s  %s (truth %.2f %.2f %.2f m)\n", t, StateName(s),
                    truth.p_WB_m.x(), truth.p_WB_m.y(), truth.p_WB_m.z());
    }
    events_ += line;
    last_state_ = s;
  }
  if (truth.crashed && !crashed_) {
    crashed_ = true;
    std::snprintf(line, sizeof line, "  t=%8.2f s  CRASH: impact %.2f m/s, tilt %.2f rad\n", t,
                  truth.crash_impact_mps, truth.crash_tilt_rad);
    events_ += line;
  }
  const bool airborne = mission::Airborne(st.state);
  if (airborne && (nav.status == 2 || nav.status == 3)) {
    const Eigen::Vector3d e = nav.p_WB_m - truth.p_WB_m;
    sq_h_ += e.head<2>().squaredNorm();
    sq_v_ += e.z() * e.z();
    sq_vel_ += (nav.v_W_mps - truth.v_W_mps).squaredNorm();
    const Eigen::Vector3d z_est = nav.q_WB * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_true = truth.q_WB * Eigen::Vector3d::UnitZ();
    const double tilt = std::acos(std::clamp(z_est.dot(z_true), -1.0, 1.0));
    sq_tilt_ += tilt * tilt;
    const double dyaw = std::remainder(estimator::Yaw(nav.q_WB) - estimator::Yaw(truth.q_WB), 2 * M_PI);
    sq_yaw_ += dyaw * dyaw;
    ++n_est_;
  }
  if (s == static_cast<int32_t>(mission::SortieState::kMission) && target.active) {
    sq_track_ += (target.p_ref_W_m - nav.p_WB_m).squaredNorm();
    ++n_track_;
  }
  if (trace_every_ > 0 && tick % trace_every_ == 0) {
    std::snprintf(line, sizeof line,
                  "  t=%8.2f %-14s truth %7.2f %7.2f %6.2f  est %7.2f %7.2f %6.2f  ref %7.2f %7.2f %6.2f\n",
                  t, StateName(s), truth.p_WB_m.x(), truth.p_WB_m.y(), truth.p_WB_m.z(), nav.p_WB_m.x(),
                  nav.p_WB_m.y(), nav.p_WB_m.z(), target.p_ref_W_m.x(), target.p_ref_W_m.y(),
                  target.p_ref_W_m.z());
    events_ += line;
  }
}

std::string SortieReport::TakeEvents() {
  std::string e;
  e.swap(events_);
  return e;
}

double SortieReport::est_horizontal_rmse_m() const { return Rms(sq_h_, n_est_); }
double SortieReport::est_vertical_rmse_m() const { return Rms(sq_v_, n_est_); }
double SortieReport::est_velocity_rmse_mps() const { return Rms(sq_vel_, n_est_); }
double SortieReport::est_tilt_rmse_rad() const { return Rms(sq_tilt_, n_est_); }
double SortieReport::est_yaw_rmse_rad() const { return Rms(sq_yaw_, n_est_); }
double SortieReport::tracking_rmse_m() const { return Rms(sq_track_, n_track_); }

std::string SortieReport::Summary() const {
  std::string out;
  char line[256];
  double worst = 0;
  for (const SortieRecord& r : sorties_) worst = std::max(worst, r.touchdown_W_m.norm());
  std::snprintf(line, sizeof line, "sorties landed: %zu, worst touch-down %.2f m from the pad centre%s\n",
                sorties_.size(), worst, crashed_ ? ", CRASHED" : "");
  out += line;
  std::snprintf(line, sizeof line,
                "estimator vs truth (airborne RMSE): horizontal %.3f m, vertical %.3f m, velocity %.3f m/s, "
                "tilt %.3f deg, yaw %.3f deg\n",
                est_horizontal_rmse_m(), est_vertical_rmse_m(), est_velocity_rmse_mps(),
                est_tilt_rmse_rad() * 180 / M_PI, est_yaw_rmse_rad() * 180 / M_PI);
  out += line;
  std::snprintf(line, sizeof line, "tracking on the estimate (mission RMSE): %.3f m\n", tracking_rmse_m());
  out += line;
  return out;
}

}  // namespace roost::app
