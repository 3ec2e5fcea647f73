// roost campaign FILE | merge | compare: Monte Carlo fault campaigns (docs/CAMPAIGNS.md).
//
// Each run i of a campaign file is `roost sim --campaign FILE --run i` in a process of its own
// (so a crash of one run is an outcome, not the end of the campaign), at most --jobs at a time.
// Outcomes are one JSON line per run, written in run order and free of anything that depends on
// how the campaign was run (timings go to timings.jsonl): a local run, the shards of a Slurm
// array or a Kubernetes Indexed Job merged, all give the same bytes.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "apps/roost/campaign.h"
#include "apps/roost/commands.h"
#include "modules/sim/campaign.h"
#include "modules/sim/faults.h"
#include "runtime/config_error.h"
#include "runtime/wall_clock.h"

extern char** environ;

namespace roost::app {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) return "";
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string RunDirName(int32_t i) {
  char b[32];
  std::snprintf(b, sizeof b, "runs/%05d", i);
  return b;
}

std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') {
      q += "\\n";
      continue;
    }
    q += c;
  }
  return q + "\"";
}

struct Shard {
  int32_t index = 0, count = 1;
};

Shard ParseShard(const std::string& text, int32_t shards) {
  Shard s;
  if (!text.empty()) {
    int k = -1, n = -1;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &tail) != 2 || n < 1 || k < 0 || k >= n) {
      throw ConfigError("--shard: expected K/N with 0 <= K < N, got '" + text + "'");
    }
    s.index = k;
    s.count = n;
    return s;
  }
  if (shards > 0) {
    // The index as the schedulers set it: Slurm array tasks, Kubernetes Indexed Jobs.
    const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
    const char* name = "SLURM_ARRAY_TASK_ID";
    if (!env) {
      env = std::getenv("JOB_COMPLETION_INDEX");
      name = "JOB_COMPLETION_INDEX";
    }
    if (!env) throw ConfigError("--shards: neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set");
    char* end = nullptr;
    const long k = std::strtol(env, &end, 10);
    if (end == env || *end != 0 || k < 0 || k >= shards) {
      throw ConfigError(std::string("--shards ") + std::to_string(shards) + ": " + name + "='" + env +
                        "' is not an index in [0, " + std::to_string(shards) + ")");
    }
    s.index = static_cast<int32_t>(k);
    s.count = shards;
  }
  return s;
}

std::string Duration(double s) {
  char b[32];
  if (s >= 3600) {
    std::snprintf(b, sizeof b, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(std::fmod(s, 3600) / 60));
  } else {
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(std::fmod(s, 60)));
  }
  return b;
}

// Wilson score interval for k of n at 95 %.
void Wilson(int64_t k, int64_t n, double* lo, double* hi) {
  if (n == 0) {
    *lo = 0;
    *hi = 1;
    return;
  }
  const double z = 1.959963984540054, p = static_cast<double>(k) / static_cast<double>(n), nn = static_cast<double>(n);
  const double den = 1 + z * z / nn, centre = p + z * z / (2 * nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn));
  *lo = std::max(0.0, (centre - half) / den);
  *hi = std::min(1.0, (centre + half) / den);
}

}  // namespace

// ---- JSON fields of our own files (summary.json, outcome lines) ------------------------------

