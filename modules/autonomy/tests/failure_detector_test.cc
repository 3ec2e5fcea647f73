// The failure detector on synthetic attitude and specific-force traces.
#include "modules/autonomy/core/failure_detector.h"

#include <cmath>

#include <gtest/gtest.h>

namespace roost::autonomy {
namespace {

constexpr int64_t kMs = 1'000'000;

FailureInputs Level(int64_t t_ns, double height_m) {
  FailureInputs in;
  in.t_ns = t_ns;
  in.armed = true;
  in.attitude_valid = true;
  in.height_m = height_m;
  in.f_B_mps2 = {0, 0, 9.81};
  return in;
}

Eigen::Quaterniond Roll(double rad) { return Eigen::Quaterniond(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitX())); }

// Feeds `ms` ticks of the same input from t0; returns the tick (ms from t0) of detection or -1.
int64_t Feed(const FailureDetectorParams& p, FailureInputs in, int64_t t0_ms, int64_t ms, FailureDetectorState* s) {
  for (int64_t k = 0; k < ms; ++k) {
    in.t_ns = (t0_ms + k) * kMs;
    if (StepFailureDetector(p, in, s)) return k;
  }
  return -1;
}

TEST(FailureDetector, LevelFlightAndAggressiveManoeuvresAtHeightNeverTrigger) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 10.0);
  EXPECT_EQ(Feed(p, in, 0, 1000, &s), -1);
  in.q_WB = Roll(1.3);  // 75°: a hard manoeuvre, recoverable at height
  EXPECT_EQ(Feed(p, in, 1000, 1000, &s), -1);
  in.q_WB = Roll(0.2);
  in.f_B_mps2 = {0, 0, 80.0};  // an IMU spike in level flight, near the ground too
  in.height_m = 0.5;
  EXPECT_EQ(Feed(p, in, 2000, 2, &s), -1);
  in.f_B_mps2 = {0, 0, 9.81};
  EXPECT_EQ(Feed(p, in, 2002, 1000, &s), -1);
  EXPECT_EQ(s.reason, 0);
}

TEST(FailureDetector, UpsideDownLatchesAFlipAfterThePersistenceTime) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 15.0);
  in.q_WB = Roll(2.0);  // 115°
  const int64_t k = Feed(p, in, 0, 200, &s);
  EXPECT_EQ(k, 50);  // persist_s = 50 ms
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kFlip));
  EXPECT_EQ(s.detected_t_ns, 50 * kMs);
  // Latched while armed, even if the attitude comes back.
  in.q_WB = Eigen::Quaterniond::Identity();
  EXPECT_EQ(Feed(p, in, 200, 100, &s), -1);
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kFlip));
  // Cleared once the pilots command the motors off.
  in.armed = false;
  EXPECT_EQ(Feed(p, in, 300, 1, &s), -1);
  EXPECT_EQ(s.reason, 0);
  EXPECT_EQ(s.detections, 1);
}

TEST(FailureDetector, TheKillSwitchStopsTheMotorsOnItsTickInLevelFlight) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 20.0);
  EXPECT_EQ(Feed(p, in, 0, 100, &s), -1);
  in.kill = true;
  EXPECT_EQ(Feed(p, in, 100, 1, &s), 0);  // this tick, no persistence time
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kKill));
  EXPECT_EQ(s.detected_t_ns, 100 * kMs);
  EXPECT_STREQ(FailureReasonName(FailureReason::kKill), "kill");
  in.kill = false;
  EXPECT_EQ(Feed(p, in, 101, 100, &s), -1);  // latched while armed
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kKill));
  in.armed = false;
  EXPECT_EQ(Feed(p, in, 201, 1, &s), -1);
  EXPECT_EQ(s.reason, 0);
  // Disarmed, a kill has nothing to stop and latches nothing.
  in.kill = true;
  EXPECT_EQ(Feed(p, in, 202, 1, &s), -1);
  EXPECT_EQ(s.reason, 0);
  EXPECT_EQ(s.kills, 1);
}

