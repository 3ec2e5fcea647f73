#include "replay/replay.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "logs/frame_digest.h"
#include "logs/log_file.h"
#include "replay/migrations.h"
#include "runtime/config_error.h"
#include "runtime/data_path.h"
#include "runtime/graph.h"
#include "runtime/system.h"
#include "runtime/wire.h"
#include "roost_git_hash.h"  // generated at build time

namespace roost::replay {
namespace {

using logs::LogFile;
using logs::LogMessage;

std::string ModuleOf(const std::string& channel) {
  const size_t dot = channel.find('.');
  return dot == std::string::npos ? channel : channel.substr(0, dot);
}

struct Compared {
  bool equal;
  std::string field, recorded, replayed;
};

// Bit comparison through the wire encoding; on a difference, the first differing field.
Compared Compare(const MessageType& type, std::string_view recorded_bytes, const void* replayed,
                 std::string* buf) {
  std::string& mine = *buf;
  mine.clear();  // keeps its capacity: no allocation per comparison
  type.encode(replayed, &mine);
  if (mine == recorded_bytes) return {true, "", "", ""};
  auto rec = type.make_channel();
  if (!type.decode(recorded_bytes, rec->mutable_data())) {
    return {false, "(whole message)", "undecodable bytes", type.to_text(replayed)};
  }
  const std::string diff = type.first_difference(rec->data(), replayed);
  // Equal field by field but not byte for byte: the recorded message carries fields this build
  // no longer has (a log from an older Roost; unknown fields are skipped by number).
  if (diff.empty()) return {true, "", "", ""};
  // "path: A vs B"
  const size_t colon = diff.find(": ");
  const size_t vs = diff.find(" vs ", colon);
  if (colon == std::string::npos || vs == std::string::npos) {
    return {false, diff, type.to_text(rec->data()), type.to_text(replayed)};
  }
  return {false, diff.substr(0, colon), diff.substr(colon + 2, vs - colon - 2), diff.substr(vs + 4)};
}

// --current-schedule: the recorded message and today's agree on every top-level field number
// both have (a field only the log has was retired, one only today's has is new since the log).
bool CommonFieldsEqual(std::string_view recorded, std::string_view mine) {
  std::vector<wire::RawField> a, b;
  if (!wire::SplitFields(recorded, &a) || !wire::SplitFields(mine, &b)) return false;
  auto same = [](const wire::RawField& x, const wire::RawField& y) {
    return x.wire_type == y.wire_type && x.varint == y.varint && x.data == y.data;
  };
  for (const wire::RawField& x : a) {
    std::vector<const wire::RawField*> in_a, in_b;
    for (const wire::RawField& y : a) if (y.number == x.number) in_a.push_back(&y);
    for (const wire::RawField& y : b) if (y.number == x.number) in_b.push_back(&y);
    if (in_b.empty()) continue;
    if (in_a.size() != in_b.size()) return false;
    for (size_t i = 0; i < in_a.size(); ++i) {
      if (!same(*in_a[i], *in_b[i])) return false;
    }
  }
  return true;
}

struct Leaves {
  std::vector<std::pair<std::string, double>> v;
};
Leaves NumericLeaves(const MessageType& type, const void* value) {
  Leaves l;
  type.for_each_leaf(value, &l, [](void* ctx, const std::string& path, const std::string&,
                                    double number, bool numeric) {
    if (numeric) static_cast<Leaves*>(ctx)->v.push_back({path, number});
  });
  return l;
}

// Carries the recorded effective parameters `rec` of one instance onto `dst` (its overrides in
// today's schedule) wherever today's effective parameters `cur` have the same key; a key they
// lack is listed in `missing` ("instance.key.sub").
void CarryParams(const YAML::Node& rec, const YAML::Node& cur, YAML::Node dst, const std::string& path,
                 int64_t* carried, std::vector<std::string>* missing) {
  for (const auto& kv : rec) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node rv = kv.second;
    const YAML::Node cv = cur[key];
    if (!cv.IsDefined()) {
      missing->push_back(path + "." + key);
      continue;
    }
    if (rv.IsMap() && cv.IsMap()) {
      if (!dst[key].IsMap()) dst[key] = YAML::Node(YAML::NodeType::Map);
      CarryParams(rv, cv, dst[key], path + "." + key, carried, missing);
    } else {
      dst[key] = YAML::Clone(rv);
      ++*carried;
    }
  }
}

ScheduleInstance* FindInstance(Schedule* s, const std::string& name) {
  for (auto& inst : s->instances) {
    if (inst.name == name) return &inst;
  }
  return nullptr;
}

// Today's shipped schedule of the recorded name, with the recorded parameters carried over
// (ReplayOptions::current_schedule).
Schedule CurrentScheduleFor(const logs::LogMeta& meta, const ModuleRegistry& registry, ReplayResult* r) {
  Schedule s = LoadScheduleFile(ResolveDataFile(meta.stack_schedule_file));
  // Today's defaults, to know which keys exist (a probe build, never stepped).
  const YAML::Node cur = YAML::Load(Graph::Build(s, registry, meta.seed)->EffectiveParamsYaml());
  const YAML::Node rec = YAML::Load(meta.stack_params_yaml);
  if (!rec.IsMap()) return s;
  std::vector<std::string> missing;
  for (const auto& kv : rec) {
    const std::string name = kv.first.as<std::string>();
    ScheduleInstance* inst = FindInstance(&s, name);
    if (inst == nullptr || !cur[name].IsMap()) {
      for (const auto& k : kv.second) missing.push_back(name + "." + k.first.as<std::string>());
      continue;
    }
    if (!inst->params.IsMap()) inst->params = YAML::Node(YAML::NodeType::Map);
    CarryParams(kv.second, cur[name], inst->params, name, &r->params_carried, &missing);
  }
  for (const std::string& m : missing) {
    bool moved = false;
    for (const ParamMove& mv : kParamMoves) {
      if (m != mv.from) continue;
      const std::string to(mv.to);
      const size_t dot = to.find('.');
      const std::string to_inst = to.substr(0, dot), to_key = to.substr(dot + 1);
      ScheduleInstance* inst = FindInstance(&s, to_inst);
      if (inst == nullptr || !cur[to_inst][to_key].IsDefined()) break;
      const size_t from_dot = m.find('.');
      if (!inst->params.IsMap()) inst->params = YAML::Node(YAML::NodeType::Map);
      inst->params[to_key] = YAML::Clone(rec[m.substr(0, from_dot)][m.substr(from_dot + 1)]);
      ++r->params_moved;
      moved = true;
      break;
    }
    if (!moved) r->params_dropped.push_back(m);
  }
  return s;
}

}  // namespace

