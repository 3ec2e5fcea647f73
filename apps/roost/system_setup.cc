#include "apps/roost/system_setup.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "modules/estimator/reflection.h"
#include "modules/registry.h"
#include "runtime/params.h"
#include "modules/sim/airframe.h"
#include "runtime/config_error.h"
#include "runtime/data_path.h"
#include "roost_git_hash.h"  // generated at build time

#include <cmath>
#include <ctime>

namespace roost::app {
namespace {

YAML::Node LoadYamlFile(const std::string& path);

// The world camera's realism profile (config/camera_profiles/): its camera: map becomes the
// parameters of the world's sim.camera instance. A world without one takes no profile; naming
// one for it is an error.
void ApplyCameraProfile(Schedule* world, const std::string& profile, const std::string& world_file) {
  if (profile.empty()) return;
  ScheduleInstance* camera = nullptr;
  for (ScheduleInstance& inst : world->instances) {
    if (inst.module == "sim.camera") camera = &inst;
  }
  if (camera == nullptr) {
    if (profile == "default") return;
    throw ConfigError(world_file + ": no sim.camera instance for the camera profile '" + profile + "'");
  }
  const bool named = profile.find('/') == std::string::npos && profile.find(".yaml") == std::string::npos;
  const std::string file = named ? ResolveDataFile("config/camera_profiles/" + profile + ".yaml") : profile;
  if (named && !std::filesystem::exists(file)) {
    throw ConfigError("--camera-profile " + profile + ": no such profile (ideal, default, paper, or a file)");
  }
  const YAML::Node root = LoadYamlFile(file);
  if (!root.IsMap() || !root["camera"] || !root["camera"].IsMap()) {
    throw ConfigError(file + ": expected camera: {sim.camera parameter: value, ...}");
  }
  for (const auto& kv : root) {
    if (kv.first.as<std::string>() != "camera") {
      throw ConfigError(file + ": " + kv.first.as<std::string>() + ": unknown key (camera)");
    }
  }
  for (const auto& kv : root["camera"]) SetParam(world, camera->name, kv.first.as<std::string>(), kv.second, file);
}

// A file made by roost calibrate is for one airframe only: its provenance must name the airframe
// this stack is configured for (estimator.airframe_id). Removes the provenance from the node.
void CheckProvenance(const Schedule& stack_sched, const std::string& file, YAML::Node* node) {
  const YAML::Node prov = (*node)["provenance"];
  if (!prov) return;  // hand-written
  std::string mine = "nominal";
  for (const auto& inst : stack_sched.instances) {
    if (inst.name == "estimator" && inst.params && inst.params["airframe_id"]) {
      mine = inst.params["airframe_id"].as<std::string>();
    }
  }
  const std::string theirs = prov["airframe_id"] ? prov["airframe_id"].as<std::string>() : "";
  if (theirs != mine) {
    throw ConfigError(file + ": provenance.airframe_id: made for airframe '" + theirs + "', this stack is airframe '" +
                      mine + "' (estimator.airframe_id)");
  }
  node->remove("provenance");
}

// A YAML file, or a ConfigError naming file:line.
YAML::Node LoadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace


SimSystem BuildSimSystem(const std::string& stack_schedule, const std::string& world_override,
                         uint64_t seed, const SimOverrides& o, IoFacility::Mode io_mode,
                         int let_threads, int64_t let_min_job_ns, SimPart part) {
  SimSystem s;
  s.io = std::make_unique<IoFacility>(io_mode);
  s.let = std::make_unique<LetExecutor>(let_threads);
  s.let->set_min_job_ns(let_min_job_ns);
  // Lockstep: a job that took under 0.1 ms last time runs on the tick thread at release (a
  // hand-off to a spinning worker costs 4-10 µs, vision without a frame 8; at 0.3 ms a camera
  // frame finished fast by its parts ran its next frame inline: landing 49x, against 53x at
  // 0.1 ms and 54x at 0.05, roost bench campaign --hours 1 --threads 2); an idle worker spins for 1 ms before it sleeps
  // (a streaming camera's next frame is released within that); a tick thread waiting at a
  // deadline runs other queued jobs. Real time sends every job to a worker, whose sleep costs
  // no core, and never runs a job on the tick thread.
  if (io_mode != IoFacility::Mode::kRealtime) {
    s.let->set_inline_below_ns(100'000);
    s.let->set_idle_spin_ns(1'000'000);
    s.let->set_help_while_waiting(true);
  }
  Schedule stack_sched = LoadScheduleFile(stack_schedule);
  if (!o.mission_file.empty()) {
    // The mission's text goes into the sequencer's parameters, so the log carries it and a
    // replay needs nothing but the log.
    std::ifstream in(ResolveDataFile(o.mission_file));
    if (!in) throw ConfigError(o.mission_file + ": cannot read the mission file" + DataSearchNote());
    std::stringstream text;
    text << in.rdbuf();
    SetParam(&stack_sched, "mission", "mission_yaml", YAML::Node(text.str()), stack_schedule);
    SetParam(&stack_sched, "mission", "mission_file", YAML::Node(o.mission_file), stack_schedule);
  }
  if (o.airframe_seed != 0) {
    // The vehicle's serial, which its operator knows (not its truth): first, so a --set wins.
    SetParam(&stack_sched, "estimator", "airframe_id", YAML::Node("airframe-" + std::to_string(o.airframe_seed)),
             stack_schedule);
  }
  for (const std::string& set : o.stack_sets) ApplySet(&stack_sched, set, stack_schedule);
  if (!o.calibration_file.empty()) {
    // Validated like any parameters when the estimator is built (unknown keys, ranges, with
    // the calibration file's keys in the messages); recorded in the log with the rest.
    YAML::Node cal = LoadYamlFile(o.calibration_file);
    if (!cal.IsMap()) throw ConfigError(o.calibration_file + ": a calibration is a map (p_IG_m: ...)");
    CheckProvenance(stack_sched, o.calibration_file, &cal);
    LoadParams<estimator::Calibration>(cal, ParamContext{o.calibration_file, ""});  // errors name the file
    SetParam(&stack_sched, "estimator", "filter.calibration", cal, stack_schedule);
  }
  if (!o.bundle_file.empty()) {
    // `bundle:` of a roost calibrate bundle file; validated as the vision module's parameter.
    YAML::Node b = LoadYamlFile(o.bundle_file);
    if (!b.IsMap() || !b["bundle"] || !b["bundle"].IsSequence()) {
      throw ConfigError(o.bundle_file + ": expected bundle: [{id, size_m, x_m, y_m, yaw_rad}, ...]");
    }
    for (const auto& kv : b) {
      const std::string key = kv.first.as<std::string>();
      if (key != "bundle" && key != "provenance") {
        throw ConfigError(o.bundle_file + ": " + key + ": unknown key (bundle, provenance)");
      }
    }
    SetParam(&stack_sched, "vision", "bundle", b["bundle"], o.bundle_file);
  }
  YAML::Node intrinsics;
  if (!o.camera_file.empty()) {
    // `camera:` of a roost calibrate camera file; validated as the vision module's parameter.
    YAML::Node c = LoadYamlFile(o.camera_file);
    if (!c.IsMap() || !c["camera"] || !c["camera"].IsMap()) {
      throw ConfigError(o.camera_file + ": expected camera: {width, height, fx, fy, cx, cy, k1, k2, p1, p2}");
    }
    CheckProvenance(stack_sched, o.camera_file, &c);
    for (const auto& kv : c) {
      const std::string key = kv.first.as<std::string>();
      if (key != "camera" && key != "sigma") {
        throw ConfigError(o.camera_file + ": " + key + ": unknown key (camera, sigma, provenance)");
      }
    }
    intrinsics = c["camera"];
    SetParam(&stack_sched, "vision", "camera", intrinsics, o.camera_file);
  }
  if (!o.camera_mount_file.empty()) {
    YAML::Node c = LoadYamlFile(o.camera_mount_file);
    if (!c.IsMap() || !c["rpy_BC_rad"] || !c["camera_time_offset_ns"]) {
      throw ConfigError(o.camera_mount_file + ": expected rpy_BC_rad: [r, p, y] and camera_time_offset_ns: N");
    }
    CheckProvenance(stack_sched, o.camera_mount_file, &c);
    for (const auto& kv : c) {
      const std::string key = kv.first.as<std::string>();
      if (key != "rpy_BC_rad" && key != "camera_time_offset_ns" && key != "camera") {
        throw ConfigError(o.camera_mount_file + ": " + key +
                          ": unknown key (camera, rpy_BC_rad, camera_time_offset_ns, provenance)");
      }
    }
    if (c["camera"] && intrinsics) {
      // A mount solved with its own intrinsics does not go with another calibration's: the two
      // trade against each other (the principal point against the rotation).
      for (const auto& kv : intrinsics) {
        const std::string key = kv.first.as<std::string>();
        if (!c["camera"][key] || std::abs(c["camera"][key].as<double>() - kv.second.as<double>()) > 1e-6 * (1 + std::abs(kv.second.as<double>()))) {
          throw ConfigError(o.camera_mount_file + ": camera." + key + ": differs from " + o.camera_file +
                            ": the mount was solved with intrinsics of its own; calibrate it with --hold-intrinsics "
                            "on a flight flown with --camera " + o.camera_file);
        }
      }
    }
    if (c["camera"]) SetParam(&stack_sched, "vision", "camera", c["camera"], o.camera_mount_file);
    // Validated with vision's parameters when the module is built (ranges, with this file's keys).
    SetParam(&stack_sched, "vision", "rpy_BC_rad", c["rpy_BC_rad"], o.camera_mount_file);
    SetParam(&stack_sched, "vision", "camera_time_offset_ns", c["camera_time_offset_ns"], o.camera_mount_file);
  }
  if (!o.mission_text.empty()) {
    SetParam(&stack_sched, "mission", "mission_yaml", YAML::Node(o.mission_text), stack_schedule);
    SetParam(&stack_sched, "mission", "mission_file", YAML::Node("(mission text)"), stack_schedule);
  }
  // Again, last: a --set wins over the calibration, bundle and mission files (setting twice is
  // the same as once; the first pass gave the calibration check the airframe id).
  for (const std::string& set : o.stack_sets) ApplySet(&stack_sched, set, stack_schedule);
  const std::string world_file = world_override.empty() ? stack_sched.world : world_override;
  if (world_file.empty()) {
    throw ConfigError(stack_schedule +
                      ": no world to fly in: give --world or a 'world:' key in the schedule");
  }
  Schedule world_sched = LoadScheduleFile(world_file);
  ApplyCameraProfile(&world_sched, o.camera_profile, world_file);
  for (const std::string& set : o.world_sets) ApplySet(&world_sched, set, world_file);
  if (o.airframe_seed != 0) s.airframe_yaml = sim::ApplyAirframe(&world_sched, o.airframe_seed, world_file);
  // The stack never sees the simulator's truth: no roost.sim.* value may enter its boundary.
  for (const ScheduleInput& in : stack_sched.inputs) {
    if (in.type.rfind("roost.sim.", 0) == 0) {
      throw ConfigError(stack_sched.At(in.line) + "input '" + in.name + "' has the simulator's type " + in.type +
                        ": the stack may not see the world's truth");
    }
  }
  if (part != SimPart::kWorld) s.stack = Graph::Build(stack_sched, AllModules(), seed, s.io.get(), s.let.get());
  if (part != SimPart::kWorld && !stack_sched.drivers.empty()) {
    Schedule driver_sched = LoadScheduleFile(stack_sched.drivers);
    for (const std::string& set : o.driver_sets) ApplySet(&driver_sched, set, stack_sched.drivers);
    s.drivers = Graph::Build(driver_sched, AllModules(), seed, s.io.get(), s.let.get());
  } else if (!o.driver_sets.empty()) {
    throw ConfigError("--driver-set " + o.driver_sets.front() + ": " +
                      (part == SimPart::kWorld
                           ? std::string("the world's process runs no vehicle drivers (they run "
                                         "with the stack: roost run --mavlink)")
                           : stack_schedule + " has no vehicle driver graph (a 'drivers:' key)"));
  }
  if (part != SimPart::kStack) s.world = Graph::Build(world_sched, AllModules(), seed, s.io.get(), s.let.get());
  if (io_mode == IoFacility::Mode::kRealtime) {
    // Real time never waits for a late LET job at its deadline: the stack's late publications
    // are recorded (LetEvent) so that replay reproduces them; the world's reach the stack as
    // inputs at the ticks they arrive, which are recorded anyway.
    if (s.stack) s.stack->set_let_lateness(LetLateness::kDefer);
    if (s.world) s.world->set_let_lateness(LetLateness::kDefer);
  }
  if (part == SimPart::kStack && s.drivers) {
    s.driver_binding = std::make_unique<DriverBinding>(s.drivers.get(), nullptr, *s.stack);
  }
  if (part != SimPart::kBoth) return s;  // the caller binds the graph to its HIL link
  s.source = std::make_unique<WorldSource>(s.world.get(), s.drivers.get(), *s.stack);
  s.system = std::make_unique<System>(s.stack.get(), s.source.get());
  s.system->AddSink(s.source.get());
  return s;
}

logs::LogMeta MakeWorldLogMeta(const Graph& world, uint64_t seed, const std::string& run_id,
                               const std::string& note) {
  logs::LogMeta m;
  m.roost_version = ROOST_VERSION;
  m.git_hash = ROOST_GIT_HASH;
  m.compiler = __VERSION__;
  m.build_flags = ROOST_BUILD_FLAGS;
  // The recorded graph is the world: its inputs are what the stack sent over the link.
  m.stack_schedule_file = world.schedule().file;
  m.stack_schedule_yaml = world.schedule().text;
  m.stack_params_yaml = world.EffectiveParamsYaml();
  m.world_schedule_file = "(another process: " + note + ")";
  for (const LoadedPlugin& p : world.plugins()) m.stack_plugins.push_back({p.name, p.version, p.path, p.file_xxh64});
  m.seed = seed;
  m.run_id = run_id;
  return m;
}

logs::LogMeta MakeLogMeta(const SimSystem& s, uint64_t seed, const std::string& run_id) {
  logs::LogMeta m;
  m.roost_version = ROOST_VERSION;
  m.git_hash = ROOST_GIT_HASH;
  m.compiler = __VERSION__;
  m.build_flags = ROOST_BUILD_FLAGS;
  m.stack_schedule_file = s.stack->schedule().file;
  m.stack_schedule_yaml = s.stack->schedule().text;
  m.stack_params_yaml = s.stack->EffectiveParamsYaml();
  if (s.world) {
    m.world_schedule_file = s.world->schedule().file;
    m.world_schedule_yaml = s.world->schedule().text;
    m.world_params_yaml = s.world->EffectiveParamsYaml();
  } else {
    m.world_schedule_file = "(another process: " + s.world_note + ")";
  }
  if (s.drivers) {
    m.drivers_schedule_file = s.drivers->schedule().file;
    m.drivers_schedule_yaml = s.drivers->schedule().text;
    m.drivers_params_yaml = s.drivers->EffectiveParamsYaml();
  }
  auto records = [](const Graph& g) {
    std::vector<logs::PluginRecord> r;
    for (const LoadedPlugin& p : g.plugins()) r.push_back({p.name, p.version, p.path, p.file_xxh64});
    return r;
  };
  m.stack_plugins = records(*s.stack);
  if (s.world) m.world_plugins = records(*s.world);
  m.seed = seed;
  m.run_id = run_id;
  return m;
}

std::string MakeRunId(uint64_t seed) {
  // Names the run directory only; never enters the graph.
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y%m%d-%H%M%S", &tm);
  return std::string(b) + "-s" + std::to_string(seed);
}

}  // namespace roost::app