TEST(FailureDetector, TipOverOnlyNearTheGround) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 5.0);
  in.q_WB = Roll(1.2);  // 69°
  EXPECT_EQ(Feed(p, in, 0, 300, &s), -1);
  in.height_m = 0.4;
  EXPECT_EQ(Feed(p, in, 300, 300, &s), 50);
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kTipOver));
}

TEST(FailureDetector, ATiltThatRecoversInsideThePersistenceTimeDoesNotTrigger) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 0.5);
  for (int rep = 0; rep < 20; ++rep) {
    in.q_WB = Roll(1.2);
    EXPECT_EQ(Feed(p, in, rep * 100, 40, &s), -1);
    in.q_WB = Roll(0.1);
    EXPECT_EQ(Feed(p, in, rep * 100 + 40, 60, &s), -1);
  }
}

TEST(FailureDetector, ImpactFollowedByTiltNearTheGround) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 0.3);
  in.f_B_mps2 = {0, 0, 90.0};
  EXPECT_EQ(Feed(p, in, 0, 3, &s), -1);  // upright: no verdict yet
  in.f_B_mps2 = {0, 0, 9.81};
  in.q_WB = Roll(0.8);                   // 46°, below the tip-over limit
  EXPECT_EQ(Feed(p, in, 3, 20, &s), 0);
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kImpact));
}

TEST(FailureDetector, DisarmedOrWithoutAttitudeNeverTriggers) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 0.1);
  in.q_WB = Roll(3.0);
  in.armed = false;
  EXPECT_EQ(Feed(p, in, 0, 500, &s), -1);
  in.armed = true;
  in.attitude_valid = false;
  EXPECT_EQ(Feed(p, in, 500, 500, &s), -1);
  in.attitude_valid = true;
  in.q_WB.coeffs().setConstant(std::nan(""));
  EXPECT_EQ(Feed(p, in, 1000, 500, &s), -1);
  EXPECT_EQ(s.reason, 0);
}

// A failed estimator freezes its attitude: the raw specific force still tells a vehicle resting
// upside down or on its side, and never one flying (thrust along body z, drag sideways).
TEST(FailureDetector, RawSpecificForceCatchesFlipAndTipOverWithoutAnEstimate) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 10.0);
  in.attitude_valid = false;
  in.f_B_mps2 = {4.0, 3.0, 12.0};  // a hard dash: drag sideways, thrust above 1 g
  EXPECT_EQ(Feed(p, in, 0, 1000, &s), -1);
  in.f_B_mps2 = {0.5, 0.0, -9.7};   // on its back
  EXPECT_EQ(Feed(p, in, 1000, 100, &s), 50);
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kFlip));
  in.armed = false;
  Feed(p, in, 1100, 1, &s);
  in.armed = true;
  in.f_B_mps2 = {9.5, 0.0, 2.0};    // on its side, at rest
  EXPECT_EQ(Feed(p, in, 1200, 400, &s), 200);
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kTipOver));
}

TEST(FailureDetector, ParameterChecks) {
  FailureDetectorParams p;
  EXPECT_STREQ(CheckFailureDetectorParams(p), "");
  p.tip_tilt_rad = 2.0;
  EXPECT_STRNE(CheckFailureDetectorParams(p), "");
}

}  // namespace
// On the legs and tilted past 35° for 0.2 s is tipping over, whatever the tip-over limit says
// higher up; the same tilt at 1 m is a manoeuvre.
TEST(FailureDetector, TiltedOnTheLegsIsATipOver) {
  FailureDetectorParams p;
  FailureDetectorState s;
  FailureInputs in = Level(0, 1.0);
  in.q_WB = Roll(0.75);  // 43°
  EXPECT_EQ(Feed(p, in, 0, 1000, &s), -1);
  in.height_m = 0.3;
  EXPECT_EQ(Feed(p, in, 1000, 1000, &s), 200);
  EXPECT_EQ(s.reason, static_cast<int32_t>(FailureReason::kTipOver));
  FailureDetectorState s2;
  in.q_WB = Roll(0.4);   // 23°: a landing in a gust
  EXPECT_EQ(Feed(p, in, 0, 2000, &s2), -1);
}

}  // namespace roost::autonomy
