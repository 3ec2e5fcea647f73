// Scheduled faults of the simulated world, from a scenario file (DESIGN.md §6, issue #4 item 8):
//
//   scenario: gps-outage-at-altitude
//   faults:
//     - {type: gps_outage, start_s: 60, duration_s: 10}
//     - {type: wind_gust, start_s: 30, duration_s: 3, velocity_mps: [4, 0, 0]}
//     - {type: motor_efficiency, start_s: 200, motor: 2, factor: 0.8}   # duration: forever
//   commands:          # operator commands, entering the stack through its input boundary
//     - {at_s: 400, command: return_to_home}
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
  }
};

struct ScheduledFault {
  std::string type;
  int32_t kind = -1;  // index into FaultTypes()
  int64_t start_ns = 0;
  int64_t end_ns = 0;  // exclusive; INT64_MAX for "until the end"
  // The type's own values (only the ones its type uses are meaningful).
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();
  double value = 0.0;
  int32_t index = 0;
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
// The fault state at t_ns (pure function of the scenario and the time).
void EvaluateFaults(const Scenario& s, int64_t t_ns, FaultState* out);
// The fault types a scenario may name.
std::vector<std::string> FaultTypes();

}  // namespace roost::sim
