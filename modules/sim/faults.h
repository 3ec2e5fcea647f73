// Scheduled faults of the simulated world, from a scenario file (DESIGN.md §6, issue #4 item 8):
//
//   scenario: gps-outage-at-altitude
//   faults:
//     - {type: gps_outage, start_s: 60, duration_s: 10}
//     - {type: wind_gust, start_s: 30, duration_s: 3, velocity_mps: [4, 0, 0]}
//     - {type: motor_efficiency, start_s: 200, motor: 2, factor: 0.8}   # duration: forever
//     - {type: gps_outage, phase: descent, sortie: 2, start_s: 1.5, duration_s: 20}
//   commands:          # operator commands, entering the stack through its input boundary
//     - {at_s: 400, command: return_to_home}
//
// A fault with `phase:` starts `start_s` after the world first sees that sortie (1-based; 0 is
// the pad before the first take-off) in that phase: the master's state (from the stack's status
// sink, which the world already receives for the payload link) and the vehicle's true position
// about the pad tell pad, takeoff, mission, return, approach and descent apart (ClassifyPhase).
// A phase that never comes leaves its fault unfired; FaultState.fired_mask says which fired.
//
// Each fault type is a parameter struct with units and ranges, so a scenario is validated like
// any parameters: unknown type or key, bad value or range, missing start — all refused with
// `file:line: faults[i].key: problem`. The sim.faults module turns the scenario into a FaultState
// every tick; world modules read it and apply what concerns them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/reflect.h"

namespace roost::sim {

// What is wrong with the world at this tick (all clear by default).
struct FaultState {
  int64_t t_ns = 0;
  bool gps_outage = false;
  Eigen::Vector3d gps_offset_m = Eigen::Vector3d::Zero();
  double gps_sigma_scale = 1.0;
  Eigen::Vector3d mag_disturbance_t = Eigen::Vector3d::Zero();
  double tag_occlusion = 0.0;            // fraction of the tag bundle hidden (from the west)
  Eigen::Vector3d wind_gust_mps = Eigen::Vector3d::Zero();
  double battery_extra_r_ohm = 0.0;
  bool cell_failure = false;
  bool charger_no_current = false;
  std::array<double, 4> motor_efficiency{1.0, 1.0, 1.0, 1.0};
  Eigen::Vector3d imu_spike_mps2 = Eigen::Vector3d::Zero();
  bool imu_nan = false;
  int32_t phase = 0;           // SortiePhase the world sees now
  int32_t sortie = 0;          // the stack's sortie counter
  uint64_t active_mask = 0;    // bit i: scenario fault i is active at this tick
  uint64_t fired_mask = 0;     // bit i: scenario fault i has been active at some tick
  static constexpr std::string_view kTypeName = "roost.sim.FaultState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "gps_outage", s.gps_outage);
    v(3, "gps_offset_m", s.gps_offset_m, {.unit = "m", .doc = "position jump, ENU"});
    v(4, "gps_sigma_scale", s.gps_sigma_scale, {.doc = "degraded accuracy factor"});
    v(5, "mag_disturbance_t", s.mag_disturbance_t, {.unit = "T", .doc = "extra field, ENU"});
    v(6, "tag_occlusion", s.tag_occlusion, {.doc = "0 none .. 1 every tag hidden"});
    v(7, "wind_gust_mps", s.wind_gust_mps, {.unit = "m/s"});
    v(8, "battery_extra_r_ohm", s.battery_extra_r_ohm, {.unit = "ohm", .doc = "sag"});
    v(9, "cell_failure", s.cell_failure, {.doc = "one cell shorted"});
    v(10, "charger_no_current", s.charger_no_current, {.doc = "contact made, no current"});
    v(11, "motor_efficiency", s.motor_efficiency, {.doc = "thrust factor per motor"});
    v(12, "imu_spike_mps2", s.imu_spike_mps2, {.unit = "m/s^2"});
    v(13, "imu_nan", s.imu_nan, {.doc = "IMU delivers an invalid (NaN-scaled) sample"});
    v(14, "phase", s.phase, {.doc = "0 pad, 1 takeoff, 2 mission, 3 return, 4 approach, 5 descent, 6 emergency"});
    v(15, "sortie", s.sortie);
    v(16, "active_mask", s.active_mask, {.doc = "bit per scenario fault"});
    v(17, "fired_mask", s.fired_mask, {.doc = "bit per scenario fault, latched"});
  }
};

// The phase of a sortie as the world tells it (for faults scheduled relative to a phase).
enum class SortiePhase : int32_t { kPad = 0, kTakeoff, kMission, kReturn, kApproach, kDescent, kEmergency, kCount };
const std::vector<std::string>& PhaseNames();  // index = SortiePhase
struct PhaseParams {
  double approach_radius_m = 3.0;  // within this of the pad (horizontally) a landing is approaching
  double descent_below_m = 3.6;    // ... and descending below this height above the pad
};
// master_state: autonomy::MasterState of the stack's status; horizontal distance and height of
// the vehicle (truth) from the pad.
SortiePhase ClassifyPhase(int32_t master_state, double horizontal_m, double height_m, const PhaseParams& p);

constexpr int kMaxScenarioFaults = 64;
// When each phase-relative fault's phase began (-1: not yet) and which faults have fired.
struct FaultTriggers {
  std::array<int64_t, kMaxScenarioFaults> phase_t_ns{};
  uint64_t fired_mask = 0;
  int32_t phase = 0, sortie = 0;  // as of the last UpdateTriggers
  FaultTriggers() { phase_t_ns.fill(-1); }
};

// What a scheduled fault does; each fault type's row in faults.cc names its kind.
enum class FaultKind : int32_t {
  kNone = -1, kGpsOutage, kGpsJump, kGpsDegraded, kMag, kTags, kGust, kSag, kCell, kCharger,
  kMotorEff, kMotorFail, kSpike, kNan
};

struct ScheduledFault {
  std::string type;
  FaultKind kind = FaultKind::kNone;
  int64_t start_ns = 0;
  int64_t end_ns = 0;  // exclusive; INT64_MAX for "until the end"
  // The type's own values (only the ones its type uses are meaningful).
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();
  double value = 0.0;
  int32_t index = 0;
  int32_t phase = -1;   // SortiePhase; -1: start_ns is absolute
  int32_t sortie = 0;   // the sortie whose phase starts the clock
  int line = 0;
};

// An operator command at a time (io::CommandKind values), e.g. `- {at_s: 300, command: return_to_home}`.
struct ScheduledCommand {
  int64_t at_ns = 0;
  int32_t command = 0;
  int line = 0;
};

struct Scenario {
  std::string file;
  std::string name;
  std::vector<ScheduledFault> faults;
  std::vector<ScheduledCommand> commands;  // sorted by time
};

// Names accepted for `command:` (index = io::CommandKind value).
const std::vector<std::string>& CommandNames();

// Throws ConfigError naming the file, line and key.
Scenario LoadScenario(const std::string& path);
Scenario ParseScenario(const std::string& text, const std::string& file);
// Notes the phases that begin at t_ns (call once per tick, before EvaluateFaults).
void UpdateTriggers(const Scenario& s, int64_t t_ns, SortiePhase phase, int32_t sortie, FaultTriggers* trig);
// The fault state at t_ns: a pure function of the scenario, the triggers and the time (it also
// latches fired faults into trig->fired_mask).
void EvaluateFaults(const Scenario& s, int64_t t_ns, FaultTriggers* trig, FaultState* out);
// The fault types a scenario may name.
std::vector<std::string> FaultTypes();

}  // namespace roost::sim