std::string JsonRaw(const std::string& text, const std::string& key) {
  // The key of the outermost object only: records nested in arrays have keys of the same names
  // (faults_fired's "sortie" beside the sortie table).
  size_t at = std::string::npos;
  int depth = 0;
  for (size_t i = 0; i < text.size() && at == std::string::npos; ++i) {
    const char c = text[i];
    if (c == '{' || c == '[') ++depth;
    if (c == '}' || c == ']') --depth;
    if (c != '"') continue;
    size_t end = i + 1;
    for (; end < text.size() && text[end] != '"'; ++end) {
      if (text[end] == '\\') ++end;
    }
    size_t colon = end + 1;
    while (colon < text.size() && text[colon] == ' ') ++colon;
    if (depth == 1 && colon < text.size() && text[colon] == ':' && text.compare(i + 1, end - i - 1, key) == 0) {
      at = colon + 1;
    }
    i = end;
  }
  if (at == std::string::npos) return "";
  while (at < text.size() && text[at] == ' ') ++at;
  if (at >= text.size()) return "";
  size_t end = at;
  if (text[at] == '"') {
    for (end = at + 1; end < text.size() && text[end] != '"'; ++end) {
      if (text[end] == '\\') ++end;
    }
    return text.substr(at, end + 1 - at);
  }
  if (text[at] == '[' || text[at] == '{') {
    int d = 0;
    bool in_str = false;
    for (end = at; end < text.size(); ++end) {
      const char c = text[end];
      if (in_str) {
        if (c == '\\') ++end;
        else if (c == '"') in_str = false;
        continue;
      }
      if (c == '"') in_str = true;
      if (c == '[' || c == '{') ++d;
      if (c == ']' || c == '}') {
        if (--d == 0) break;
      }
    }
    return text.substr(at, end + 1 - at);
  }
  while (end < text.size() && text[end] != ',' && text[end] != '}' && text[end] != '\n') ++end;
  return text.substr(at, end - at);
}

std::string JsonText(const std::string& text, const std::string& key) {
  const std::string r = JsonRaw(text, key);
  return r.size() >= 2 && r[0] == '"' ? r.substr(1, r.size() - 2) : r;
}

double JsonNumber(const std::string& text, const std::string& key, double fallback) {
  const std::string r = JsonRaw(text, key);
  if (r.empty() || r == "null") return fallback;
  char* end = nullptr;
  const double v = std::strtod(r.c_str(), &end);
  return end == r.c_str() ? fallback : v;
}

// ---- classification ----------------------------------------------------------------------------

RunOutcome ClassifyRun(const sim::CampaignSpec& spec, const sim::RunDraw& d, const std::string& summary_json,
                       int exit_status) {
  RunOutcome o;
  o.run = d.index;
  o.seed = d.seed;
  const std::string& j = summary_json;
  if (exit_status != 0 && exit_status != 4) {
    o.cls = OutcomeClass::kFailure;
    o.reason = exit_status >= 128 ? "process error: killed by signal " + std::to_string(exit_status - 128)
                                  : "process error: exit status " + std::to_string(exit_status);
    if (j.empty()) return o;
  }
  if (j.empty() || JsonRaw(j, "digest").empty()) {
    o.cls = OutcomeClass::kFailure;
    if (o.reason.empty()) o.reason = "process error: no summary.json";
    return o;
  }
  o.digest = JsonText(j, "digest");
  o.final_state = JsonText(j, "final_state");
  o.sorties = static_cast<int32_t>(JsonNumber(j, "sorties", 0));
  o.off_pad = static_cast<int32_t>(JsonNumber(j, "landed_off_pad", 0));
  o.emergency = static_cast<int32_t>(JsonNumber(j, "emergency_landings", 0));
  o.fallbacks = static_cast<int32_t>(JsonNumber(j, "gps_fallbacks", 0));
  o.max_distance_m = JsonNumber(j, "max_distance_m", 0);
  o.fired = JsonRaw(j, "faults_fired");
  if (o.fired.empty()) o.fired = "[]";
  // Touch-downs, with where they came down.
  const std::string table = JsonRaw(j, "sortie");
  o.touchdowns = "[";
  for (size_t at = table.find('{'); at != std::string::npos; at = table.find('{', at + 1)) {
    const size_t end = table.find('}', at);
    const std::string rec = table.substr(at, end - at + 1);
    char b[160];
    std::snprintf(b, sizeof b, "%s{\"x_m\": %s, \"y_m\": %s, \"on_pad\": %s, \"vision\": %s}",
                  o.touchdowns.size() > 1 ? ", " : "", JsonRaw(rec, "touchdown_x_m").c_str(),
                  JsonRaw(rec, "touchdown_y_m").c_str(), JsonRaw(rec, "on_pad").c_str(), JsonRaw(rec, "vision").c_str());
    o.touchdowns += b;
  }
  o.touchdowns += "]";
  const bool crashed = JsonRaw(j, "crashed") == "true";
  const double motors_after = JsonNumber(j, "motors_after_crash_s", 0);
  const double fence = JsonNumber(j, "fence_radius_m", 60);
  const int64_t lost = static_cast<int64_t>(JsonNumber(j, "data_lost", 0));
  bool motor_lost = false;
  // faults_fired lists scenario indices, which are the draw's order.
  for (size_t k = 0; k < d.faults.size(); ++k) {
    motor_lost |= d.faults[k].type == "motor_failure" &&
                  o.fired.find("\"index\": " + std::to_string(k) + ",") != std::string::npos;
  }
  std::vector<std::string> fail, degraded;
  if (!o.reason.empty()) fail.push_back(o.reason);
  if (motors_after > 1.0) fail.push_back("motors running after the crash");
  if (crashed && !motor_lost) fail.push_back("crash or tip-over");
  if (o.max_distance_m > fence + 10.0) fail.push_back("fly-away past the geofence");
  if (lost > 0) fail.push_back("mission data lost (" + std::to_string(lost) + ")");
  if (o.emergency) degraded.push_back("emergency landing");
  if (o.off_pad) degraded.push_back("landed off the pad");
  if (o.fallbacks) degraded.push_back("landed without the pad in view");
  if (o.final_state == "alert") degraded.push_back("alert: " + JsonText(j, "alert_reason"));
  if (o.final_state != "done" && o.final_state != "alert") degraded.push_back("stopped in " + o.final_state);
  if (o.sorties < spec.sorties && o.final_state == "done") degraded.push_back("fewer sorties than planned");
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
    return s;
  };
  if (!fail.empty()) {
    o.cls = OutcomeClass::kFailure;
    o.reason = join(fail);
  } else if (crashed && motor_lost) {
    o.cls = OutcomeClass::kUnsurvivable;
    o.reason = "motor lost; motors off after the crash";
  } else if (!degraded.empty()) {
    o.cls = OutcomeClass::kDegraded;
    o.reason = join(degraded);
  } else {
    o.cls = OutcomeClass::kNominal;
  }
  return o;
}

