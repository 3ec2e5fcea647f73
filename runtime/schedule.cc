#include "runtime/schedule.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "runtime/config_error.h"
#include "runtime/data_path.h"
#include "runtime/rate_group.h"

namespace roost {
namespace {

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

class Parser {
 public:
  explicit Parser(Schedule* s) : s_(s) {}

  // The document being parsed starts at this line of the schedule's text (0 for the first).
  void set_line_offset(int offset) { line_offset_ = offset; }
  int Line(const YAML::Node& n) const {
    const int l = LineOf(n);
    return l > 0 ? l + line_offset_ : 0;
  }

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& msg) const {
    throw ConfigError(s_->At(Line(n)) + msg);
  }

  void CheckKeys(const YAML::Node& n, const std::set<std::string>& allowed,
                 const std::string& what) const {
    if (!n.IsMap()) Fail(n, what + ": expected a map");
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) Fail(kv.first, what + ": a key must be text");
      const std::string k = kv.first.Scalar();
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(kv.first, what + ": unknown key '" + k + "' (allowed: " + list + ")");
      }
    }
  }

  std::string Str(const YAML::Node& parent, const char* key, const std::string& what,
                  bool required = true) const {
    const YAML::Node n = parent[key];
    if (!n) {
      if (required) Fail(parent, what + ": missing key '" + key + "'");
      return "";
    }
    if (!n.IsScalar() || n.Scalar().empty()) Fail(n, what + ": '" + key + "' must be a string");
    return n.Scalar();
  }

  int64_t Int(const YAML::Node& parent, const char* key, const std::string& what, bool required,
              int64_t def) const {
    const YAML::Node n = parent[key];
    if (!n) {
      if (required) Fail(parent, what + ": missing key '" + key + "'");
      return def;
    }
    try {
      return n.as<int64_t>();
    } catch (const YAML::BadConversion&) {
      Fail(n, what + ": '" + key + "' must be an integer, got '" + n.Scalar() + "'");
    }
  }

  int32_t Rate(const YAML::Node& parent, const std::string& what) const {
    const int64_t r = Int(parent, "rate_hz", what, true, 0);
    if (!IsAllowedRate(static_cast<int32_t>(r)) || r > 1000) {
      Fail(parent["rate_hz"], what + ": rate_hz " + std::to_string(r) +
                                  " is not one of 1000, 200, 60, 20");
    }
    return static_cast<int32_t>(r);
  }

  // `execution: inline|let` and `deadline_ticks`: a LET deadline lies within [1, shortest period]
  // ticks. At least one tick: a job's outputs are never visible in the tick that released it, so a
  // LET job can never be part of a zero-delay cycle; at most the period: a job is published
  // before its next release, so one never overlaps itself.
  void Execution(const YAML::Node& n, const std::string& what, int32_t rate_hz, bool* let,
                 int32_t* deadline) const {
    if (n["execution"]) {
      const std::string e = Str(n, "execution", what);
      if (e != "let" && e != "inline") {
        Fail(n["execution"], what + ": execution must be 'inline' or 'let', got '" + e + "'");
      }
      *let = e == "let";
    }
    const int32_t period = ShortestPeriodTicks(rate_hz);
    if (n["deadline_ticks"]) {
      if (!*let) Fail(n["deadline_ticks"], what + ": deadline_ticks needs 'execution: let'");
      const int64_t d = Int(n, "deadline_ticks", what, false, period);
      if (d < 1 || d > period) {
        Fail(n["deadline_ticks"], what + ": deadline_ticks " + std::to_string(d) + " outside [1, " +
                                      std::to_string(period) + "] (at least one tick, at most the " +
                                      std::to_string(rate_hz) + " Hz period)");
      }
      *deadline = static_cast<int32_t>(d);
    } else if (*let) {
      *deadline = period;
    }
  }

  ScheduleEndpoint Endpoint(const YAML::Node& parent, const char* key,
                            const std::string& what) const {
    const std::string s = Str(parent, key, what);
    const size_t dot = s.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == s.size() ||
        s.find('.', dot + 1) != std::string::npos) {
      Fail(parent[key], what + ": '" + key + "' must be 'instance.port', got '" + s + "'");
    }
    return {s.substr(0, dot), s.substr(dot + 1)};
  }

  // A later document of the text: a schedule that extends the one before it. It may remove
  // instances, inputs and outputs of the base (`remove:`), then adds plugins, inputs,
  // instances, connections, outputs and log records, and may rename the schedule and name a
  // world of its own; the rate groups and log policy stay the base's.
  void ParseExtension(const YAML::Node& root) {
    if (!root || !root.IsMap()) throw ConfigError(s_->At(Line(root)) + "a schedule must be a YAML map");
    CheckKeys(root,
              {"schedule", "description", "extends", "world", "drivers", "remove", "plugins",
               "instances", "connections", "unconnected", "inputs", "outputs", "defines", "log"},
              "schedule (extending " + s_->name + ")");
    s_->name = Str(root, "schedule", "schedule");
    if (root["world"]) s_->world = Str(root, "world", "schedule");  // resolved by the loader
    if (root["drivers"]) s_->drivers = Str(root, "drivers", "schedule");
    Remove(root);
    Inputs(root);
    Plugins(root);
    Instances(root, false);
    Connections(root);
    if (const YAML::Node lg = root["log"]) {
      CheckKeys(lg, {"record"}, "log (an extension adds records only)");
      Records(lg);
    }
    Outputs(root);
  }

  void Parse(const YAML::Node& root) {
    if (!root || !root.IsMap()) throw ConfigError(s_->file + ": a schedule must be a YAML map");
    // `defines:` holds YAML anchors that several instances' params share (a station's
    // position, say); the parser ignores its content.
    CheckKeys(root,
              {"schedule", "description", "world", "drivers", "groups", "inputs", "outputs",
               "instances", "connections", "unconnected", "log", "defines", "plugins"},
              "schedule");
    s_->name = Str(root, "schedule", "schedule");
    if (root["world"]) s_->world = Str(root, "world", "schedule");
    if (root["drivers"]) s_->drivers = Str(root, "drivers", "schedule");

    if (const YAML::Node g = root["groups"]) {
      if (!g.IsSequence()) Fail(g, "groups: expected a list");
      std::set<int32_t> seen;
      for (const auto& n : g) {
        const std::string what = "groups[" + std::to_string(s_->groups.size()) + "]";
        CheckKeys(n, {"rate_hz", "phase", "budget_us", "execution", "deadline_ticks"}, what);
        ScheduleGroup grp;
        grp.rate_hz = Rate(n, what);
        grp.line = Line(n);
        if (!seen.insert(grp.rate_hz).second) {
          Fail(n, what + ": rate group " + std::to_string(grp.rate_hz) + " Hz listed twice");
        }
        const int64_t phase = Int(n, "phase", what, false, DefaultPhase(grp.rate_hz));
        if (phase < 0 || phase >= kHyperperiodTicks) {
          Fail(n["phase"], what + ": phase " + std::to_string(phase) + " outside [0, 50) ticks");
        }
        grp.phase = static_cast<int32_t>(phase);
        const int64_t budget_us = Int(n, "budget_us", what, false, 1000);
        if (budget_us <= 0) Fail(n["budget_us"], what + ": budget_us must be > 0");
        grp.budget_ns = budget_us * 1000;
        Execution(n, what + " (" + std::to_string(grp.rate_hz) + " Hz)", grp.rate_hz, &grp.let,
                  &grp.deadline_ticks);
        s_->groups.push_back(grp);
      }
    } else {
      for (int32_t r : kAllowedRatesHz) s_->groups.push_back({r, DefaultPhase(r), 1'000'000, false, 0, 0});
    }

    Inputs(root);
    Plugins(root);
    Instances(root, true);
    Connections(root);
    Log(root);
    Outputs(root);
  }

 private:
  void Inputs(const YAML::Node& root) {
    const YAML::Node in = root["inputs"];
    if (!in) return;
    if (!in.IsSequence()) Fail(in, "inputs: expected a list");
    std::set<std::string> seen;
    for (const auto& i : s_->inputs) seen.insert(i.name);
    for (const auto& n : in) {
      const std::string what = "inputs[" + std::to_string(s_->inputs.size()) + "]";
      CheckKeys(n, {"name", "type", "description"}, what);
      ScheduleInput i{Str(n, "name", what), Str(n, "type", what), Line(n)};
      if (!seen.insert(i.name).second) Fail(n, what + ": input '" + i.name + "' listed twice");
      s_->inputs.push_back(i);
    }
  }

  // An extension's `remove: {instances: [...], inputs: [...], outputs: [...]}`: taken out of the
  // base before anything is added, with every connection, output and log record that names
  // them (a role that hands a base's job to another processor: issue 21's companion).
  void Remove(const YAML::Node& root) {
    const YAML::Node r = root["remove"];
    if (!r) return;
    if (!r.IsMap()) Fail(r, "remove: expected a map of instances, inputs, outputs");
    CheckKeys(r, {"instances", "inputs", "outputs"}, "remove");
    auto names = [&](const char* key) {
      std::vector<std::pair<std::string, YAML::Node>> v;
      if (const YAML::Node l = r[key]) {
        if (!l.IsSequence()) Fail(l, std::string("remove.") + key + ": expected a list of names");
        for (const auto& n : l) {
          if (!n.IsScalar() || n.Scalar().empty()) Fail(n, std::string("remove.") + key + ": each entry is a name");
          v.push_back({n.Scalar(), n});
        }
      }
      return v;
    };
    for (const auto& entry : names("instances")) {
      // Named copies: a lambda may not capture a structured binding (clang before 16).
      const std::string name = entry.first;
      const YAML::Node node = entry.second;
      auto it = std::find_if(s_->instances.begin(), s_->instances.end(),
                             [&](const ScheduleInstance& i) { return i.name == name; });
      if (it == s_->instances.end()) Fail(node, "remove.instances: no instance '" + name + "' in the base");
      for (const std::string* f : {&s_->log.rotate_on, &s_->log.keep_if}) {
        if (f->rfind(name + ".", 0) == 0) Fail(node, "remove.instances: '" + name + "' is the base's log." + (f == &s_->log.rotate_on ? "rotate_on" : "keep_if"));
      }
      // Rebuilt, not erased: erase would assign YAML::Nodes over each other, and a Node's
      // assignment writes into the node it refers to (another instance's params).
      std::vector<ScheduleInstance> kept;
      for (auto i = s_->instances.begin(); i != s_->instances.end(); ++i) {
        if (i != it) kept.push_back(*i);
      }
      s_->instances.swap(kept);
      std::erase_if(s_->connections, [&](const ScheduleConnection& c) { return c.from.instance == name || c.to.instance == name; });
      std::erase_if(s_->outputs, [&](const ScheduleOutput& o) { return o.from.instance == name; });
      std::erase_if(s_->unconnected, [&](const ScheduleUnconnected& u) { return u.port.instance == name; });
      std::erase_if(s_->log.record, [&](const ScheduleRecord& rec) { return rec.channel.rfind(name + ".", 0) == 0; });
    }
    for (const auto& entry : names("inputs")) {
      const std::string name = entry.first;
      const YAML::Node node = entry.second;
      const size_t before = s_->inputs.size();
      std::erase_if(s_->inputs, [&](const ScheduleInput& i) { return i.name == name; });
      if (s_->inputs.size() == before) Fail(node, "remove.inputs: no input '" + name + "' in the base");
      std::erase_if(s_->connections, [&](const ScheduleConnection& c) {
        return c.from.instance == kInputInstance && c.from.port == name;
      });
    }
    for (const auto& entry : names("outputs")) {
      const std::string name = entry.first;
      const YAML::Node node = entry.second;
      const size_t before = s_->outputs.size();
      std::erase_if(s_->outputs, [&](const ScheduleOutput& o) { return o.name == name; });
      if (s_->outputs.size() == before) Fail(node, "remove.outputs: no output '" + name + "' in the base");
    }
  }

  void Plugins(const YAML::Node& root) {
    const YAML::Node p = root["plugins"];
    if (!p) return;
    if (!p.IsSequence()) Fail(p, "plugins: expected a list of shared-library paths");
    for (const auto& n : p) {
      if (!n.IsScalar() || n.Scalar().empty()) Fail(n, "plugins: each entry must be a path");
      s_->plugins.push_back({n.Scalar(), Line(n)});
    }
  }

  void Instances(const YAML::Node& root, bool required) {
    const YAML::Node inst = root["instances"];
    if (!inst && !required) return;
    if (!inst || !inst.IsSequence() || inst.size() == 0) {
      Fail(inst ? inst : root, "instances: expected a non-empty list");
    }
    std::set<std::string> names;
    for (const auto& i : s_->instances) names.insert(i.name);
    for (const auto& n : inst) {
      const std::string what = "instances[" + std::to_string(s_->instances.size()) + "]";
      CheckKeys(n, {"name", "module", "rate_hz", "params", "description", "execution", "deadline_ticks"},
                what);
      ScheduleInstance i;
      i.name = Str(n, "name", what);
      i.module = Str(n, "module", what);
      i.rate_hz = Rate(n, what + " '" + i.name + "'");
      if (n["params"]) i.params = n["params"];
      i.line = Line(n);
      Execution(n, what + " '" + i.name + "'", i.rate_hz, &i.let, &i.deadline_ticks);
      if (i.name == kInputInstance || i.name.find('.') != std::string::npos) {
        Fail(n["name"], what + ": instance name '" + i.name + "' is reserved or contains '.'");
      }
      if (!names.insert(i.name).second) {
        Fail(n["name"], what + ": instance name '" + i.name + "' used twice");
      }
      bool group_found = false;
      for (const auto& g : s_->groups) group_found |= g.rate_hz == i.rate_hz;
      if (!group_found) {
        Fail(n["rate_hz"], what + " '" + i.name + "': no rate group " +
                               std::to_string(i.rate_hz) + " Hz in groups:");
      }
      s_->instances.push_back(i);
    }
  }

  void Connections(const YAML::Node& root) {
    if (const YAML::Node c = root["connections"]) {
      if (!c.IsSequence()) Fail(c, "connections: expected a list");
      for (const auto& n : c) {
        const std::string what = "connections[" + std::to_string(s_->connections.size()) + "]";
        CheckKeys(n, {"from", "to", "delay"}, what);
        ScheduleConnection conn;
        conn.from = Endpoint(n, "from", what);
        conn.to = Endpoint(n, "to", what);
        const int64_t d = Int(n, "delay", what, false, 0);
        if (d != 0 && d != 1) Fail(n["delay"], what + ": delay must be 0 or 1 tick");
        conn.delay = static_cast<int>(d);
        conn.line = Line(n);
        s_->connections.push_back(conn);
      }
    }
    if (const YAML::Node u = root["unconnected"]) {
      if (!u.IsSequence()) Fail(u, "unconnected: expected a list of instance.port inputs");
      for (size_t k = 0; k < u.size(); ++k) {
        const std::string what = "unconnected[" + std::to_string(k) + "]";
        if (!u[k].IsScalar()) Fail(u[k], what + ": expected 'instance.port'");
        YAML::Node wrap;
        wrap["port"] = u[k];
        ScheduleUnconnected e{Endpoint(wrap, "port", what), Line(u[k])};
        s_->unconnected.push_back(e);
      }
    }
  }

  void Log(const YAML::Node& root) {
    if (const YAML::Node lg = root["log"]) {
      CheckKeys(lg, {"record", "rotate_on", "rotate_every_s", "keep_if", "snapshot_every_s"}, "log");
      Records(lg);
      if (lg["rotate_on"]) {
        s_->log.rotate_on = Str(lg, "rotate_on", "log");
        s_->log.rotate_line = Line(lg["rotate_on"]);
      }
      if (lg["rotate_every_s"]) {
        const int64_t every = Int(lg, "rotate_every_s", "log", false, 0);
        if (every < 60 || every > 86400) Fail(lg["rotate_every_s"], "log: rotate_every_s must be in [60, 86400]");
        s_->log.rotate_every_ticks = every * 1000;
      }
      if (const YAML::Node k = lg["keep_if"]) {
        CheckKeys(k, {"field", "values"}, "log.keep_if");
        s_->log.keep_if = Str(k, "field", "log.keep_if");
        s_->log.keep_if_line = Line(k);
        const YAML::Node v = k["values"];
        if (!v || !v.IsSequence() || v.size() == 0) Fail(k, "log.keep_if.values: expected a non-empty list of numbers");
        for (const auto& x : v) {
          double d = 0;
          try {
            d = x.as<double>();
          } catch (const YAML::Exception&) {
            Fail(x, "log.keep_if.values: '" + (x.IsScalar() ? x.Scalar() : std::string("?")) + "' is not a number");
          }
          s_->log.keep_if_values.push_back(d);
        }
      }
      const int64_t snap = Int(lg, "snapshot_every_s", "log", false, 10);
      if (snap < 1 || snap > 3600) Fail(lg["snapshot_every_s"], "log: snapshot_every_s must be in [1, 3600]");
      s_->log.snapshot_every_ticks = snap * 1000;
    }
  }

  void Records(const YAML::Node& lg) {
    if (const YAML::Node rec = lg["record"]) {
      if (!rec.IsSequence()) Fail(rec, "log.record: expected a list");
      for (const auto& n : rec) {
        const std::string what = "log.record[" + std::to_string(s_->log.record.size()) + "]";
        CheckKeys(n, {"channel", "every_ticks"}, what);
        ScheduleRecord r{Str(n, "channel", what), Int(n, "every_ticks", what, false, 1), Line(n)};
        if (r.every_ticks < 1) Fail(n["every_ticks"], what + ": every_ticks must be >= 1");
        s_->log.record.push_back(r);
      }
    }
  }

  void Outputs(const YAML::Node& root) {
    if (const YAML::Node out = root["outputs"]) {
      if (!out.IsSequence()) Fail(out, "outputs: expected a list");
      std::set<std::string> seen;
      for (const auto& o : s_->outputs) seen.insert(o.name);
      for (const auto& n : out) {
        const std::string what = "outputs[" + std::to_string(s_->outputs.size()) + "]";
        CheckKeys(n, {"name", "from", "description"}, what);
        ScheduleOutput o{Str(n, "name", what), Endpoint(n, "from", what), Line(n)};
        if (!seen.insert(o.name).second) Fail(n, what + ": output '" + o.name + "' listed twice");
        s_->outputs.push_back(o);
      }
    }
  }

  Schedule* s_;
  int line_offset_ = 0;
};

}  // namespace

