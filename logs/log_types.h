// Messages the log itself carries (their schemas go into every file like any other).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/graph.h"
#include "runtime/reflect.h"

namespace roost::logs {

inline constexpr int32_t kLogFormatVersion = 1;

// A module plugin a graph loaded (runtime/plugin.h): replay loads the same file and refuses a
// different one.
struct PluginRecord {
  std::string name;
  std::string version;
  std::string path;
  uint64_t file_xxh64 = 0;
  static constexpr std::string_view kTypeName = "roost.log.PluginRecord";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "name", s.name);
    v(2, "version", s.version, {.doc = "the plugin's own version"});
    v(3, "path", s.path, {.doc = "absolute path of the shared library"});
    v(4, "file_xxh64", s.file_xxh64, {.doc = "XXH64 of the shared library's bytes"});
  }
};

// Everything needed to replay with nothing else at hand: build, schedules, parameters, seeds.
struct LogMeta {
  int32_t format_version = kLogFormatVersion;
  std::string roost_version;
  std::string git_hash;
  std::string compiler;
  std::string build_flags;
  std::string stack_schedule_file;
  std::string stack_schedule_yaml;
  std::string stack_params_yaml;  // effective parameters of every stack instance
  std::string world_schedule_file;
  std::string world_schedule_yaml;
  std::string world_params_yaml;
  std::string calibration_yaml;
  uint64_t seed = 0;
  std::string run_id;
  int32_t file_index = 0;  // 0 for the first file of a run
  int64_t first_tick = 0;
  int64_t digest_period_ticks = 50;
  int64_t snapshot_every_ticks = 10'000;
  std::vector<std::string> stack_channels;  // channel names, index = digest slot
  std::vector<PluginRecord> stack_plugins;
  std::vector<PluginRecord> world_plugins;
  // The vehicle's driver graph (the stack schedule's `drivers:`), "" when it has none. Its
  // outputs are recorded as the stack's inputs; this says which stores and links made them.
  std::string drivers_schedule_file;
  std::string drivers_schedule_yaml;
  std::string drivers_params_yaml;
  static constexpr std::string_view kTypeName = "roost.log.LogMeta";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "format_version", s.format_version);
    v(2, "roost_version", s.roost_version);
    v(3, "git_hash", s.git_hash, {.doc = "build identity"});
    v(4, "compiler", s.compiler);
    v(5, "build_flags", s.build_flags);
    v(6, "stack_schedule_file", s.stack_schedule_file);
    v(7, "stack_schedule_yaml", s.stack_schedule_yaml, {.doc = "the schedule file's bytes"});
    v(8, "stack_params_yaml", s.stack_params_yaml, {.doc = "effective parameters, by instance"});
    v(9, "world_schedule_file", s.world_schedule_file);
    v(10, "world_schedule_yaml", s.world_schedule_yaml);
    v(11, "world_params_yaml", s.world_params_yaml);
    v(12, "calibration_yaml", s.calibration_yaml);
    v(13, "seed", s.seed, {.doc = "run seed of the simulated world"});
    v(14, "run_id", s.run_id);
    v(15, "file_index", s.file_index);
    v(16, "first_tick", s.first_tick, {.unit = "tick"});
    v(17, "digest_period_ticks", s.digest_period_ticks, {.unit = "tick"});
    v(18, "snapshot_every_ticks", s.snapshot_every_ticks, {.unit = "tick"});
    v(19, "stack_channels", s.stack_channels, {.doc = "stack channel names; digest slot order"});
    v(20, "stack_plugins", s.stack_plugins, {.doc = "module plugins the stack schedule loaded"});
    v(21, "world_plugins", s.world_plugins, {.doc = "module plugins the world schedule loaded"});
    v(22, "drivers_schedule_file", s.drivers_schedule_file,
      {.doc = "the vehicle's driver graph, or empty"});
    v(23, "drivers_schedule_yaml", s.drivers_schedule_yaml);
    v(24, "drivers_params_yaml", s.drivers_params_yaml,
      {.doc = "its effective parameters (store paths, link)"});
  }
};