const char* OutcomeClassName(OutcomeClass c) {
  switch (c) {
    case OutcomeClass::kNominal: return "nominal";
    case OutcomeClass::kDegraded: return "degraded";
    case OutcomeClass::kFailure: return "failure";
    case OutcomeClass::kUnsurvivable: return "unsurvivable";
  }
  return "?";
}

std::string RunCommand(const std::string& campaign_file, int32_t index, uint64_t seed_base) {
  return "roost sim --campaign " + campaign_file + " --run " + std::to_string(index) + " --seed-base " +
         std::to_string(seed_base);
}

std::string OutcomeLine(const sim::CampaignSpec& spec, const sim::RunDraw& d, const RunOutcome& o) {
  char wind[160];
  std::snprintf(wind, sizeof wind, "[%.3f, %.3f, 0]", d.wind_W_mps.x(), d.wind_W_mps.y());
  std::string l = "{\"run\": " + std::to_string(o.run) + ", \"seed\": " + std::to_string(o.seed) +
                  ", \"command\": " + Quote(RunCommand(spec.file, o.run, spec.seed_base)) + ", \"class\": \"" +
                  OutcomeClassName(o.cls) + "\", \"reason\": " + Quote(o.reason) + ", \"wind_mps\": " + wind +
                  ", \"gust_sigma_mps\": " + sim::ExactNumber(std::round(d.gust_sigma_mps * 1000) / 1000) +
                  ", \"faults\": " + sim::FaultsJson(d) + ", \"fired\": " + (o.fired.empty() ? "[]" : o.fired) +
                  ", \"sorties\": " + std::to_string(o.sorties) + ", \"off_pad\": " + std::to_string(o.off_pad) +
                  ", \"emergency\": " + std::to_string(o.emergency) + ", \"final_state\": \"" + o.final_state +
                  "\", \"max_distance_m\": " + sim::ExactNumber(std::round(o.max_distance_m * 1000) / 1000) +
                  ", \"touchdowns\": " + (o.touchdowns.empty() ? "[]" : o.touchdowns) +
                  (d.airframe_seed ? ", \"airframe_seed\": " + std::to_string(d.airframe_seed) : std::string()) +
                  ", \"digest\": \"" + o.digest + "\"}";
  return l;
}