std::string Schedule::At(int line) const {
  std::string f = file;
  int local = line;
  for (const ScheduleSegment& seg : segments) {
    if (line >= seg.first_line) {
      f = seg.file;
      local = line - seg.first_line + 1;
    }
  }
  return local > 0 ? f + ":" + std::to_string(local) + ": " : f + ": ";
}

int32_t ShortestPeriodTicks(int32_t rate_hz) {
  // 60 Hz fires at 17, 17, 16 ms; the others divide 1000.
  return static_cast<int32_t>(1000 / rate_hz);
}

int32_t DefaultPhase(int32_t rate_hz) {
  switch (rate_hz) {
    case 200:
      return 1;
    case 60:
      return 3;
    case 20:
      return 4;
    default:
      return 0;
  }
}

Schedule ParseSchedule(const std::string& text, const std::string& file) {
  return ParseSchedule(text, file, {});
}

Schedule ParseSchedule(const std::string& text, const std::string& file,
                       const std::vector<ScheduleSegment>& segments) {
  Schedule s;
  s.file = file;
  s.text = text;
  s.segments = segments;
  // The documents, split at "---" lines by hand: yaml-cpp 0.7's LoadAll loops forever on some
  // malformed input (found by tests/fuzz), its Load does not.
  struct Doc {
    std::string text;
    int first_line;  // of `text` in the whole
  };
  std::vector<Doc> docs{{"", 1}};
  int line_no = 0;
  for (size_t at = 0; at < text.size();) {
    const size_t nl = text.find('\n', at);
    const size_t end = nl == std::string::npos ? text.size() : nl + 1;
    std::string line = text.substr(at, end - at);
    ++line_no;
    const bool marker = line.rfind("---", 0) == 0 && (line.size() == 3 || line[3] == '\n' || line[3] == ' ' ||
                                                     line[3] == '\r' || line[3] == '\t');
    if (marker) {
      line.replace(0, 3, "   ");
      if (!docs.back().text.empty()) docs.push_back({"", line_no});
      else docs.back().first_line = line_no;
    }
    docs.back().text += line;
    at = end;
  }
  Parser p(&s);
  int parsed = 0;
  for (const Doc& d : docs) {
    const int offset = d.first_line - 1;
    YAML::Node root;
    try {
      root = YAML::Load(d.text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(s.At(e.mark.line + 1 + offset) + "YAML syntax: " + e.msg);
    }
    if (!root || root.IsNull()) continue;  // a document of comments only (or a leading "---")
    p.set_line_offset(offset);
    try {
      if (parsed++ == 0) p.Parse(root);
      else p.ParseExtension(root);
    } catch (const YAML::Exception& e) {
      // A value of a kind the checks did not foresee (found by tests/fuzz): still file and line.
      throw ConfigError(s.At(e.mark.line + 1 + offset) + e.msg);
    }
  }
  if (parsed == 0) throw ConfigError(file + ": a schedule must be a YAML map");
  return s;
}

std::string ResolvePluginPath(const std::string& name, const std::string& schedule_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::path(name).is_absolute()) return name;
  if (name.find('/') != std::string::npos) {
    return fs::absolute(fs::path(schedule_dir) / name, ec).lexically_normal().string();
  }
  for (const std::string& dir : PluginSearchDirs()) {
    const fs::path c = fs::path(dir) / name;
    if (fs::exists(c, ec)) return fs::absolute(c, ec).lexically_normal().string();
  }
  const fs::path beside = fs::path(schedule_dir) / name;
  if (fs::exists(beside, ec)) return fs::absolute(beside, ec).lexically_normal().string();
  return name;  // LoadPlugin's error names it and where it was looked for
}

