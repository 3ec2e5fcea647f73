#include "apps/roost/commands.h"

#include "modules/sim/campaign.h"

#include <cinttypes>
#include <cmath>
#include <utility>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "apps/roost/checkpoint.h"
#include "apps/roost/flight_report.h"
#include "apps/roost/sortie_report.h"
#include "apps/roost/system_setup.h"
#include "modules/autonomy/core/master.h"
#include "modules/link/session.h"
#include "modules/mavlink/hil_link.h"
#include "modules/sim/msgs.h"
#include "logs/recorder.h"
#include "modules/registry.h"
#include "runtime/config_error.h"
#include "runtime/realtime.h"
#include "runtime/stream_endpoint.h"
#include "runtime/wall_clock.h"

namespace roost::app {
namespace {

int g_exit_code = 0;

struct CommonOptions {
  std::string schedule = "schedules/roost_stack.yaml";
  std::string world;
  // autopilot: the stack closes the attitude loop and drives the rotors; companion: a flight
  // controller does, on the stack's attitude setpoints (schedules/roost_companion.yaml).
  std::string role = "autopilot";
  CLI::Option* schedule_option = nullptr;
  uint64_t seed = 1;
  double seconds = 0;
  std::string log_dir;  // "" = out/runs/<run id>
  bool no_log = false;
  int32_t log_keep = 0;       // retention: newest files kept (0: all), flagged ones always
  double log_budget_mb = 0;   // retention: disk budget of the run's logs (0: none)
  int32_t threads = 0;        // LET worker threads (0: inline); results do not depend on it
  SimOverrides overrides;
  CLI::Option* airframe_option = nullptr;  // given on the command line?
  bool no_calibrate = false;
  std::string calibration_cache = "out/airframes";
};

// The airframe the main job flies when none is named: a drawn one, since no built vehicle is its
// CAD model (issue 18). Any seed ≠ 0 draws one; this one is the documented default.
constexpr uint64_t kDefaultAirframeSeed = 1;

void AddCommon(CLI::App* cmd, CommonOptions* o, double default_seconds) {
  o->seconds = default_seconds;
  o->schedule_option = cmd->add_option("--schedule", o->schedule, "stack schedule (YAML)")->capture_default_str();
  cmd->add_option("--role", o->role,
                  "autopilot: the stack flies the rotors (1 kHz attitude loop, HIL_ACTUATOR_CONTROLS over --mavlink); "
                  "companion: a flight controller closes the attitude loop on the stack's attitude setpoints "
                  "(SET_ATTITUDE_TARGET): schedules/roost_companion.yaml, whose world emulates the controller")
      ->check(CLI::IsMember({"autopilot", "companion"}))
      ->capture_default_str();
  cmd->add_option("--world", o->world, "world schedule (default: the schedule's world: key)");
  cmd->add_option("--seed", o->seed, "run seed for the simulated world")->capture_default_str();
  cmd->add_option("--seconds", o->seconds,
                  default_seconds == 0 ? "simulated seconds to run (0: until the sortie sequencer is "
                                         "done, at most 3 h)"
                                       : "simulated seconds to run")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--log", o->log_dir, "run directory for the MCAP logs (default out/runs/<run id>)");
  cmd->add_flag("--no-log", o->no_log, "do not record");
  cmd->add_option("--log-keep", o->log_keep,
                  "keep the newest N log files (one per sortie) and every failed sortie's (log.keep_if); 0: all")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--log-budget-mb", o->log_budget_mb,
                  "disk budget of the run's logs: the oldest files beyond it are deleted (0: none)")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--mission", o->overrides.mission_file,
                  "mission file (YAML, e.g. config/missions/survey.yaml) for the sortie sequencer");
  cmd->add_option("--calibration", o->overrides.calibration_file,
                  "sensor calibration (YAML, e.g. config/calibration/pelican_sim.yaml) for the estimator");
  cmd->add_option("--set", o->overrides.stack_sets, "stack parameter: instance.param=value (repeatable)");
  o->airframe_option = cmd->add_option(
      "--airframe-seed", o->overrides.airframe_seed,
      "fly a drawn airframe: the world's true parameters around nominal (facts.md tolerances; 0: the "
      "nominal airframe exactly). Default with the shipped schedules: airframe 1, calibrated then flown");
  cmd->add_flag("--no-calibrate", o->no_calibrate,
                "fly the drawn airframe on the stack's nominal (CAD) calibration instead of its own");
  cmd->add_option("--calibration-cache", o->calibration_cache,
                  "where each airframe's calibration files are made once and kept (airframe-SEED/)")
      ->capture_default_str();
  cmd->add_option("--camera-profile", o->overrides.camera_profile,
                  "the world camera's realism: ideal (no noise, blur or stamp errors), default (blueFOX class "
                  "outdoors), paper (the paper's indoor flights), or a profile file (config/camera_profiles/)")
      ->capture_default_str();
  cmd->add_option("--bundle", o->overrides.bundle_file, "tag bundle file (roost calibrate bundle) for the vision module");
  cmd->add_option("--camera", o->overrides.camera_file,
                  "camera intrinsics file (roost calibrate camera): vision's focal lengths, principal point, distortion");
  cmd->add_option("--camera-mount", o->overrides.camera_mount_file,
                  "camera mount file (roost calibrate camera-mount): vision's camera rotation and time offset");
  cmd->add_option("--world-set", o->overrides.world_sets,
                  "world parameter: instance.param=value, e.g. vehicle.wind_mean_W_mps=[5,0,0]");
  cmd->add_option(
      "--driver-set", o->overrides.driver_sets,
      "vehicle driver parameter (schedules/vehicle_drivers.yaml): instance.param=value, "
      "e.g. link.downlink_period_s=5");
  cmd->add_option("--threads", o->threads,
                  "worker threads for the schedules' LET jobs (vision, camera rendering); 0 runs them "
                  "on the tick thread. Outputs and digests are the same for any count")
      ->capture_default_str()
      ->check(CLI::Range(0, 16));
}

// "LET: N job(s) threw ..." when a module broke the no-throw rule on a worker, else "".
std::string LetExceptionsLine(const SimSystem& s) {
  const int64_t threw = s.let->stats().exceptions;
  if (threw == 0) return "";
  return "LET: " + std::to_string(threw) + " job(s) threw on a worker thread (a module broke the no-throw rule)\n";
}

// Starts a recorder on the system unless --no-log; prints where it writes.
// `boot` > 1 (a resumed run): the logs go to DIR/boot-N, and the disk budget is what the
// earlier processes' logs left of it (their files are not this process's to delete).
std::unique_ptr<logs::Recorder> StartRecorder(SimSystem& s, const CommonOptions& o, bool lockstep,
                                              int64_t first_tick = 0, int32_t boot = 1) {
  if (o.no_log) return nullptr;
  const std::string run_id = MakeRunId(o.seed);
  logs::RecorderOptions ro;
  ro.lossless = lockstep;  // sim waits for the disk; run (real time) drops and records the drop
  ro.dir = o.log_dir.empty() ? "out/runs/" + run_id : o.log_dir;
  ro.world = s.world.get();
  ro.keep_files = o.log_keep;
  ro.budget_bytes = static_cast<uint64_t>(o.log_budget_mb * 1e6);
  if (boot > 1) {
    uint64_t earlier = 0;
    std::error_code ec;
    for (auto it = std::filesystem::recursive_directory_iterator(ro.dir, ec);
         !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_regular_file(ec) && it->path().extension() == ".mcap") earlier += it->file_size(ec);
    }
    if (ro.budget_bytes > 0) {
      // At least 1 MB: a budget the earlier boots used up still records this one's newest file.
      ro.budget_bytes = std::max<uint64_t>(ro.budget_bytes > earlier ? ro.budget_bytes - earlier : 0, 1'000'000);
    }
    ro.dir += "/boot-" + std::to_string(boot);
  }
  auto rec = std::make_unique<logs::Recorder>(*s.system, MakeLogMeta(s, o.seed, run_id), ro);
  std::string err;
  if (!rec->Start(first_tick, &err)) throw ConfigError(err);
  std::printf("recording to %s\n", ro.dir.c_str());
  return rec;
}

void FinishRecorder(std::unique_ptr<logs::Recorder>& rec, double seconds) {
  if (!rec) return;
  const logs::RecorderStats st = rec->Finish();
  std::printf("log: %d file(s), %llu messages, %.2f MB (%.1f MB per flight hour), %lld dropped, "
              "queue high water %.2f MB%s%s\n",
              st.files, static_cast<unsigned long long>(st.messages), st.bytes / 1e6,
              st.bytes / 1e6 * 3600.0 / seconds, static_cast<long long>(st.dropped),
              st.queue_high_water / 1e6, st.error.empty() ? "" : "; ERROR: ", st.error.c_str());
  if (st.files_deleted > 0) {
    std::printf("log retention: %d file(s) deleted (%.2f MB), listed in run_index.yaml\n", st.files_deleted,
                st.bytes_deleted / 1e6);
  }
  if (st.messages_lost_io > 0) {
    std::printf("log: %llu messages lost to write errors\n", static_cast<unsigned long long>(st.messages_lost_io));
  }
  if (!st.error.empty() || st.dropped > 0) SetExitCode(st.error.empty() ? 0 : 3);
}