// ---- the summary (roost campaign and roost report) -------------------------------------------

std::string CampaignSummary(const std::vector<std::string>& lines) {
  std::map<std::string, int64_t> cls;
  int64_t runs = 0, sorties = 0, on_pad = 0, approach_descent = 0;
  struct Row {
    int64_t fired = 0, nominal = 0, degraded = 0, failure = 0, unsurvivable = 0;
  };
  std::map<std::string, Row> by_type, by_phase;
  std::vector<std::string> failures;
  for (const std::string& l : lines) {
    ++runs;
    const std::string c = JsonText(l, "class");
    ++cls[c];
    sorties += static_cast<int64_t>(JsonNumber(l, "sorties", 0));
    const std::string td = JsonRaw(l, "touchdowns");
    for (size_t at = td.find("\"on_pad\": true"); at != std::string::npos; at = td.find("\"on_pad\": true", at + 1)) ++on_pad;
    if (c == "failure") failures.push_back("  run " + JsonRaw(l, "run") + ": " + JsonText(l, "reason") + "  (" +
                                           JsonText(l, "command") + ")");
    // Fired faults: their type from the drawn list by index, their phase as the world saw it.
    const std::string drawn = JsonRaw(l, "faults"), fired = JsonRaw(l, "fired");
    std::vector<std::string> types;
    for (size_t at = drawn.find("\"type\": \""); at != std::string::npos; at = drawn.find("\"type\": \"", at + 1)) {
      const size_t s = at + 9;
      types.push_back(drawn.substr(s, drawn.find('"', s) - s));
    }
    std::set<std::string> seen_types, seen_phases;
    bool late = false;
    for (size_t at = fired.find('{'); at != std::string::npos; at = fired.find('{', at + 1)) {
      const std::string rec = fired.substr(at, fired.find('}', at) - at + 1);
      const int idx = static_cast<int>(JsonNumber(rec, "index", -1));
      const std::string ph = JsonText(rec, "phase");
      if (idx >= 0 && idx < static_cast<int>(types.size())) seen_types.insert(types[idx]);
      seen_phases.insert(ph);
      late |= ph == "approach" || ph == "descent";
    }
    approach_descent += late;
    if (seen_types.empty()) seen_types.insert("(none)");
    auto add = [&](Row& r) {
      ++r.fired;
      if (c == "nominal") ++r.nominal;
      if (c == "degraded") ++r.degraded;
      if (c == "failure") ++r.failure;
      if (c == "unsurvivable") ++r.unsurvivable;
    };
    for (const auto& t : seen_types) add(by_type[t]);
    for (const auto& p : seen_phases) add(by_phase[p]);
  }
  std::string s;
  char b[512];
  double lo, hi;
  Wilson(cls["failure"], runs, &lo, &hi);
  std::snprintf(b, sizeof b,
                "runs %" PRId64 ": nominal %" PRId64 ", degraded but safe %" PRId64 ", failure %" PRId64
                " (%.2f %%, 95 %% CI %.2f-%.2f %%), unsurvivable (motor lost) %" PRId64 "\n",
                runs, cls["nominal"], cls["degraded"], cls["failure"],
                runs ? 100.0 * static_cast<double>(cls["failure"]) / static_cast<double>(runs) : 0.0, 100 * lo, 100 * hi,
                cls["unsurvivable"]);
  s += b;
  std::snprintf(b, sizeof b, "sorties %" PRId64 ", on the pad %" PRId64 " (%.1f %%); runs with a fault in approach or descent %" PRId64 " (%.1f %%)\n",
                sorties, on_pad, sorties ? 100.0 * static_cast<double>(on_pad) / static_cast<double>(sorties) : 0.0,
                approach_descent, runs ? 100.0 * static_cast<double>(approach_descent) / static_cast<double>(runs) : 0.0);
  s += b;
  auto table = [&](const char* title, const std::map<std::string, Row>& rows) {
    std::snprintf(b, sizeof b, "%-22s %6s %8s %9s %8s %12s\n", title, "runs", "nominal", "degraded", "failure", "unsurvivable");
    s += b;
    for (const auto& [k, r] : rows) {
      std::snprintf(b, sizeof b, "%-22s %6" PRId64 " %8" PRId64 " %9" PRId64 " %8" PRId64 " %12" PRId64 "\n", k.c_str(),
                    r.fired, r.nominal, r.degraded, r.failure, r.unsurvivable);
      s += b;
    }
  };
  table("fault fired (type)", by_type);
  table("fault fired (phase)", by_phase);
  if (!failures.empty()) {
    s += "failures:\n";
    for (const auto& f : failures) s += f + "\n";
  }
  return s;
}

