#include "modules/autonomy/core/mission_manager.h"

#include <utility>

namespace roost::autonomy {

MissionOffer OfferMission(uint64_t counter, bool is_new_mission, bool authenticated, const std::string& text,
                          bool valid, MissionManagerState* s) {
  if (counter == s->command_counter) return MissionOffer::kIgnored;
  s->command_counter = counter;
  if (!is_new_mission || !authenticated) return MissionOffer::kIgnored;
  ++s->received;
  if (!valid) {
    ++s->rejected;
    return MissionOffer::kRejected;
  }
  // A later valid mission replaces an earlier one that has not flown yet.
  s->pending_yaml = text;
  return MissionOffer::kPending;
}

bool TakeUpPending(MissionManagerState* s) {
  if (s->pending_yaml.empty()) return false;
  s->mission_yaml = std::move(s->pending_yaml);
  s->pending_yaml.clear();
  ++s->generation;
  ++s->applied;
  return true;
}

void ResolveHome(const HomeSources& h, MissionManagerState* s) {
  if (s->home_resolved) return;
  s->home_resolved = true;
  if (h.use_store && h.store_valid) {
    s->home_W_m = h.store_W_m;
    s->home_yaw_rad = h.store_yaw_rad;
    s->home_from_store = true;
  } else {
    s->home_W_m = h.pad_W_m;
    s->home_yaw_rad = h.pad_yaw_rad;
    s->home_from_store = false;
  }
}

bool TakeHomeEvent(int32_t events, MissionManagerState* s) {
  if (events == s->home_events) return false;
  s->home_events = events;
  return true;
}

}  // namespace roost::autonomy
