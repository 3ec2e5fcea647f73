// The sortie sequencer's status: state, sortie counters and the last touch-down.
#pragma once

#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "runtime/reflect.h"

namespace roost::mission {

enum class SortieState : int32_t {
  kWaitEstimator = 0, kSpinUp = 1, kTakeoff = 2, kMission = 3, kReturn = 4, kDescend = 5,
  kLanded = 6, kDone = 7, kAborted = 8, kApproach = 9, kAlign = 10
};

// Take-off to touch-down.
inline bool Airborne(SortieState s) {
  return (s >= SortieState::kTakeoff && s <= SortieState::kDescend) || s == SortieState::kApproach ||
         s == SortieState::kAlign;
}

// Events, counted and reported with the tick they happened at.
enum class SortieEvent : int32_t {
  kNone = 0, kSpinUpFailed = 1, kMissionRejected = 2, kEstimatorLost = 3, kTouchdown = 4,
  kSortieDone = 5, kPadNotFound = 6, kVisionLanding = 7
};

struct SortieStatus {
  int64_t t_ns = 0;
  SortieState state = SortieState::kWaitEstimator;
  int32_t sortie = 0;        // 1-based, the one in progress (or last flown)
  int32_t sorties_done = 0;  // landed and finished
  double flight_time_s = 0.0;
  double last_flight_s = 0.0;
  Eigen::Vector3d touchdown_p_W_m = Eigen::Vector3d::Zero();  // estimate at the last touch-down
  int32_t events = 0;
  SortieEvent last_event = SortieEvent::kNone;
  int64_t last_event_t_ns = 0;
  int32_t passes = 0;  // extra passes of a continuous mission in this sortie
  bool vision_landing = false;  // this descent follows the pad estimate
  static constexpr std::string_view kTypeName = "roost.mission.SortieStatus";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "t_ns", s.t_ns, {.unit = "ns"});
    v(2, "state", s.state, {.doc = "0 wait estimator, 1 spin-up, 2 take-off, 3 mission, 4 return, 5 descend, 6 landed, 7 done, 8 aborted, 9 approach (acquire the pad), 10 align over the pad"});
    v(3, "sortie", s.sortie);
    v(4, "sorties_done", s.sorties_done);
    v(5, "flight_time_s", s.flight_time_s, {.unit = "s"});
    v(6, "last_flight_s", s.last_flight_s, {.unit = "s"});
    v(7, "touchdown_p_W_m", s.touchdown_p_W_m, {.unit = "m"});
    v(8, "events", s.events);
    v(9, "last_event", s.last_event, {.doc = "1 spin-up failed, 2 mission rejected, 3 estimator lost, 4 touch-down, 5 sortie done, 6 pad not found (GPS landing), 7 vision landing started"});
    v(10, "last_event_t_ns", s.last_event_t_ns, {.unit = "ns"});
    v(11, "passes", s.passes);
    v(12, "vision_landing", s.vision_landing);
  }
};

}  // namespace roost::mission
