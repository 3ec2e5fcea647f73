// The simulated world's checkpoint, for `roost sim --resume`: what lets a campaign go on after
// the process is killed (kill -9, a crash, a power cut of the computer running the simulator).
//
// On a vehicle a process restart loses only the stack's memory: the vehicle, its battery and the
// charger carry on, and the stack starts cold and reads its stores (home, payload, link
// counters). In the simulator the world dies with the process, so while the vehicle charges on
// the pad `roost sim` saves the world graph's snapshot here, and a resumed run restores it and
// starts a cold stack on it at the snapshot's tick (the onboard monotonic clock does not restart
// with a process). What happened after the last checkpoint is lost to the world, not to the
// stores: a kill in flight rolls the world back to the pad (docs/CAMPAIGNS.md).
#pragma once

#include <cstdint>
#include <string>

#include "runtime/graph.h"
#include "runtime/reflect.h"

namespace roost::app {

struct SimCheckpoint {
  uint32_t version = 1;
  uint64_t seed = 0;
  uint64_t world_params_digest = 0;  // the world's schedule and effective parameters
  int64_t next_tick = 0;             // the world's snapshot is taken before this tick runs
  int32_t boots = 1;                 // processes of this campaign so far, this one included
  Blob world;                        // the world graph's snapshot (logs::SnapshotRecord, wire)
  uint64_t world_state_digest = 0;   // checked after restoring
  std::string report;                // SortieReport::SaveCarry
  std::string command;               // the command line that wrote it
  int32_t sorties = 0;               // landed by this and the earlier processes
  static constexpr std::string_view kTypeName = "roost.app.SimCheckpoint";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "version", s.version);
    v(2, "seed", s.seed);
    v(3, "world_params_digest", s.world_params_digest);
    v(4, "next_tick", s.next_tick, {.unit = "tick"});
    v(5, "boots", s.boots);
    v(6, "world", s.world);
    v(7, "world_state_digest", s.world_state_digest);
    v(8, "report", s.report);
    v(9, "command", s.command);
    v(10, "sorties", s.sorties);
  }
};

// Digest of what a resumed world must share with the one that wrote the checkpoint.
uint64_t WorldParamsDigest(const Graph& world);

// Fills `world` and `world_state_digest` from the graph before `next_tick`.
void CaptureWorld(const Graph& world, int64_t next_tick, SimCheckpoint* c);

// Writes `dir`/checkpoint.bin atomically (a temporary file renamed over it: a kill while writing
// leaves the previous checkpoint) and `dir`/checkpoint.json beside it for people and scripts.
// False with the reason on an I/O error (the flight goes on; the next checkpoint tries again).
bool WriteCheckpoint(const std::string& dir, const SimCheckpoint& c, std::string* error);

// Reads `dir`/checkpoint.bin. Throws ConfigError naming the file on a missing, truncated or
// foreign file.
SimCheckpoint ReadCheckpoint(const std::string& dir);

// Restores the world graph from the checkpoint. Throws ConfigError naming the file when the
// world was built differently (seed, schedule, --set) or the snapshot does not restore.
void RestoreWorld(const std::string& dir, const SimCheckpoint& c, uint64_t seed, Graph* world);

}  // namespace roost::app
