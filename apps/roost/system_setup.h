// Builds a running system from a stack schedule: the stack graph, its world graph (the
// simulator, from --world or the schedule's `world:` key) and the bindings between them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "logs/log_types.h"
#include "runtime/digest.h"
#include "runtime/system.h"

namespace roost::app {

struct SimSystem {
  std::unique_ptr<IoFacility> io;  // first: outlives the graphs whose drivers post to it
  std::unique_ptr<LetExecutor> let;  // the LET jobs' workers, shared by world and stack
  std::string airframe_yaml;       // what the airframe draw set ("" for the nominal airframe)
  std::unique_ptr<Graph> stack;
  std::unique_ptr<Graph> world;
  // The vehicle's drivers (the stack schedule's `drivers:`), or null. In one process the
  // source steps them; for a HIL link (SimPart::kStack) `driver_binding` binds them to the
  // stack, and the caller puts a DriverSource in front of its link.
  std::unique_ptr<Graph> drivers;
  std::unique_ptr<DriverBinding> driver_binding;
  std::unique_ptr<WorldSource> source;
  std::unique_ptr<System> system;
  std::string world_note;  // SimPart::kStack: where the world is ("HIL link tcp://...")
};

// What BuildSimSystem builds: both graphs bound in one process, or one of them for a HIL link
// (modules/mavlink/hil_link.h), which the caller then binds (no source, no system). The
// vehicle's drivers go with the stack: kStack builds them, kWorld does not.
enum class SimPart { kBoth, kStack, kWorld };

// Overrides applied to the schedules before they are built (so the log records them).
struct SimOverrides {
  std::vector<std::string> stack_sets;  // "instance.param=value"
  std::vector<std::string> world_sets;
  std::vector<std::string> driver_sets;  // the vehicle's drivers: "home_store.path=..."
  std::string mission_file;             // "" = the schedule's mission
  std::string calibration_file;         // "" = the schedule's estimator calibration
  std::string mission_text;             // a mission given as text (benchmarks), "" = none
  std::string bundle_file;              // "" = the vision module's bundle (the real pad's layout)
  std::string camera_mount_file;        // roost calibrate camera-mount: vision's rpy_BC_rad and time offset
  std::string camera_file;              // roost calibrate camera: vision's intrinsics
  // The world camera's realism profile: ideal, default, paper (config/camera_profiles/NAME.yaml)
  // or a file of that form; applied to the world's sim.camera instance before world_sets.
  std::string camera_profile = "default";
  // ≠ 0: the world flies this airframe, its true parameters drawn around nominal
  // (modules/sim/airframe.h) after world_sets are applied; 0: the nominal airframe exactly.
  uint64_t airframe_seed = 0;
};

// Throws ConfigError naming the file and key on any problem. `io_mode`: how the drivers' I/O
// runs (runtime/io_facility.h): inline for tests and tools, lockstep for `roost sim`, realtime
// for `roost run` (and there a LET job late at its deadline is deferred, not waited for).
// `let_threads`: worker threads for the schedules' LET jobs (0: inline on the tick thread); the
// results do not depend on it, only the wall time does.
SimSystem BuildSimSystem(const std::string& stack_schedule, const std::string& world_override,
                         uint64_t seed, const SimOverrides& overrides = {},
                         IoFacility::Mode io_mode = IoFacility::Mode::kInline, int let_threads = 0,
                         int64_t let_min_job_ns = 0, SimPart part = SimPart::kBoth);

// The log header of a run: build identity, both schedules with their effective parameters, seed.
logs::LogMeta MakeLogMeta(const SimSystem& s, uint64_t seed, const std::string& run_id);

// The log header of `roost world serve`: the world graph recorded as a graph of its own (its
// inputs the stack's commands over the HIL link, its outputs truth included).
logs::LogMeta MakeWorldLogMeta(const Graph& world, uint64_t seed, const std::string& run_id, const std::string& note);

// "20261214-051500-s1": wall-clock start and seed, to name a run directory.
std::string MakeRunId(uint64_t seed);

// Chains every tick's output digest into one 64-bit value: equal chains, equal runs.
class DigestChain final : public TickObserver {
 public:
  void OnTickEnd(int64_t tick, const Graph& stack) override {
    Digester d;
    d.Add(chain_);
    d.Add(tick);
    d.Add(stack.TickDigest());
    chain_ = d.Finish();
  }
  uint64_t value() const { return chain_; }

 private:
  uint64_t chain_ = 0;
};

}  // namespace roost::app
