#include "modules/sim/faults.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "modules/autonomy/core/master.h"
#include "runtime/config_error.h"
#include "runtime/data_path.h"
#include "runtime/params.h"
#include "runtime/yaml_check.h"

namespace roost::sim {
namespace {

// The parameter struct of each fault type: timing plus the type's own values.
#define ROOST_FAULT_TIMING(v, s) \
  v(1, "type", s.type); \
  v(2, "start_s", s.start_s, {.unit = "s", .min = 0, .max = 1e7, .doc = "required; after the phase began if phase is set"}); \
  v(3, "duration_s", s.duration_s, {.unit = "s", .min = 0.001, .max = 1e9, .doc = "default: forever"}); \
  v(20, "phase", s.phase, {.doc = "pad | takeoff | mission | return | approach | descent | emergency; empty: absolute time"}); \
  v(21, "sortie", s.sortie, {.min = 0, .max = 1000000, .doc = "with phase: the sortie (1-based; 0 the pad before the first)"})

struct FaultTiming {
  std::string type;
  double start_s = -1, duration_s = 1e9;
  std::string phase;
  int32_t sortie = 1;
};

struct PlainFault : FaultTiming {
  static constexpr std::string_view kTypeName = "roost.sim.fault.Plain";
  template <class S, class V>
  static void Fields(S& s, V&& v) { ROOST_FAULT_TIMING(v, s); }
};
struct VectorFault : FaultTiming {
  Eigen::Vector3d vec = Eigen::Vector3d::Zero();
  static constexpr std::string_view kTypeName = "roost.sim.fault.Vector";
};
struct GpsJump : VectorFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "offset_m", s.vec, {.unit = "m", .min = -1000, .max = 1000, .doc = "ENU"});
  }
};
struct WindGust : VectorFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "velocity_mps", s.vec, {.unit = "m/s", .min = -30, .max = 30, .doc = "ENU"});
  }
};
struct MagDisturbance : VectorFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "field_ut", s.vec, {.unit = "uT", .min = -500, .max = 500, .doc = "ENU"});
  }
};
struct ImuSpike : VectorFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "accel_mps2", s.vec, {.unit = "m/s^2", .min = -1000, .max = 1000});
  }
};
struct ScalarFault : FaultTiming {
  double value = 0;
  int32_t motor = 0;
  static constexpr std::string_view kTypeName = "roost.sim.fault.Scalar";
};
struct GpsDegraded : ScalarFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "sigma_scale", s.value, {.min = 1, .max = 100});
  }
};
struct TagOcclusion : ScalarFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "fraction", s.value, {.min = 0, .max = 1, .doc = "1: full occlusion"});
  }
};
struct BatterySag : ScalarFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "extra_resistance_ohm", s.value, {.unit = "ohm", .min = 0, .max = 1});
  }
};
struct MotorEfficiency : ScalarFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "motor", s.motor, {.min = 0, .max = 3});
    v(5, "factor", s.value, {.min = 0, .max = 1, .doc = "thrust factor; 0: motor failure"});
  }
};
struct MotorFailure : ScalarFault {
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    ROOST_FAULT_TIMING(v, s);
    v(4, "motor", s.motor, {.min = 0, .max = 3});
  }
};

template <class F>
ScheduledFault Load(const YAML::Node& n, const std::string& file, const std::string& prefix) {
  F f{};
  params_detail::LoadStruct(n, &f, {file, prefix}, "");
  if (f.start_s < 0) {
    throw ConfigError(params_detail::Where({file, prefix}, n, "start_s") + ": required");
  }
  ScheduledFault s;
  s.type = f.type;
  if (!f.phase.empty()) {
    const auto& names = PhaseNames();
    for (size_t k = 0; k < names.size(); ++k) {
      if (names[k] == f.phase) s.phase = static_cast<int32_t>(k);
    }
    if (s.phase < 0) {
      std::string known;
      for (const auto& nm : names) known += (known.empty() ? "" : ", ") + nm;
      throw ConfigError(params_detail::Where({file, prefix}, n, "phase") + ": unknown phase '" + f.phase +
                        "' (known: " + known + ")");
    }
    s.sortie = f.sortie;
  } else if (n["sortie"]) {
    throw ConfigError(params_detail::Where({file, prefix}, n, "sortie") + ": needs a phase");
  }
  s.start_ns = static_cast<int64_t>(std::llround(f.start_s * 1e9));
  s.end_ns = f.duration_s >= 1e9 ? std::numeric_limits<int64_t>::max()
                                 : s.start_ns + static_cast<int64_t>(std::llround(f.duration_s * 1e9));
  if constexpr (std::is_base_of_v<VectorFault, F>) s.vector = f.vec;
  if constexpr (std::is_base_of_v<ScalarFault, F>) {
    s.value = f.value;
    s.index = f.motor;
  }
  s.line = n.Mark().line + 1;
  return s;
}

