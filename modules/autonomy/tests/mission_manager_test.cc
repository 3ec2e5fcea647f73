// The logic around the autopilots: the mission manager, the estimator supervisor and the
// payload's capture decision (core/mission_manager.h, core/supervisors.h).
#include <cmath>

#include <gtest/gtest.h>

#include "modules/autonomy/core/mission_manager.h"
#include "modules/autonomy/core/supervisors.h"

namespace roost::autonomy {
namespace {

TEST(MissionManager, OnlyNewAuthenticatedMissionsCountAndValidOnesWaitForTheTakeoff) {
  MissionManagerState s;
  // Another kind of command, and an unauthenticated mission: ignored, but their counters are used up.
  EXPECT_EQ(OfferMission(1, false, true, "x", true, &s), MissionOffer::kIgnored);
  EXPECT_EQ(OfferMission(2, true, false, "x", true, &s), MissionOffer::kIgnored);
  EXPECT_EQ(s.received, 0);
  // A malformed one is counted and rejected; the flown mission stays.
  EXPECT_EQ(OfferMission(3, true, true, "bad", false, &s), MissionOffer::kRejected);
  EXPECT_EQ(s.rejected, 1);
  EXPECT_TRUE(s.pending_yaml.empty());
  // The same counter again (the input holds its last value): not counted twice.
  EXPECT_EQ(OfferMission(3, true, true, "bad", false, &s), MissionOffer::kIgnored);
  EXPECT_EQ(s.received, 1);
  // Two valid ones before a take-off: the later replaces the earlier.
  EXPECT_EQ(OfferMission(4, true, true, "a", true, &s), MissionOffer::kPending);
  EXPECT_EQ(OfferMission(5, true, true, "b", true, &s), MissionOffer::kPending);
  EXPECT_EQ(s.received, 3);
  EXPECT_EQ(s.pending_yaml, "b");
  EXPECT_TRUE(s.mission_yaml.empty());
  // The take-off takes it up, once.
  EXPECT_TRUE(TakeUpPending(&s));
  EXPECT_EQ(s.mission_yaml, "b");
  EXPECT_TRUE(s.pending_yaml.empty());
  EXPECT_EQ(s.generation, 1);
  EXPECT_EQ(s.applied, 1);
  EXPECT_FALSE(TakeUpPending(&s));
  EXPECT_EQ(s.generation, 1);
}

TEST(MissionManager, HomeComesFromTheStoreWhenAllowedAndValidAndIsResolvedOnce) {
  HomeSources h;
  h.pad_W_m = {1, 2, 0};
  h.pad_yaw_rad = 0.5;
  h.store_W_m = {3, 4, 0.1};
  h.store_yaw_rad = -0.2;
  for (const bool use : {false, true}) {
    for (const bool valid : {false, true}) {
      MissionManagerState s;
      h.use_store = use;
      h.store_valid = valid;
      ResolveHome(h, &s);
      const bool from_store = use && valid;
      EXPECT_EQ(s.home_from_store, from_store);
      EXPECT_EQ(s.home_W_m, from_store ? h.store_W_m : h.pad_W_m);
      EXPECT_EQ(s.home_yaw_rad, from_store ? h.store_yaw_rad : h.pad_yaw_rad);
      // A record arriving later does not move home within this boot.
      HomeSources later = h;
      later.store_W_m = {9, 9, 9};
      ResolveHome(later, &s);
      EXPECT_EQ(s.home_W_m, from_store ? h.store_W_m : h.pad_W_m);
    }
  }
}

TEST(MissionManager, EachTakeoffPointIsStoredOnce) {
  MissionManagerState s;
  EXPECT_FALSE(TakeHomeEvent(0, &s));
  EXPECT_TRUE(TakeHomeEvent(1, &s));
  EXPECT_FALSE(TakeHomeEvent(1, &s));
  EXPECT_TRUE(TakeHomeEvent(2, &s));
}

TEST(EstimatorSupervisor, StandbyOncePerIdleStretchAndEveryInitialisationRequest) {
  EstimatorSupervisorState s;
  // Idle on the pad: one standby command, not one per tick.
  EstimatorOrder o = SuperviseEstimator(true, true, 0, false, false, &s);
  EXPECT_TRUE(o.send);
  EXPECT_TRUE(o.standby);
  EXPECT_FALSE(SuperviseEstimator(true, true, 0, false, false, &s).send);
  // The take-off asks for an initialisation on the pad.
  o = SuperviseEstimator(true, false, 1, true, false, &s);
  EXPECT_TRUE(o.send);
  EXPECT_FALSE(o.standby);
  EXPECT_EQ(o.init_counter, 1);
  EXPECT_TRUE(o.position_hint);
  EXPECT_FALSE(SuperviseEstimator(true, false, 1, true, false, &s).send);
  // A second request in the air (a re-initialisation away from the pad): no position hint.
  o = SuperviseEstimator(true, false, 2, false, false, &s);
  EXPECT_EQ(o.init_counter, 2);
  EXPECT_FALSE(o.position_hint);
  // Landed again: standby again, carrying the last counter (not a new initialisation).
  o = SuperviseEstimator(true, true, 2, false, false, &s);
  EXPECT_TRUE(o.standby);
  EXPECT_EQ(o.init_counter, 2);
  // With standby off, idling sends nothing.
  EstimatorSupervisorState t;
  EXPECT_FALSE(SuperviseEstimator(false, true, 0, false, false, &t).send);
}

// The ground flag (issue 17, campaign 1400000 run 97: drag fused on the legs pulled the estimate
// to the wind's speed while the vehicle sat on the pad): a command when it changes, carrying the
// last counter and standby so that it neither re-initialises nor wakes the filter.
TEST(EstimatorSupervisor, TheGroundFlagIsSentWhenItChanges) {
  EstimatorSupervisorState s;
  EstimatorOrder o = SuperviseEstimator(true, false, 1, true, false, &s);  // the take-off's init
  EXPECT_TRUE(o.send);
  EXPECT_FALSE(o.on_ground);
  EXPECT_FALSE(SuperviseEstimator(true, false, 1, true, false, &s).send);
  o = SuperviseEstimator(true, false, 1, true, true, &s);  // a touch-down being confirmed
  EXPECT_TRUE(o.send);
  EXPECT_TRUE(o.on_ground);
  EXPECT_EQ(o.init_counter, 1);
  EXPECT_FALSE(o.standby);
  EXPECT_FALSE(SuperviseEstimator(true, false, 1, true, true, &s).send);
  o = SuperviseEstimator(true, true, 1, true, true, &s);  // motors off, idle: standby, still on the ground
  EXPECT_TRUE(o.standby);
  EXPECT_TRUE(o.on_ground);
  o = SuperviseEstimator(true, false, 1, true, false, &s);  // a re-landing lifts off
  EXPECT_TRUE(o.send);
  EXPECT_FALSE(o.on_ground);
  EXPECT_TRUE(o.standby);  // the filter is not woken by the flag
}

// The precision-landing flag the same way: a command on each change, nothing else in it new.
TEST(EstimatorSupervisor, ThePrecisionLandingFlagIsSentWhenItChanges) {
  EstimatorSupervisorState s;
  EstimatorOrder o = SuperviseEstimator(true, false, 1, true, false, &s);
  EXPECT_FALSE(o.precision_landing);
  o = SuperviseEstimator(true, false, 1, true, false, &s, true);  // the descent on vision starts
  EXPECT_TRUE(o.send);
  EXPECT_TRUE(o.precision_landing);
  EXPECT_EQ(o.init_counter, 1);
  EXPECT_FALSE(o.standby);
  EXPECT_FALSE(SuperviseEstimator(true, false, 1, true, false, &s, true).send);
  o = SuperviseEstimator(true, false, 1, true, true, &s, true);  // touch-down being confirmed
  EXPECT_TRUE(o.send);
  EXPECT_TRUE(o.on_ground);
  EXPECT_TRUE(o.precision_landing);
  o = SuperviseEstimator(true, false, 1, true, false, &s, false);  // tags lost: the retry climbs
  EXPECT_TRUE(o.send);
  EXPECT_FALSE(o.precision_landing);
}

TEST(Payload, CapturesOnlyAtCaptureWaypointsOncePerEvent) {
  PayloadState s;
  const std::vector<int32_t> capture = {1, 0, 1};
  EXPECT_EQ(CaptureOnEvent(0, -1, capture, &s), 0u);  // no event yet
  EXPECT_EQ(CaptureOnEvent(1, 0, capture, &s), 1u);
  EXPECT_EQ(CaptureOnEvent(1, 0, capture, &s), 0u);   // the same event, seen again
  EXPECT_EQ(CaptureOnEvent(2, 1, capture, &s), 0u);   // not a capture point
  EXPECT_EQ(CaptureOnEvent(3, 2, capture, &s), 2u);
  EXPECT_EQ(CaptureOnEvent(4, 3, capture, &s), 0u);   // outside the route
  EXPECT_EQ(CaptureOnEvent(5, -1, capture, &s), 0u);
  EXPECT_EQ(CaptureOnEvent(6, 0, {}, &s), 0u);        // a route without captures
  EXPECT_EQ(s.captures, 2u);
}

TEST(RotorMonitor, TheWorstRotorsErrorAsAFractionOfItsCommand) {
  const RotorFollowing f = CompareRotors({100, 200, 100, 100}, {104, 170, 100, 110});
  EXPECT_TRUE(f.commanded);
  EXPECT_DOUBLE_EQ(f.worst_error, 0.15);  // rotor 2: 30 of 200 (rotor 4's 10 of 100 is less)
  EXPECT_DOUBLE_EQ(CompareRotors({50, 50, 50, 50}, {50, 50, 50, 50}).worst_error, 0.0);
  // One rotor commanded to stand still: nothing to compare, and a spin-up check cannot pass.
  const RotorFollowing idle = CompareRotors({100, 0, 100, 100}, {100, 0, 100, 100});
  EXPECT_FALSE(idle.commanded);
  EXPECT_EQ(idle.worst_error, 0.0);
  EXPECT_FALSE(CompareRotors({100, std::nan(""), 100, 100}, {100, 100, 100, 100}).commanded);
}

}  // namespace
}  // namespace roost::autonomy
