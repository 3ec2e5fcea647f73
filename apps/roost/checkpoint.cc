#include "apps/roost/checkpoint.h"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "logs/log_types.h"
#include "runtime/config_error.h"
#include "runtime/digest.h"
#include "runtime/wire.h"

namespace roost::app {
namespace {

constexpr char kFile[] = "checkpoint.bin";
// Leads the file so that a foreign file is named as one, not as a decode error.
constexpr char kMagic[] = "ROOSTCKP";

bool WriteAtomically(const std::filesystem::path& path, const std::string& bytes, std::string* error) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) {
      *error = tmp.string() + ": write failed (disk full?)";
      return false;
    }
  }
  // No fsync: the checkpoint has to survive the process, not the machine (the page cache keeps a
  // renamed file across a kill -9).
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    *error = path.string() + ": " + ec.message();
    return false;
  }
  return true;
}

}  // namespace

uint64_t WorldParamsDigest(const Graph& world) {
  Digester d;
  d.Add(world.schedule().file);
  d.Add(world.EffectiveParamsYaml());
  return d.Finish();
}

void CaptureWorld(const Graph& world, int64_t next_tick, SimCheckpoint* c) {
  c->next_tick = next_tick;
  c->world_state_digest = world.StateDigest();
  c->world.bytes = wire::Encode(logs::ToRecord(world.Snapshot(next_tick), c->world_state_digest));
  c->world_params_digest = WorldParamsDigest(world);
}

bool WriteCheckpoint(const std::string& dir, const SimCheckpoint& c, std::string* error) {
  const std::filesystem::path d(dir);
  if (!WriteAtomically(d / kFile, std::string(kMagic) + wire::Encode(c), error)) return false;
  char json[512];
  std::snprintf(json, sizeof json,
                "{\"next_tick\": %" PRId64 ", \"t_s\": %.3f, \"boots\": %d, \"sorties\": %d, \"seed\": %" PRIu64
                ", \"bytes\": %zu}\n",
                c.next_tick, static_cast<double>(c.next_tick) * 1e-3, c.boots, c.sorties, c.seed,
                c.world.bytes.size() + c.report.size());
  return WriteAtomically(d / "checkpoint.json", json, error);
}

SimCheckpoint ReadCheckpoint(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kFile).string();
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path + ": no checkpoint to resume from (a run writes one while it charges on the pad)");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string bytes = ss.str();
  const size_t m = sizeof kMagic - 1;
  if (bytes.size() < m || bytes.compare(0, m, kMagic) != 0) {
    throw ConfigError(path + ": not a roost sim checkpoint");
  }
  SimCheckpoint c;
  if (!wire::Decode(std::string_view(bytes).substr(m), &c)) {
    throw ConfigError(path + ": truncated or corrupted checkpoint (" + std::to_string(bytes.size()) + " bytes)");
  }
  if (c.version != 1) throw ConfigError(path + ": checkpoint version " + std::to_string(c.version) + " is not 1");
  return c;
}

void RestoreWorld(const std::string& dir, const SimCheckpoint& c, uint64_t seed, Graph* world) {
  const std::string path = (std::filesystem::path(dir) / kFile).string();
  if (c.seed != seed) {
    throw ConfigError(path + ": written by a run with seed " + std::to_string(c.seed) + ", not " +
                      std::to_string(seed) + " (resume with the command in checkpoint.json)");
  }
  if (c.world_params_digest != WorldParamsDigest(*world)) {
    throw ConfigError(path + ": written by a world with other parameters or another schedule (its command: " +
                      c.command + ")");
  }
  logs::SnapshotRecord rec;
  if (!wire::Decode(c.world.bytes, &rec)) throw ConfigError(path + ": the world's snapshot does not decode");
  std::string err;
  if (!world->Restore(logs::ToGraphSnapshot(rec), &err)) throw ConfigError(path + ": " + err);
  if (world->StateDigest() != c.world_state_digest) {
    throw ConfigError(path + ": the restored world's state digest differs from the saved one");
  }
}

}  // namespace roost::app
