// Mission files (YAML): waypoints in site ENU metres or WGS84, hover times, single or continuous,
// speed limits, take-off/approach heights and a geofence. Parsed and validated once, with
// errors that name the file, line and key; the plan is checked for feasibility before it is
// accepted (trajectory::Plan from the take-off point through every waypoint).
#pragma once

#include <string>
#include <vector>

#include "modules/trajectory/core/trajectory.h"

namespace roost::mission {

struct SiteOrigin {
  double lat_deg = 47.3769, lon_deg = 8.5417, alt_m = 408.0;
};

struct MissionPlan {
  std::string name;
  bool continuous = false;
  double max_speed_mps = 3.0;
  double max_accel_mps2 = 2.0;
  double max_vertical_speed_mps = 1.0;
  double takeoff_altitude_m = 5.0;
  double approach_altitude_m = 4.0;
  // PX4's MPC_LAND_SPEED default; slower descents spend longer blind below the tags (≈ 0.55 m)
  // and the bench's 2σ touch-down ellipse grew from 0.056 m (0.8 m/s) to 0.10 m (0.5 m/s).
  double descent_speed_mps = 0.7;
  double geofence_radius_m = 150.0;
  double geofence_min_altitude_m = 1.0;
  double geofence_max_altitude_m = 50.0;
  std::vector<trajectory::Waypoint> waypoints;
  std::vector<bool> capture;  // per waypoint: a payload capture when it is reached
  // per waypoint: the downward camera streams on the leg to it and while at it (the tags seen
  // there refresh the pad estimate; calibration manoeuvres over the pad for the camera mount)
  std::vector<bool> camera;
  double planned_duration_s = 0.0;  // one pass, from the take-off height back to it
};

// The mission flown when none is given: a 20 m square at 6 m with a hover at two corners.
extern const char kDefaultMissionYaml[];

// Throws ConfigError("file:line: key: message") on any problem.
MissionPlan ParseMission(const std::string& text, const std::string& file, const SiteOrigin& site,
                         const trajectory::Limits& vehicle);

}  // namespace roost::mission
