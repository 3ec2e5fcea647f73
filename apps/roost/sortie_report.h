// What a 6-DoF campaign did, read from the world's truth and the stack's channels after each
// tick (observation only: nothing here feeds back into either graph): the master's transitions,
// one record per sortie (flight and charge time, touch-down point against the pad centre, what
// happened), the estimator's error against truth, and tracking on the estimate.
// `roost report` draws the figures from the logs instead.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "modules/control/msgs.h"
#include "modules/estimator/msgs.h"
#include "modules/autonomy/msgs.h"
#include "modules/io/msgs.h"
#include "modules/sim/faults.h"
#include "modules/sim/msgs.h"
#include "modules/vision/msgs.h"
#include "runtime/system.h"

namespace roost::app {

struct SortieRecord {
  int32_t sortie = 0;
  double takeoff_s = 0, touchdown_s = 0;
  Eigen::Vector2d touchdown_W_m = Eigen::Vector2d::Zero();  // truth, relative to the pad
  // Truth at the first leg contact of the sortie's last descent, relative to the pad: what the
  // vehicle moved between it and touchdown_W_m (motors off) it moved on its legs. Not carried
  // across a resume (0 there).
  Eigen::Vector2d contact_W_m = Eigen::Vector2d::Zero();
  double charge_s = -1;          // on the charger after this sortie, until the next take-off
  double soc_takeoff = 0, soc_landing = 0;  // truth
  bool on_pad = false;           // the legs rest on the pad (the charger sees them)
  bool vision = false, fallback = false, emergency = false;
  int32_t tag_retries = 0, relands = 0;
  int32_t reason = 0;            // the landing pilot's autonomy::Reason
  std::string events;            // the master's off-nominal events in this sortie
};

class SortieReport final : public TickObserver {
 public:
  // `drivers`: the vehicle's driver graph (its home store's and payload link's status), or null.
  SortieReport(const Graph& world, const Graph& stack, const Graph* drivers,
               Eigen::Vector2d pad_W_m = {0, 0});
  bool enabled() const { return truth_ && status_ && nav_ && target_ && pilots_; }
  void OnTickEnd(int64_t tick, const Graph& stack) override;
  std::string TakeEvents();
  std::string Summary() const;
  void set_trace_every(int64_t every_ticks) { trace_every_ = every_ticks; }
  void set_verbose(bool v) { verbose_ = v; }  // every master transition, not just sortie lines
  // "sortie 3, mission, battery 71 %" for a progress display.
  std::string ProgressLine() const;
  // Every sortie's line, for summary.txt.
  std::string SortieTable() const;
  // The whole run as JSON for scripts (summary.json).
  std::string Json(double sim_s, double wall_s, uint64_t seed, const std::string& digest) const;

  const std::vector<SortieRecord>& sorties() const { return sorties_; }
  // What a campaign's outcome classes need (docs/CAMPAIGNS.md).
  struct FiredFault {
    int32_t index = 0;   // in the scenario
    double t_s = 0;
    int32_t phase = 0;   // sim::SortiePhase when it first became active
    int32_t sortie = 0;
  };
  const std::vector<FiredFault>& fired_faults() const { return fired_; }
  double max_distance_m() const { return max_distance_m_; }      // truth, horizontally from the pad
  double motors_after_crash_s() const { return motors_after_crash_s_; }  // rotors spinning after the crash
  int64_t data_lost() const;   // captures or home records the onboard stores could not keep
  int64_t driver_errors() const;
  bool crashed() const { return crashed_; }
  // Airborne (take-off to touch-down) root-mean-square errors of the estimate against truth.
  double est_horizontal_rmse_m() const;
  double est_vertical_rmse_m() const;
  double est_velocity_rmse_mps() const;
  double est_tilt_rmse_rad() const;
  double est_yaw_rmse_rad() const;
  // Reference-model position against the estimate, while flying the mission.
  double tracking_rmse_m() const;
  // The bundle's per-frame height of the vehicle above the landing point against truth (paper
  // Fig. 7), binned by true height in 0.5 m steps from 0: frames, mean and 2σ of the error. The
  // truth is taken at the exposure time the stack assigns the frame. A resumed run's bins hold
  // its last process's frames only.
  struct HeightBin {
    int64_t n = 0;
    double sum_m = 0, sq_m2 = 0;
  };
  static constexpr double kHeightBinM = 0.5;
  const std::array<HeightBin, 14>& bundle_height_bins() const { return height_bins_; }
  std::string BundleHeightLine() const;
  // Master state of the last tick (autonomy::MasterState).
  int32_t state() const { return last_state_; }
  // The campaign cannot go on without a command: done, or landed in alert, for 5 s.
  bool finished() const;
  // One line per sortie (flight time, landing error, charge time, events).
  static std::string SortieLine(const SortieRecord& r);

  // What a resumed process carries over from the one before it (roost sim --resume): the
  // sorties, fired faults and error sums, as text. The new stack numbers its sorties from 1
  // again; the report goes on from the carried count.
  std::string SaveCarry() const;
  // False, with the reason, on text that does not parse.
  bool LoadCarry(const std::string& text, std::string* error);
  // The process of the campaign this is (1: the first; summary.json's "boots").
  void set_boot(int32_t boot) { boot_ = boot; }

 private:
  int32_t boot_ = 1;
  int32_t sortie_offset_ = 0;  // sorties flown by earlier processes of this campaign
  const sim::Truth* truth_ = nullptr;
  const autonomy::AutonomyStatus* status_ = nullptr;
  const autonomy::AutopilotStatus* pilots_ = nullptr;
  const sim::PowerTruth* power_ = nullptr;
  bool airborne_ = false;
  bool sortie_open_ = false;  // taken off, not yet landed
  bool in_contact_ = true;    // a leg touches the ground (the world's truth)
  Eigen::Vector2d contact_W_m_ = Eigen::Vector2d::Zero();
  std::string sortie_events_;
  double soc_takeoff_pending_ = 0;
  size_t printed_ = 0;  // sortie lines already in events_
  bool verbose_ = false;
  void PrintPending();
  const estimator::NavState* nav_ = nullptr;
  const control::AttitudeTarget* target_ = nullptr;
  Eigen::Vector2d pad_;
  const autonomy::HealthReport* health_ = nullptr;
  const sim::FaultState* faults_ = nullptr;
  const io::DriverStatus* link_status_ = nullptr;
  const io::DriverStatus* home_status_ = nullptr;
  uint64_t fired_mask_ = 0;
  std::vector<FiredFault> fired_;
  double max_distance_m_ = 0, motors_after_crash_s_ = 0;
  int32_t last_state_ = -1;
  double end_since_s_ = -1.0, last_t_s_ = 0.0;  // when done or alert was entered; the last tick
  bool crashed_ = false;
  std::vector<SortieRecord> sorties_;
  double takeoff_s_ = 0;
  double sq_h_ = 0, sq_v_ = 0, sq_vel_ = 0, sq_tilt_ = 0, sq_yaw_ = 0;
  int64_t n_est_ = 0;
  double sq_track_ = 0;
  int64_t n_track_ = 0;
  const vision::PadEstimate* vision_pad_ = nullptr;
  std::array<double, 512> truth_z_{};  // truth height by tick, the last 512 ticks
  int64_t last_frame_t_ns_ = 0;
  std::array<HeightBin, 14> height_bins_{};
  std::string events_;
  int64_t trace_every_ = 0;
};

}  // namespace roost::app
