// The replay engine (DESIGN.md §3): rebuild the stack graph from a log's own metadata, restore
// the snapshot at the start (or the nearest one before --from), feed the recorded inputs at their
// ticks in lockstep, and compare: every frame digest (per channel), every recorded sink value and
// every recorded output, bit for bit. Recorded outputs are compared, never fed back.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/graph.h"
#include "runtime/module.h"

namespace roost::replay {

struct ReplayOptions {
  // "instance.param=value" (a nested key: "instance.group.param=value"), applied over the
  // recorded parameters.
  std::vector<std::string> sets;
  double from_s = -1.0;                 // start at the nearest snapshot at or before this time
  std::vector<std::string> compare;     // channels to summarise differences on ("inst.port")
  // Rebuild the stack from today's shipped schedule of the same name instead of the recorded
  // one, carrying the recorded parameters over by instance and key (and through the table of
  // moved keys, migrations.h). For a log made by an older Roost whose schedule no longer
  // builds: the recorded inputs go through today's modules, and every recorded output that still
  // exists under its name is compared. Starts at the beginning of the flight (old module states
  // cannot be restored into new modules); frame digests are not compared (the channels differ).
  bool current_schedule = false;
  // Called after every replayed tick (golden fingerprints, plots); observes, never feeds back.
  std::function<void(int64_t tick, const Graph& stack)> on_tick;
};

struct Divergence {
  int64_t tick = -1;
  std::string module, channel, field, recorded, replayed, what;
  std::string Format() const;
};

struct ChannelDiffSummary {
  std::string channel;
  int64_t compared = 0, differing = 0;
  int64_t first_tick = -1;
  std::string max_field;
  double max_abs_diff = 0.0;
};

struct ReplayResult {
  bool ok = false;           // the log could be replayed at all
  bool bit_exact = false;
  std::string error;         // why it could not be replayed
  std::vector<std::string> warnings;
  int64_t first_tick = 0, ticks = 0, inputs = 0, digests = 0, values_compared = 0;
  int64_t frames_diverged = 0, values_diverged = 0;
  Divergence first;          // earliest divergence (exact tick from values, else frame)
  std::vector<ChannelDiffSummary> summaries;
  // --current-schedule: how the recorded parameters were carried over.
  bool migrated = false;
  int64_t params_carried = 0, params_moved = 0;
  std::vector<std::string> params_dropped;  // "instance.key" not in today's schedule
  int64_t outputs_not_compared = 0;         // recorded outputs with no channel of that name now
  double wall_s = 0.0;
  std::string Format() const;
};

// `logs`: one file, or a run's files in order (a run directory is expanded by the caller).
ReplayResult Replay(const std::vector<std::string>& logs, const ModuleRegistry& registry,
                    const ReplayOptions& options);

// The log files of a path: itself if a file, else the run index's files in order.
std::vector<std::string> LogFilesOf(const std::string& path, std::string* error);

}  // namespace roost::replay