namespace {

Schedule LoadScheduleFileAt(const std::string& path, int depth) {
  namespace fs = std::filesystem;
  std::ifstream f(ResolveDataFile(path), std::ios::binary);
  if (!f) throw ConfigError(path + ": cannot open schedule file" + DataSearchNote());
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string own = ss.str();
  const fs::path dir = fs::path(path).parent_path();

  // `extends: base.yaml` (relative to this file): the base's text first, then this file's.
  std::string base_path;
  bool own_world = false;    // an extension that names a world of its own
  bool own_drivers = false;  // or a driver graph of its own
  try {
    const YAML::Node root = YAML::Load(own);
    own_world = root && root.IsMap() && root["world"];
    own_drivers = root && root.IsMap() && root["drivers"];
    if (root && root.IsMap() && root["extends"]) {
      if (!root["extends"].IsScalar() || root["extends"].Scalar().empty()) {
        throw ConfigError(path + ":" + std::to_string(root["extends"].Mark().line + 1) +
                          ": extends: expected the path of the schedule this one extends");
      }
      // Beside this file, else among Roost's data ("schedules/roost_stack.yaml" from anywhere).
      const std::string e = root["extends"].Scalar();
      base_path = (dir / e).lexically_normal().string();
      std::error_code ec;
      if (!fs::exists(ResolveDataFile(base_path), ec)) base_path = e;
    }
  } catch (const YAML::Exception&) {
    // Reported with its line by ParseSchedule below.
  }
  Schedule s;
  if (base_path.empty()) {
    s = ParseSchedule(own, path);
    if (!s.world.empty()) s.world = (dir / s.world).lexically_normal().string();
    if (!s.drivers.empty()) s.drivers = (dir / s.drivers).lexically_normal().string();
  } else {
    if (depth >= 8) throw ConfigError(path + ": extends: more than 8 levels (a cycle?)");
    const Schedule base = LoadScheduleFileAt(base_path, depth + 1);
    std::vector<ScheduleSegment> segs = base.segments;
    if (segs.empty()) segs.push_back({1, base.file});
    std::string text = base.text;
    if (!text.empty() && text.back() != '\n') text += '\n';
    const int base_lines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    text += "---\n" + own;
    segs.push_back({base_lines + 2, path});
    s = ParseSchedule(text, path, segs);
    // The base's world resolved against the base's own directory; an extension's against its.
    s.world = own_world ? (dir / s.world).lexically_normal().string() : base.world;
    s.drivers = own_drivers ? (dir / s.drivers).lexically_normal().string() : base.drivers;
  }
  for (SchedulePlugin& p : s.plugins) {
    std::string owner = path;
    for (const ScheduleSegment& seg : s.segments) {
      if (p.line >= seg.first_line) owner = seg.file;
    }
    p.path = ResolvePluginPath(p.path, fs::path(ResolveDataFile(owner)).parent_path().string());
  }
  return s;
}

}  // namespace

