#include "modules/autonomy/core/supervisors.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace roost::autonomy {

RotorFollowing CompareRotors(const std::array<double, 4>& command_radps, const std::array<double, 4>& measured_radps) {
  RotorFollowing f;
  for (int i = 0; i < 4; ++i) {
    if (!(command_radps[i] > 0)) return {};
  }
  f.commanded = true;
  for (int i = 0; i < 4; ++i) {
    f.worst_error = std::max(f.worst_error, std::abs(measured_radps[i] - command_radps[i]) / command_radps[i]);
  }
  return f;
}

EstimatorOrder SuperviseEstimator(bool standby_when_idle, bool pilot_idle, int32_t estimator_inits,
                                  bool init_on_pad, bool on_ground, EstimatorSupervisorState* s,
                                  bool precision_landing) {
  EstimatorOrder o;
  if (on_ground != s->on_ground || precision_landing != s->precision_landing) {
    // Repeats the last order's counter and standby: only the flags are news.
    s->on_ground = on_ground;
    s->precision_landing = precision_landing;
    o.send = true;
    o.standby = s->standby;
    o.init_counter = s->init_counter;
  }
  if (standby_when_idle && pilot_idle && !s->standby) {
    o.send = true;
    o.standby = true;
    o.init_counter = s->init_counter;
    s->standby = true;
  }
  if (estimator_inits != s->inits_seen) {
    s->inits_seen = estimator_inits;
    s->standby = false;
    o = EstimatorOrder{};
    o.send = true;
    o.init_counter = ++s->init_counter;
    o.position_hint = init_on_pad;
  }
  o.on_ground = s->on_ground;
  o.precision_landing = s->precision_landing;
  return o;
}

uint32_t CaptureOnEvent(int32_t waypoint_events, int32_t waypoint, const std::vector<int32_t>& capture,
                        PayloadState* s) {
  if (waypoint_events == s->events_seen) return 0;
  s->events_seen = waypoint_events;
  if (waypoint < 0 || waypoint >= static_cast<int32_t>(capture.size())) return 0;
  if (capture[static_cast<std::size_t>(waypoint)] == 0) return 0;
  return ++s->captures;
}

}  // namespace roost::autonomy
