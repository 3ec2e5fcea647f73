// Schedules as data (DESIGN.md §1–2): module instances, rate groups, call order, connections,
// declared one-tick delays, boundary inputs, output sinks and parameter overrides, read from
// schedules/*.yaml. Parsing checks the file's shape (keys, types, rates); Graph::Build checks it
// against the module registry (modules, ports, types, producers, order, cycles).
//
// Tick order: groups in the order of `groups:` (default 1000, 200, 60, 20 Hz), and within a group
// the instances in the order of `instances:`. A connection whose consumer runs before its
// producer in that order must say `delay: 1` and then reads the value as of the previous tick.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace roost {

struct ScheduleGroup {
  int32_t rate_hz = 0;
  int32_t phase = 0;       // ticks, in [0, 50)
  int64_t budget_ns = 0;   // real-time overrun threshold for one firing of the group
  // `execution: let`: the whole group is one logical-execution-time job (its members in call
  // order, on a worker thread), released when the group fires, published at release + deadline.
  bool let = false;
  int32_t deadline_ticks = 0;  // LET deadline; 0 until resolved (default: the shortest period)
  int line = 0;
};

struct ScheduleInstance {
  std::string name;
  std::string module;
  int32_t rate_hz = 0;
  YAML::Node params;  // overrides; null for defaults
  // `execution: let`: a logical-execution-time job of its own: inputs latched when it runs in
  // the call order, outputs visible to the rest of the graph at release + deadline_ticks.
  bool let = false;
  int32_t deadline_ticks = 0;  // 0 until resolved (default: the group's shortest period)
  int line = 0;
};

struct ScheduleEndpoint {
  std::string instance;  // "input" for a boundary stream
  std::string port;
};

struct ScheduleConnection {
  ScheduleEndpoint from;
  ScheduleEndpoint to;
  int delay = 0;  // 0 or 1 tick
  int line = 0;
};

// An input port deliberately left without a producer (`unconnected:`): it reads its type's
// defaults. A module reused where part of its inputs do not exist (a flight controller's
// estimator has no camera) says so in the schedule instead of being fed a stand-in.
struct ScheduleUnconnected {
  ScheduleEndpoint port;
  int line = 0;
};

struct ScheduleInput {
  std::string name;
  std::string type;  // message type name, checked against the consuming ports
  int line = 0;
};

struct ScheduleOutput {
  std::string name;
  ScheduleEndpoint from;
  int line = 0;
};

// What the log records besides inputs and digests (logs/recorder.h reads it).
struct ScheduleRecord {
  std::string channel;      // "instance.port"
  int64_t every_ticks = 1;  // record every n-th write
  int line = 0;
};
struct ScheduleLog {
  std::vector<ScheduleRecord> record;
  std::string rotate_on;              // "instance.port.field": new file when it changes
  int rotate_line = 0;
  int64_t rotate_every_ticks = 0;     // also a new file when the open one is this long; 0: never
  // "instance.port.field" and values: a file during which the field took one of them is kept
  // by the retention policy (e.g. the master in emergency or alert: a failed sortie).
  std::string keep_if;
  std::vector<double> keep_if_values;
  int keep_if_line = 0;
  int64_t snapshot_every_ticks = 10'000;
};

// A module plugin the schedule loads (runtime/plugin.h): a shared library adding module types.
struct SchedulePlugin {
  std::string path;  // as written; LoadScheduleFile makes it absolute, relative to its file
  int line = 0;
};

// One file's part of a schedule's text: a schedule that `extends:` another is recorded as the
// base's documents followed by its own ("---"-separated), so a log needs no other file.
struct ScheduleSegment {
  int first_line = 1;  // line of the combined text where this file's line 1 is
  std::string file;
};

struct Schedule {
  std::string file;  // path as given, for messages
  std::string name;
  std::string world;  // path of the world schedule this stack flies in (resolved), or ""
  // Path of the vehicle-side driver graph (resolved), or "": the vehicle's own drivers (home
  // store, payload store and link), stepped beside the stack whatever the world is.
  std::string drivers;
  std::string text;   // the file's bytes (with any base's before them), for the log header
  std::vector<ScheduleSegment> segments;  // empty: all of `text` is `file`
  std::vector<SchedulePlugin> plugins;
  std::vector<ScheduleGroup> groups;
  std::vector<ScheduleInstance> instances;
  std::vector<ScheduleConnection> connections;
  std::vector<ScheduleUnconnected> unconnected;
  std::vector<ScheduleInput> inputs;
  std::vector<ScheduleOutput> outputs;
  ScheduleLog log;

  // "file:line: " prefix for messages (the line of `text`, mapped to its own file).
  std::string At(int line) const;
};

// The name boundary streams have as a producer in connections: `input.<stream>`.
inline constexpr const char* kInputInstance = "input";

// Default phase offsets: 200 Hz on ticks ≡ 1 (mod 5), 60 Hz at 3, 20, 37 (mod 50) and 20 Hz at
// 4 (mod 50), so the 20 Hz work never shares a tick with the 200 Hz or 60 Hz work (checked by
// tests/schedule_slots_test).
int32_t DefaultPhase(int32_t rate_hz);

// The shortest interval between two firings of a group of this rate, in ticks (60 Hz: 16): the
// default and the largest LET deadline, so that a job is published before it is released again.
int32_t ShortestPeriodTicks(int32_t rate_hz);

Schedule LoadScheduleFile(const std::string& path);

// Where a schedule's `plugins:` entry is: an absolute path as is; a path with a '/' relative to
// the schedule's directory; a bare file name ("libroost_wind.so") searched in $ROOST_PLUGIN_PATH
// (':'-separated), then <binary>/../lib/roost/plugins, then beside the schedule.
std::string ResolvePluginPath(const std::string& name, const std::string& schedule_dir);

// Sets instance `inst`'s parameter at a dotted path ("gains.kp") to `value`, creating maps on
// the way; throws ConfigError naming `where` when the instance does not exist.
void SetParam(Schedule* s, const std::string& inst, const std::string& path, const YAML::Node& value,
              const std::string& where);
// Applies "instance.key[.key...]=value" (value parsed as YAML), as --set takes it.
void ApplySet(Schedule* s, const std::string& set, const std::string& where);
Schedule ParseSchedule(const std::string& text, const std::string& file_for_messages);
// The same for a text made of several files' documents (a schedule that `extends:` another).
Schedule ParseSchedule(const std::string& text, const std::string& file_for_messages,
                       const std::vector<ScheduleSegment>& segments);

}  // namespace roost
