// `roost log export --format foxglove`: a second MCAP file of views in Foxglove's well-known
// schemas, derived from a Roost log (logs/foxglove_schemas.h). The recorded log is unchanged; the
// views are derived afterwards rather than recorded, because the camera view repeats the camera
// input's pixels (docs/ARCHITECTURE.md §8 has the measured sizes).
//
//   /camera/image     foxglove.RawImage        every camera frame (mono8, the read-out window)
//   /tf               foxglove.FrameTransforms world → body (estimate, 20 Hz) and body → camera
//                                              (the recorded vision extrinsics); world → body_truth
//                                              (100 Hz); world → pad (the vision estimate)
//   /pose/estimate    foxglove.PoseInFrame     the estimator's pose, world frame (20 Hz)
//   /pose/truth       foxglove.PoseInFrame     the simulator's pose (100 Hz; sim logs only)
//   /gps              foxglove.LocationFix     every GPS fix, with its reported accuracy
//   /scene            foxglove.SceneUpdate     the pad (the vision estimate, 1 Hz) and the
//                                              planned path (trajectory setpoints, per log file)
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace roost::app {

struct FoxgloveExportResult {
  std::map<std::string, uint64_t> messages;  // by topic
  uint64_t bytes = 0;
};

// Throws ConfigError naming the file on an unreadable log or output.
FoxgloveExportResult ExportFoxglove(const std::vector<std::string>& log_files,
                                    const std::string& out_path);

}  // namespace roost::app
