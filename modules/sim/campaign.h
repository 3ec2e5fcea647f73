// Monte Carlo fault campaigns (issue 17): a campaign file gives the missions, the number of
// runs, a seed base and distributions — wind and gusts, and for each fault type of the world
// (faults.h) a probability, the sortie phase it starts in, and ranges for its start, duration and
// size. Run i draws its values from its own seeded stream (DrawRun), so every run is defined by
// (file, i) alone, whatever machine, shard or order runs it; it is flown as one `roost sim` with
// a scenario file written from the draw.
//
//   campaign: default
//   runs: 1000
//   seed_base: 1000
//   missions: [config/missions/survey.yaml, ""]   # one per run, uniformly ("" = built-in)
//   sorties: 2                                    # per run
//   hours: 3                                      # cap on each run's simulated time
//   wind: {mean_mps: [0, 6], gust_mps: [0, 2], direction_deg: [0, 360]}
//   faults:
//     - type: gps_outage
//       probability: 0.5
//       phase: [takeoff, mission, return, approach, descent]   # one, uniformly
//       sortie: [1, 2]                                           # integers, inclusive
//       start_s: [0, 10]         # after the phase begins
//       duration_s: [5, 60]      # omitted: forever
//     - {type: motor_efficiency, probability: 0.1, phase: mission, motor: [0, 3], factor: [0.75, 0.95]}
//     - {type: wind_gust, probability: 0.2, phase: descent, velocity_mps: [[-2, -2, 0], [2, 2, 0]]}
//
// A value is a constant or a range [lo, hi] (uniform; integers when both ends are integers); a
// vector value is [x, y, z] or a range [[lo x, y, z], [hi x, y, z]]. Every fault is checked at
// load by writing the scenario of its range's two corners and parsing it as a scenario, so an
// unknown key or a value outside the fault type's own range is refused at file:line: key.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace roost::sim {

struct CampaignRange {
  double lo = 0, hi = 0;
  bool integer = false;
};

struct CampaignFaultSpec {
  std::string type;
  int line = 0;
  double probability = 1.0;
  std::vector<int32_t> phases;  // SortiePhase candidates; empty: start_s is absolute sim time
  CampaignRange sortie{1, 1, true};
  CampaignRange start_s;
  CampaignRange duration_s;
  bool forever = true;          // no duration_s
  std::vector<std::pair<std::string, CampaignRange>> scalars;  // the type's own values, file order
  std::vector<std::pair<std::string, std::pair<Eigen::Vector3d, Eigen::Vector3d>>> vectors;
};

struct CampaignSpec {
  std::string file, name, description;
  int32_t runs = 100;
  uint64_t seed_base = 1;
  std::vector<std::string> missions{""};  // "" = the built-in mission
  int32_t sorties = 2;
  double hours = 3.0;
  CampaignRange wind_mean_mps, gust_mps, wind_direction_deg{0, 360, false};
  std::vector<CampaignFaultSpec> faults;
  std::vector<std::string> stack_sets, world_sets;  // constant overrides for every run
  int32_t airframes = 0;  // > 0: runs fly this many drawn airframes in turn (0: the nominal one)
  // With airframes: each airframe is calibrated once (its calibration flight and camera flight,
  // roost calibrate extrinsics and camera-mount), cached under calibration_cache by airframe
  // seed, and its runs fly with the files (calibrate-then-fly). false: the stack flies nominal.
  bool calibrate = false;
  std::string calibration_cache = "out/airframes";
};

struct DrawnFault {
  std::string type;
  int32_t phase = -1;   // SortiePhase, -1 absolute
  int32_t sortie = 0;
  double start_s = 0;
  double duration_s = -1;  // < 0: forever
  std::vector<std::pair<std::string, double>> scalars;
  std::vector<std::pair<std::string, Eigen::Vector3d>> vectors;
  int32_t spec = 0;     // index into CampaignSpec::faults
};

struct RunDraw {
  int32_t index = 0;
  uint64_t seed = 0;    // the run's world seed (seed_base + index)
  std::string mission;  // "" built-in
  Eigen::Vector3d wind_W_mps = Eigen::Vector3d::Zero();
  double gust_sigma_mps = 0;
  std::vector<DrawnFault> faults;
  uint64_t airframe_seed = 0;  // roost sim --airframe-seed; 0: the nominal airframe
};

// Throws ConfigError naming file:line: key.
CampaignSpec LoadCampaign(const std::string& path);
CampaignSpec ParseCampaign(const std::string& text, const std::string& file);

// Run `index`'s draw: a pure function of the spec and the index.
RunDraw DrawRun(const CampaignSpec& spec, int32_t index);
// The scenario file of a draw (faults.h syntax), values printed so they read back exactly.
std::string ScenarioYaml(const CampaignSpec& spec, const RunDraw& d);
// The drawn faults as a JSON array (for the outcome lines).
std::string FaultsJson(const RunDraw& d);
// A double printed with the fewest digits that read back to the same value.
std::string ExactNumber(double v);

}  // namespace roost::sim