using Loader = ScheduledFault (*)(const YAML::Node&, const std::string&, const std::string&);
struct FaultType {
  std::string name;
  FaultKind kind;
  Loader load;
};
const std::vector<FaultType>& Loaders() {
  static const std::vector<FaultType> k = {
      {"gps_outage", FaultKind::kGpsOutage, &Load<PlainFault>},
      {"gps_jump", FaultKind::kGpsJump, &Load<GpsJump>},
      {"gps_degraded", FaultKind::kGpsDegraded, &Load<GpsDegraded>},
      {"mag_disturbance", FaultKind::kMag, &Load<MagDisturbance>},
      {"tag_occlusion", FaultKind::kTags, &Load<TagOcclusion>},
      {"wind_gust", FaultKind::kGust, &Load<WindGust>},
      {"battery_sag", FaultKind::kSag, &Load<BatterySag>},
      {"cell_failure", FaultKind::kCell, &Load<PlainFault>},
      {"charger_no_current", FaultKind::kCharger, &Load<PlainFault>},
      {"motor_efficiency", FaultKind::kMotorEff, &Load<MotorEfficiency>},
      {"motor_failure", FaultKind::kMotorFail, &Load<MotorFailure>},
      {"imu_spike", FaultKind::kSpike, &Load<ImuSpike>},
      {"imu_nan", FaultKind::kNan, &Load<PlainFault>}};
  return k;
}

}  // namespace

const std::vector<std::string>& PhaseNames() {
  static const std::vector<std::string> k = {"pad", "takeoff", "mission", "return", "approach", "descent",
                                             "emergency"};
  return k;
}

SortiePhase ClassifyPhase(int32_t master_state, double horizontal_m, double height_m, const PhaseParams& p) {
  using autonomy::MasterState;  // the stack's status sink carries it as its integer
  switch (static_cast<MasterState>(master_state)) {
    case MasterState::kTakeoff: return SortiePhase::kTakeoff;
    case MasterState::kMission:
    case MasterState::kHold: return SortiePhase::kMission;
    case MasterState::kLanding:
    case MasterState::kLandingPause:
    case MasterState::kLandingFinal:
      if (horizontal_m > p.approach_radius_m) return SortiePhase::kReturn;
      return height_m > p.descent_below_m ? SortiePhase::kApproach : SortiePhase::kDescent;
    case MasterState::kEmergency: return SortiePhase::kEmergency;
    default: return SortiePhase::kPad;
  }
}

const std::vector<std::string>& CommandNames() {
  static const std::vector<std::string> k = {"none", "force_takeoff", "force_land", "return_to_home",
                                             "emergency_land", "end_mission", "", "kill"};  // 6: missions come from the base
  return k;
}

std::vector<std::string> FaultTypes() {
  std::vector<std::string> t;
  for (const FaultType& f : Loaders()) t.push_back(f.name);
  return t;
}