Schedule LoadScheduleFile(const std::string& path) { return LoadScheduleFileAt(path, 0); }

void SetParam(Schedule* s, const std::string& inst, const std::string& dotted, const YAML::Node& value,
              const std::string& where) {
  for (auto& i : s->instances) {
    if (i.name != inst) continue;
    if (!i.params || !i.params.IsMap()) i.params = YAML::Node(YAML::NodeType::Map);
    std::vector<std::string> keys;
    std::string path = dotted;
    for (size_t p; (p = path.find('.')) != std::string::npos; path = path.substr(p + 1)) {
      keys.push_back(path.substr(0, p));
    }
    keys.push_back(path);
    std::vector<YAML::Node> chain{i.params};
    for (size_t k = 0; k + 1 < keys.size(); ++k) {
      if (!chain.back()[keys[k]]) chain.back()[keys[k]] = YAML::Node(YAML::NodeType::Map);
      chain.push_back(chain.back()[keys[k]]);
    }
    chain.back()[keys.back()] = value;
    return;
  }
  throw ConfigError("no instance '" + inst + "' in " + where);
}

void ApplySet(Schedule* s, const std::string& set, const std::string& where) {
  const size_t eq = set.find('=');
  const size_t dot = set.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq) {
    throw ConfigError("--set '" + set + "': expected instance.param=value");
  }
  YAML::Node value;
  try {
    value = YAML::Load(set.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set '" + set + "': value is not valid YAML: " + e.msg);
  }
  try {
    SetParam(s, set.substr(0, dot), set.substr(dot + 1, eq - dot - 1), value, where);
  } catch (const ConfigError& e) {
    throw ConfigError("--set '" + set + "': " + e.what());
  }
}

}  // namespace roost
