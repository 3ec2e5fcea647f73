// Subcommands of the roost CLI. Each Add* registers one subcommand and its callback.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "logs/log_file.h"
#include "modules/calibration/core/bundle_calibration.h"
#include "modules/calibration/core/lever_arm_calibration.h"
#include "modules/calibration/core/mag_calibration.h"
#include "modules/vision/core/vision.h"

namespace roost::app {

// Storage for the options a subcommand's callback reads: CLI11 binds to addresses that must live
// as long as the App, and these live until exit, when they are freed (no leak at exit).
template <class T, class... A>
T* Keep(A&&... args) {
  static std::vector<std::unique_ptr<T>> store;
  store.push_back(std::make_unique<T>(std::forward<A>(args)...));
  return store.back().get();
}

void AddSimCommand(CLI::App& app);       // roost sim
void AddRunCommand(CLI::App& app);       // roost run
void AddWorldCommand(CLI::App& app);     // roost world serve (HIL simulator)
void AddGcsCommand(CLI::App& app);       // roost gcs (a minimal ground station, the kill switch)
void AddScheduleCommand(CLI::App& app);  // roost schedule check|slots
void AddAutonomyCommand(CLI::App& app);  // roost autonomy dot
void AddModulesCommand(CLI::App& app);   // roost modules
void AddBenchCommand(CLI::App& app);     // roost bench scheduler|log
void AddReplayCommand(CLI::App& app);    // roost replay
void AddLogCommand(CLI::App& app);       // roost log info|export|recover|schema
void AddReportCommand(CLI::App& app);    // roost report RUN_DIR
void AddCalibrateCommand(CLI::App& app); // roost calibrate bundle|extrinsics|camera|camera-mount
void AddBaseCommand(CLI::App& app);      // roost base serve|export|keygen|end-mission|send-mission|status
void AddLinkCommand(CLI::App& app);      // roost link downlink|status
// Writes a base store's records as PNG with a CSV index.
void ExportBase(const std::string& db, const std::string& out_dir);

// The payload link under random kill -9 of both sides (apps/roost/bench_link.cc).
struct LinkKillOptions {
  std::string dir;
  int records = 200;       // per batch; another batch is added whenever one is through
  int width = 160, height = 120;  // a Lepton-class thermal frame, 38.4 kB
  int kills = 50;          // kills in total (each picks the base or the vehicle at random)
  int min_interval_us = 2000, max_interval_us = 40000;
  int window = 8;
  uint64_t seed = 1;
};
struct LinkKillResult {
  int added = 0, kills_base = 0, kills_vehicle = 0;
  int kills_mid_transfer = 0;  // with records still pending onboard
  int64_t at_base = 0, lost = 0, duplicated = 0, corrupt = 0, pending_onboard = 0, bytes = 0;
  double wall_s = 0;
  std::string error;
};
LinkKillResult RunLinkKillCampaign(const LinkKillOptions& opt);
void AddLinkBench(CLI::App* bench);

// Generated .proto files (path → text) for every message type a log can carry.
std::map<std::string, std::string> ProtoFiles();

// roost bench log (apps/roost/bench_log.cc).
void RunLogBench(double seconds);
// roost bench world: cost of one 1 kHz step of the 6-DoF world.
void RunWorldBench();
void RunVisionBench(int frames_per_altitude, const std::string& csv_path);
// `roost bench calibration`: the bundle on a rendered survey, the extrinsics on a recorded
// calibration flight; solve times and errors against the scenario's truth.
void RunCalibrationBench(int views, uint64_t seed);
// `threads`: LET workers (the digest chain it prints is the same for any count).
void RunCampaignBench(double hours, const std::string& mission_file, const std::vector<std::string>& sets,
                      int threads);
// Seeds seed_base + 1 .. seed_base + landings; `schedule`: the stack schedule to fly. Landing i
// approaches from waypoint i mod `approaches` of a ring around the pad (paper Fig. 8; 1: the
// old single waypoint's bearing) and, with airframes > 0, flies drawn airframe
// airframe_base + i mod airframes with its own calibration files (made once into `cache`).
struct LandingBenchOptions {
  int landings = 25;
  double wind_mps = 0.0;
  std::string csv_path = "out/bench/landing.csv";
  std::vector<std::string> extra_sets;
  std::string schedule = "schedules/roost_stack.yaml";
  uint64_t seed_base = 0;
  int approaches = 8;
  double approach_radius_m = 6.0;
  double descent_speed_mps = 0.7;  // the mission's constant-speed descent onto the pad
  int airframes = 0;
  uint64_t airframe_base = 1;
  std::string cache = "out/airframes";
};
void RunLandingBench(const LandingBenchOptions& o);

// Writes one logged channel as CSV rows (with the header if `header`); returns the rows written.
// Throws ConfigError naming `path` if the channel is not in the log.
uint64_t ExportChannelCsv(const logs::LogFile& f, const std::string& path, const std::string& channel, FILE* out,
                          bool header, std::string* topic = nullptr, uint64_t* bad = nullptr);

// roost sim --scenario bundle-survey: rendered views of the pad with a master tag, and their truth.
void WriteBundleSurvey(const std::string& dir, int views, uint64_t seed);
// roost sim --scenario camera-survey: rendered views of a flat tag grid taken with the true camera
// of the world `stack_schedule` flies in (its --world-set values and airframe draw applied).
void WriteCameraSurvey(const std::string& dir, int views, uint64_t seed, const std::string& stack_schedule,
                       const std::vector<std::string>& world_sets, uint64_t airframe_seed);
// A camera.yaml's intrinsics (width, height, fx, fy, cx, cy, k1, k2, p1, p2); throws ConfigError
// naming the file and key.
vision::Intrinsics ReadIntrinsicsYaml(const YAML::Node& c, const std::string& file);
// A survey folder's frames (DIR/frames/*.png, *.pgm) in name order; throws ConfigError if none.
std::vector<std::filesystem::path> SurveyFrames(const std::string& dir);
// roost calibrate camera DIR: the intrinsics file written (out, or DIR/intrinsics.yaml); throws
// ConfigError naming the file, key or what the views leave unobserved.
std::string CalibrateCamera(const std::string& dir, const std::string& out);
void AddCalibrateCameraCommand(CLI::App* calibrate);
// Reads a survey folder and detects every listed tag in every frame (throws ConfigError naming
// the file or key).
calibration::BundleCalibrationInput ReadBundleSurvey(const std::string& dir, int* frames_read);
// The downward camera's frames of a flight's log, intrinsics and tag list from the log's
// vision parameters; master_id < 0: the bundle's first tag. *nominal: the log's bundle.
calibration::BundleCalibrationInput ReadBundleLog(const std::string& path, int32_t master_id, int every,
                                                  std::vector<vision::BundleTag>* nominal, int* frames_read);
// Magnetometer samples with the logged attitude, in flight and clear of the pad (roost calibrate
// extrinsics); throws ConfigError naming the file on a log without them.
std::vector<calibration::MagSampleWithAttitude> ReadMagFlight(const std::string& path, int* nav_samples);
calibration::LeverArmInput ReadLeverArmFlight(const std::string& path);
// `roost calibrate extrinsics`'s solve: the magnetometer on the logged attitude (first), then the
// GPS-inertial-magnetic batch started from it (result; its mag is what is written when ok).
// Throws ConfigError naming the log when either cannot be solved.
struct ExtrinsicsSolution {
  calibration::MagCalibrationResult first;
  calibration::LeverArmInput input;
  calibration::LeverArmResult result;
  const calibration::MagCalibrationResult& mag() const { return result.mag.ok ? result.mag : first; }
};
ExtrinsicsSolution SolveExtrinsics(const std::string& log, double window_s, int* nav_samples);
// The calibration flight's mission and stack settings (`roost sim --scenario calibration-flight`).
struct SimOverrides;
void ApplyCalibrationFlight(SimOverrides* ov);
// Flies the calibration flight (seed, one sortie) for `ticks` and records it losslessly into dir:
// the input of `roost calibrate extrinsics`, for tests and benchmarks. 650 000 ticks cover the
// take-off and the whole pattern.
void RecordCalibrationFlight(const std::string& dir, uint64_t seed, int64_t ticks = 650'000,
                             uint64_t airframe_seed = 0);
// The camera calibration flight (`--scenario camera-calibration`), 200 s: take-off, the block over
// the pad, landing; the stack flies with `calibration_file` (roost calibrate extrinsics: the
// estimator's yaw is the mount's reference about the optical axis) and vision with
// `camera_file`'s intrinsics, when given.
void RecordCameraCalibrationFlight(const std::string& dir, uint64_t seed, uint64_t airframe_seed,
                                   const std::string& camera_file = "", const std::string& calibration_file = "");
// roost calibrate extrinsics / camera-mount on a log; "" out: beside it. Returns the file written.
std::string CalibrateExtrinsics(const std::string& log, const std::string& out, double window_s);
std::string CalibrateCameraMount(const std::string& log, const std::string& out, bool hold_intrinsics);
// roost calibrate bundle on a survey folder or a flight's log (master < 0: the bundle's first
// tag; every: use every N-th frame of a log). "" out: DIR/bundle.yaml. Returns the file written.
std::string CalibrateBundleFrom(const std::string& dir, const std::string& out, bool six, int master, int every);
// A drawn airframe's calibration from its camera survey and its own two calibration flights:
// the --calibration, --camera, --camera-mount and --bundle files (the mount solved with the
// survey's intrinsics held, the bundle from the camera flight's frames), made once and cached under `cache`/airframe-SEED/ (the files appear whole,
// by rename, so concurrent runs of one campaign can share the cache).
struct AirframeFiles {
  std::string calibration, camera, camera_mount, bundle;
};
AirframeFiles AirframeCalibration(const std::string& cache, uint64_t airframe_seed);
// Flies `o`'s airframe (o->airframe_seed ≠ 0) with its own files from `cache` (made if missing).
void FlyCalibrated(const std::string& cache, SimOverrides* o);

// Writes a whole text file; throws ConfigError naming it when it cannot.
void WriteTextFile(const std::string& path, const std::string& text);

// Exit status set by the subcommand that ran (0 on success).
int ExitCode();
// The process's command line, as typed (recorded in checkpoints so a resume can be copied).
void SetCommandLine(int argc, char** argv);
const std::string& CommandLine();
void SetExitCode(int code);

}  // namespace roost::app
