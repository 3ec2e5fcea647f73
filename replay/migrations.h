// Parameters that moved between modules, for replaying a log made by an older Roost through
// today's schedules (roost replay --current-schedule). Each row: where the key was
// ("instance.key"), where it lives now, and the change that moved it. Oldest first; a key that
// moved twice has two rows, applied in order.
#pragma once

namespace roost::replay {

struct ParamMove {
  const char* from;   // "instance.key" in the recorded parameters
  const char* to;     // "instance.key" in today's schedule
  const char* since;  // the change
};

inline constexpr ParamMove kParamMoves[] = {
    // Issue 17: the mission, the home store and the estimator commands left autonomy.pilots.
    {"pilots.mission_yaml", "mission.mission_yaml", "issue 17, pilots split"},
    {"pilots.mission_file", "mission.mission_file", "issue 17, pilots split"},
    {"pilots.origin_lat_deg", "mission.origin_lat_deg", "issue 17, pilots split"},
    {"pilots.origin_lon_deg", "mission.origin_lon_deg", "issue 17, pilots split"},
    {"pilots.origin_alt_m", "mission.origin_alt_m", "issue 17, pilots split"},
    {"pilots.pad_W_m", "mission.pad_W_m", "issue 17, pilots split"},
    {"pilots.pad_yaw_rad", "mission.pad_yaw_rad", "issue 17, pilots split"},
    {"pilots.rest_height_m", "mission.rest_height_m", "issue 17, pilots split"},
    {"pilots.vehicle", "mission.vehicle", "issue 17, pilots split"},
    {"pilots.use_stored_home", "mission.use_stored_home", "issue 17, pilots split"},
    {"pilots.estimator_standby_landed", "estimator_control.standby_landed", "issue 17, pilots split"},
};

}  // namespace roost::replay