std::string Divergence::Format() const {
  std::ostringstream os;
  char t[32];
  std::snprintf(t, sizeof t, "%.3f", tick * 1e-3);
  os << "first divergence at tick " << tick << " (t = " << t << " s): " << what;
  if (!module.empty()) os << "\n  module  " << module;
  if (!channel.empty()) os << "\n  channel " << channel;
  if (!field.empty()) os << "\n  field   " << field;
  if (!recorded.empty() || !replayed.empty()) {
    os << "\n  recorded " << recorded << "\n  replayed " << replayed;
  }
  return os.str();
}

std::string ReplayResult::Format() const {
  std::ostringstream os;
  for (const auto& w : warnings) os << "warning: " << w << "\n";
  if (!ok) {
    os << "replay failed: " << error << "\n";
    return os.str();
  }
  if (migrated) {
    os << "current schedule: " << params_carried << " recorded parameter values carried over, " << params_moved
       << " moved (replay/migrations.h), " << params_dropped.size() << " not in today's schedule";
    for (size_t i = 0; i < params_dropped.size() && i < 8; ++i) os << (i ? ", " : " (") << params_dropped[i];
    if (!params_dropped.empty()) os << (params_dropped.size() > 8 ? ", ...)" : ")");
    os << "; " << outputs_not_compared << " recorded output channel(s) have no channel of that name now;"
       << " frame digests not compared (the graph differs)\n";
  }
  if (bit_exact) {
    os << "bit-exact: " << ticks << " ticks, " << inputs << " inputs, " << digests << " digests, "
       << values_compared << " recorded values\n";
  } else {
    os << "DIVERGED: " << frames_diverged << " of " << digests << " frame digests and "
       << values_diverged << " of " << values_compared << " recorded values differ over " << ticks
       << " ticks\n"
       << first.Format() << "\n";
  }
  for (const auto& s : summaries) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "compare %s: %lld of %lld values differ; first at tick %lld; max |diff| %.6g "
                  "in %s\n",
                  s.channel.c_str(), static_cast<long long>(s.differing),
                  static_cast<long long>(s.compared), static_cast<long long>(s.first_tick),
                  s.max_abs_diff, s.max_field.empty() ? "-" : s.max_field.c_str());
    os << b;
  }
  return os.str();
}

