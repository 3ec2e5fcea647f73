// roost replay, roost log info|export|recover|schema.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "apps/roost/commands.h"
#include "apps/roost/foxglove_export.h"
#include "logs/export.h"
#include "logs/log_file.h"
#include "logs/recorder.h"
#include "logs/schema.h"
#include "modules/io/msgs.h"
#include "modules/registry.h"
#include "replay/replay.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"
#include "runtime/wire.h"

namespace roost::app {
namespace {

logs::LogFile OpenOrThrow(const std::string& path) {
  logs::LogFile f;
  std::string err;
  if (!f.Open(path, &err)) throw ConfigError(err);
  return f;
}

void PrintInfo(const logs::LogFile& f) {
  const logs::LogMeta& m = f.meta();
  const auto& rep = f.report();
  const auto& msgs = f.messages();
  const int64_t t0 = msgs.empty() ? 0 : msgs.front().tick;
  const int64_t t1 = msgs.empty() ? 0 : msgs.back().tick;
  const double dur = (t1 - t0 + 1) * 1e-3;
  std::printf("%s: %.2f MB, %s\n", f.path().c_str(), f.mcap().size() / 1e6,
              rep.clean ? "complete (summary and footer valid)" : "INCOMPLETE or damaged");
  for (const auto& p : rep.problems) std::printf("  problem: %s\n", p.c_str());
  std::printf("  run %s, file %d, ticks %" PRId64 "..%" PRId64 " (%.3f s), %" PRIu64
              " messages in %" PRIu64 " chunks\n",
              m.run_id.c_str(), m.file_index, t0, t1, dur, rep.messages, rep.chunks);
  std::printf("  build: roost %s git %s, %s, flags %s\n", m.roost_version.c_str(),
              m.git_hash.c_str(), m.compiler.c_str(), m.build_flags.c_str());
  std::printf("  config: stack %s, world %s, seed %" PRIu64 ", digest every %" PRId64
              " ticks, snapshot every %" PRId64 " ticks\n",
              m.stack_schedule_file.c_str(), m.world_schedule_file.c_str(), m.seed,
              m.digest_period_ticks, m.snapshot_every_ticks);
  if (!m.drivers_schedule_file.empty())
    std::printf("  vehicle drivers: %s\n", m.drivers_schedule_file.c_str());
  for (const auto* list : {&m.stack_plugins, &m.world_plugins}) {
    for (const logs::PluginRecord& p : *list) {
      std::printf("  plugin (%s): %s %s, %s, xxh64 %016" PRIx64 "\n", list == &m.stack_plugins ? "stack" : "world",
                  p.name.c_str(), p.version.c_str(), p.path.c_str(), p.file_xxh64);
    }
  }
  std::map<uint16_t, uint64_t> counts, bytes;
  std::map<uint32_t, uint64_t> dropped;
  const uint16_t drop_id = f.FindChannel("drop");
  for (const auto& msg : msgs) {
    ++counts[msg.channel_id];
    bytes[msg.channel_id] += msg.size;
    if (msg.channel_id == drop_id) {
      logs::LogDrop d;
      if (wire::Decode(f.data(msg), &d)) dropped[d.channel_id] += d.count;
    }
  }
  std::printf("  %-34s %-9s %-32s %9s %9s %10s %8s\n", "channel", "kind", "type", "messages",
              "rate Hz", "payload B", "dropped");
  for (const auto& [id, c] : f.mcap().channels()) {
    const auto sit = f.mcap().schemas().find(c.schema_id);
    std::printf("  %-34s %-9s %-32s %9" PRIu64 " %9.1f %10" PRIu64 " %8" PRIu64 "\n",
                c.topic.c_str(), f.Kind(id).c_str(),
                sit == f.mcap().schemas().end() ? "?" : sit->second.name.c_str(), counts[id],
                counts[id] / dur, bytes[id], dropped[id]);
  }
  uint64_t total_drops = 0;
  for (const auto& [c, n] : dropped) total_drops += n;
  std::printf("  drops: %" PRIu64 " messages%s\n", total_drops,
              total_drops ? " (gaps are marked by /roost/log/drops records)" : "");
}

}  // namespace

std::map<std::string, std::string> ProtoFiles() {
  std::vector<SchemaDef> schemas = {
      SchemaOf<logs::LogMeta>(),        SchemaOf<logs::FrameDigest>(),
      SchemaOf<logs::SnapshotRecord>(), SchemaOf<logs::LogDrop>(),
      SchemaOf<logs::LogOverrun>(),     SchemaOf<logs::LogInvalidInput>(),
      SchemaOf<LetEvent>(),
      SchemaOf<io::ImuSample>(),
      SchemaOf<io::GpsFix>(),           SchemaOf<io::BaroSample>(),
      SchemaOf<io::MagSample>(),        SchemaOf<io::CameraFrame>(),
      SchemaOf<io::ChargerStatus>(),    SchemaOf<io::MotorFeedback>(),
      SchemaOf<io::MotorCommand>(),     SchemaOf<io::Command>(),
      SchemaOf<io::HomeRecord>()};
  // Every port type of every registered module.
  for (const auto& spec : AllModules().all()) {
    ModuleInit init("describe", spec.type, YAML::Node(), {"(defaults)", spec.type});
    auto m = spec.factory(init);
    for (const auto& p : init.ports()) schemas.push_back(p.type->schema());
  }
  std::set<std::string> packages;
  for (const auto& s : schemas) {
    for (const auto& m : s.messages) packages.insert(m.full_name.substr(0, m.full_name.rfind('.')));
  }
  std::map<std::string, std::string> files;
  for (const auto& pkg : packages) {
    std::string file = pkg;
    std::replace(file.begin(), file.end(), '.', '/');
    files[file + ".proto"] = logs::ProtoText(schemas, pkg);
  }
  return files;
}

uint64_t ExportChannelCsv(const logs::LogFile& f, const std::string& path, const std::string& channel, FILE* out,
                          bool header, std::string* topic, uint64_t* bad) {
  const logs::McapChannel* ch = nullptr;
  const std::string suffix = "/" + channel;
  for (const auto& [id, c] : f.mcap().channels()) {
    const bool ends_with = c.topic.size() > suffix.size() &&
                           c.topic.compare(c.topic.size() - suffix.size(), suffix.size(), suffix) == 0;
    if (c.topic == channel || ends_with) ch = &c;
  }
  if (!ch) throw ConfigError(path + ": no channel '" + channel + "' (see roost log info)");
  if (topic) *topic = ch->topic;
  const auto& schema = f.mcap().schemas().at(ch->schema_id);
  // A batched channel's records hold many samples; the log reader hands them out one sample at a
  // time, so each is decoded as the batch's sample type (`<Type>Batch` holds `repeated <Type>`).
  std::string root = schema.name;
  const std::string kBatch = "Batch";
  if (ch->metadata.count("roost.batch") && root.size() > kBatch.size() &&
      root.compare(root.size() - kBatch.size(), kBatch.size(), kBatch) == 0) {
    root.resize(root.size() - kBatch.size());
  }
  logs::SchemaDecoder dec;
  std::string err;
  if (!dec.Init(schema.data, root, &err)) throw ConfigError(path + ": " + err);
  std::vector<std::string> names, values;
  uint64_t rows = 0;
  for (const auto& m : f.messages()) {
    if (m.channel_id != ch->id) continue;
    if (!dec.Flatten(f.data(m), &names, &values)) {
      if (bad) ++*bad;
      continue;
    }
    if (header) {
      std::fprintf(out, "tick,t_s");
      for (const auto& n : names) std::fprintf(out, ",%s", n.c_str());
      std::fprintf(out, "\n");
      header = false;
    }
    std::fprintf(out, "%" PRId64 ",%.3f", m.tick, m.tick * 1e-3);
    for (const auto& v : values) std::fprintf(out, ",%s", v.c_str());
    std::fprintf(out, "\n");
    ++rows;
  }
  return rows;
}

void AddReplayCommand(CLI::App& app) {
  auto* path = Keep<std::string>();
  auto* opt = Keep<replay::ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Replay a log (a file or a run directory) from its own metadata and compare every "
                "output bit for bit; or, with --set, show where a change makes outputs diverge");
  cmd->add_option("log", *path, "MCAP file or run directory")->required();
  cmd->add_option("--set", opt->sets, "instance.param=value override (repeatable)");
  cmd->add_option("--from", opt->from_s, "start at the nearest snapshot at or before T seconds");
  cmd->add_option("--compare", opt->compare,
                  "summarise differences on this recorded channel (instance.port; repeatable)");
  cmd->add_flag("--current-schedule", opt->current_schedule,
                "a log from an older Roost: replay it through today's schedule of the same name, the recorded "
                "parameters carried over, and compare the recorded outputs that still exist");
  cmd->callback([path, opt] {
    std::string err;
    const auto files = replay::LogFilesOf(*path, &err);
    if (files.empty()) throw ConfigError(err);
    const int64_t t0 = WallClockNs();
    const replay::ReplayResult r = replay::Replay(files, AllModules(), *opt);
    const double wall = (WallClockNs() - t0) * 1e-9;
    std::fputs(r.Format().c_str(), stdout);
    if (r.ok) {
      std::printf("replayed %zu file(s) from tick %" PRId64 ": %.1f s of flight in %.2f s wall, "
                  "%.0fx real time\n",
                  files.size(), r.first_tick, r.ticks * 1e-3, wall, r.ticks * 1e-3 / wall);
    }
    SetExitCode(!r.ok ? 2 : (r.bit_exact ? 0 : 1));
  });
}

void AddLogCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("log", "Inspect, export and recover logs");
  cmd->require_subcommand(1);

  auto* info_path = Keep<std::string>();
  CLI::App* info = cmd->add_subcommand("info", "Channels, counts, rates, duration, drops, build, config");
  info->add_option("log", *info_path, "MCAP file or run directory")->required();
  info->callback([info_path] {
    std::string err;
    for (const auto& f : replay::LogFilesOf(*info_path, &err)) PrintInfo(OpenOrThrow(f));
    if (!err.empty()) throw ConfigError(err);
  });

  auto* ex_path = Keep<std::string>();
  auto* ex_channel = Keep<std::string>();
  auto* ex_out = Keep<std::string>();
  auto* ex_csv = Keep<bool>(true);
  auto* ex_format = Keep<std::string>("csv");
  CLI::App* ex = cmd->add_subcommand(
      "export", "Write one channel as CSV, decoded through the schema embedded in the log; or, with --format "
                "foxglove, an MCAP of views in Foxglove's schemas (camera image, transforms, poses, GPS, scene)");
  ex->add_option("log", *ex_path, "MCAP file, or a run directory (its files in order, one header)")->required();
  ex->add_option("--channel", *ex_channel, "csv: topic (/roost/output/estimator.estimate) or its last part");
  ex->add_option("--format", *ex_format, "csv (one channel) or foxglove (views MCAP; needs --out)")
      ->check(CLI::IsMember({"csv", "foxglove"}))
      ->capture_default_str();
  ex->add_flag("--csv", *ex_csv, "the same as --format csv");
  ex->add_option("-o,--out", *ex_out, "output file (default for csv: standard output)");
  ex->callback([ex_path, ex_channel, ex_out, ex_format] {
    std::string err;
    const auto files = replay::LogFilesOf(*ex_path, &err);
    if (files.empty()) throw ConfigError(*ex_path + ": no logs (" + err + ")");
    if (*ex_format == "foxglove") {
      if (ex_out->empty()) throw ConfigError("export --format foxglove: give --out FILE.mcap");
      const FoxgloveExportResult r = ExportFoxglove(files, *ex_out);
      uint64_t n = 0;
      for (const auto& [topic, count] : r.messages) {
        std::printf("  %-16s %" PRIu64 " messages\n", topic.c_str(), count);
        n += count;
      }
      std::printf("wrote %s: %" PRIu64 " messages, %.1f MB\n", ex_out->c_str(), n, static_cast<double>(r.bytes) / 1e6);
      return;
    }
    if (ex_channel->empty()) throw ConfigError("export: give --channel (see roost log info), or --format foxglove");
    FILE* out = ex_out->empty() ? stdout : std::fopen(ex_out->c_str(), "w");
    if (!out) throw ConfigError(*ex_out + ": cannot create");
    std::string topic;
    uint64_t bad = 0, rows = 0;
    for (size_t i = 0; i < files.size(); ++i) {
      const logs::LogFile f = OpenOrThrow(files[i]);
      rows += ExportChannelCsv(f, files[i], *ex_channel, out, i == 0, &topic, &bad);
    }
    if (out != stdout) std::fclose(out);
    std::fprintf(stderr, "exported %" PRIu64 " rows of %s%s\n", rows, topic.c_str(),
                 bad ? " -- some messages did not decode" : "");
  });

  auto* rc_in = Keep<std::string>();
  auto* rc_out = Keep<std::string>();
  CLI::App* rc = cmd->add_subcommand(
      "recover", "Rebuild a truncated or damaged log: every complete chunk, a fresh summary");
  rc->add_option("log", *rc_in, "damaged MCAP file")->required();
  rc->add_option("-o,--out", *rc_out, "output (default: LOG.recovered.mcap)");
  rc->callback([rc_in, rc_out] {
    const std::string out = rc_out->empty() ? *rc_in + ".recovered.mcap" : *rc_out;
    std::string err;
    const logs::McapScanReport r = logs::RecoverMcap(*rc_in, out, &err);
    for (const auto& p : r.problems) std::printf("%s: %s\n", rc_in->c_str(), p.c_str());
    if (!err.empty()) throw ConfigError(err);
    std::printf("recovered %" PRIu64 " messages in %" PRIu64 " complete chunks (%" PRIu64
                " of %" PRIu64 " bytes were good) into %s\n",
                r.messages, r.chunks, r.good_bytes,
                static_cast<uint64_t>(std::filesystem::file_size(*rc_in)), out.c_str());
  });

  auto* sc_dir = Keep<std::string>("logs/proto");
  CLI::App* sc = cmd->add_subcommand(
      "schema", "Write the .proto files of every logged message type, generated from the C++ field lists");
  sc->add_option("--out", *sc_dir, "directory")->capture_default_str();
  sc->callback([sc_dir] {
    for (const auto& [file, text] : ProtoFiles()) {
      const auto path = std::filesystem::path(*sc_dir) / file;
      std::filesystem::create_directories(path.parent_path());
      std::ofstream(path) << text;
      std::printf("wrote %s\n", path.string().c_str());
    }
  });
}

}  // namespace roost::app
