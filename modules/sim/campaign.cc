#include "modules/sim/campaign.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "modules/math/core/dmath.h"
#include "modules/sim/core/random.h"
#include "modules/sim/faults.h"
#include "runtime/config_error.h"
#include "runtime/data_path.h"
#include "runtime/yaml_check.h"

namespace roost::sim {
namespace {

// The campaign's value shapes (ranges, vectors, name lists) on top of the shared checks.
struct Ctx : YamlChecker {
  using YamlChecker::YamlChecker;
  static bool IsInteger(const YAML::Node& n) {
    const std::string& s = n.Scalar();
    if (s.empty()) return false;
    for (size_t i = 0; i < s.size(); ++i) {
      if (!(std::isdigit(static_cast<unsigned char>(s[i])) || (i == 0 && (s[i] == '-' || s[i] == '+')))) return false;
    }
    return true;
  }
  // A constant or [lo, hi]; `integer` says whether both ends are written as whole numbers (the
  // caller decides whether that makes the draw a whole number).
  CampaignRange Range(const YAML::Node& n, const std::string& key, double min, double max) const {
    CampaignRange r;
    if (n.IsScalar()) {
      r.lo = r.hi = Number(n, key);
      r.integer = IsInteger(n);
    } else if (n.IsSequence() && n.size() == 2 && n[0].IsScalar() && n[1].IsScalar()) {
      r.lo = Number(n[0], key);
      r.hi = Number(n[1], key);
      r.integer = IsInteger(n[0]) && IsInteger(n[1]);
      if (r.hi < r.lo) Fail(n, key, "range [lo, hi] with hi < lo");
    } else {
      Fail(n, key, "expected a number or a range [lo, hi]");
    }
    if (r.lo < min || r.hi > max) {
      std::ostringstream os;
      os << "outside [" << min << ", " << max << "]";
      Fail(n, key, os.str());
    }
    return r;
  }
  Eigen::Vector3d Vec(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) Fail(n, key, "expected [x, y, z]");
    return {Number(n[0], key), Number(n[1], key), Number(n[2], key)};
  }
  std::vector<std::string> Texts(const YAML::Node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (n.IsScalar()) {
      out.push_back(n.Scalar());
    } else if (n.IsSequence() && n.size() > 0) {
      for (size_t i = 0; i < n.size(); ++i) out.push_back(Text(n[i], key + "[" + std::to_string(i) + "]"));
    } else {
      Fail(n, key, "expected a name or a non-empty list of names");
    }
    return out;
  }
};

double Draw(Rng& rng, const CampaignRange& r) {
  if (r.integer) {
    const int64_t lo = std::llround(r.lo), hi = std::llround(r.hi);
    return static_cast<double>(lo + static_cast<int64_t>(rng.NextU64() % static_cast<uint64_t>(hi - lo + 1)));
  }
  const double u = rng.Uniform();  // always drawn, so a constant does not shift later draws
  return r.lo == r.hi ? r.lo : r.lo + (r.hi - r.lo) * u;
}

CampaignFaultSpec ParseFault(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsMap() || !n["type"]) c.Fail(n, key, "expected a map with a type");
  CampaignFaultSpec f;
  f.line = n.Mark().line + 1;
  f.type = c.Text(n["type"], key + ".type");
  const auto types = FaultTypes();
  bool known = false;
  std::string names;
  for (const auto& t : types) {
    known |= t == f.type;
    names += (names.empty() ? "" : ", ") + t;
  }
  if (!known) c.Fail(n["type"], key + ".type", "unknown fault type '" + f.type + "' (known: " + names + ")");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) c.Fail(kv.first, key, "a key must be text");
    const std::string k = kv.first.Scalar();
    const std::string kk = key + "." + k;
    const YAML::Node v = kv.second;
    if (k == "type") continue;
    if (k == "probability") {
      f.probability = c.Range(v, kk, 0, 1).lo;
      if (!v.IsScalar()) c.Fail(v, kk, "expected a number in [0, 1]");
    } else if (k == "phase") {
      for (const std::string& p : c.Texts(v, kk)) {
        int32_t idx = -1;
        const auto& pn = PhaseNames();
        for (size_t i = 0; i < pn.size(); ++i) {
          if (pn[i] == p) idx = static_cast<int32_t>(i);
        }
        if (idx < 0) c.Fail(v, kk, "unknown phase '" + p + "'");
        f.phases.push_back(idx);
      }
    } else if (k == "sortie") {
      f.sortie = c.Range(v, kk, 0, 1e6);
      if (!f.sortie.integer) c.Fail(v, kk, "expected whole numbers");
    } else if (k == "start_s") {
      f.start_s = c.Range(v, kk, 0, 1e7);
      f.start_s.integer = false;
    } else if (k == "duration_s") {
      f.duration_s = c.Range(v, kk, 0.001, 1e9);
      f.duration_s.integer = false;
      f.forever = false;
    } else if (v.IsSequence() && v.size() == 2 && v[0].IsSequence()) {
      f.vectors.push_back({k, {c.Vec(v[0], kk), c.Vec(v[1], kk)}});
    } else if (v.IsSequence() && v.size() == 3) {
      const Eigen::Vector3d x = c.Vec(v, kk);
      f.vectors.push_back({k, {x, x}});
    } else {
      CampaignRange r = c.Range(v, kk, -1e9, 1e9);
      // Indices are drawn as whole numbers, every other value uniformly on the real range.
      r.integer = r.integer && k == "motor";
      f.scalars.push_back({k, r});
    }
  }
  if (!f.phases.empty() && !n["sortie"]) f.sortie = {1, 1, true};
  if (f.phases.empty() && n["sortie"]) c.Fail(n["sortie"], key + ".sortie", "needs a phase");
  return f;
}

}  // namespace