std::vector<std::string> LogFilesOf(const std::string& path, std::string* error) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(path)) return {path};
  const fs::path index = fs::path(path) / "run_index.yaml";
  std::vector<std::string> files;
  try {
    const YAML::Node root = YAML::LoadFile(index.string());
    for (const auto& f : root["files"]) files.push_back((fs::path(path) / f["file"].as<std::string>()).string());
  } catch (const YAML::Exception& e) {
    *error = index.string() + ": " + e.what();
    return {};
  }
  if (files.empty()) *error = index.string() + ": lists no files";
  return files;
}

ReplayResult Replay(const std::vector<std::string>& paths, const ModuleRegistry& registry,
                    const ReplayOptions& opt) {
  ReplayResult r;
  if (paths.empty()) {
    r.error = "no log files";
    return r;
  }
  auto first_file = std::make_unique<LogFile>();
  if (!first_file->Open(paths[0], &r.error)) return r;
  const logs::LogMeta meta = first_file->meta();

  // Rebuild the stack from the log alone: recorded schedule, recorded parameters, then --set.
  std::unique_ptr<Graph> stack;
  const bool migrate = opt.current_schedule;
  r.migrated = migrate;
  if (migrate) {
    try {
      Schedule s = CurrentScheduleFor(meta, registry, &r);
      for (const auto& set : opt.sets) ApplySet(&s, set, "today's schedule");
      stack = Graph::Build(s, registry, meta.seed);
    } catch (const ConfigError& e) {
      r.error = std::string("cannot build today's schedule with the recorded parameters: ") + e.what();
      return r;
    } catch (const YAML::Exception& e) {
      r.error = std::string("recorded parameters do not parse: ") + e.what();
      return r;
    }
  }
  if (!migrate) try {
    Schedule s = ParseSchedule(meta.stack_schedule_yaml, meta.stack_schedule_file + " (recorded)");
    const YAML::Node recorded = YAML::Load(meta.stack_params_yaml);
    for (auto& inst : s.instances) {
      if (recorded && recorded.IsMap() && recorded[inst.name]) inst.params = YAML::Clone(recorded[inst.name]);
    }
    for (const auto& set : opt.sets) ApplySet(&s, set, "the recorded schedule");
    // The recorded plugin files, by the absolute paths they were loaded from.
    if (s.plugins.size() != meta.stack_plugins.size()) {
      r.error = "the recorded schedule names " + std::to_string(s.plugins.size()) +
                " plugin(s) but the log header records " + std::to_string(meta.stack_plugins.size());
      return r;
    }
    for (size_t i = 0; i < s.plugins.size(); ++i) s.plugins[i].path = meta.stack_plugins[i].path;
    stack = Graph::Build(s, registry, meta.seed);
  } catch (const ConfigError& e) {
    r.error = std::string("cannot rebuild the recorded graph: ") + e.what() +
              " (was the log made by another build? it says git " + meta.git_hash +
              "; --current-schedule replays it through today's schedule)";
    return r;
  } catch (const YAML::Exception& e) {
    r.error = std::string("recorded configuration does not parse: ") + e.what();
    return r;
  }
#ifdef ROOST_GIT_HASH
  if (meta.git_hash != ROOST_GIT_HASH || meta.build_flags != ROOST_BUILD_FLAGS ||
      meta.compiler != __VERSION__) {
    r.warnings.push_back("log made by another build (git " + meta.git_hash + ", " +
                         meta.compiler + ", " + meta.build_flags + "); this is git " +
                         ROOST_GIT_HASH + ", " + __VERSION__ + ": differences may come from the build");
  }
#endif
  for (size_t i = 0; !migrate && i < meta.stack_plugins.size(); ++i) {
    const logs::PluginRecord& want = meta.stack_plugins[i];
    const LoadedPlugin& got = stack->plugins()[i];
    if (got.file_xxh64 != want.file_xxh64 || got.name != want.name || got.version != want.version) {
      char h[2][17];
      std::snprintf(h[0], sizeof h[0], "%016llx", static_cast<unsigned long long>(want.file_xxh64));
      std::snprintf(h[1], sizeof h[1], "%016llx", static_cast<unsigned long long>(got.file_xxh64));
      r.error = "plugin mismatch: " + want.path + ": the log was recorded with " + want.name + " " +
                want.version + " (xxh64 " + h[0] + "), the file is now " + got.name + " " + got.version +
                " (xxh64 " + h[1] + "); replay needs the plugin the flight ran (rebuild it from the recorded version)";
      return r;
    }
  }
  if (!migrate && stack->channel_names() != meta.stack_channels) {
    r.error = "the rebuilt graph's channels differ from the recorded ones; digests cannot be compared";
    return r;
  }

  InputBoundary boundary(stack.get());
  std::vector<std::unique_ptr<Channel>> scratch;
  for (size_t i = 0; i < stack->input_names().size(); ++i) {
    scratch.push_back(stack->input_channel_type(static_cast<int>(i)).make_channel());
  }
  std::map<std::string, ChannelDiffSummary> summaries;
  for (const auto& c : opt.compare) {
    ChannelDiffSummary s;
    s.channel = c;
    summaries[c] = s;
  }

  // Exact (value) divergences and frame-digest divergences are kept apart: a frame only says
  // "somewhere in these 50 ticks", so an exact divergence inside the first diverged frame wins.
  Divergence first_value, first_frame;
  int64_t first_frame_last = -1;
  auto diverge = [&](const Divergence& d) {
    if (first_value.tick < 0 || d.tick < first_value.tick) first_value = d;
  };
  auto diverge_frame = [&](const Divergence& d, int64_t last) {
    if (first_frame.tick < 0 || d.tick < first_frame.tick) {
      first_frame = d;
      first_frame_last = last;
    }
  };

  const int64_t period = meta.digest_period_ticks;
  logs::FrameDigester frames(stack->channel_count());
  std::string encode_buf;
  const int64_t from_tick = opt.from_s >= 0 ? static_cast<int64_t>(std::llround(opt.from_s * 1000)) : -1;
  bool started = false;
  int64_t tick = 0;

  for (size_t fi = 0; fi < paths.size(); ++fi) {
    std::unique_ptr<LogFile> f;
    if (fi == 0) {
      f = std::move(first_file);
    } else {
      f = std::make_unique<LogFile>();
      if (!f->Open(paths[fi], &r.error)) {
        if (fi + 1 == paths.size() && f->cut_before_first_chunk()) {
          // The run stopped (a kill, a power cut) within the last file's first chunk: replay ends
          // with the file before it, and says so.
          r.warnings.push_back(r.error + ": the last file holds no complete chunk; replay ends before it");
          r.error.clear();
          break;
        }
        return r;
      }
    }
    for (const auto& p : f->report().problems) {
      if (!f->report().clean) r.warnings.push_back(f->path() + ": " + p);
    }
    // Channel roles in this file.
    // Role of every log channel id, resolved once per file (ids are small and dense).
    enum class Role { kNone, kInput, kSink, kOutput, kLet };
    struct ChannelRole {
      Role role = Role::kNone;
      int index = -1;        // input stream, sink, or stack channel
      std::string name;      // stack channel name, for reports
    };
    std::vector<ChannelRole> roles(f->mcap().channels().empty() ? 1 : f->mcap().channels().rbegin()->first + 1);
    for (size_t i = 0; i < stack->input_names().size(); ++i) {
      if (uint16_t id = f->FindChannel("input", stack->input_names()[i])) {
        roles[id] = {Role::kInput, static_cast<int>(i), "input." + stack->input_names()[i]};
      }
    }
    bool have_sinks = false;
    for (size_t i = 0; i < stack->output_names().size(); ++i) {
      if (uint16_t id = f->FindChannel("sink", stack->output_names()[i])) {
        const auto& o = stack->schedule().outputs[i];
        roles[id] = {Role::kSink, static_cast<int>(i), o.from.instance + "." + o.from.port};
        have_sinks = true;
      }
    }
    for (size_t i = 0; i < stack->channel_count(); ++i) {
      if (uint16_t id = f->FindChannel("output", stack->channel_names()[i])) {
        roles[id] = {Role::kOutput, static_cast<int>(i), stack->channel_names()[i]};
      }
    }
    if (uint16_t id = f->FindChannel("let")) roles[id] = {Role::kLet, -1, "runtime.let_events"};
    if (migrate && fi == 0) {
      for (const auto& [id, c] : f->mcap().channels()) {
        const auto k = c.metadata.find("roost.kind");
        const bool recorded_value = k != c.metadata.end() && (k->second == "output" || k->second == "sink");
        if (recorded_value && (id >= roles.size() || roles[id].role == Role::kNone)) ++r.outputs_not_compared;
      }
    }
    auto role_of = [&](uint16_t id) -> const ChannelRole& {
      static const ChannelRole kNone;
      return id < roles.size() ? roles[id] : kNone;
    };
    std::vector<char> sink_seen(stack->output_names().size(), 0);
    const uint16_t digest_id = f->FindChannel("digest");
    const uint16_t snapshot_id = f->FindChannel("snapshot");
    const auto& msgs = f->messages();
    if (msgs.empty()) continue;
    // A file may end with the snapshot for the next tick; that tick is not part of this file.
    int64_t last_tick = msgs.front().tick;
    for (const auto& m : msgs) {
      if (m.channel_id != snapshot_id) last_tick = std::max(last_tick, m.tick);
    }
    if (!started && from_tick >= 0 && last_tick < from_tick && fi + 1 < paths.size()) continue;

    // Where to start in this file: its first snapshot, or the last one at or before --from.
    size_t start_msg = msgs.size();
    for (size_t i = 0; i < msgs.size(); ++i) {
      if (msgs[i].channel_id != snapshot_id) continue;
      if (!started && from_tick >= 0 && msgs[i].tick > from_tick && start_msg < msgs.size()) break;
      start_msg = i;
      if (started || from_tick < 0) break;
    }
    if (start_msg == msgs.size()) {
      if (!started) {
        r.error = f->path() + ": no snapshot to start from";
        return r;
      }
    } else {
      logs::SnapshotRecord snap;
      if (!wire::Decode(f->data(msgs[start_msg]), &snap)) {
        r.error = f->path() + ": snapshot at tick " + std::to_string(msgs[start_msg].tick) + " does not decode";
        return r;
      }
      if (!started && migrate) {
        // Today's modules start from their constructors; that is the recorded start only at tick 0.
        if (snap.next_tick != 0) {
          r.error = f->path() + ": the log starts at tick " + std::to_string(snap.next_tick) +
                    " (a resumed run); --current-schedule replays only from the start of a flight";
          return r;
        }
        tick = 0;
        r.first_tick = 0;
        started = true;
      } else if (migrate) {
        // (module states are today's, not comparable with the recorded snapshot)
      } else if (!started) {
        const GraphSnapshot g = logs::ToGraphSnapshot(snap);
        std::string err;
        if (!stack->Restore(g, &err)) {
          r.error = f->path() + ": " + err;
          return r;
        }
        tick = snap.next_tick;
        r.first_tick = tick;
        started = true;
      } else if (snap.next_tick != tick || snap.state_digest != stack->StateDigest()) {
        diverge({snap.next_tick, "", "", "", "state digest " + std::to_string(snap.state_digest),
                 "state digest " + std::to_string(stack->StateDigest()),
                 "module state at the start of " + f->path() + " differs from the replayed state"});
      }
    }

    // Skip to the first message of the start tick.
    size_t i = 0;
    while (i < msgs.size() && msgs[i].tick < tick) ++i;
    for (; tick <= last_tick; ++tick) {
      size_t j = i;
      while (j < msgs.size() && msgs[j].tick == tick) ++j;
      stack->BeginTick(tick);
      for (size_t k = i; k < j; ++k) {
        const ChannelRole& role = role_of(msgs[k].channel_id);
        if (role.role != Role::kInput) continue;
        Channel& s = *scratch[role.index];
        if (!s.type().decode(f->data(msgs[k]), s.mutable_data())) {
          r.error = f->path() + ": input '" + stack->input_names()[role.index] + "' at tick " +
                    std::to_string(tick) + " does not decode";
          return r;
        }
        boundary.Deliver(tick, role.index, s.data());
        ++r.inputs;
      }
      // Real-time runs: LET jobs that were published late are published late again.
      for (size_t k = i; k < j; ++k) {
        if (role_of(msgs[k].channel_id).role != Role::kLet) continue;
        LetEvent e;
        if (!wire::Decode(f->data(msgs[k]), &e) || !stack->ApplyLetEvent(e)) {
          r.error = f->path() + ": LET event at tick " + std::to_string(tick) +
                    (wire::Decode(f->data(msgs[k]), &e)
                         ? " names job " + std::to_string(e.job) + " released at tick " +
                               std::to_string(e.release_tick) + ", which is not in flight in the replay"
                         : " does not decode");
          return r;
        }
      }
      stack->Step(tick);
      frames.AddTick(tick, *stack);

      // Sinks: every replayed write must be in the log, and every logged one replayed.
      std::fill(sink_seen.begin(), sink_seen.end(), 0);
      for (size_t k = i; k < j; ++k) {
        const ChannelRole& role = role_of(msgs[k].channel_id);
        if (role.role != Role::kSink && role.role != Role::kOutput) continue;
        const Channel& ch = role.role == Role::kSink ? stack->output_channel(role.index)
                                                     : stack->channel(role.index);
        const std::string& name = role.name;
        if (role.role == Role::kSink) sink_seen[role.index] = 1;
        ++r.values_compared;
        if (ch.last_write_tick() != tick) {
          ++r.values_diverged;
          diverge({tick, ModuleOf(name), name, "", "written", "not written",
                   "a recorded output was not produced"});
          continue;
        }
        Compared c = Compare(ch.type(), f->data(msgs[k]), ch.data(), &encode_buf);
        if (migrate && !c.equal && CommonFieldsEqual(f->data(msgs[k]), encode_buf)) c = {true, "", "", ""};
        auto sit = summaries.find(name);
        if (sit != summaries.end()) {
          auto& sm = sit->second;
          ++sm.compared;
          if (!c.equal) {
            ++sm.differing;
            if (sm.first_tick < 0) sm.first_tick = tick;
            auto rec = ch.type().make_channel();
            ch.type().decode(f->data(msgs[k]), rec->mutable_data());
            const Leaves a = NumericLeaves(ch.type(), rec->data());
            const Leaves b = NumericLeaves(ch.type(), ch.data());
            for (size_t q = 0; q < a.v.size() && q < b.v.size(); ++q) {
              const double d = std::abs(a.v[q].second - b.v[q].second);
              if (d > sm.max_abs_diff) {
                sm.max_abs_diff = d;
                sm.max_field = a.v[q].first;
              }
            }
          }
        }
        if (!c.equal) {
          ++r.values_diverged;
          diverge({tick, ModuleOf(name), name, c.field, c.recorded, c.replayed,
                   "recorded and replayed values differ"});
        }
      }
      for (size_t s = 0; s < sink_seen.size(); ++s) {
        if (sink_seen[s] || stack->output_channel(static_cast<int>(s)).last_write_tick() != tick) continue;
        if (!have_sinks) break;
        ++r.values_diverged;
        const auto& o = stack->schedule().outputs[s];
        diverge({tick, o.from.instance, o.from.instance + "." + o.from.port, "", "not written",
                 "written", "replay produced a sink value the log does not have"});
      }

      if (!migrate && logs::FrameDigester::IsFrameEnd(tick, period)) {
        const logs::FrameDigest& mine = frames.Close(tick, period);
        for (size_t k = i; k < j; ++k) {
          if (msgs[k].channel_id != digest_id) continue;
          logs::FrameDigest rec;
          if (!wire::Decode(f->data(msgs[k]), &rec)) continue;
          ++r.digests;
          if (rec.digest == mine.digest) continue;
          ++r.frames_diverged;
          std::string chans;
          std::string first_channel;
          for (size_t c = 0; c < rec.channel_digests.size() && c < mine.channel_digests.size(); ++c) {
            if (rec.channel_digests[c] == mine.channel_digests[c]) continue;
            if (first_channel.empty()) first_channel = stack->channel_names()[c];
            chans += (chans.empty() ? "" : ", ") + stack->channel_names()[c];
          }
          diverge_frame({rec.first_tick, ModuleOf(first_channel), chans, "", "", "",
                         "frame digest of ticks " + std::to_string(rec.first_tick) + ".." +
                             std::to_string(rec.last_tick) + " differs (channels listed; the "
                             "exact tick is known only for recorded outputs)"},
                        rec.last_tick);
        }
      }
      if (opt.on_tick) opt.on_tick(tick, *stack);
      i = j;
      ++r.ticks;
    }
  }
  for (auto& [name, s] : summaries) r.summaries.push_back(s);
  if (first_value.tick >= 0 && (first_frame.tick < 0 || first_value.tick <= first_frame_last)) {
    r.first = first_value;
    if (first_frame.tick >= 0 && first_frame.channel != first_value.channel) {
      r.first.what += "; in that frame the digests of " + first_frame.channel + " differ";
    }
  } else {
    r.first = first_frame;
  }
  r.ok = true;
  r.bit_exact = r.first.tick < 0;
  return r;
}

}  // namespace roost::replay