std::vector<std::string> ReadOutcomeLines(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError(path + ": cannot open outcomes file");
  std::vector<std::string> lines;
  std::string l;
  int n = 0;
  while (std::getline(f, l)) {
    ++n;
    if (l.empty()) continue;
    if (l.front() != '{' || l.back() != '}' || JsonRaw(l, "run").empty() || JsonRaw(l, "class").empty()) {
      throw ConfigError(path + ":" + std::to_string(n) + ": not an outcome line");
    }
    lines.push_back(l);
  }
  return lines;
}

namespace {

struct Child {
  pid_t pid = -1;
  int32_t run = 0;
  int64_t start_ns = 0;
};

struct CampaignOptions {
  std::string file, out, shard;
  int32_t shards = 0, jobs = 0, runs = 0;
  int64_t seed_base = -1;
  std::string keep_logs = "failed";
  std::string binary;
};

void RunCampaign(const CampaignOptions& opt) {
  sim::CampaignSpec spec = sim::LoadCampaign(opt.file);
  if (opt.runs > 0) spec.runs = opt.runs;
  if (opt.seed_base >= 0) spec.seed_base = static_cast<uint64_t>(opt.seed_base);
  if (opt.keep_logs != "failed" && opt.keep_logs != "all" && opt.keep_logs != "none") {
    throw ConfigError("--keep-logs: expected failed, all or none, got '" + opt.keep_logs + "'");
  }
  const Shard shard = ParseShard(opt.shard, opt.shards);
  const std::string out = opt.out.empty() ? "out/campaigns/" + (spec.name.empty() ? std::string("campaign") : spec.name)
                                          : opt.out;
  fs::create_directories(out + "/runs");
  std::vector<int32_t> todo;
  for (int32_t i = 0; i < spec.runs; ++i) {
    if (i % shard.count == shard.index) todo.push_back(i);
  }
  const int jobs = opt.jobs > 0 ? opt.jobs : std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  std::string binary = opt.binary;
  if (binary.empty()) binary = fs::read_symlink("/proc/self/exe").string();
  std::fprintf(stderr, "roost campaign: %s, %zu of %d runs (shard %d/%d), %d jobs, out %s\n", opt.file.c_str(),
               todo.size(), spec.runs, shard.index, shard.count, jobs, out.c_str());
  if (spec.calibrate) {
    // Calibrate-then-fly: each airframe this shard flies is calibrated once, before the runs.
    std::set<uint64_t> airframes;
    for (const int32_t i : todo) airframes.insert(sim::DrawRun(spec, i).airframe_seed);
    int n = 0;
    for (const uint64_t a : airframes) {
      const int64_t ta = WallClockNs();
      const auto files = AirframeCalibration(spec.calibration_cache, a);
      std::fprintf(stderr, "airframe %d of %zu (seed %" PRIu64 "): %s, %s, %s, %s (%.0f s)\n", ++n, airframes.size(),
                   a, files.calibration.c_str(), files.camera.c_str(), files.camera_mount.c_str(), files.bundle.c_str(),
                   static_cast<double>(WallClockNs() - ta) * 1e-9);
    }
  }
  std::map<int32_t, std::string> lines;  // by run: written in run order
  std::map<int32_t, std::string> timing;
  std::map<std::string, int64_t> counts;
  std::vector<Child> running;
  size_t next = 0, done = 0;
  const int64_t t0 = WallClockNs();
  double busy_s = 0;
  auto progress = [&] {
    const double el = static_cast<double>(WallClockNs() - t0) * 1e-9;
    const double eta = done ? el / static_cast<double>(done) * static_cast<double>(todo.size() - done) : 0;
    const int width = 30;
    const int fill = todo.empty() ? width : static_cast<int>(width * done / todo.size());
    std::fprintf(stderr, "\r[%s%s] %zu/%zu runs  nominal %" PRId64 "  degraded %" PRId64 "  failure %" PRId64
                 "  unsurvivable %" PRId64 "  %s elapsed, ETA %s ",
                 std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(), done, todo.size(),
                 counts["nominal"], counts["degraded"], counts["failure"], counts["unsurvivable"], Duration(el).c_str(),
                 done ? Duration(eta).c_str() : "?");
    std::fflush(stderr);
  };
  progress();
  while (done < todo.size()) {
    while (static_cast<int>(running.size()) < jobs && next < todo.size()) {
      const int32_t i = todo[next++];
      const std::string dir = out + "/" + RunDirName(i);
      fs::remove_all(dir);
      fs::create_directories(dir);
      const std::string idx = std::to_string(i);
      // Exactly the outcome line's command, plus where to put the run.
      std::vector<std::string> args = {binary, "sim", "--campaign", opt.file, "--run", idx, "--seed-base",
                                       std::to_string(spec.seed_base), "--out", dir, "--quiet"};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      const std::string log = dir + "/stdout.txt";
      posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, 1, 2);
      pid_t pid = -1;
      const int rc = posix_spawn(&pid, binary.c_str(), &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (rc != 0) throw ConfigError(binary + ": cannot start a run: " + std::strerror(rc));
      running.push_back({pid, i, WallClockNs()});
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw ConfigError(std::string("waitpid: ") + std::strerror(errno));
    }
    auto it = std::find_if(running.begin(), running.end(), [pid](const Child& c) { return c.pid == pid; });
    if (it == running.end()) continue;
    const Child c = *it;
    running.erase(it);
    const int exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    const std::string dir = out + "/" + RunDirName(c.run);
    const std::string summary = ReadFile(dir + "/summary.json");
    const sim::RunDraw d = sim::DrawRun(spec, c.run);
    const RunOutcome o = ClassifyRun(spec, d, summary, exit_status);
    lines[c.run] = OutcomeLine(spec, d, o);
    ++counts[OutcomeClassName(o.cls)];
    const double wall = static_cast<double>(WallClockNs() - c.start_ns) * 1e-9;
    busy_s += wall;
    char tb[200];
    std::snprintf(tb, sizeof tb, "{\"run\": %d, \"wall_s\": %.3f, \"simulated_s\": %.3f, \"exit\": %d}", c.run, wall,
                  JsonNumber(summary, "simulated_s", 0), exit_status);
    timing[c.run] = tb;
    // Logs: kept for failures (and unsurvivable runs, which must show the motors off), dropped
    // for the rest unless asked.
    const bool keep = opt.keep_logs == "all" ||
                      (opt.keep_logs == "failed" && (o.cls == OutcomeClass::kFailure || o.cls == OutcomeClass::kUnsurvivable));
    if (!keep) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".mcap" || ext == ".sqlite" || e.path().filename() == "runs.idx") fs::remove(e.path(), ec);
      }
    }
    ++done;
    progress();
  }
  std::fputc('\n', stderr);
  std::string all, times;
  std::vector<std::string> ordered;
  for (const auto& [i, l] : lines) {
    all += l + "\n";
    ordered.push_back(l);
  }
  for (const auto& [i, t] : timing) times += t + "\n";
  WriteTextFile(out + "/outcomes.jsonl", all);
  WriteTextFile(out + "/timings.jsonl", times);
  const double wall = static_cast<double>(WallClockNs() - t0) * 1e-9;
  std::string summary = "campaign " + spec.name + " (" + opt.file + "), shard " + std::to_string(shard.index) + "/" +
                        std::to_string(shard.count) + "\n" + CampaignSummary(ordered);
  char b[256];
  std::snprintf(b, sizeof b, "wall %.1f s with %d jobs; %.1f runs per core-hour (%.1f core-s per run)\n", wall, jobs,
                busy_s > 0 ? static_cast<double>(todo.size()) / (busy_s / 3600.0) : 0.0,
                todo.empty() ? 0.0 : busy_s / static_cast<double>(todo.size()));
  summary += b;
  WriteTextFile(out + "/summary.txt", summary);
  std::fputs(summary.c_str(), stdout);
  std::printf("outcomes: %s/outcomes.jsonl (timings: %s/timings.jsonl)\n", out.c_str(), out.c_str());
  if (counts["failure"] > 0) SetExitCode(1);
}