int64_t Ticks(double seconds) { return static_cast<int64_t>(seconds * 1000.0 + 0.5); }

bool HasInstance(const std::string& schedule_file, const std::string& name) {
  const Schedule sched = LoadScheduleFile(schedule_file);
  for (const auto& i : sched.instances) {
    if (i.name == name) return true;
  }
  return false;
}

}  // namespace

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw ConfigError(path + ": cannot write");
}

int ExitCode() { return g_exit_code; }
namespace {
std::string g_command_line;
}
void SetCommandLine(int argc, char** argv) {
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) {
    if (i) g_command_line += ' ';
    const std::string a = argv[i];
    const bool plain = a.find_first_of(" \t'\"$\\*?;&|<>()[]{}") == std::string::npos && !a.empty();
    g_command_line += plain ? a : "'" + a + "'";
  }
}
const std::string& CommandLine() { return g_command_line; }
void SetExitCode(int code) { g_exit_code = code; }

void ApplyCalibrationFlight(SimOverrides* ov) {
  // Figure-eights turning through every heading, yaw spins and dashes, one sortie, with
  // magnetometer fusion off so that the logged attitude does not depend on the calibration being
  // estimated, and yaw rates up to 3.5 rad/s (200 deg/s, PX4's MC_YAWRATE_MAX default; the spins
  // are what observes the lever arm, its information growing with the rate squared).
  if (ov->mission_file.empty()) ov->mission_file = "config/missions/calibration_flight.yaml";
  // First, so that the user's own --set still wins.
  ov->stack_sets.insert(ov->stack_sets.begin(), {"estimator.filter.mag_sigma_ut=100",
                                                 "trajectory.vehicle.max_rate_z_radps=3.5",
                                                 "mission.vehicle.max_rate_z_radps=3.5"});
}

namespace {
// One sortie of the stack in lockstep, recorded losslessly into dir for `ticks`.
void RecordOneSortie(const std::string& dir, uint64_t seed, int64_t ticks, SimOverrides o, const char* tag) {
  o.stack_sets.push_back("master.sorties=1");
  SimSystem s = BuildSimSystem("schedules/roost_stack.yaml", "", seed, o);
  logs::RecorderOptions ro;
  ro.dir = dir;
  ro.world = s.world.get();
  ro.lossless = true;
  logs::Recorder rec(*s.system, MakeLogMeta(s, seed, tag), ro);
  std::string err;
  if (!rec.Start(0, &err)) throw ConfigError(err);
  for (int64_t t = 0; t < ticks; ++t) s.system->Step(t);
  rec.Finish();
}
}  // namespace

void RecordCalibrationFlight(const std::string& dir, uint64_t seed, int64_t ticks, uint64_t airframe_seed) {
  SimOverrides o;
  o.airframe_seed = airframe_seed;
  ApplyCalibrationFlight(&o);
  RecordOneSortie(dir, seed, ticks, o, "calflight");
}

