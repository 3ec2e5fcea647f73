// The master state machine (paper §III-C, Fig. 10's timeline): it computes nothing and only
// reacts to events — from the health monitor, the commands and the autopilots' results — with
// the transitions of one table (kMasterTable). Each state wakes at most one autopilot; entering
// a state aborts whatever ran before. Several events in one tick are taken in a fixed priority
// order (the order of MasterEvent: safety first), and at most one transition fires per tick.
#pragma once

#include <cstdint>
#include <string>

#include "modules/autonomy/core/machine.h"

namespace roost::autonomy {

enum class MasterState : int32_t {
  kBoot = 0,
  kCharging = 1,      // on the pad, charging; the next sortie starts at the take-off level
  kTakeoff = 2,
  kMission = 3,
  kHold = 4,          // hover in place (a sensor policy); the mission pilot holds
  kLanding = 5,       // return home and land; then charge and fly again
  kLandingPause = 6,  // ForceLand: land, then wait for ForceTakeoff
  kLandingFinal = 7,  // mission end: land, then done
  kEmergency = 8,     // descend in place
  kPaused = 9,        // landed after ForceLand
  kAlert = 10,        // landed and unable to go on (no charge, emergency landing, failed take-off)
  kDone = 11,         // mission ended; landed and reporting
};
constexpr int32_t kMasterStates = 12;
const char* MasterStateName(MasterState s);

// In priority order: a lower value wins when several arrive in one tick.
enum class MasterEvent : int32_t {
  kCrashDetected = 0,  // the failure detector cut the motors (flip, tip-over, impact)
  kCmdEmergencyLand,
  kBatteryCritical,
  kEstimatorFailed,
  kPolicyFailure,
  kEmergencyDone,
  kTakeoffFailed,     // on the ground (pre-flight, estimator, spin-up)
  kTakeoffAborted,    // in the air (climb rejected)
  kTakeoffDeferred,   // on the ground, the estimator did not initialise (no GPS): wait and retry
  kLandingFailed,
  kLandingDone,
  kCmdMissionEnd,
  kCmdForceLand,
  kBatteryLow,
  kPolicyLand,
  kGeofence,
  kCmdReturnToHome,
  kBatteryReturn,
  kMissionDone,
  kMissionFailed,
  kPolicyHold,
  kPolicyClear,
  kTakeoffDone,
  kCampaignComplete,  // the configured number of sorties is flown
  kCmdForceTakeoff,
  kChargeReached,
  kBooted,
  kCount
};
const char* MasterEventName(MasterEvent e);

enum class Pilot : int32_t { kNone = 0, kTakeoff = 1, kMission = 2, kLanding = 3, kEmergency = 4 };
const char* PilotName(Pilot p);
// The autopilot a state wakes (kHold wakes the mission pilot with its hold flag set).
Pilot PilotFor(MasterState s);
bool Airborne(MasterState s);

struct MasterTransition {
  MasterState from;
  MasterEvent event;
  MasterState to;
};
extern const MasterTransition kMasterTable[];
extern const int32_t kMasterTableSize;

// Events present this tick, as a bit set over MasterEvent.
using EventSet = uint32_t;
constexpr EventSet Bit(MasterEvent e) { return 1u << static_cast<int32_t>(e); }

// The transition the events cause from `s`: returns true and sets *to and *cause, or false.
bool MasterStep(MasterState s, EventSet events, MasterState* to, MasterEvent* cause);

// The daily flight window (daylight, a site's permit): take-offs only between start_h and
// end_h local time, the clock reading time_of_day_at_start_h at t = 0. start_h == end_h: always
// open; start_h > end_h: the window spans midnight. A sortie flying at the window's end finishes.
struct FlightWindow {
  double start_h = 0.0;
  double end_h = 0.0;
  double time_of_day_at_start_h = 12.0;
};
bool FlightWindowOpen(const FlightWindow& w, int64_t t_ns);

// The whole autonomy diagram: the master and every autopilot, in Graphviz dot.
std::string AutonomyDot();

}  // namespace roost::autonomy