void MergeCampaign(const std::string& out, const std::vector<std::string>& inputs, int32_t expect_runs) {
  std::map<int64_t, std::string> by_run;
  for (const std::string& in : inputs) {
    const std::string path = fs::is_directory(in) ? in + "/outcomes.jsonl" : in;
    for (const std::string& l : ReadOutcomeLines(path)) {
      const int64_t run = static_cast<int64_t>(JsonNumber(l, "run", -1));
      auto [it, fresh] = by_run.emplace(run, l);
      if (!fresh && it->second != l) {
        throw ConfigError(path + ": run " + std::to_string(run) + " appears twice with different outcomes");
      }
    }
  }
  if (expect_runs > 0) {
    std::string missing;
    int n = 0;
    for (int32_t i = 0; i < expect_runs; ++i) {
      if (!by_run.count(i) && n++ < 10) missing += " " + std::to_string(i);
    }
    if (n) throw ConfigError("merge: " + std::to_string(n) + " of " + std::to_string(expect_runs) + " runs missing:" + missing);
  }
  std::string all;
  std::vector<std::string> ordered;
  for (const auto& [r, l] : by_run) {
    all += l + "\n";
    ordered.push_back(l);
  }
  fs::create_directories(out);
  WriteTextFile(out + "/outcomes.jsonl", all);
  std::printf("merged %zu runs from %zu shard(s) into %s/outcomes.jsonl\n%s", by_run.size(), inputs.size(), out.c_str(),
              CampaignSummary(ordered).c_str());
}

