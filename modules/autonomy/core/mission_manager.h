// The mission manager (autonomy.mission; issues 10 and 17): which mission the autopilots fly,
// which one waits for the next take-off, and where home is. Missions from the base station
// arrive as text (an authenticated io::Command); the adapter validates them against the site and
// the vehicle (mission::ParseMission) and hands the verdict in, so this stays free of YAML.
// Paper §II: a new mission is taken up between sorties, never in flight.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace roost::autonomy {

struct MissionManagerState {
  // The flown mission's text ("" = the parameters'), and a validated one waiting for the next
  // take-off. Text in the state, so a replay from a snapshot flies the mission active then.
  std::string mission_yaml;
  std::string pending_yaml;
  int32_t generation = 0;          // steps with each mission taken up
  uint64_t command_counter = 0;    // the last command looked at
  int32_t received = 0, applied = 0, rejected = 0;
  int32_t request_seq = 0;         // the master's last request
  bool home_resolved = false;
  bool home_from_store = false;
  Eigen::Vector3d home_W_m = Eigen::Vector3d::Zero();
  double home_yaw_rad = 0;
  int32_t home_events = 0;         // the pilots' take-off points already written to the store
};

enum class MissionOffer : int32_t { kIgnored = 0, kPending = 1, kRejected = 2 };

// A command with a counter not seen before: a NewMission that is authenticated is counted, and
// kept for the next take-off if `valid` (the current mission stays either way). Any other
// command, a repeat, or an unauthenticated one is ignored.
MissionOffer OfferMission(uint64_t counter, bool is_new_mission, bool authenticated, const std::string& text,
                          bool valid, MissionManagerState* s);

// A take-off starts: a pending mission becomes the flown one. Returns true when it did.
bool TakeUpPending(MissionManagerState* s);

// Home, once per boot: the home store's last take-off point when it has one and use_store is
// set (a restart in the middle of a campaign), else the surveyed pad of the parameters.
struct HomeSources {
  bool use_store = true;
  bool store_valid = false;
  Eigen::Vector3d store_W_m = Eigen::Vector3d::Zero();
  double store_yaw_rad = 0;
  Eigen::Vector3d pad_W_m = Eigen::Vector3d::Zero();
  double pad_yaw_rad = 0;
};
void ResolveHome(const HomeSources& h, MissionManagerState* s);

// The pilots reported take-off point number `events` (their home_events counter): true when it
// is one not yet stored.
bool TakeHomeEvent(int32_t events, MissionManagerState* s);

}  // namespace roost::autonomy