std::string ExactNumber(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

CampaignSpec ParseCampaign(const std::string& text, const std::string& file) {
  const Ctx c(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(file + ":1: a campaign is a YAML map (campaign:, runs:, faults:, ...)");
  try {
    c.Keys(root, {"campaign", "description", "runs", "seed_base", "mission", "missions", "sorties", "hours", "wind",
                  "faults", "set", "world_set", "airframes", "calibrate", "calibration_cache"},
           "");
    CampaignSpec s;
    s.file = file;
    if (root["campaign"]) s.name = c.Text(root["campaign"], "campaign");
    if (root["description"]) s.description = c.Text(root["description"], "description");
    if (root["runs"]) {
      const CampaignRange r = c.Range(root["runs"], "runs", 1, 1e7);
      if (!r.integer || !root["runs"].IsScalar()) c.Fail(root["runs"], "runs", "expected a whole number");
      s.runs = static_cast<int32_t>(r.lo);
    }
    if (root["seed_base"]) {
      const CampaignRange r = c.Range(root["seed_base"], "seed_base", 0, 9e15);
      if (!r.integer || !root["seed_base"].IsScalar()) c.Fail(root["seed_base"], "seed_base", "expected a whole number");
      s.seed_base = static_cast<uint64_t>(r.lo);
    }
    if (root["mission"] && root["missions"]) c.Fail(root["missions"], "missions", "give mission or missions, not both");
    if (root["mission"]) s.missions = {c.Text(root["mission"], "mission")};
    if (root["missions"]) s.missions = c.Texts(root["missions"], "missions");
    if (root["sorties"]) {
      const CampaignRange r = c.Range(root["sorties"], "sorties", 1, 10000);
      if (!r.integer || !root["sorties"].IsScalar()) c.Fail(root["sorties"], "sorties", "expected a whole number");
      s.sorties = static_cast<int32_t>(r.lo);
    }
    if (root["airframes"]) {
      const CampaignRange r = c.Range(root["airframes"], "airframes", 0, 100000);
      if (!r.integer || !root["airframes"].IsScalar()) c.Fail(root["airframes"], "airframes", "expected a whole number");
      s.airframes = static_cast<int32_t>(r.lo);
    }
    if (const YAML::Node n = root["calibrate"]) {
      try {
        s.calibrate = n.as<bool>();
      } catch (const YAML::Exception&) {
        c.Fail(n, "calibrate", "expected true or false");
      }
      if (s.calibrate && s.airframes == 0) c.Fail(n, "calibrate", "needs airframes: K (the nominal airframe is the stack's)");
    }
    if (root["calibration_cache"]) s.calibration_cache = c.Text(root["calibration_cache"], "calibration_cache");
    if (root["hours"]) {
      s.hours = c.Range(root["hours"], "hours", 0.01, 1000).lo;
      if (!root["hours"].IsScalar()) c.Fail(root["hours"], "hours", "expected a number");
    }
    if (const YAML::Node w = root["wind"]) {
      // (ranges here are real-valued even when written as whole numbers)
      if (!w.IsMap()) c.Fail(w, "wind", "expected a map (mean_mps, gust_mps, direction_deg)");
      c.Keys(w, {"mean_mps", "gust_mps", "direction_deg"}, "wind");
      if (w["mean_mps"]) s.wind_mean_mps = c.Range(w["mean_mps"], "wind.mean_mps", 0, 30);
      if (w["gust_mps"]) s.gust_mps = c.Range(w["gust_mps"], "wind.gust_mps", 0, 20);
      if (w["direction_deg"]) s.wind_direction_deg = c.Range(w["direction_deg"], "wind.direction_deg", -360, 720);
      s.wind_mean_mps.integer = s.gust_mps.integer = s.wind_direction_deg.integer = false;
    }
    for (const char* k : {"set", "world_set"}) {
      if (const YAML::Node n = root[k]) {
        auto& out = std::string(k) == "set" ? s.stack_sets : s.world_sets;
        for (const std::string& x : c.Texts(n, k)) {
          if (x.find('=') == std::string::npos) c.Fail(n, k, "expected instance.param=value, got '" + x + "'");
          out.push_back(x);
        }
      }
    }
    if (const YAML::Node fs = root["faults"]) {
      if (!fs.IsSequence()) c.Fail(fs, "faults", "expected a list");
      for (size_t i = 0; i < fs.size(); ++i) {
        const std::string key = "faults[" + std::to_string(i) + "]";
        s.faults.push_back(ParseFault(c, fs[i], key));
        // Both corners of the ranges must make a scenario the world accepts.
        for (int corner = 0; corner < 2; ++corner) {
          const CampaignFaultSpec& f = s.faults.back();
          RunDraw d;
          DrawnFault x;
          x.type = f.type;
          x.phase = f.phases.empty() ? -1 : f.phases[0];
          x.sortie = static_cast<int32_t>(corner ? f.sortie.hi : f.sortie.lo);
          x.start_s = corner ? f.start_s.hi : f.start_s.lo;
          x.duration_s = f.forever ? -1 : (corner ? f.duration_s.hi : f.duration_s.lo);
          for (const auto& [k, r] : f.scalars) x.scalars.push_back({k, corner ? r.hi : r.lo});
          for (const auto& [k, r] : f.vectors) x.vectors.push_back({k, corner ? r.second : r.first});
          d.faults.push_back(x);
          try {
            ParseScenario(ScenarioYaml(s, d), "(draw)");
          } catch (const ConfigError& e) {
            // "(draw):3: faults[0].factor: value ..." → this file's line and key.
            std::string m = e.what();
            const size_t at = m.find("faults[0]");
            m = at == std::string::npos ? m : m.substr(at + 9);
            if (!m.empty() && m[0] == '.') m = m.substr(1);
            throw ConfigError(file + ":" + std::to_string(f.line) + ": " + key + (m.empty() || m[0] == ':' ? "" : ".") +
                              m + (corner ? " (at the range's upper end)" : " (at the range's lower end)"));
          }
        }
      }
    }
    return s;
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

CampaignSpec LoadCampaign(const std::string& path) {
  std::ifstream f(ResolveDataFile(path));
  if (!f) throw ConfigError(path + ": cannot open campaign file" + DataSearchNote());
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseCampaign(ss.str(), path);
}

RunDraw DrawRun(const CampaignSpec& spec, int32_t index) {
  // One stream per run, apart from the world's own (which the run seed feeds).
  Rng rng(MixSeed(spec.seed_base, 0xca4a16'0000'0000ULL + static_cast<uint64_t>(index)));
  RunDraw d;
  d.index = index;
  d.seed = spec.seed_base + static_cast<uint64_t>(index);
  if (spec.airframes > 0) {
    // Run i flies airframe i mod K: K vehicles, each flying runs/K of the campaign. Apart from the
    // run's stream, so adding airframes leaves every other draw as it was; never 0; fits an int64.
    const uint64_t k = static_cast<uint64_t>(index % spec.airframes);
    d.airframe_seed = (MixSeed(spec.seed_base, 0xa1f4a3e0'0000'0000ULL + k) >> 1) | 1ULL;
  }
  const uint64_t m = rng.NextU64() % spec.missions.size();
  d.mission = spec.missions[m];
  const double speed = Draw(rng, spec.wind_mean_mps);
  const double dir = Draw(rng, spec.wind_direction_deg) * M_PI / 180.0;
  d.wind_W_mps = {speed * dmath::Cos(dir), speed * dmath::Sin(dir), 0.0};
  d.gust_sigma_mps = Draw(rng, spec.gust_mps);
  for (size_t i = 0; i < spec.faults.size(); ++i) {
    const CampaignFaultSpec& f = spec.faults[i];
    // Every draw is made whether the fault happens or not, so changing one fault's probability
    // leaves the other faults' values of a run as they were (paired comparisons).
    const bool happens = rng.Uniform() < f.probability;
    DrawnFault x;
    x.type = f.type;
    x.spec = static_cast<int32_t>(i);
    const uint64_t ph = rng.NextU64();
    x.phase = f.phases.empty() ? -1 : f.phases[ph % f.phases.size()];
    x.sortie = static_cast<int32_t>(Draw(rng, f.sortie));
    x.start_s = Draw(rng, f.start_s);
    const double dur = Draw(rng, f.duration_s);
    x.duration_s = f.forever ? -1 : dur;
    for (const auto& [k, r] : f.scalars) x.scalars.push_back({k, Draw(rng, r)});
    for (const auto& [k, r] : f.vectors) {
      Eigen::Vector3d v;
      for (int a = 0; a < 3; ++a) v[a] = Draw(rng, {r.first[a], r.second[a], false});
      x.vectors.push_back({k, v});
    }
    if (happens) d.faults.push_back(std::move(x));
  }
  return d;
}

std::string ScenarioYaml(const CampaignSpec& spec, const RunDraw& d) {
  std::string y = "# Drawn by roost campaign from " + spec.file + ", run " + std::to_string(d.index) + ".\n";
  y += "scenario: " + (spec.name.empty() ? std::string("campaign") : spec.name) + "-" + std::to_string(d.index) + "\n";
  y += "faults:";
  if (d.faults.empty()) y += " []";
  y += "\n";
  for (const DrawnFault& f : d.faults) {
    y += "  - {type: " + f.type;
    if (f.phase >= 0) y += ", phase: " + PhaseNames()[f.phase] + ", sortie: " + std::to_string(f.sortie);
    y += ", start_s: " + ExactNumber(f.start_s);
    if (f.duration_s >= 0) y += ", duration_s: " + ExactNumber(f.duration_s);
    for (const auto& [k, v] : f.scalars) y += ", " + k + ": " + ExactNumber(v);
    for (const auto& [k, v] : f.vectors) {
      y += ", " + k + ": [" + ExactNumber(v.x()) + ", " + ExactNumber(v.y()) + ", " + ExactNumber(v.z()) + "]";
    }
    y += "}\n";
  }
  return y;
}

std::string FaultsJson(const RunDraw& d) {
  std::string j = "[";
  for (size_t i = 0; i < d.faults.size(); ++i) {
    const DrawnFault& f = d.faults[i];
    j += std::string(i ? ", " : "") + "{\"type\": \"" + f.type + "\", \"phase\": \"" +
         (f.phase >= 0 ? PhaseNames()[f.phase] : std::string("absolute")) + "\", \"sortie\": " + std::to_string(f.sortie) +
         ", \"start_s\": " + ExactNumber(f.start_s) + ", \"duration_s\": " + (f.duration_s >= 0 ? ExactNumber(f.duration_s) : "null");
    for (const auto& [k, v] : f.scalars) j += ", \"" + k + "\": " + ExactNumber(v);
    for (const auto& [k, v] : f.vectors) {
      j += ", \"" + k + "\": [" + ExactNumber(v.x()) + ", " + ExactNumber(v.y()) + ", " + ExactNumber(v.z()) + "]";
    }
    j += "}";
  }
  return j + "]";
}

}  // namespace roost::sim