void CompareCampaigns(const std::string& a_path, const std::string& b_path) {
  auto load = [](const std::string& p) {
    std::map<int64_t, std::string> m;
    for (const std::string& l : ReadOutcomeLines(fs::is_directory(p) ? p + "/outcomes.jsonl" : p)) {
      m[static_cast<int64_t>(JsonNumber(l, "run", -1))] = l;
    }
    return m;
  };
  const auto a = load(a_path), b = load(b_path);
  int64_t n = 0, fa = 0, fb = 0, da = 0, db = 0, only_a = 0, only_b = 0, unpaired = 0, same = 0;
  std::vector<std::string> changed;
  for (const auto& [run, la] : a) {
    auto it = b.find(run);
    if (it == b.end()) {
      ++unpaired;
      continue;
    }
    const std::string& lb = it->second;
    if (JsonRaw(la, "seed") != JsonRaw(lb, "seed") || JsonRaw(la, "faults") != JsonRaw(lb, "faults")) {
      ++unpaired;  // not the same draw: a different campaign file or seed base
      continue;
    }
    ++n;
    const bool xa = JsonText(la, "class") == "failure", xb = JsonText(lb, "class") == "failure";
    fa += xa;
    fb += xb;
    da += JsonText(la, "class") == "degraded";
    db += JsonText(lb, "class") == "degraded";
    only_a += xa && !xb;
    only_b += xb && !xa;
    same += JsonText(la, "digest") == JsonText(lb, "digest");
    if (JsonText(la, "class") != JsonText(lb, "class") && changed.size() < 20) {
      changed.push_back("  run " + std::to_string(run) + ": " + JsonText(la, "class") + " -> " + JsonText(lb, "class") +
                        " (" + JsonText(lb, "reason") + ")");
    }
  }
  double la_lo, la_hi, lb_lo, lb_hi;
  Wilson(fa, n, &la_lo, &la_hi);
  Wilson(fb, n, &lb_lo, &lb_hi);
  std::printf("paired runs %" PRId64 " (unpaired %" PRId64 "); identical digests %" PRId64 "\n", n, unpaired, same);
  std::printf("failure rate A %.2f %% (95 %% CI %.2f-%.2f), B %.2f %% (95 %% CI %.2f-%.2f)\n",
              n ? 100.0 * fa / n : 0.0, 100 * la_lo, 100 * la_hi, n ? 100.0 * fb / n : 0.0, 100 * lb_lo, 100 * lb_hi);
  std::printf("degraded A %" PRId64 ", B %" PRId64 "\n", da, db);
  // McNemar's exact test on the discordant pairs: under "no change", failures fixed and failures
  // introduced are equally likely.
  const int64_t m = only_a + only_b;
  double p = 1.0;
  if (m > 0) {
    const int64_t k = std::min(only_a, only_b);
    double tail = 0, term = std::pow(0.5, static_cast<double>(m));
    for (int64_t i = 0; i <= k; ++i) {
      tail += term;
      term *= static_cast<double>(m - i) / static_cast<double>(i + 1);
    }
    p = std::min(1.0, 2 * tail);
  }
  std::printf("failures only in A (fixed by B) %" PRId64 ", only in B (introduced) %" PRId64 "; McNemar exact p = %.4g\n",
              only_a, only_b, p);
  for (const auto& c : changed) std::puts(c.c_str());
}

}  // namespace