void RecordCameraCalibrationFlight(const std::string& dir, uint64_t seed, uint64_t airframe_seed,
                                   const std::string& camera_file, const std::string& calibration_file) {
  SimOverrides o;
  o.airframe_seed = airframe_seed;
  o.camera_file = camera_file;
  o.calibration_file = calibration_file;
  o.mission_file = "config/missions/camera_calibration.yaml";
  RecordOneSortie(dir, seed, 200'000, o, "camflight");
}

AirframeFiles AirframeCalibration(const std::string& cache, uint64_t airframe_seed) {
  namespace fs = std::filesystem;
  const std::string dir = cache + "/airframe-" + std::to_string(airframe_seed);
  const AirframeFiles f{dir + "/calibration.yaml", dir + "/intrinsics.yaml", dir + "/camera_mount.yaml",
                        dir + "/bundle.yaml"};
  if (fs::exists(f.calibration) && fs::exists(f.camera) && fs::exists(f.camera_mount) && fs::exists(f.bundle)) {
    return f;
  }
  fs::create_directories(dir);
  // The flights' seeds follow the airframe's, so every process that fills the cache writes the
  // same values (the provenance names its own scratch directory); that directory keeps two
  // processes apart until the rename.
  const std::string work = dir + "/work-" + std::to_string(::getpid());
  fs::remove_all(work);
  RecordCalibrationFlight(work + "/calflight", airframe_seed % 1'000'000'007ULL, 650'000, airframe_seed);
  CalibrateExtrinsics(work + "/calflight", work + "/calibration.yaml", 6.0);
  WriteCameraSurvey(work + "/survey", 200, airframe_seed % 1'000'000'021ULL, "schedules/roost_stack.yaml", {},
                    airframe_seed);
  CalibrateCamera(work + "/survey", work + "/intrinsics.yaml");
  RecordCameraCalibrationFlight(work + "/camflight", airframe_seed % 1'000'000'009ULL, airframe_seed,
                                work + "/intrinsics.yaml", work + "/calibration.yaml");
  CalibrateCameraMount(work + "/camflight", work + "/camera_mount.yaml", true);
  // The pad as printed and laid, from the same flight's frames (its block over the pad).
  CalibrateBundleFrom(work + "/camflight", work + "/bundle.yaml", false, -1, 5);
  fs::rename(work + "/calibration.yaml", f.calibration);
  fs::rename(work + "/intrinsics.yaml", f.camera);
  fs::rename(work + "/camera_mount.yaml", f.camera_mount);
  fs::rename(work + "/bundle.yaml", f.bundle);
  fs::remove_all(work);
  return f;
}

void FlyCalibrated(const std::string& cache, SimOverrides* o) {
  const AirframeFiles f = AirframeCalibration(cache, o->airframe_seed);
  o->calibration_file = f.calibration;
  o->camera_file = f.camera;
  o->camera_mount_file = f.camera_mount;
  o->bundle_file = f.bundle;
}

namespace {
// Calibrate-then-fly, the main job's default (issue 18): with the shipped schedules and no
// --airframe-seed the world flies airframe 1; a drawn airframe flies with its own calibration
// files (made once, by its calibration flights, into the cache) unless the command names files
// of its own or says --no-calibrate. `calibrate` false: the run is itself a calibration input.
void ResolveAirframe(CommonOptions* o, bool calibrate) {
  // First, as every command that flies calls this before it builds: the role's schedule.
  if (o->role == "companion") {
    if (o->schedule_option->count() > 0 && o->schedule != "schedules/roost_companion.yaml") {
      throw ConfigError("--role companion flies schedules/roost_companion.yaml; to fly --schedule " + o->schedule +
                        ", leave --role out");
    }
    o->schedule = "schedules/roost_companion.yaml";
  }
  const bool shipped = (o->schedule == "schedules/roost_stack.yaml" || o->schedule == "schedules/roost_companion.yaml") &&
                       o->world.empty();
  if (o->airframe_option->count() == 0 && shipped) o->overrides.airframe_seed = kDefaultAirframeSeed;
  SimOverrides& ov = o->overrides;
  if (!calibrate || o->no_calibrate || ov.airframe_seed == 0) return;
  if (!ov.calibration_file.empty() || !ov.camera_file.empty() || !ov.camera_mount_file.empty() ||
      !ov.bundle_file.empty()) {
    return;  // the user's own files, and only those
  }
  FlyCalibrated(o->calibration_cache, &ov);
}

// One line naming the airframe flown and the files the stack flies with.
std::string AirframeLine(const CommonOptions& o) {
  const SimOverrides& ov = o.overrides;
  std::string line = ov.airframe_seed == 0 ? "airframe: nominal (the world is the stack's CAD values)"
                                           : "airframe: " + std::to_string(ov.airframe_seed) + " (drawn)";
  std::string files;
  for (const std::string* f : {&ov.calibration_file, &ov.camera_file, &ov.camera_mount_file, &ov.bundle_file}) {
    if (!f->empty()) files += (files.empty() ? "" : ", ") + *f;
  }
  line += files.empty() ? "; the stack's nominal calibration" : "; flies with " + files;
  return line + "\n";
}
}  // namespace

void AddSimCommand(CLI::App& app) {
  auto* o = Keep<CommonOptions>();
  auto* quiet = Keep<bool>(false);
  auto* verbose = Keep<bool>(false);
  auto* trace_ms = Keep<int64_t>(0);
  auto* hours = Keep<double>(2.0);
  auto* sorties_max = Keep<int>(0);
  auto* scenario = Keep<std::string>();
  auto* base_port = Keep<int>(0);
  auto* link_key = Keep<std::string>("link.key");
  CLI::App* cmd = app.add_subcommand(
      "sim", "Fly the stack in the simulated world in lockstep, as fast as the machine allows: with "
             "the default schedule, a multi-sortie campaign with recharging (the main job)");
  AddCommon(cmd, o, 0.0);
  cmd->add_option("--hours", *hours, "campaign length in simulated hours: no take-off after it")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--sorties", *sorties_max, "stop after this many sorties (0: no limit)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--base-port", *base_port,
                  "downlink captures to a base station on 127.0.0.1:PORT while landed (roost base serve)")
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--link-key", *link_key, "pre-shared key file of the link (mode 0600)")->capture_default_str();
  cmd->add_option("--scenario", *scenario,
                  "fault and command scenario (YAML, e.g. tests/data/scenarios/...), bundle-survey (views of the "
                  "pad with a master tag for roost calibrate bundle), camera-survey (views of a tag grid with the "
                  "airframe's camera for roost calibrate camera), calibration-flight (for roost calibrate "
                  "extrinsics) or camera-calibration (for roost calibrate camera-mount)");
  auto* survey_views = Keep<int>(200);
  cmd->add_option("--survey-views", *survey_views, "bundle-survey, camera-survey: views to render")->check(CLI::Range(3, 100000));
  cmd->add_option("--out", o->log_dir, "run directory: logs, summary.txt, summary.json (default out/runs/<run id>)");
  cmd->add_flag("--quiet", *quiet, "print only the summary");
  cmd->add_flag("--verbose", *verbose, "print every master transition");
  cmd->add_option("--trace-ms", *trace_ms, "print truth, estimate and reference every N ms");
  auto* resume = Keep<bool>(false);
  auto* checkpoint_s = Keep<double>(60.0);
  cmd->add_flag("--resume", *resume,
                "go on with the campaign in --out DIR from its checkpoint (after a kill or crash of the process): "
                "the world from its snapshot, a cold stack reading the stores; the same command otherwise");
  cmd->add_option("--checkpoint-s", *checkpoint_s,
                  "simulated seconds between checkpoints of the world while the vehicle charges (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  auto* campaign_file = Keep<std::string>();
  auto* campaign_run = Keep<int32_t>(-1);
  auto* campaign_seed_base = Keep<int64_t>(-1);
  cmd->add_option("--campaign", *campaign_file,
                  "fly one run of a campaign file (roost campaign): its seed, wind, mission, sorties and drawn faults");
  cmd->add_option("--run", *campaign_run, "with --campaign: the run index")->check(CLI::Range(0, 10000000));
  cmd->add_option("--seed-base", *campaign_seed_base, "with --campaign: the seed base (default: the file's)")
      ->check(CLI::Range(int64_t{0}, int64_t{9'000'000'000'000'000}));
  cmd->callback([o, quiet, verbose, trace_ms, hours, sorties_max, scenario, survey_views, base_port, link_key,
                 campaign_file, campaign_run, campaign_seed_base, resume, checkpoint_s] {
    if (*resume && o->log_dir.empty()) throw ConfigError("--resume needs --out DIR: the run to go on with");
    if (!campaign_file->empty()) {
      if (*campaign_run < 0) throw ConfigError("--campaign needs --run INDEX");
      if (!scenario->empty()) throw ConfigError("--campaign draws its own scenario: drop --scenario");
      sim::CampaignSpec spec = sim::LoadCampaign(*campaign_file);
      if (*campaign_seed_base >= 0) spec.seed_base = static_cast<uint64_t>(*campaign_seed_base);
      if (*campaign_run >= spec.runs) {
        throw ConfigError(*campaign_file + ": run " + std::to_string(*campaign_run) + " is past its " +
                          std::to_string(spec.runs) + " runs");
      }
      const sim::RunDraw d = sim::DrawRun(spec, *campaign_run);
      o->seed = d.seed;
      o->overrides.airframe_seed = d.airframe_seed;
      if (spec.calibrate && d.airframe_seed != 0) {
        // Calibrate-then-fly: the airframe's own calibration, made once (roost campaign makes
        // them before the runs; a lone run makes its airframe's if the cache lacks it).
        FlyCalibrated(spec.calibration_cache, &o->overrides);
      }
      *sorties_max = spec.sorties;
      *hours = spec.hours;
      if (!d.mission.empty()) o->overrides.mission_file = d.mission;
      char wind[160];
      std::snprintf(wind, sizeof wind, "vehicle.wind_mean_W_mps=[%s, %s, 0]", sim::ExactNumber(d.wind_W_mps.x()).c_str(),
                    sim::ExactNumber(d.wind_W_mps.y()).c_str());
      o->overrides.world_sets.insert(o->overrides.world_sets.begin(),
                                     {wind, "vehicle.gust_sigma_mps=" + sim::ExactNumber(d.gust_sigma_mps)});
      o->overrides.stack_sets.insert(o->overrides.stack_sets.begin(), spec.stack_sets.begin(), spec.stack_sets.end());
      o->overrides.world_sets.insert(o->overrides.world_sets.begin(), spec.world_sets.begin(), spec.world_sets.end());
      if (o->log_dir.empty()) o->log_dir = "out/runs/campaign-" + std::to_string(*campaign_run);
      std::filesystem::create_directories(o->log_dir);
      *scenario = o->log_dir + "/scenario.yaml";
      WriteTextFile(*scenario, sim::ScenarioYaml(spec, d));
    } else {
      ResolveAirframe(o, *scenario != "camera-survey" && *scenario != "bundle-survey" &&
                             *scenario != "calibration-flight" && *scenario != "camera-calibration");
    }
    if (*scenario == "camera-survey") {
      // Not a flight either: the camera held over a printed grid, as its intrinsics are calibrated.
      if (o->log_dir.empty()) throw ConfigError("--scenario camera-survey needs --out DIR");
      WriteCameraSurvey(o->log_dir, *survey_views, o->seed, o->schedule, o->overrides.world_sets,
                        o->overrides.airframe_seed);
      return;
    }
    if (*scenario == "bundle-survey") {
      // Not a flight: the camera carried over the pad by hand, as the bundle is calibrated.
      if (o->log_dir.empty()) throw ConfigError("--scenario bundle-survey needs --out DIR");
      WriteBundleSurvey(o->log_dir, *survey_views, o->seed);
      return;
    }
    SimOverrides ov = o->overrides;
    const bool camera_flight = *scenario == "camera-calibration";
    const bool calibration_flight = *scenario == "calibration-flight" || camera_flight;
    if (calibration_flight) {
      if (o->log_dir.empty()) throw ConfigError("--scenario " + *scenario + " needs --out DIR");
      if (o->no_log) throw ConfigError("--scenario " + *scenario + " records the log it is for; drop --no-log");
      if (camera_flight) {
        // Spins and rocking over the pad with the camera on (roost calibrate camera-mount). A flight
        // of its own: the same manoeuvres at 3 m in the extrinsics flight worsened its GPS lever
        // arm by 4 mm (airframe 4242: 14 mm against the 10 mm goal).
        if (ov.mission_file.empty()) ov.mission_file = "config/missions/camera_calibration.yaml";
      } else {
        ApplyCalibrationFlight(&ov);
      }
      *sorties_max = 1;
      scenario->clear();
    }
    const bool campaign = o->schedule == "schedules/roost_stack.yaml" || HasInstance(o->schedule, "master");
    // A resumed run: the checkpoint first, so a foreign or broken one is named before anything runs.
    SimCheckpoint ckpt;
    if (*resume) {
      if (!campaign) throw ConfigError("--resume goes on with a campaign: " + o->schedule + " has no master");
      if (o->no_log) throw ConfigError("--resume needs the run's stores: drop --no-log");
      ckpt = ReadCheckpoint(o->log_dir);
    }
    if (campaign) {
      // The stack restarts cold and counts its sorties from 1: the campaign's limit is what is left.
      if (*resume && *sorties_max > 0) {
        if (ckpt.sorties >= *sorties_max) {
          throw ConfigError(o->log_dir + "/checkpoint.bin: its " + std::to_string(ckpt.sorties) +
                            " sorties are the campaign's " + std::to_string(*sorties_max) + ": nothing to resume");
        }
        *sorties_max -= ckpt.sorties;
      }
      ov.stack_sets.insert(ov.stack_sets.begin(), {"master.campaign_s=" + std::to_string(*hours * 3600.0),
                                                   "master.sorties=" + std::to_string(*sorties_max)});
    }
    if (!scenario->empty()) ov.world_sets.insert(ov.world_sets.begin(), "faults.scenario=" + *scenario);
    if (o->log_dir.empty()) {
      // A new directory per run (two runs in the same second get -2, -3, ...).
      const std::string base = "out/runs/" + MakeRunId(o->seed);
      o->log_dir = base;
      for (int k = 2; std::filesystem::exists(o->log_dir); ++k) o->log_dir = base + "-" + std::to_string(k);
    }
    if (campaign && !o->no_log) {
      // The onboard home store lives with the run's logs (a second run into the same --out
      // reads it, through the input boundary: the log records what it read).
      std::filesystem::create_directories(o->log_dir);
      ov.driver_sets.insert(ov.driver_sets.begin(),
                            "home_store.path=" + o->log_dir + "/home.sqlite");
      // So does the onboard payload store: captures wait there for the base station.
      ov.driver_sets.insert(ov.driver_sets.begin(), "link.path=" + o->log_dir + "/payload.sqlite");
    }
    if (*base_port > 0) {
      if (o->no_log) throw ConfigError("--base-port needs the onboard payload store: drop --no-log");
      ov.driver_sets.push_back("link.port=" + std::to_string(*base_port));
      ov.driver_sets.push_back("link.key_file=" + *link_key);
    }
    SimSystem s = BuildSimSystem(o->schedule, o->world, o->seed, ov, IoFacility::Mode::kLockstep, o->threads);
    if (!s.airframe_yaml.empty() && !o->log_dir.empty()) {
      // The airframe's truth, for scoring calibrations and error budgets; never read by the stack.
      std::filesystem::create_directories(o->log_dir);
      WriteTextFile(o->log_dir + "/airframe.yaml",
                    "# Simulator truth: this airframe's drawn parameters (modules/sim/airframe.h).\n" + s.airframe_yaml);
    }
    DigestChain chain;
    s.system->AddTickObserver(&chain);
    Hover1dReport report(*s.world, *s.stack);
    if (report.enabled()) s.system->AddTickObserver(&report);
    report.set_trace_every(*trace_ms);
    SortieReport sorties(*s.world, *s.stack, s.drivers.get());
    if (sorties.enabled()) s.system->AddTickObserver(&sorties);
    sorties.set_trace_every(*trace_ms);
    sorties.set_verbose(*verbose);
    int64_t first_tick = 0;
    int32_t boot = 1;
    if (*resume) {
      RestoreWorld(o->log_dir, ckpt, o->seed, s.world.get());
      // The vehicle's drivers restart cold with the stack and read their stores.
      if (s.drivers) s.drivers->StartAt(ckpt.next_tick);
      std::string err;
      if (!sorties.LoadCarry(ckpt.report, &err)) {
        throw ConfigError(o->log_dir + "/checkpoint.bin: the sortie report does not load: " + err);
      }
      first_tick = ckpt.next_tick;
      boot = ckpt.boots + 1;
      s.stack->StartAt(first_tick);
      sorties.set_boot(boot);
      std::printf("resuming %s at t=%.3f s (boot %d, %d sorties flown): the world from its checkpoint, a cold "
                  "stack\n",
                  o->log_dir.c_str(), static_cast<double>(first_tick) * 1e-3, boot, ckpt.sorties);
    }
    const bool checkpoints = campaign && !o->no_log && sorties.enabled() && *checkpoint_s > 0;
    auto rec = StartRecorder(s, *o, /*lockstep=*/true, first_tick, boot);
    // --seconds 0: until the campaign is over (its hours plus an hour for the last landing), or
    // 90 s for stacks without an autonomy engine. The campaign's clock counts from tick 0 of its
    // first process: a resumed one ends where the uninterrupted run would have.
    const bool until_done = o->seconds == 0;
    const int64_t ticks =
        until_done ? (sorties.enabled() ? Ticks(*hours * 3600.0 + 3600.0) : Ticks(90.0))
                   : first_tick + Ticks(o->seconds);
    int64_t last_checkpoint = first_tick;
    std::string checkpoint_error;
    if (until_done && sorties.enabled()) {
      std::printf("roost sim: %s in %s, seed %" PRIu64 ", campaign of %.2f h%s%s\n", s.stack->schedule().file.c_str(),
                  s.world->schedule().file.c_str(), o->seed, *hours,
                  *sorties_max ? (" or " + std::to_string(*sorties_max) + " sorties").c_str() : "",
                  scenario->empty() ? "" : (", scenario " + *scenario).c_str());
    } else {
      std::printf("roost sim: %s in %s, seed %" PRIu64 ", %.1f s (%" PRId64 " ticks)\n",
                  s.stack->schedule().file.c_str(), s.world->schedule().file.c_str(), o->seed,
                  until_done ? 90.0 : o->seconds, ticks);
    }
    std::fputs(AirframeLine(*o).c_str(), stdout);
    const int64_t t0 = WallClockNs();
    int64_t ran = 0;
    const bool tty = isatty(fileno(stdout));
    for (int64_t t = first_tick; t < ticks; ++t, ran = t - first_tick) {
      if (until_done && sorties.enabled() && sorties.finished()) break;
      s.system->Step(t);
      // While the vehicle charges the world is at rest on the pad: a checkpoint there loses at
      // most checkpoint_s of charging to a kill.
      if (checkpoints && t % 1000 == 999 && t + 1 - last_checkpoint >= Ticks(*checkpoint_s) &&
          sorties.state() == static_cast<int32_t>(autonomy::MasterState::kCharging)) {
        last_checkpoint = t + 1;
        SimCheckpoint c;
        c.seed = o->seed;
        c.boots = boot;
        c.command = CommandLine();
        c.report = sorties.SaveCarry();
        c.sorties = static_cast<int32_t>(sorties.sorties().size());
        CaptureWorld(*s.world, t + 1, &c);
        std::string err;
        if (!WriteCheckpoint(o->log_dir, c, &err) && checkpoint_error.empty()) {
          checkpoint_error = err;
          std::printf("checkpoint: %s (the flight goes on)\n", err.c_str());
        }
      }
      if (!*quiet && (t % 1000 == 999 || t + 1 == ticks)) {
        if (report.enabled()) std::fputs(report.TakeEvents().c_str(), stdout);
        if (sorties.enabled()) {
          const std::string ev = sorties.TakeEvents();
          if (tty && !ev.empty()) std::fputs("\r\033[K", stdout);
          std::fputs(ev.c_str(), stdout);
          // Progress: on a terminal one line rewritten in place, in a pipe every 10 simulated minutes.
          if (tty || t % 600'000 == 599'999) {
            const double wall = static_cast<double>(WallClockNs() - t0) * 1e-9;
            std::printf("%s  [%6.1f min simulated, %5.1f s wall, %s]%s", tty ? "\r\033[K" : "", (t + 1) / 60000.0,
                        wall, sorties.ProgressLine().c_str(), tty ? "" : "\n");
            std::fflush(stdout);
          }
        }
      }
    }
    if (tty && !*quiet && sorties.enabled()) std::fputs("\r\033[K", stdout);
    const double wall_s = static_cast<double>(WallClockNs() - t0) * 1e-9;
    const double sim_s = static_cast<double>(ran) * 1e-3;
    if (!*quiet && sorties.enabled()) std::fputs(sorties.TakeEvents().c_str(), stdout);
    std::string summary;
    if (report.enabled()) summary += report.Summary();
    if (sorties.enabled()) summary += sorties.Summary();
    char line[256];
    std::snprintf(line, sizeof line, "run: %" PRId64 " ticks (%.1f s simulated) in %.2f s wall, %.0fx real time\n", ran,
                  sim_s, wall_s, sim_s / wall_s);
    summary += line;
    if (const std::string threw = LetExceptionsLine(s); !threw.empty()) {
      summary += threw;
      SetExitCode(4);
    }
    std::fputs(summary.c_str(), stdout);
    FinishRecorder(rec, sim_s);
    std::fputs(s.system->boundary().InvalidSummary().c_str(), stdout);
    std::printf("output digest chain: %016" PRIx64 "\n", chain.value());
    if (sorties.enabled()) {
      std::filesystem::create_directories(o->log_dir);
      char digest[32];
      std::snprintf(digest, sizeof digest, "%016" PRIx64, chain.value());
      const std::string text = sorties.SortieTable() + summary;
      WriteTextFile(o->log_dir + "/summary.txt", text);
      WriteTextFile(o->log_dir + "/summary.json", sorties.Json(sim_s, wall_s, o->seed, digest));
      std::printf("summary: %s/summary.txt, %s/summary.json\n", o->log_dir.c_str(), o->log_dir.c_str());
      if (sorties.crashed()) SetExitCode(4);
      if (checkpoints && sorties.finished()) {
        // Done (or in alert): a resume would fly the end again from the last charge.
        std::error_code ec;
        std::filesystem::remove(o->log_dir + "/checkpoint.bin", ec);
      }
      if (calibration_flight) {
        // The world's own sensor parameters, for scoring roost calibrate extrinsics.
        WriteTextFile(o->log_dir + "/truth.yaml",
                      "# Simulator truth of the calibration flight: the world's effective parameters.\n" +
                          s.world->EffectiveParamsYaml());
        std::printf("calibration flight: logs and truth.yaml in %s (roost calibrate %s %s)\n", o->log_dir.c_str(),
                    camera_flight ? "camera-mount" : "extrinsics", o->log_dir.c_str());
      }
    }
  });
}

// Where the world is when the stack runs over a HIL link (--mavlink), and the world's end of it.
struct HilOptions {
  std::string url;         // "" = the world in this process
  double wait_s = 60.0;    // for the peer to connect
  std::string key_file;    // "" = unsigned MAVLink
  std::string gcs_url;     // "" = no ground station
};

void AddHilKeyOption(CLI::App* cmd, HilOptions* h) {
  cmd->add_option("--mavlink-key", h->key_file,
                  "sign every MAVLink frame with this pre-shared key (64 hex digits, mode 0600; roost base keygen "
                  "makes one) and drop unsigned, forged or replayed ones; both ends need the same file");
}

// Signs the link's MAVLink when asked; the signing clock starts at the calendar time now.
void MaybeSign(mavlink::HilLink* hil_link, const HilOptions& h, uint8_t link_id) {
  if (h.key_file.empty()) return;
  mavlink::SigningKey k;
  const link::Key secret = link::LoadKeyFile(h.key_file);
  std::copy(secret.begin(), secret.end(), k.secret.begin());
  k.link_id = link_id;
  hil_link->EnableSigning(k, mavlink::SigningTimestamp(UnixTimeS() * 1'000'000'000));
}

// World side of the link: sensor-to-actuator latency (HIL_SENSOR sent → the HIL_ACTUATOR_CONTROLS
// computed from it received), from the wall clock, for the report only.
struct HilLatency {
  static constexpr size_t kRing = 1 << 16;
  std::vector<int64_t> sent_ns = std::vector<int64_t>(kRing, -1);
  std::vector<uint64_t> sent_us = std::vector<uint64_t>(kRing, 0);
  LatencyHistogram hist;
  uint64_t last_echo = 0;
  static void Sent(void* ctx, uint64_t time_us) {
    auto* l = static_cast<HilLatency*>(ctx);
    const size_t i = static_cast<size_t>(time_us / 1000) % kRing;
    l->sent_ns[i] = WallClockNs();
    l->sent_us[i] = time_us;
  }
  static void Echo(void* ctx, uint64_t time_us) {
    auto* l = static_cast<HilLatency*>(ctx);
    if (time_us == 0 || time_us == l->last_echo) return;  // the same sample answered again
    l->last_echo = time_us;
    const size_t i = static_cast<size_t>(time_us / 1000) % kRing;
    if (l->sent_us[i] == time_us && l->sent_ns[i] >= 0) l->hist.Add(WallClockNs() - l->sent_ns[i]);
  }
};

// World side: each touch-down from truth alone (legs down, still, rotors stopped after flying),
// against the pad centre at the site origin, as `roost sim` measures them.
class HilTouchdowns final : public TickObserver {
 public:
  explicit HilTouchdowns(const Graph& world) {
    const int o = world.OutputIndex("truth");
    if (o >= 0) truth_ = &world.output_channel(o);
    const int f = world.OutputIndex("fc");
    if (f >= 0) fc_ = static_cast<const io::FcStatus*>(world.output_channel(f).data());
  }
  // Companion role: the emulated flight controller armed (its companion may have gone).
  bool fc_armed() const { return fc_ && fc_->armed; }
  void OnTickEnd(int64_t tick, const Graph&) override {
    if (fc_ && (fc_->armed != fc_armed_ || fc_->failsafe != fc_failsafe_)) {
      static const char* const kFailsafe[] = {"", ", failsafe: companion lost, landing on its own",
                                              ", failsafe: landed"};
      char line[160];
      std::snprintf(line, sizeof line, "flight controller at %.3f s: %s%s\n", tick * 1e-3,
                    fc_->armed ? "armed" : "disarmed", kFailsafe[std::clamp(fc_->failsafe, 0, 2)]);
      events_ += line;
      fc_armed_ = fc_->armed;
      fc_failsafe_ = fc_->failsafe;
    }
    if (!truth_) return;
    const auto& t = *static_cast<const sim::Truth*>(truth_->data());
    if (t.p_WB_m.z() > 1.0) flying_ = true;
    double rotors = 0;
    for (double w : t.rotor_radps) rotors = std::max(rotors, std::abs(w));
    int legs = 0;
    for (bool c : t.leg_contact) legs += c;
    if (flying_ && legs >= 3 && t.v_W_mps.norm() < 0.05 && rotors < 1.0) {
      flying_ = false;
      points_.push_back(t.p_WB_m.head<2>());
      char line[160];
      std::snprintf(line, sizeof line, "touch-down %zu at t=%.1f s: (%+.3f, %+.3f) m from the pad centre%s\n",
                    points_.size(), tick * 1e-3, t.p_WB_m.x(), t.p_WB_m.y(), t.crashed ? " (crashed)" : "");
      events_ += line;
    }
  }
  std::string TakeEvents() { return std::exchange(events_, std::string()); }
  std::string Summary() const {
    if (points_.empty()) return "touch-downs: none\n";
    Eigen::Vector2d mean = Eigen::Vector2d::Zero(), ms = Eigen::Vector2d::Zero();
    for (const auto& p : points_) {
      mean += p;
      ms += p.cwiseProduct(p);
    }
    mean /= static_cast<double>(points_.size());
    ms /= static_cast<double>(points_.size());
    char line[200];
    std::snprintf(line, sizeof line,
                  "touch-downs: %zu, mean (%+.3f, %+.3f) m, 2σ about the pad centre %.3f × %.3f m (x × y)\n",
                  points_.size(), mean.x(), mean.y(), 2 * std::sqrt(ms.x()), 2 * std::sqrt(ms.y()));
    return line;
  }

 private:
  const Channel* truth_ = nullptr;
  const io::FcStatus* fc_ = nullptr;
  bool fc_armed_ = false;
  int32_t fc_failsafe_ = 0;
  bool flying_ = false;
  std::vector<Eigen::Vector2d> points_;
  std::string events_;
};

// The tick thread's real-time placement, for roost run and roost world serve.
void AddRealtimeOptions(CLI::App* cmd, RealtimeOptions* rt, int64_t* spin_us) {
  cmd->add_option("--rt-priority", rt->rt_priority, "request SCHED_FIFO at this priority (1-99)")
      ->check(CLI::Range(0, 99));
  cmd->add_flag("--mlock", rt->lock_memory, "lock memory with mlockall");
  cmd->add_option("--tick-cpu", rt->tick_cpu,
                  "run the tick thread alone on this CPU and the LET workers, log writer and I/O threads on "
                  "the others (-1: any CPU)")
      ->capture_default_str();
  cmd->add_option("--tick-spin-us", *spin_us,
                  "sleep until this long before each tick, then spin on the clock (keeps the tick CPU from "
                  "going idle; burns that share of it, so give the tick thread a CPU of its own with --tick-cpu; "
                  "a host that rations CPU time may then deschedule it: 300 helped on the 2-vCPU VM, 1000 did not)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
}

void AddRunCommand(CLI::App& app) {
  auto* o = Keep<CommonOptions>();
  auto* rt = Keep<RealtimeOptions>();
  auto* hil = Keep<HilOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Onboard execution paced by the wall clock, with the simulated world in this process or, "
             "with --mavlink, in another (roost world serve); prints live status and the lateness and "
             "overrun report");
  AddCommon(cmd, o, 10.0);
  auto* spin_us = Keep<int64_t>(0);
  AddRealtimeOptions(cmd, rt, spin_us);
  cmd->add_option("--mavlink", hil->url,
                  "fly against a HIL simulator (roost world serve) over MAVLink at this URL (tcp://127.0.0.1:4560 "
                  "or udp://...); side values and camera frames use the next two TCP ports");
  cmd->add_option("--hil-wait-s", hil->wait_s, "with --mavlink: how long to retry connecting")->capture_default_str();
  AddHilKeyOption(cmd, hil);
  cmd->add_option("--gcs", hil->gcs_url,
                  "with --mavlink: a ground station at udp://HOST:PORT (roost gcs, QGroundControl): HEARTBEAT at 1 Hz, "
                  "its signed forced-disarm command is the kill switch");
  auto* min_job_us = Keep<int64_t>(0);
  cmd->add_option("--let-min-job-us", *min_job_us,
                  "emulate a slower computer: every LET job takes at least this long (timing only; a job "
                  "late at its deadline is published late, recorded, and replays so)")
      ->check(CLI::Range(int64_t{0}, int64_t{10'000'000}));
  cmd->callback([o, rt, hil, min_job_us, spin_us] {
    rt->spin_ns = *spin_us * 1000;
    const bool over_hil = !hil->url.empty();
    // Over HIL the stack's calibration files are its own business (the world process flies the
    // airframe); in one process the airframe is resolved as for roost sim.
    ResolveAirframe(o, true);
    SimSystem s = BuildSimSystem(o->schedule, o->world, o->seed, o->overrides, IoFacility::Mode::kRealtime,
                                 o->threads, *min_job_us * 1000, over_hil ? SimPart::kStack : SimPart::kBoth);
    std::unique_ptr<mavlink::HilLink> link;
    std::unique_ptr<DriverSource> driver_source;
    if (over_hil) {
      std::printf("roost run: connecting to the HIL simulator at %s\n", hil->url.c_str());
      std::fflush(stdout);
      link = std::make_unique<mavlink::HilLink>(
          s.stack.get(), mavlink::HilSide::kStack,
          mavlink::HilLink::Open(hil->url, mavlink::HilSide::kStack, hil->wait_s),
          mavlink::HilDriverScales{}, s.driver_binding.get());
      MaybeSign(link.get(), *hil, 1);
      s.world_note = "HIL link " + hil->url;
      if (s.driver_binding) {
        // The vehicle's drivers (home store, payload store and link) run here, beside the stack.
        driver_source = std::make_unique<DriverSource>(s.driver_binding.get(), link.get());
        s.system = std::make_unique<System>(s.stack.get(), driver_source.get());
        s.system->AddSink(driver_source.get());
      } else {
        s.system = std::make_unique<System>(s.stack.get(), link.get());
      }
      s.system->AddSink(link.get());
      rt->stop = [&link] { return link->peer_closed(); };
      if (!hil->gcs_url.empty()) {
        const StreamUrl g = ParseStreamUrl(hil->gcs_url);
        if (!g.udp) throw ConfigError(hil->gcs_url + ": a ground station link is udp://HOST:PORT");
        StreamEndpoint::Options go;
        link->AttachGcs(StreamEndpoint::Open(g, StreamEndpoint::Role::kConnect, go));
      }
    } else if (!hil->gcs_url.empty()) {
      throw ConfigError("--gcs needs --mavlink: the ground station talks to the stack of a HIL pair");
    }
    DigestChain chain;
    s.system->AddTickObserver(&chain);
    std::unique_ptr<Hover1dReport> report;
    if (s.world) {
      report = std::make_unique<Hover1dReport>(*s.world, *s.stack);
      if (report->enabled()) s.system->AddTickObserver(report.get());
    }
    const bool reporting = report && report->enabled();
    auto rec = StartRecorder(s, *o, /*lockstep=*/false);
    if (rec) {
      rt->on_overrun = [&rec](int64_t tick, int32_t rate, int64_t exec_ns, int64_t budget_ns) {
        rec->RecordOverrun(tick, rate, exec_ns, budget_ns);
      };
    }
    rt->let_busy = [&s] { return s.stack->LetBusy() || (s.world && s.world->LetBusy()); };
    rt->status = [&report, reporting](const std::string& line) {
      std::printf("%s\n", line.c_str());
      if (reporting) std::fputs(report->TakeEvents().c_str(), stdout);
      std::fflush(stdout);
    };
    std::printf("roost run: %s in %s, %.1f s at 1 kHz\n", s.stack->schedule().file.c_str(),
                s.world ? s.world->schedule().file.c_str() : s.world_note.c_str(), o->seconds);
    std::fputs(AirframeLine(*o).c_str(), stdout);
    if (link) link->Start(hil->wait_s);  // last: the world's clock starts with the answer
    const RealtimeReport r = RunRealtime(*s.system, 0, Ticks(o->seconds), *rt);
    std::fputs(r.Format().c_str(), stdout);
    std::fputs(LetExceptionsLine(s).c_str(), stdout);
    for (const Graph* g : {s.stack.get(), s.world.get()}) {
      if (g == nullptr) continue;
      const LetStats& l = g->let_stats();
      if (l.releases == 0) continue;
      std::printf("LET jobs of %s on %d worker thread(s): %lld releases, %lld published late (%lld ticks "
                  "in all, recorded), %lld release stalls\n",
                  g->schedule().name.c_str(), o->threads, static_cast<long long>(l.releases),
                  static_cast<long long>(l.late), static_cast<long long>(l.late_ticks),
                  static_cast<long long>(l.release_stalls));
    }
    if (reporting) std::fputs(report->Summary().c_str(), stdout);
    if (link) {
      if (r.ticks < Ticks(o->seconds)) std::printf("the HIL link closed after %lld ticks\n", static_cast<long long>(r.ticks));
      link->Flush();
      std::fputs(link->Report().c_str(), stdout);
      if (s.driver_binding && (s.driver_binding->deferred() > 0 || s.driver_binding->lost() > 0)) {
        std::printf(
            "vehicle drivers: %lld value(s) a tick late behind the ground station's, %lld lost\n",
            static_cast<long long>(s.driver_binding->deferred()),
            static_cast<long long>(s.driver_binding->lost()));
      }
    }
    FinishRecorder(rec, static_cast<double>(r.ticks) * 1e-3);
    std::fputs(s.system->boundary().InvalidSummary().c_str(), stdout);
    std::printf("output digest chain: %016" PRIx64 "\n", chain.value());
  });
}

void AddGcsCommand(CLI::App& app) {
  auto* url = Keep<std::string>("udp://127.0.0.1:14550");
  auto* key_file = Keep<std::string>();
  auto* kill_after_s = Keep<double>(-1.0);
  auto* kill_after_armed_s = Keep<double>(-1.0);
  auto* seconds = Keep<double>(30.0);
  CLI::App* cmd = app.add_subcommand(
      "gcs", "A minimal ground station: listens for a vehicle's HEARTBEAT (roost run --gcs) and prints its state; "
             "with --kill-after-s sends the kill switch (a signed forced disarm) and prints the answer");
  cmd->add_option("url", *url, "listen here (udp://HOST:PORT)")->capture_default_str();
  cmd->add_option("--mavlink-key", *key_file, "sign with this pre-shared key (the vehicle's --mavlink-key)");
  cmd->add_option("--kill-after-s", *kill_after_s, "send the kill switch this long after the first heartbeat");
  cmd->add_option("--kill-after-armed-s", *kill_after_armed_s,
                  "send the kill switch this long after the first heartbeat that says armed");
  cmd->add_option("--seconds", *seconds, "stop listening after this long")->capture_default_str();
  cmd->callback([url, key_file, kill_after_s, kill_after_armed_s, seconds] {
    const StreamUrl u = ParseStreamUrl(*url);
    if (!u.udp) throw ConfigError(*url + ": a ground station listens on udp://HOST:PORT");
    auto ep = StreamEndpoint::Open(u, StreamEndpoint::Role::kListen, StreamEndpoint::Options{});
    mavlink::SigningKey key;
    const bool signing = !key_file->empty();
    if (signing) {
      const link::Key secret = link::LoadKeyFile(*key_file);
      std::copy(secret.begin(), secret.end(), key.secret.begin());
      key.link_id = 7;
    }
    mavlink::Parser::Options po;
    if (signing) po.key = &key;
    mavlink::Parser parser(po);
    const int64_t t0 = WallClockNs();
    int64_t first_hb = -1, first_armed = -1;
    bool sent = false, acked = false;
    uint8_t seq = 0, last_base_mode = 255;
    int heartbeats = 0;
    std::printf("roost gcs: listening on %s%s\n", url->c_str(), signing ? " (signed)" : "");
    std::fflush(stdout);
    while (WallClockNs() - t0 < static_cast<int64_t>(*seconds * 1e9) && !acked) {
      uint8_t buf[2048];
      const size_t n = ep->Read(buf, sizeof buf);
      const uint64_t now = mavlink::SigningTimestamp(UnixTimeS() * 1'000'000'000);
      parser.Feed(buf, n, now, [&](const mavlink::Frame& f) {
        if (f.header.msgid == mavlink::Heartbeat::kId) {
          mavlink::Heartbeat h;
          f.Decode(&h);
          ++heartbeats;
          if (first_hb < 0) first_hb = WallClockNs();
          if (first_armed < 0 && (h.base_mode & 128)) first_armed = WallClockNs();
          if (h.base_mode != last_base_mode) {
            std::printf("vehicle %d: %s%s\n", f.header.sysid, (h.base_mode & 128) ? "armed" : "disarmed",
                        f.is_signed ? " (signed)" : "");
            std::fflush(stdout);
            last_base_mode = h.base_mode;
          }
        } else if (f.header.msgid == mavlink::CommandAck::kId) {
          mavlink::CommandAck a;
          f.Decode(&a);
          const char* names[] = {"accepted", "temporarily rejected", "denied", "unsupported", "failed", "in progress"};
          std::printf("kill switch: %s (MAV_RESULT %d)\n", a.result < 6 ? names[a.result] : "?", a.result);
          acked = true;
          if (a.result != 0) SetExitCode(5);
        }
      });
      const bool after_first = first_hb >= 0 && *kill_after_s >= 0 &&
                               WallClockNs() - first_hb >= static_cast<int64_t>(*kill_after_s * 1e9);
      const bool after_armed = first_armed >= 0 && *kill_after_armed_s >= 0 &&
                               WallClockNs() - first_armed >= static_cast<int64_t>(*kill_after_armed_s * 1e9);
      if (!sent && (after_first || after_armed)) {
        mavlink::CommandLong c;
        c.target_system = 1;
        c.target_component = 1;
        c.command = 400;  // MAV_CMD_COMPONENT_ARM_DISARM
        c.param1 = 0;
        c.param2 = 21196;  // forced: in flight too
        uint8_t frame[mavlink::kMaxFrame];
        const size_t len = mavlink::Pack(c, seq++, 255, 190, frame, signing ? &key : nullptr, signing ? now : 0);
        ep->Write(frame, len);
        sent = true;
        std::printf("kill switch sent%s\n", signing ? " (signed)" : " (unsigned)");
        std::fflush(stdout);
      }
      if (n == 0) ep->WaitReadable(1, 0.01);
    }
    std::printf("roost gcs: %d heartbeat(s)%s\n", heartbeats, sent && !acked ? "; the kill switch was not answered" : "");
    if (sent && !acked) SetExitCode(5);
    if (heartbeats == 0) SetExitCode(5);
  });
}

void AddWorldCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("world", "The simulated world on its own");
  cmd->require_subcommand(1);
  auto* o = Keep<CommonOptions>();
  auto* hil = Keep<HilOptions>();
  hil->url = "tcp://127.0.0.1:4560";
  CLI::App* serve = cmd->add_subcommand(
      "serve", "Run the world as a HIL simulator paced by the wall clock: sensors out over MAVLink (HIL_SENSOR, "
               "HIL_GPS), actuator outputs in (HIL_ACTUATOR_CONTROLS); a stack connects with roost run --mavlink");
  AddCommon(serve, o, 0.0);
  serve->add_option("--mavlink", hil->url, "listen here (tcp:// or udp://; side and camera streams on the next two "
                                           "TCP ports)")->capture_default_str();
  serve->add_option("--hil-wait-s", hil->wait_s, "how long to wait for the stack to connect")->capture_default_str();
  AddHilKeyOption(serve, hil);
  auto* rt_keep = Keep<RealtimeOptions>();
  auto* spin_us = Keep<int64_t>(0);
  AddRealtimeOptions(serve, rt_keep, spin_us);
  serve->callback([o, hil, rt_keep, spin_us] {
    ResolveAirframe(o, false);  // the world flies the airframe; the stack brings its own calibration
    SimSystem s = BuildSimSystem(o->schedule, o->world, o->seed, o->overrides, IoFacility::Mode::kRealtime,
                                 o->threads, 0, SimPart::kWorld);
    std::printf("roost world serve: %s, seed %llu; waiting for a stack on %s (and the next two ports)\n",
                s.world->schedule().file.c_str(), static_cast<unsigned long long>(o->seed), hil->url.c_str());
    std::fputs(AirframeLine(*o).c_str(), stdout);
    std::fflush(stdout);
    mavlink::HilLink link(s.world.get(), mavlink::HilSide::kWorld,
                          mavlink::HilLink::Open(hil->url, mavlink::HilSide::kWorld, hil->wait_s));
    HilLatency latency;
    link.set_on_sensor_sent(&HilLatency::Sent, &latency);
    link.set_on_actuator_echo(&HilLatency::Echo, &latency);
    System system(s.world.get(), &link);
    system.AddSink(&link);
    system.AddTickObserver(&link);
    HilTouchdowns touchdowns(*s.world);
    system.AddTickObserver(&touchdowns);
    // The world's own log: what the stack sent, and everything the world produced, its truth
    // (pose, rates, velocity, acceleration: what HIL_STATE_QUATERNION would carry, and more)
    // included. Truth stays in this process: the link never sends it.
    std::unique_ptr<logs::Recorder> rec;
    if (!o->no_log) {
      const std::string run_id = MakeRunId(o->seed);
      logs::RecorderOptions ro;
      ro.dir = o->log_dir.empty() ? "out/runs/world-" + run_id : o->log_dir;
      ro.keep_files = o->log_keep;
      ro.budget_bytes = static_cast<uint64_t>(o->log_budget_mb * 1e6);
      rec = std::make_unique<logs::Recorder>(system, MakeWorldLogMeta(*s.world, o->seed, run_id, "HIL link " + hil->url), ro);
      std::string err;
      if (!rec->Start(0, &err)) throw ConfigError(err);
      std::printf("recording the world (truth included) to %s\n", ro.dir.c_str());
    }
    RealtimeOptions& rt = *rt_keep;
    rt.spin_ns = *spin_us * 1000;
    rt.let_busy = [&s] { return s.world->LetBusy(); };  // the camera's rendering
    // A flight controller outlives its companion: the world runs on until it has landed the
    // vehicle and disarmed (its failsafe), then stops as it does without one.
    rt.stop = [&link, &touchdowns] { return link.peer_closed() && !touchdowns.fc_armed(); };
    rt.status = [&touchdowns](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fputs(touchdowns.TakeEvents().c_str(), stdout);
      std::fflush(stdout);
    };
    MaybeSign(&link, *hil, 0);
    link.Start(hil->wait_s);
    std::printf("stack connected: the world runs\n");
    std::fflush(stdout);
    const int64_t ticks = o->seconds > 0 ? Ticks(o->seconds) : Ticks(3 * 3600.0);
    const RealtimeReport r = RunRealtime(system, 0, ticks, rt);
    std::fputs(touchdowns.TakeEvents().c_str(), stdout);
    std::fputs(r.Format().c_str(), stdout);
    link.Flush();
    std::fputs(link.Report().c_str(), stdout);
    const bool companion = s.world->InputIndex("attitude_setpoint") >= 0;
    std::fputs(latency.hist
                   .Format(companion ? "sensor-to-setpoint latency (HIL_SENSOR sent to the SET_ATTITUDE_TARGET computed from it "
                                       "received; the controller closes its loop in this process)"
                                     : "sensor-to-actuator latency (HIL_SENSOR sent to the controls computed from it received)")
                   .c_str(),
               stdout);
    if (latency.hist.count() > 0) {
      auto ms = [](int64_t ns) {
        return ns == INT64_MAX ? std::string("> 10 ms") : "<= " + std::to_string(ns / 1'000'000.0).substr(0, 4) + " ms";
      };
      std::printf("%s latency p99 %s, p99.9 %s (bucket upper bounds)\n", companion ? "sensor-to-setpoint" : "sensor-to-actuator",
                  ms(latency.hist.Percentile(0.99)).c_str(), ms(latency.hist.Percentile(0.999)).c_str());
    }
    std::fputs(touchdowns.Summary().c_str(), stdout);
    FinishRecorder(rec, static_cast<double>(r.ticks) * 1e-3);
  });
}

void AddAutonomyCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("autonomy", "The autonomy engine's state machines");
  cmd->require_subcommand(1);
  auto* out = Keep<std::string>("docs/autonomy.dot");
  CLI::App* dot = cmd->add_subcommand(
      "dot", "Write the master and autopilot state diagram (Graphviz) generated from the transition tables");
  dot->add_option("--out", *out, "file to write ('-' for stdout)")->capture_default_str();
  dot->callback([out] {
    const std::string text = autonomy::AutonomyDot();
    if (*out == "-") {
      std::fputs(text.c_str(), stdout);
    } else {
      WriteTextFile(*out, text);
      std::printf("wrote %s (render: dot -Tpng %s -o autonomy.png)\n", out->c_str(), out->c_str());
    }
  });
}

void AddScheduleCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("schedule", "Check a schedule or print its slot table");
  cmd->require_subcommand(1);
  auto* file = Keep<std::string>();
  CLI::App* check = cmd->add_subcommand("check", "Validate a schedule against the module registry");
  check->add_option("file", *file, "schedule YAML")->required();
  check->callback([file] {
    const Schedule sched = LoadScheduleFile(*file);
    const auto g = Graph::Build(sched, AllModules());
    std::printf("%s: ok: %zu instances, %zu channels, %zu inputs, %zu outputs\n", file->c_str(),
                g->instances().size(), g->channel_count(), g->input_names().size(),
                g->output_names().size());
    for (const auto& j : g->let_jobs()) {
      std::printf("  LET job %s: %d Hz, deadline %d ticks, %zu latched input(s), %zu output(s)\n", j->name.c_str(),
                  g->groups()[j->group].clock.rate_hz(), j->deadline_ticks, j->inputs.size(), j->outputs.size());
    }
  });
  auto* file2 = Keep<std::string>();
  CLI::App* slots = cmd->add_subcommand(
      "slots", "Print which groups and instances run on each tick of the 50-tick hyperperiod");
  slots->add_option("file", *file2, "schedule YAML")->required();
  slots->callback([file2] {
    const Schedule sched = LoadScheduleFile(*file2);
    auto g = Graph::Build(sched, AllModules());
    std::printf("tick  groups firing (call order)\n");
    for (int64_t t = 0; t < kHyperperiodTicks; ++t) {
      std::string line;
      for (const auto& grp : g->groups()) {
        if (!grp.clock.FiresAt(t)) continue;
        line += "  " + std::to_string(grp.clock.rate_hz()) + "Hz[";
        for (size_t m = 0; m < grp.member_instances.size(); ++m) {
          line += (m ? " " : "") + g->instances()[grp.member_instances[m]].name;
        }
        line += "]";
      }
      std::printf("%4" PRId64 "%s\n", t, line.c_str());
    }
  });
}

void AddModulesCommand(CLI::App& app) {
  auto* type = Keep<std::string>();
  CLI::App* cmd = app.add_subcommand("modules", "List module types, their ports and parameters");
  cmd->add_option("type", *type, "show only this module type");
  cmd->callback([type] {
    for (const auto& spec : AllModules().all()) {
      if (!type->empty() && spec.type != *type) continue;
      ModuleInit init("describe", spec.type, YAML::Node(), {"(defaults)", spec.type});
      auto m = spec.factory(init);
      std::printf("%s: %s\n", spec.type.c_str(), spec.summary.c_str());
      for (const auto& p : init.ports()) {
        std::printf("  %-6s %-12s %s\n", p.dir == PortDecl::Dir::kInput ? "in" : "out",
                    p.name.c_str(), std::string(p.type->name).c_str());
      }
      if (!init.params_schema().empty()) {
        std::printf(" parameters (%s):\n%s", std::string(init.params_type()).c_str(),
                    init.params_schema().c_str());
      }
    }
  });
}

void AddBenchCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("bench", "Benchmarks that print figures");
  cmd->require_subcommand(1);
  auto run = [](const std::string& filter) {
    std::string f = "--benchmark_filter=" + filter;
    std::vector<char*> args = {const_cast<char*>("roost-bench"), f.data()};
    int argc = static_cast<int>(args.size());
    benchmark::Initialize(&argc, args.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  };
  auto* filter = Keep<std::string>("^BM_(ModuleCall|BaselineVirtualCall|EmptyTick4Groups|RelayChainTick)");
  CLI::App* sched = cmd->add_subcommand(
      "scheduler", "Dispatch overhead per module call and per tick (Google Benchmark)");
  sched->add_option("--filter", *filter, "benchmark name regex")->capture_default_str();
  sched->callback([filter, run] { run(*filter); });
  auto* flight_filter = Keep<std::string>("^BM_Flight");
  CLI::App* flight = cmd->add_subcommand(
      "flight", "Estimator (propagation, updates, per simulated second vs a sensors-only baseline), "
                "controller per tick, trajectory generation for 50 waypoints (Google Benchmark)");
  flight->add_option("--filter", *flight_filter, "benchmark name regex")->capture_default_str();
  flight->callback([flight_filter, run] { run(*flight_filter); });
  auto* seconds = Keep<double>(600.0);
  CLI::App* log = cmd->add_subcommand(
      "log", "Log writer throughput, MB per flight hour with and without frames, replay vs "
             "simulation speed");
  log->add_option("--seconds", *seconds, "simulated flight length")->capture_default_str();
  log->callback([seconds] { RunLogBench(*seconds); });
  CLI::App* world = cmd->add_subcommand("world", "Cost of one 1 kHz step of the 6-DoF world");
  world->callback([] { RunWorldBench(); });
  auto* vframes = Keep<int>(40);
  auto* vcsv = Keep<std::string>("out/bench/vision.csv");
  CLI::App* vis = cmd->add_subcommand(
      "vision", "The paper's Figs. 6-7: height error (2 sigma) and detection rate against altitude "
                "per tag size and for the bundle, cost per frame full-frame and with a region of interest");
  vis->add_option("--frames", *vframes, "frames per altitude")->capture_default_str()->check(CLI::Range(2, 10000));
  vis->add_option("--csv", *vcsv, "CSV output")->capture_default_str();
  auto* lo = Keep<LandingBenchOptions>();
  CLI::App* land = cmd->add_subcommand(
      "landing", "The paper's Figs. 8-9: seeded vision landings approaching from a ring of waypoints; the 2 sigma "
                 "touch-down ellipse about its mean and about the pad centre, with confidence intervals, calm or in "
                 "gusty wind, on the nominal or on drawn and calibrated airframes");
  land->add_option("--landings", lo->landings, "seeded landings")->capture_default_str()->check(CLI::Range(2, 10000));
  land->add_option("--wind", lo->wind_mps, "mean wind (m/s, from the west), gusts σ 0.3 × wind")
      ->capture_default_str()->check(CLI::Range(0.0, 15.0));
  land->add_option("--csv", lo->csv_path, "CSV output")->capture_default_str();
  land->add_option("--set", lo->extra_sets, "stack parameter for every landing: instance.param=value (repeatable)");
  land->add_option("--schedule", lo->schedule, "stack schedule to fly (e.g. one without LET, to compare)")
      ->capture_default_str();
  land->add_option("--seed-base", lo->seed_base, "landings fly seeds seed-base + 1 ... seed-base + landings")
      ->capture_default_str();
  land->add_option("--approaches", lo->approaches,
                   "waypoints on a ring around the pad the landings approach from in turn (paper Fig. 8)")
      ->capture_default_str()->check(CLI::Range(1, 360));
  land->add_option("--approach-radius-m", lo->approach_radius_m, "the ring's radius")
      ->capture_default_str()->check(CLI::Range(1.0, 25.0));
  land->add_option("--descent-speed-mps", lo->descent_speed_mps,
                   "the mission's descent speed onto the pad (descent_speed_mps; PX4 MPC_LAND_SPEED)")
      ->capture_default_str()->check(CLI::Range(0.1, 3.0));
  land->add_option("--airframes", lo->airframes,
                   "fly drawn airframes in turn, each calibrated then flown (0: the nominal airframe)")
      ->capture_default_str()->check(CLI::Range(0, 1000));
  land->add_option("--airframe-base", lo->airframe_base, "the first drawn airframe's seed")->capture_default_str();
  land->add_option("--calibration-cache", lo->cache, "where the airframes' calibration files are kept")
      ->capture_default_str();
  land->callback([lo] {
    std::filesystem::create_directories(std::filesystem::path(lo->csv_path).parent_path());
    RunLandingBench(*lo);
  });
  auto* chours = Keep<double>(10.6);
  auto* cmission = Keep<std::string>();
  auto* csets = Keep<std::vector<std::string>>();
  CLI::App* camp = cmd->add_subcommand(
      "campaign", "The paper's long-duration experiment: a multi-hour campaign with recharging, unrecorded; "
                  "sorties, landings off the pad, wall time per simulated hour split by activity");
  camp->add_option("--hours", *chours, "simulated hours")->capture_default_str()->check(CLI::Range(0.01, 1000.0));
  camp->add_option("--mission", *cmission, "mission file (default: the built-in mission)");
  camp->add_option("--set", *csets, "stack parameter: instance.param=value (repeatable)");
  auto* cthreads = Keep<int>(0);
  camp->add_option("--threads", *cthreads, "worker threads for the LET jobs (0: on the tick thread)")
      ->capture_default_str()
      ->check(CLI::Range(0, 16));
  camp->callback([chours, cmission, csets, cthreads] { RunCampaignBench(*chours, *cmission, *csets, *cthreads); });
  auto* cviews = Keep<int>(200);  // as roost sim --scenario bundle-survey
  auto* cseed = Keep<uint64_t>(1);
  CLI::App* calb = cmd->add_subcommand(
      "calibration", "Solve time of each calibration on its scenario: the tag bundle on a rendered survey, the "
                     "magnetometer and lever arms on a recorded calibration flight, with the errors against truth");
  calb->add_option("--views", *cviews, "survey views")->capture_default_str()->check(CLI::Range(3, 100000));
  calb->add_option("--seed", *cseed, "scenario seed")->capture_default_str();
  calb->callback([cviews, cseed] { RunCalibrationBench(*cviews, *cseed); });
  vis->callback([vframes, vcsv] {
    std::filesystem::create_directories(std::filesystem::path(*vcsv).parent_path());
    RunVisionBench(*vframes, *vcsv);
  });
  AddLinkBench(cmd);
}

}  // namespace roost::app
