// What surrounds the autopilots: the rotors' report they read (autonomy.rotor_monitor), and
// what follows from their status (AutopilotStatus's event counters): the estimator's standby
// and re-initialisation (autonomy.estimator_control) and the payload's capture triggers
// (autonomy.payload). Paper §III-A: every take-off initialises the estimator from rest; between
// sorties it is stopped.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace roost::autonomy {

// How far the measured rotor speeds are from the controller's commands: the largest
// |measured − commanded| / commanded over the four rotors. `commanded` is false (and the error
// 0) while any rotor is commanded to stand still, so a spin-up check cannot pass on it.
struct RotorFollowing {
  bool commanded = false;
  double worst_error = 0;  // fraction of the command
};
RotorFollowing CompareRotors(const std::array<double, 4>& command_radps, const std::array<double, 4>& measured_radps);

struct EstimatorSupervisorState {
  int32_t init_counter = 0;  // EstimatorCommand.init_counter last sent
  int32_t inits_seen = 0;    // the pilots' estimator_inits last acted on
  bool standby = false;      // the estimator was last told to stop
  bool on_ground = false;    // ... and that the vehicle is on its legs
  bool precision_landing = false;  // ... and that a landing's descent on vision runs
};

struct EstimatorOrder {
  bool send = false;           // write an EstimatorCommand now
  bool standby = false;        // ... stopping the estimator
  int32_t init_counter = 0;    // ... or re-initialising it under this counter
  bool position_hint = false;  // ... on the pad (position and heading hints apply)
  bool on_ground = false;      // every command: the vehicle is on its legs (no drag fusion)
  bool precision_landing = false;  // every command: a landing's descent on vision
};

// `pilot_idle`: no pilot runs (landed, motors off). `estimator_inits`, `init_on_pad`: the
// pilots' status. Standby is sent once per idle stretch (when enabled); a new initialisation
// request always wins and clears it.
// `on_ground`, `precision_landing`: the pilots' flags, sent on every change.
EstimatorOrder SuperviseEstimator(bool standby_when_idle, bool pilot_idle, int32_t estimator_inits,
                                  bool init_on_pad, bool on_ground, EstimatorSupervisorState* s,
                                  bool precision_landing = false);

struct PayloadState {
  uint32_t captures = 0;   // capture ids handed out
  int32_t events_seen = 0; // the pilots' waypoint_events last acted on
};

// A waypoint-reached event not seen before, at a route index whose capture flag is set: returns
// the new capture id (1, 2, …); otherwise 0. An index outside the route never captures.
uint32_t CaptureOnEvent(int32_t waypoint_events, int32_t waypoint, const std::vector<int32_t>& capture,
                        PayloadState* s);

}  // namespace roost::autonomy