namespace {
Scenario ParseScenarioChecked(const std::string& text, const std::string& file) {
  const YamlChecker c(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(file + ": a scenario must be a YAML map");
  c.Keys(root, {"scenario", "description", "faults", "commands"}, "");
  Scenario s;
  s.file = file;
  if (root["scenario"]) s.name = c.Text(root["scenario"], "scenario");
  if (const YAML::Node cmds = root["commands"]) {
    if (!cmds.IsSequence()) {
      throw ConfigError(file + ":" + std::to_string(cmds.Mark().line + 1) + ": commands: expected a list");
    }
    for (size_t i = 0; i < cmds.size(); ++i) {
      const YAML::Node n = cmds[i];
      const std::string where = file + ":" + std::to_string(n.Mark().line + 1) + ": commands[" + std::to_string(i) + "]";
      if (!n.IsMap() || !n["at_s"] || !n["command"] || n.size() != 2) {
        throw ConfigError(where + ": expected {at_s: seconds, command: name}");
      }
      ScheduledCommand c;
      double at_s = -1;
      try {
        at_s = n["at_s"].as<double>();
      } catch (const YAML::Exception&) {
      }
      if (!(at_s >= 0 && at_s < 1e7)) throw ConfigError(where + ".at_s: '" + n["at_s"].Scalar() + "' is not a time in [0, 1e7) s");
      c.at_ns = static_cast<int64_t>(std::llround(at_s * 1e9));
      const std::string name = n["command"].IsScalar() ? n["command"].Scalar() : "";
      const auto& names = CommandNames();
      c.command = -1;
      for (size_t k = 1; k < names.size(); ++k) {
        if (!names[k].empty() && names[k] == name) c.command = static_cast<int32_t>(k);
      }
      if (c.command < 0) {
        std::string known;
        for (size_t k = 1; k < names.size(); ++k) {
          if (!names[k].empty()) known += (known.empty() ? "" : ", ") + names[k];
        }
        throw ConfigError(where + ".command: unknown command '" + name + "' (known: " + known + ")");
      }
      c.line = n.Mark().line + 1;
      s.commands.push_back(c);
    }
    std::stable_sort(s.commands.begin(), s.commands.end(),
                     [](const ScheduledCommand& a, const ScheduledCommand& b) { return a.at_ns < b.at_ns; });
  }
  const YAML::Node faults = root["faults"];
  if (faults && !faults.IsSequence()) {
    throw ConfigError(file + ":" + std::to_string(faults.Mark().line + 1) + ": faults: expected a list");
  }
  if (!faults) return s;
  for (size_t i = 0; i < faults.size(); ++i) {
    const YAML::Node n = faults[i];
    const std::string prefix = "faults[" + std::to_string(i) + "]";
    if (!n.IsMap() || !n["type"]) {
      throw ConfigError(file + ":" + std::to_string(n.Mark().line + 1) + ": " + prefix +
                        ": expected a map with a type");
    }
    const std::string type = c.Text(n["type"], prefix + ".type");
    const FaultType* ft = nullptr;
    for (const FaultType& f : Loaders()) {
      if (f.name == type) ft = &f;
    }
    if (!ft) {
      std::string known;
      for (const auto& t : FaultTypes()) known += (known.empty() ? "" : ", ") + t;
      throw ConfigError(file + ":" + std::to_string(n["type"].Mark().line + 1) + ": " + prefix +
                        ".type: unknown fault type '" + type + "' (known: " + known + ")");
    }
    if (static_cast<int>(s.faults.size()) >= kMaxScenarioFaults) {
      throw ConfigError(file + ":" + std::to_string(n.Mark().line + 1) + ": " + prefix + ": more than " +
                        std::to_string(kMaxScenarioFaults) + " faults");
    }
    s.faults.push_back(ft->load(n, file, prefix));
    s.faults.back().kind = ft->kind;
  }
  return s;
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& file) {
  try {
    return ParseScenarioChecked(text, file);
  } catch (const YAML::Exception& e) {
    // A value of a kind the checks did not foresee: still an error naming the file and line.
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Scenario LoadScenario(const std::string& path) {
  std::ifstream f(ResolveDataFile(path));
  if (!f) throw ConfigError(path + ": cannot open scenario file" + DataSearchNote());
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseScenario(ss.str(), path);
}

void UpdateTriggers(const Scenario& s, int64_t t_ns, SortiePhase phase, int32_t sortie, FaultTriggers* trig) {
  trig->phase = static_cast<int32_t>(phase);
  trig->sortie = sortie;
  for (size_t i = 0; i < s.faults.size(); ++i) {
    const ScheduledFault& f = s.faults[i];
    if (f.phase >= 0 && trig->phase_t_ns[i] < 0 && f.phase == static_cast<int32_t>(phase) && f.sortie == sortie) {
      trig->phase_t_ns[i] = t_ns;
    }
  }
}

void EvaluateFaults(const Scenario& s, int64_t t_ns, FaultTriggers* trig, FaultState* o) {
  *o = FaultState{};
  o->t_ns = t_ns;
  o->phase = trig->phase;
  o->sortie = trig->sortie;
  for (size_t i = 0; i < s.faults.size(); ++i) {
    const ScheduledFault& f = s.faults[i];
    int64_t t_rel = t_ns;
    if (f.phase >= 0) {
      if (trig->phase_t_ns[i] < 0) continue;
      t_rel = t_ns - trig->phase_t_ns[i];
    }
    if (t_rel < f.start_ns || t_rel >= f.end_ns) continue;
    o->active_mask |= uint64_t{1} << i;
    switch (f.kind) {
      case FaultKind::kGpsOutage: o->gps_outage = true; break;
      case FaultKind::kGpsJump: o->gps_offset_m += f.vector; break;
      case FaultKind::kGpsDegraded: o->gps_sigma_scale = std::max(o->gps_sigma_scale, f.value); break;
      case FaultKind::kMag: o->mag_disturbance_t += f.vector * 1e-6; break;
      case FaultKind::kTags: o->tag_occlusion = std::max(o->tag_occlusion, f.value); break;
      case FaultKind::kGust: o->wind_gust_mps += f.vector; break;
      case FaultKind::kSag: o->battery_extra_r_ohm += f.value; break;
      case FaultKind::kCell: o->cell_failure = true; break;
      case FaultKind::kCharger: o->charger_no_current = true; break;
      case FaultKind::kMotorEff: o->motor_efficiency[f.index] *= f.value; break;
      case FaultKind::kMotorFail: o->motor_efficiency[f.index] = 0.0; break;
      case FaultKind::kSpike: o->imu_spike_mps2 += f.vector; break;
      case FaultKind::kNan: o->imu_nan = true; break;
      case FaultKind::kNone: break;
    }
  }
  trig->fired_mask |= o->active_mask;
  o->fired_mask = trig->fired_mask;
}

}  // namespace roost::sim