// Digest of every stack output written in one 50-tick frame (20 Hz): the whole frame and per
// channel (0 for a channel not written in the frame). Per frame rather than per tick keeps
// digests near 5 MB per flight hour; recorded outputs pin a divergence to its exact tick.
struct FrameDigest {
  int64_t first_tick = 0;
  int64_t last_tick = 0;
  uint64_t digest = 0;
  std::vector<uint64_t> channel_digests;
  static constexpr std::string_view kTypeName = "roost.log.FrameDigest";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "first_tick", s.first_tick, {.unit = "tick"});
    v(2, "last_tick", s.last_tick, {.unit = "tick"});
    v(3, "digest", s.digest, {.doc = "XXH3 chain over every write of the frame"});
    v(4, "channel_digests", s.channel_digests, {.doc = "per stack channel, LogMeta order"});
  }
};

// A snapshot of the stack graph, taken before `next_tick` runs.
struct SnapshotRecord {
  int64_t next_tick = 0;
  std::vector<Blob> module_states;
  std::vector<Blob> channel_values;
  std::vector<int64_t> channel_seqs;
  std::vector<int64_t> channel_last_write_ticks;
  uint64_t state_digest = 0;
  std::vector<int64_t> let_release_ticks;   // LET jobs in flight (runtime/graph.h)
  std::vector<int64_t> let_publish_ticks;
  std::vector<int64_t> let_published_seqs;
  std::vector<int64_t> let_deferred;
  static constexpr std::string_view kTypeName = "roost.log.SnapshotRecord";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "next_tick", s.next_tick, {.unit = "tick"});
    v(2, "module_states", s.module_states);
    v(3, "channel_values", s.channel_values);
    v(4, "channel_seqs", s.channel_seqs);
    v(5, "channel_last_write_ticks", s.channel_last_write_ticks, {.unit = "tick"});
    v(6, "state_digest", s.state_digest);
    v(7, "let_release_ticks", s.let_release_ticks, {.unit = "tick"});
    v(8, "let_publish_ticks", s.let_publish_ticks, {.unit = "tick"});
    v(9, "let_published_seqs", s.let_published_seqs);
    v(10, "let_deferred", s.let_deferred);
  }
};

// Conversions between the graph's snapshot and its log record (recorder and replay).
SnapshotRecord ToRecord(const GraphSnapshot& g, uint64_t state_digest);
GraphSnapshot ToGraphSnapshot(const SnapshotRecord& r);

// Messages that could not be logged because the writer fell behind: never a silent gap.
struct LogDrop {
  int64_t first_tick = 0;
  int64_t last_tick = 0;
  uint32_t channel_id = 0;  // MCAP channel id of the dropped messages
  uint64_t count = 0;
  static constexpr std::string_view kTypeName = "roost.log.LogDrop";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "first_tick", s.first_tick, {.unit = "tick"});
    v(2, "last_tick", s.last_tick, {.unit = "tick"});
    v(3, "channel_id", s.channel_id);
    v(4, "count", s.count);
  }
};

// A boundary input with a non-finite field (delivered as it came; recorded so it is never silent).
struct LogInvalidInput {
  int64_t tick = 0;
  uint32_t channel_id = 0;  // MCAP channel of the input stream
  std::string field;        // "accel_scale=nan"
  static constexpr std::string_view kTypeName = "roost.log.LogInvalidInput";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "tick", s.tick, {.unit = "tick"});
    v(2, "channel_id", s.channel_id);
    v(3, "field", s.field, {.doc = "first non-finite field and its value"});
  }
};

// A rate group that ran longer than its budget (real-time runs only; observed, never acted on).
struct LogOverrun {
  int64_t tick = 0;
  int32_t rate_hz = 0;
  int64_t exec_ns = 0;
  int64_t budget_ns = 0;
  static constexpr std::string_view kTypeName = "roost.log.LogOverrun";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "tick", s.tick, {.unit = "tick"});
    v(2, "rate_hz", s.rate_hz, {.unit = "Hz"});
    v(3, "exec_ns", s.exec_ns, {.unit = "ns"});
    v(4, "budget_ns", s.budget_ns, {.unit = "ns"});
  }
};

}  // namespace roost::logs