void AddCampaignCommand(CLI::App& app) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand("campaign", "Monte Carlo fault campaigns: roost campaign FILE | merge | compare "
                                                 "(docs/CAMPAIGNS.md)");
  cmd->add_option("file", o->file, "campaign file (YAML), e.g. config/campaigns/default.yaml");
  cmd->add_option("--out", o->out, "campaign directory (default out/campaigns/<name>)");
  cmd->add_option("--jobs", o->jobs, "runs at a time, one process each (default: the number of cores)")->check(CLI::Range(1, 1024));
  cmd->add_option("--shard", o->shard, "run only the runs i with i mod N = K (K/N)");
  cmd->add_option("--shards", o->shards, "N shards, this one's index from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--runs", o->runs, "override the file's run count")->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed-base", o->seed_base, "override the file's seed base")->check(CLI::Range(int64_t{0}, int64_t{9'000'000'000'000'000}));
  cmd->add_option("--keep-logs", o->keep_logs, "failed (default), all or none")->capture_default_str();
  cmd->add_option("--roost", o->binary, "roost binary for the runs (default: this one)");
  auto mo = std::make_shared<std::string>();
  auto mi = std::make_shared<std::vector<std::string>>();
  auto mn = std::make_shared<int32_t>(0);
  CLI::App* merge = cmd->add_subcommand("merge", "Join shard outcomes into one outcomes.jsonl (bytes equal to a local run)");
  merge->add_option("--out", *mo, "merged campaign directory")->required();
  merge->add_option("--runs", *mn, "expected run count: refuse a merge with runs missing");
  merge->add_option("shards", *mi, "shard directories or outcomes.jsonl files")->required();
  merge->callback([mo, mi, mn] { MergeCampaign(*mo, *mi, *mn); });
  auto ca = std::make_shared<std::string>(), cb = std::make_shared<std::string>();
  CLI::App* cmp = cmd->add_subcommand("compare", "Two campaigns on paired seeds (before/after a change): failure rates "
                                                 "with confidence intervals, McNemar's test");
  cmp->add_option("a", *ca, "campaign directory or outcomes.jsonl (before)")->required();
  cmp->add_option("b", *cb, "campaign directory or outcomes.jsonl (after)")->required();
  cmp->callback([ca, cb] { CompareCampaigns(*ca, *cb); });
  cmd->callback([o, cmd] {
    if (cmd->get_subcommands().empty()) {
      if (o->file.empty()) throw ConfigError("roost campaign: a campaign file is needed (e.g. config/campaigns/default.yaml)");
      RunCampaign(*o);
    }
  });
}

}  // namespace roost::app
