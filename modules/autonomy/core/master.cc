#include "modules/autonomy/core/master.h"

#include <cmath>

#include "modules/autonomy/core/autopilots.h"

namespace roost::autonomy {
namespace {

using S = MasterState;
using E = MasterEvent;

constexpr const char* kStateNames[kMasterStates] = {
    "boot", "charging", "takeoff", "mission", "hold", "landing", "landing_pause", "landing_final",
    "emergency", "paused", "alert", "done"};

constexpr const char* kEventNames[static_cast<int>(E::kCount)] = {
    "crash_detected", "cmd_emergency_land", "battery_critical", "estimator_failed", "policy_failure", "emergency_done",
    "takeoff_failed", "takeoff_aborted", "takeoff_deferred", "landing_failed", "landing_done", "cmd_mission_end",
    "cmd_force_land", "battery_low", "policy_land", "geofence", "cmd_return_to_home", "battery_return",
    "mission_done", "mission_failed", "policy_hold", "policy_clear", "takeoff_done", "campaign_complete",
    "cmd_force_takeoff", "charge_reached", "booted"};

// The emergency triggers apply to every airborne state but the landings already under way:
// a critical battery on final approach to the pad is better spent finishing it.
#define ROOST_EMERGENCY_FROM(st)                                                              \
  {st, E::kCrashDetected, S::kAlert}, {st, E::kCmdEmergencyLand, S::kEmergency}, {st, E::kBatteryCritical, S::kEmergency},        \
      {st, E::kEstimatorFailed, S::kEmergency}, {st, E::kPolicyFailure, S::kEmergency}
#define ROOST_RETURN_FROM(st)                                                                 \
  {st, E::kCmdMissionEnd, S::kLandingFinal}, {st, E::kCmdForceLand, S::kLandingPause},        \
      {st, E::kBatteryLow, S::kLanding}, {st, E::kPolicyLand, S::kLanding},                   \
      {st, E::kGeofence, S::kLanding}, {st, E::kCmdReturnToHome, S::kLanding}

}  // namespace

const MasterTransition kMasterTable[] = {
    {S::kBoot, E::kBooted, S::kCharging},
    {S::kCharging, E::kCmdMissionEnd, S::kDone},
    {S::kCharging, E::kCmdForceLand, S::kPaused},
    {S::kCharging, E::kCampaignComplete, S::kDone},
    {S::kCharging, E::kCmdForceTakeoff, S::kTakeoff},
    {S::kCharging, E::kChargeReached, S::kTakeoff},
    ROOST_EMERGENCY_FROM(S::kTakeoff),
    {S::kTakeoff, E::kTakeoffFailed, S::kAlert},
    {S::kTakeoff, E::kTakeoffDeferred, S::kCharging},
    {S::kTakeoff, E::kTakeoffAborted, S::kLanding},
    ROOST_RETURN_FROM(S::kTakeoff),
    {S::kTakeoff, E::kTakeoffDone, S::kMission},
    ROOST_EMERGENCY_FROM(S::kMission),
    ROOST_RETURN_FROM(S::kMission),
    {S::kMission, E::kBatteryReturn, S::kLanding},
    {S::kMission, E::kMissionDone, S::kLanding},
    {S::kMission, E::kMissionFailed, S::kLanding},
    {S::kMission, E::kPolicyHold, S::kHold},
    ROOST_EMERGENCY_FROM(S::kHold),
    ROOST_RETURN_FROM(S::kHold),
    {S::kHold, E::kBatteryReturn, S::kLanding},
    {S::kHold, E::kMissionFailed, S::kLanding},
    {S::kHold, E::kPolicyClear, S::kMission},
    {S::kLanding, E::kCrashDetected, S::kAlert},
    {S::kLanding, E::kCmdEmergencyLand, S::kEmergency},
    {S::kLanding, E::kEstimatorFailed, S::kEmergency},
    {S::kLanding, E::kPolicyFailure, S::kEmergency},
    {S::kLanding, E::kLandingFailed, S::kAlert},
    {S::kLanding, E::kLandingDone, S::kCharging},
    {S::kLanding, E::kCmdMissionEnd, S::kLandingFinal},
    {S::kLanding, E::kCmdForceLand, S::kLandingPause},
    {S::kLandingPause, E::kCrashDetected, S::kAlert},
    {S::kLandingPause, E::kCmdEmergencyLand, S::kEmergency},
    {S::kLandingPause, E::kEstimatorFailed, S::kEmergency},
    {S::kLandingPause, E::kPolicyFailure, S::kEmergency},
    {S::kLandingPause, E::kLandingFailed, S::kAlert},
    {S::kLandingPause, E::kLandingDone, S::kPaused},
    {S::kLandingPause, E::kCmdMissionEnd, S::kLandingFinal},
    {S::kLandingFinal, E::kCrashDetected, S::kAlert},
    {S::kLandingFinal, E::kCmdEmergencyLand, S::kEmergency},
    {S::kLandingFinal, E::kEstimatorFailed, S::kEmergency},
    {S::kLandingFinal, E::kPolicyFailure, S::kEmergency},
    {S::kLandingFinal, E::kLandingFailed, S::kAlert},
    {S::kLandingFinal, E::kLandingDone, S::kDone},
    {S::kEmergency, E::kCrashDetected, S::kAlert},
    {S::kEmergency, E::kEmergencyDone, S::kAlert},
    {S::kPaused, E::kCmdForceTakeoff, S::kTakeoff},
    {S::kPaused, E::kCmdMissionEnd, S::kDone},
    {S::kAlert, E::kCmdForceTakeoff, S::kTakeoff},
    {S::kAlert, E::kCmdMissionEnd, S::kDone},
};
const int32_t kMasterTableSize = sizeof(kMasterTable) / sizeof(kMasterTable[0]);

#undef ROOST_EMERGENCY_FROM
#undef ROOST_RETURN_FROM

const char* MasterStateName(MasterState s) {
  const int i = static_cast<int>(s);
  return i >= 0 && i < kMasterStates ? kStateNames[i] : "?";
}
const char* MasterEventName(MasterEvent e) {
  const int i = static_cast<int>(e);
  return i >= 0 && i < static_cast<int>(E::kCount) ? kEventNames[i] : "?";
}
const char* PilotName(Pilot p) {
  switch (p) {
    case Pilot::kNone: return "none";
    case Pilot::kTakeoff: return "takeoff";
    case Pilot::kMission: return "mission";
    case Pilot::kLanding: return "landing";
    case Pilot::kEmergency: return "emergency";
  }
  return "?";
}

Pilot PilotFor(MasterState s) {
  switch (s) {
    case S::kTakeoff: return Pilot::kTakeoff;
    case S::kMission:
    case S::kHold: return Pilot::kMission;
    case S::kLanding:
    case S::kLandingPause:
    case S::kLandingFinal: return Pilot::kLanding;
    case S::kEmergency: return Pilot::kEmergency;
    default: return Pilot::kNone;
  }
}

bool Airborne(MasterState s) { return PilotFor(s) != Pilot::kNone; }

bool MasterStep(MasterState s, EventSet events, MasterState* to, MasterEvent* cause) {
  for (int e = 0; e < static_cast<int>(E::kCount); ++e) {
    if (!(events & (1u << e))) continue;
    for (int32_t i = 0; i < kMasterTableSize; ++i) {
      const MasterTransition& t = kMasterTable[i];
      if (t.from == s && static_cast<int>(t.event) == e) {
        *to = t.to;
        *cause = static_cast<E>(e);
        return true;
      }
    }
  }
  return false;
}

std::string AutonomyDot() {
  std::string s = "// Generated by `roost autonomy dot` from the transition tables; do not edit.\n";
  s += "digraph autonomy {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  s += "  subgraph cluster_master {\n    label=\"master\";\n";
  for (int i = 0; i < kMasterStates; ++i) {
    const Pilot p = PilotFor(static_cast<S>(i));
    s += std::string("    m_") + kStateNames[i] + " [label=\"" + kStateNames[i] +
         (p == Pilot::kNone ? "" : std::string("\\n(wakes ") + PilotName(p) + ")") + "\"];\n";
  }
  for (int32_t i = 0; i < kMasterTableSize; ++i) {
    const MasterTransition& t = kMasterTable[i];
    s += std::string("    m_") + MasterStateName(t.from) + " -> m_" + MasterStateName(t.to) + " [label=\"" +
         MasterEventName(t.event) + "\"];\n";
  }
  s += "  }\n";
  s += DotCluster(kTakeoffSpec, "t_");
  s += DotCluster(kMissionSpec, "mi_");
  s += DotCluster(kLandingSpec, "l_");
  s += DotCluster(kEmergencySpec, "e_");
  return s + "}\n";
}

bool FlightWindowOpen(const FlightWindow& w, int64_t t_ns) {
  if (w.start_h == w.end_h) return true;
  const double hours = w.time_of_day_at_start_h + static_cast<double>(t_ns) * (1e-9 / 3600.0);
  const double h = hours - 24.0 * std::floor(hours / 24.0);
  return w.start_h < w.end_h ? (h >= w.start_h && h < w.end_h) : (h >= w.start_h || h < w.end_h);
}

}  // namespace roost::autonomy
