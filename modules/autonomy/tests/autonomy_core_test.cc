// The autonomy core alone: every row of the master's table, and every transition of every
// autopilot, table-driven (each case: a prepared state, the inputs, the expected phase and
// outputs); each table test then checks that its pilot's table was exercised row by row.
// Then the battery monitor (sag compensation) and the health monitor (flags, policies).
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <map>
#include <string>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "modules/autonomy/core/autopilots.h"
#include "modules/autonomy/core/battery_monitor.h"
#include "modules/autonomy/core/health.h"
#include "modules/autonomy/core/master.h"

namespace roost::autonomy {
namespace {

using S = MasterState;
using E = MasterEvent;
constexpr int64_t kSec = 1'000'000'000;

// ---- master ------------------------------------------------------------------------------------

TEST(Master, EveryTableRowFiresAlone) {
  for (int32_t i = 0; i < kMasterTableSize; ++i) {
    const MasterTransition& t = kMasterTable[i];
    MasterState to;
    MasterEvent cause;
    ASSERT_TRUE(MasterStep(t.from, Bit(t.event), &to, &cause)) << MasterStateName(t.from) << " " << MasterEventName(t.event);
    EXPECT_EQ(to, t.to) << MasterStateName(t.from) << " --" << MasterEventName(t.event) << "-->";
    EXPECT_EQ(cause, t.event);
  }
}

TEST(Master, EventsWithoutARowChangeNothing) {
  for (int s = 0; s < kMasterStates; ++s) {
    for (int e = 0; e < static_cast<int>(E::kCount); ++e) {
      bool listed = false;
      for (int32_t i = 0; i < kMasterTableSize; ++i) {
        listed |= kMasterTable[i].from == static_cast<S>(s) && kMasterTable[i].event == static_cast<E>(e);
      }
      MasterState to;
      MasterEvent cause;
      EXPECT_EQ(MasterStep(static_cast<S>(s), Bit(static_cast<E>(e)), &to, &cause), listed)
          << MasterStateName(static_cast<S>(s)) << " " << MasterEventName(static_cast<E>(e));
    }
  }
}

TEST(Master, SafetyEventsWinWhenSeveralArriveTogether) {
  MasterState to;
  MasterEvent cause;
  // Critical battery and the mission's end in the same tick: the emergency landing.
  ASSERT_TRUE(MasterStep(S::kMission, Bit(E::kBatteryReturn) | Bit(E::kMissionDone) | Bit(E::kBatteryCritical), &to, &cause));
  EXPECT_EQ(to, S::kEmergency);
  EXPECT_EQ(cause, E::kBatteryCritical);
  // The campaign's end beats a full battery on the pad.
  ASSERT_TRUE(MasterStep(S::kCharging, Bit(E::kChargeReached) | Bit(E::kCampaignComplete), &to, &cause));
  EXPECT_EQ(to, S::kDone);
  // A critical battery during the landing is spent finishing it.
  EXPECT_FALSE(MasterStep(S::kLanding, Bit(E::kBatteryCritical) | Bit(E::kBatteryLow), &to, &cause));
}

TEST(Master, EveryStateIsReachableFromBootAndDoneIsFinal) {
  std::set<S> seen = {S::kBoot};
  for (bool grew = true; grew;) {
    grew = false;
    for (int32_t i = 0; i < kMasterTableSize; ++i) {
      if (seen.count(kMasterTable[i].from) && seen.insert(kMasterTable[i].to).second) grew = true;
    }
  }
  EXPECT_EQ(seen.size(), static_cast<size_t>(kMasterStates));
  for (int32_t i = 0; i < kMasterTableSize; ++i) EXPECT_NE(kMasterTable[i].from, S::kDone);
  // Every airborne state has a way to the emergency landing.
  for (int s = 0; s < kMasterStates; ++s) {
    if (!Airborne(static_cast<S>(s)) || static_cast<S>(s) == S::kEmergency) continue;
    MasterState to;
    MasterEvent cause;
    EXPECT_TRUE(MasterStep(static_cast<S>(s), Bit(E::kCmdEmergencyLand), &to, &cause)) << s;
    EXPECT_EQ(to, S::kEmergency);
  }
}

TEST(Master, DiagramNamesEveryStateAndTransition) {
  const std::string dot = AutonomyDot();
  EXPECT_NE(dot.find("digraph autonomy"), std::string::npos);
  for (int s = 0; s < kMasterStates; ++s) {
    EXPECT_NE(dot.find(std::string("m_") + MasterStateName(static_cast<S>(s))), std::string::npos);
  }
  for (const MachineSpec* m : {&kTakeoffSpec, &kMissionSpec, &kLandingSpec, &kEmergencySpec}) {
    for (int32_t i = 0; i < m->num_transitions; ++i) EXPECT_NE(dot.find(m->transitions[i].when), std::string::npos);
  }
}

// ---- autopilots, table-driven --------------------------------------------------------------------

// Transitions taken by the cases below, per machine, for the coverage check.
std::set<std::pair<int32_t, int32_t>>& Taken(const char* machine) {
  static std::map<std::string, std::set<std::pair<int32_t, int32_t>>> m;
  return m[machine];
}

// Every row of a pilot's table was taken by some case of its table test (ctest runs each test
// in its own process, so each table test checks its own machine).
void ExpectCovered(const MachineSpec& m) {
  const auto& taken = Taken(m.name);
  for (int32_t i = 0; i < m.num_transitions; ++i) {
    const Transition& t = m.transitions[i];
    EXPECT_TRUE(taken.count({t.from, t.to})) << m.name << ": " << m.state_names[t.from] << " -> "
                                             << m.state_names[t.to] << " (" << t.when << ") not covered";
  }
}

PilotInputs Hovering() {
  PilotInputs in;
  in.t_ns = 100 * kSec;
  in.nav_status = estimator::Status::kOk;
  in.airborne = true;
  in.p_W_m = {0.0, 0.0, 4.0};
  in.z_ref_m = 4.0;
  in.hover_thrust_n = 15.7;
  in.thrust_n = 15.7;
  return in;
}

Route TestRoute() {
  Route r;
  r.waypoints = {{{5, 0, 5}, 0, 0}, {{5, 5, 5}, 0, 1}, {{0, 5, 5}, 0, 0}};
  r.planned_duration_s = 40;
  return r;
}

// Pre-set the touch-down condition (still, reference below, thrust backed off).
void OnGround(PilotInputs* in) {
  in->p_W_m = {0, 0, 0.12};
  in->v_W_mps.setZero();
  in->z_ref_m = -0.5;
  in->thrust_n = 5.0;
}

struct TakeoffCase {
  const char* name;
  TakeoffPhase from;
  std::function<void(PilotInputs*, TakeoffState*, bool*)> setup;
  TakeoffPhase to;
  std::function<void(const PilotOutputs&, const TakeoffState&)> check;
};

TEST(Autopilots, TakeoffTable) {
  const PilotParams p;
  const Route r = TestRoute();
  const std::vector<TakeoffCase> cases = {
      {"battery ok", TakeoffPhase::kPreflight, [](PilotInputs* in, TakeoffState*, bool*) { in->contact = true; },
       TakeoffPhase::kInitEstimator,
       [](const PilotOutputs& o, const TakeoffState&) { EXPECT_TRUE(o.estimator_init); EXPECT_TRUE(o.init_on_pad); }},
      {"battery low", TakeoffPhase::kPreflight, [](PilotInputs*, TakeoffState*, bool* ok) { *ok = false; },
       TakeoffPhase::kFailed, [](const PilotOutputs& o, const TakeoffState& s) {
         EXPECT_EQ(s.reason, Reason::kBatteryPreflight);
         EXPECT_EQ(o.motors, MotorMode::kOff);
       }},
      {"old estimate is not a fresh one", TakeoffPhase::kInitEstimator,
       [](PilotInputs* in, TakeoffState*, bool*) { in->nav_status = estimator::Status::kOk; }, TakeoffPhase::kInitEstimator, nullptr},
      {"estimator ready", TakeoffPhase::kInitEstimator,
       [](PilotInputs* in, TakeoffState* s, bool*) { s->init_started = true; in->nav_status = estimator::Status::kOk; },
       TakeoffPhase::kSpinUp, nullptr},
      {"init timeout", TakeoffPhase::kInitEstimator,
       [](PilotInputs* in, TakeoffState* s, bool*) { s->since_ns = in->t_ns - 31 * kSec; in->nav_status = estimator::Status::kInitialising; },
       TakeoffPhase::kFailed,
       [](const PilotOutputs&, const TakeoffState& s) { EXPECT_EQ(s.reason, Reason::kEstimatorInitTimeout); }},
      {"rotors follow", TakeoffPhase::kSpinUp,
       [](PilotInputs* in, TakeoffState* s, bool*) {
         s->since_ns = in->t_ns - 2 * kSec;
         in->rotors_commanded = true;
         in->worst_rotor_error = 0.10;  // within spinup_tolerance (0.15)
         in->p_W_m = {0.1, 0.0, 0.12};
       },
       TakeoffPhase::kClimb, [](const PilotOutputs& o, const TakeoffState&) {
         EXPECT_EQ(o.motors, MotorMode::kFly);
         ASSERT_TRUE(o.new_motion);
         EXPECT_EQ(o.motion.kind, Motion::kVertical);
         EXPECT_DOUBLE_EQ(o.motion.z_stop_m, 5.0);
         EXPECT_TRUE(o.motion.from_estimate);  // not the previous landing's reference
         EXPECT_TRUE(o.store_home);
         EXPECT_NEAR(o.home_W_m.x(), 0.1, 1e-12);
       }},
      {"rotor mismatch", TakeoffPhase::kSpinUp,
       [](PilotInputs* in, TakeoffState* s, bool*) {
         s->since_ns = in->t_ns - 2 * kSec;
         in->rotors_commanded = true;
         in->worst_rotor_error = 0.40;  // one ESC lags: 40 % off
       },
       TakeoffPhase::kFailed, [](const PilotOutputs& o, const TakeoffState& s) {
         EXPECT_EQ(s.reason, Reason::kSpinUpFailed);
         EXPECT_EQ(o.motors, MotorMode::kOff);
       }},
      {"at take-off height", TakeoffPhase::kClimb, [](PilotInputs* in, TakeoffState*, bool*) { in->traj_done = true; },
       TakeoffPhase::kDone, nullptr},
      {"climb rejected", TakeoffPhase::kClimb, [](PilotInputs* in, TakeoffState*, bool*) { in->traj_rejected = true; },
       TakeoffPhase::kFailed,
       [](const PilotOutputs& o, const TakeoffState& s) {
         EXPECT_EQ(s.reason, Reason::kTrajectoryRejected);
         EXPECT_EQ(o.motors, MotorMode::kFly);  // in the air: the master decides
       }},
  };
  for (const TakeoffCase& c : cases) {
    SCOPED_TRACE(c.name);
    PilotInputs in = Hovering();
    TakeoffState s;
    s.phase = c.from;
    s.since_ns = in.t_ns - kSec / 20;
    bool battery_ok = true;
    if (c.setup) c.setup(&in, &s, &battery_ok);
    PilotOutputs out;
    StepTakeoff(p, r, in, battery_ok, &s, &out);
    EXPECT_EQ(s.phase, c.to);
    EXPECT_EQ(s.invalid_transitions, 0);
    if (c.check) c.check(out, s);
    if (c.from != c.to) Taken("takeoff").insert({static_cast<int32_t>(c.from), static_cast<int32_t>(c.to)});
  }
  ExpectCovered(kTakeoffSpec);
}

struct MissionCase {
  const char* name;
  MissionPhase from;
  std::function<void(PilotInputs*, MissionState*, Route*, bool*)> setup;
  MissionPhase to;
  std::function<void(const PilotOutputs&, const MissionState&)> check;
};

TEST(Autopilots, MissionTable) {
  const PilotParams p;
  const std::vector<MissionCase> cases = {
      {"plan sent", MissionPhase::kStart, nullptr, MissionPhase::kFlying,
       [](const PilotOutputs& o, const MissionState&) {
         ASSERT_TRUE(o.new_motion);
         EXPECT_EQ(o.motion.waypoints.size(), 3u);
       }},
      {"no waypoints", MissionPhase::kStart, [](PilotInputs*, MissionState*, Route* r, bool*) { r->waypoints.clear(); },
       MissionPhase::kDone, nullptr},
      {"waypoint reached: capture", MissionPhase::kFlying,
       [](PilotInputs* in, MissionState*, Route*, bool*) { in->traj_waypoint = 0; }, MissionPhase::kFlying,
       [](const PilotOutputs& o, const MissionState& s) {
         EXPECT_TRUE(o.capture);
         EXPECT_EQ(s.next_waypoint, 1);
       }},
      {"pattern flown", MissionPhase::kFlying, [](PilotInputs* in, MissionState*, Route*, bool*) { in->traj_done = true; },
       MissionPhase::kDone, [](const PilotOutputs&, const MissionState& s) { EXPECT_EQ(s.passes, 1); }},
      {"next pass (continuous)", MissionPhase::kFlying,
       [](PilotInputs* in, MissionState*, Route* r, bool*) {
         in->traj_done = true;
         r->continuous = true;
       },
       MissionPhase::kFlying, [](const PilotOutputs& o, const MissionState& s) {
         EXPECT_TRUE(o.new_motion);
         EXPECT_EQ(s.passes, 1);
       }},
      {"continuous, no time for another pass", MissionPhase::kFlying,
       [](PilotInputs* in, MissionState* s, Route* r, bool*) {
         in->traj_done = true;
         r->continuous = true;
         s->started_ns = in->t_ns - 1790 * kSec;
       },
       MissionPhase::kDone, nullptr},
      {"hold requested", MissionPhase::kFlying, [](PilotInputs*, MissionState*, Route*, bool* hold) { *hold = true; },
       MissionPhase::kHolding, [](const PilotOutputs& o, const MissionState&) {
         ASSERT_TRUE(o.new_motion);
         EXPECT_EQ(o.motion.kind, Motion::kHold);
         EXPECT_DOUBLE_EQ(o.motion.hold_p_W_m.z(), 4.0);
       }},
      {"rejected", MissionPhase::kFlying, [](PilotInputs* in, MissionState*, Route*, bool*) { in->traj_rejected = true; },
       MissionPhase::kFailed,
       [](const PilotOutputs&, const MissionState& s) { EXPECT_EQ(s.reason, Reason::kTrajectoryRejected); }},
      {"hold cleared: resume at the waypoint not yet reached", MissionPhase::kHolding,
       [](PilotInputs*, MissionState* s, Route*, bool*) { s->next_waypoint = 2; }, MissionPhase::kFlying,
       [](const PilotOutputs& o, const MissionState& s) {
         ASSERT_TRUE(o.new_motion);
         EXPECT_EQ(o.motion.waypoints.size(), 1u);
         EXPECT_EQ(s.first_waypoint, 2);
       }},
      {"flying to a camera waypoint: the camera streams", MissionPhase::kFlying,
       [](PilotInputs* in, MissionState* s, Route* r, bool*) {
         r->camera = {false, true, false};
         s->next_waypoint = 1;
         in->traj_waypoint = -1;
       },
       MissionPhase::kFlying, [](const PilotOutputs& o, const MissionState&) { EXPECT_TRUE(o.camera_on); }},
      {"at a camera waypoint (reached, hovering): still streaming", MissionPhase::kFlying,
       [](PilotInputs* in, MissionState* s, Route* r, bool*) {
         r->camera = {false, true, false};
         s->next_waypoint = 2;
         in->traj_waypoint = -1;
       },
       MissionPhase::kFlying, [](const PilotOutputs& o, const MissionState&) { EXPECT_TRUE(o.camera_on); }},
      {"on a leg without the camera: off", MissionPhase::kFlying,
       [](PilotInputs* in, MissionState* s, Route* r, bool*) {
         r->camera = {true, false, false};
         s->next_waypoint = 2;
         in->traj_waypoint = -1;
       },
       MissionPhase::kFlying, [](const PilotOutputs& o, const MissionState&) { EXPECT_FALSE(o.camera_on); }},
      {"hold expired", MissionPhase::kHolding,
       [](PilotInputs* in, MissionState* s, Route*, bool* hold) {
         *hold = true;
         s->since_ns = in->t_ns - 31 * kSec;
       },
       MissionPhase::kFailed, [](const PilotOutputs&, const MissionState& s) { EXPECT_EQ(s.reason, Reason::kHoldExpired); }},
  };
  for (const MissionCase& c : cases) {
    SCOPED_TRACE(c.name);
    PilotInputs in = Hovering();
    Route r = TestRoute();
    MissionState s;
    s.phase = c.from;
    s.since_ns = in.t_ns - kSec;
    s.started_ns = in.t_ns - 60 * kSec;
    bool hold = false;
    if (c.setup) c.setup(&in, &s, &r, &hold);
    PilotOutputs out;
    StepMission(p, r, in, hold, &s, &out);
    EXPECT_EQ(s.phase, c.to);
    EXPECT_EQ(s.invalid_transitions, 0);
    if (c.check) c.check(out, s);
    if (c.from != c.to || std::string(c.name).find("next pass") == 0) {
      Taken("mission").insert({static_cast<int32_t>(c.from), static_cast<int32_t>(c.to)});
    }
  }
  ExpectCovered(kMissionSpec);
}

struct LandingCase {
  const char* name;
  LandingPhase from;
  std::function<void(PilotInputs*, LandingState*, PilotParams*)> setup;
  LandingPhase to;
  std::function<void(const PilotOutputs&, const LandingState&)> check;
};

TEST(Autopilots, LandingTable) {
  const Route r = TestRoute();
  auto pad_seen = [](PilotInputs* in) {
    in->pad_valid = in->pad_initialised = true;
    in->p_WP_m = {0.3, -0.2, 0.0};
    in->pad_yaw_rad = 0.1;
    in->pad_age_s = 0.05;
  };
  const std::vector<LandingCase> cases = {
      {"airborne: return", LandingPhase::kStart, nullptr, LandingPhase::kReturn,
       [](const PilotOutputs& o, const LandingState&) {
         ASSERT_TRUE(o.new_motion);
         ASSERT_EQ(o.motion.waypoints.size(), 1u);
         EXPECT_DOUBLE_EQ(o.motion.waypoints[0].p_W_m.z(), 4.0);
       }},
      {"already on the ground", LandingPhase::kStart, [](PilotInputs* in, LandingState*, PilotParams*) { in->airborne = false; },
       LandingPhase::kWaitCharge, [](const PilotOutputs& o, const LandingState&) {
         EXPECT_FALSE(o.new_motion);
         EXPECT_EQ(o.motors, MotorMode::kOff);
       }},
      {"home reached, vision", LandingPhase::kReturn, [](PilotInputs* in, LandingState*, PilotParams*) { in->traj_done = true; },
       LandingPhase::kApproach, nullptr},
      {"home reached, GPS only", LandingPhase::kReturn,
       [](PilotInputs* in, LandingState*, PilotParams* p) {
         in->traj_done = true;
         p->vision_landing = false;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_FALSE(s.on_vision);
         ASSERT_TRUE(o.new_motion);
         EXPECT_LT(o.motion.v_z_mps, 0);
         EXPECT_FALSE(o.camera_on);
       }},
      {"pad valid", LandingPhase::kApproach, [&](PilotInputs* in, LandingState*, PilotParams*) { pad_seen(in); },
       LandingPhase::kAlign, [](const PilotOutputs& o, const LandingState&) {
         ASSERT_TRUE(o.new_motion);
         EXPECT_NEAR(o.motion.waypoints[0].p_W_m.x(), 0.3, 1e-12);
         EXPECT_NEAR(o.motion.waypoints[0].yaw_rad, 0.1, 1e-12);
         EXPECT_TRUE(o.camera_on);
       }},
      {"pad not found", LandingPhase::kApproach,
       [](PilotInputs* in, LandingState* s, PilotParams*) { s->since_ns = in->t_ns - 21 * kSec; }, LandingPhase::kDescend,
       [](const PilotOutputs&, const LandingState& s) {
         EXPECT_TRUE(s.fallback);
         EXPECT_EQ(s.reason, Reason::kPadNotFound);
       }},
      {"GPS lost, no pad for 5 s: the search climbs for a wider view", LandingPhase::kApproach,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->since_ns = in->t_ns - 6 * kSec;
         in->gps_aiding = false;
       },
       LandingPhase::kApproach, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.search_climb);
         ASSERT_TRUE(o.new_motion);
         EXPECT_NEAR(o.motion.waypoints[0].p_W_m.z(), 7.0, 1e-12);  // over home, the route's home at 0
       }},
      {"GPS back during the search climb: down to the approach height", LandingPhase::kApproach,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->since_ns = in->t_ns - 8 * kSec;
         s->gps_lost = s->search_climb = true;
       },
       LandingPhase::kApproach, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_FALSE(s.search_climb);
         ASSERT_TRUE(o.new_motion);
         EXPECT_NEAR(o.motion.waypoints[0].p_W_m.z(), 4.0, 1e-12);
       }},
      {"pad not found, GPS lost: the search waits for it", LandingPhase::kApproach,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->since_ns = in->t_ns - 21 * kSec;
         in->gps_aiding = false;
       },
       LandingPhase::kApproach, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.gps_lost);
         EXPECT_FALSE(s.fallback);
         EXPECT_TRUE(o.camera_on);
       }},
      {"pad not found, GPS lost past the wait: GPS fallback", LandingPhase::kApproach,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->since_ns = in->t_ns - 61 * kSec;
         in->gps_aiding = false;
       },
       LandingPhase::kDescend, [](const PilotOutputs&, const LandingState& s) {
         EXPECT_TRUE(s.fallback);
         EXPECT_EQ(s.reason, Reason::kPadNotFound);
       }},
      {"GPS back during the search: it starts again", LandingPhase::kApproach,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->since_ns = in->t_ns - 50 * kSec;
         s->gps_lost = true;
       },
       LandingPhase::kApproach, [](const PilotOutputs&, const LandingState& s) {
         EXPECT_FALSE(s.gps_lost);
         EXPECT_EQ(s.since_ns, 100 * kSec);
         EXPECT_FALSE(s.fallback);
       }},
      {"descent drifting sideways: hold the height", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState*, PilotParams*) {
         in->p_W_m = {0.1, 0, 2.5};
         in->v_W_mps = {0.6, 0.3, -0.5};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.paused);
         EXPECT_EQ(s.descent_pauses, 1);
         ASSERT_TRUE(o.new_motion);
         EXPECT_EQ(o.motion.kind, Motion::kHold);
         EXPECT_DOUBLE_EQ(o.motion.hold_p_W_m.z(), 2.5);
         EXPECT_DOUBLE_EQ(o.motion.hold_p_W_m.x(), 0.0);  // over the target, not where it drifted
       }},
      {"descent far from its target near the ground: hold above the floor", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState*, PilotParams*) { in->p_W_m = {2.0, 0, 0.3}; },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.paused);
         ASSERT_TRUE(o.new_motion);
         EXPECT_DOUBLE_EQ(o.motion.hold_p_W_m.z(), 0.5);  // descent_pause_floor_m over home
       }},
      {"paused: settled for a second, descend again", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->paused = true;
         s->descent_pauses = 1;
         s->pause_since_ns = in->t_ns - 5 * kSec;
         s->settled_since_ns = in->t_ns - 11 * kSec / 10;
         in->v_W_mps = {0.1, 0.1, 0};
         in->p_W_m = {0.2, 0.1, 2.0};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_FALSE(s.paused);
         ASSERT_TRUE(o.new_motion);
         EXPECT_EQ(o.motion.kind, Motion::kVertical);
         EXPECT_LT(o.motion.v_z_mps, 0);
       }},
      {"paused: not settled, keep holding", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->paused = true;
         s->pause_since_ns = in->t_ns - 5 * kSec;
         s->settled_since_ns = in->t_ns - 2 * kSec;
         in->v_W_mps = {0.3, 0, 0};  // above the resume limit
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.paused);
         EXPECT_EQ(s.settled_since_ns, -1);
         EXPECT_FALSE(o.new_motion);
       }},
      {"paused too long: descend anyway", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->paused = true;
         s->pause_since_ns = in->t_ns - 31 * kSec;
         in->v_W_mps = {0.4, 0, 0};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_FALSE(s.paused);
         EXPECT_TRUE(o.new_motion);
       }},
      {"pauses used up: the descent goes on", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->descent_pauses = 5;
         in->v_W_mps = {0.8, 0, 0};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_FALSE(s.paused);
         EXPECT_FALSE(o.new_motion);
       }},
      {"paused: no touch-down while holding", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         OnGround(in);
         s->paused = true;
         s->pause_since_ns = in->t_ns - kSec;
         s->touchdown_since_ns = in->t_ns - kSec;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_EQ(o.motors, MotorMode::kFly); }},
      {"over the pad", LandingPhase::kAlign,
       [&](PilotInputs* in, LandingState*, PilotParams*) {
         pad_seen(in);
         in->traj_done = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.on_vision);
         EXPECT_TRUE(o.motion.track_xy);
         EXPECT_NEAR(o.motion.hold_p_W_m.x(), 0.3, 1e-12);
       }},
      {"pad estimate moved: follow it", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         s->on_vision = true;
         s->target_W_m = {0.28, -0.2};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) {
         EXPECT_TRUE(o.update_motion);
         EXPECT_FALSE(o.new_motion);
         EXPECT_NEAR(o.motion.hold_p_W_m.x(), 0.3, 1e-12);
       }},
      {"tag loss above blind height", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->pad_age_s = 1.5;
         in->p_W_m.z() = 2.0;
         s->on_vision = true;
       },
       LandingPhase::kRetryClimb, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_EQ(s.tag_retries, 1);
         ASSERT_TRUE(o.new_motion);
         EXPECT_GT(o.motion.v_z_mps, 0);
         EXPECT_DOUBLE_EQ(o.motion.z_stop_m, 4.0);
       }},
      {"tags leave the view below the blind height: go on", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->pad_age_s = 1.5;
         in->p_W_m.z() = 0.5;
         s->on_vision = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_EQ(s.tag_retries, 0);
         EXPECT_TRUE(o.camera_on);  // 0.5 m: above camera_off_height_m
       }},
      {"the estimator's height drifted from home: the height over the pad decides", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_WP_m.z() = 0.76;  // the vertical 0.76 m off since take-off, the pad measured in it
         in->pad_age_s = 1.5;
         in->p_W_m.z() = 0.88;  // resting on the pad, 0.88 m over the home of take-off
         s->on_vision = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_EQ(s.tag_retries, 0);
         EXPECT_FALSE(o.camera_on);
       }},
      {"below the camera's last useful height: camera off, on the last estimate", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->pad_age_s = 0.6;
         in->p_W_m.z() = 0.35;
         s->on_vision = true;
         s->target_W_m = {0.3, -0.2};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_FALSE(o.camera_on);
         EXPECT_TRUE(s.on_vision);
         EXPECT_FALSE(s.fallback);
         EXPECT_FALSE(o.new_motion);
       }},
      {"retries used up: land on the last estimate", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->pad_age_s = 1.5;
         in->p_W_m.z() = 2.0;
         s->on_vision = true;
         s->tag_retries = 2;
         s->target_W_m = {0.3, -0.2};
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.fallback);
         EXPECT_FALSE(s.on_vision);
         EXPECT_EQ(s.reason, Reason::kTagLossRetriesExhausted);
         EXPECT_NEAR(o.motion.hold_p_W_m.x(), 0.3, 1e-12);  // the last pad estimate, not home
       }},
      {"the descent on vision's last centimetres: level", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_W_m.z() = 0.2;
         s->on_vision = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(o.level);
         EXPECT_EQ(s.level_since_ns, 100 * kSec);
       }},
      {"above the level height: leaning into the wind as usual", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_W_m.z() = 0.3;
         s->on_vision = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_FALSE(o.level); }},
      {"a pause holds height leaning into the wind, never level", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_W_m.z() = 0.2;
         in->v_W_mps.x() = 0.8;  // blown sideways: the descent pauses
         s->on_vision = true;
         s->level_since_ns = in->t_ns - kSec / 5;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_TRUE(s.paused);
         EXPECT_FALSE(o.level);
         EXPECT_LT(s.level_since_ns, 0);
       }},
      {"in the air level for at most touchdown_level_max_s", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_W_m.z() = 0.2;
         s->on_vision = true;
         s->level_since_ns = in->t_ns - 3 * kSec;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_FALSE(o.level); }},
      {"on the legs level until the motors stop", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         OnGround(in);
         s->on_vision = true;
         s->level_since_ns = in->t_ns - 3 * kSec;
         s->touchdown_since_ns = in->t_ns - kSec / 5;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_TRUE(o.level); }},
      {"GPS lost: the height over the pad is not the tags', not levelled", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_W_m.z() = 0.2;
         in->gps_aiding = false;
         s->on_vision = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_FALSE(o.level); }},
      {"a GPS landing is not levelled (its height over home may have wandered)", LandingPhase::kDescend,
       [&](PilotInputs* in, LandingState* s, PilotParams*) {
         pad_seen(in);
         in->p_W_m.z() = 0.2;
         s->on_vision = false;
         s->fallback = true;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_FALSE(o.level); }},
      {"touch-down held", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         OnGround(in);
         s->touchdown_since_ns = in->t_ns - kSec / 2;
       },
       LandingPhase::kWaitCharge, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_EQ(o.motors, MotorMode::kOff);
         EXPECT_NEAR(s.touchdown_W_m.z(), 0.12, 1e-12);
       }},
      {"touch-down not yet held", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         OnGround(in);
         s->touchdown_since_ns = in->t_ns - kSec / 5;
       },
       LandingPhase::kDescend, [](const PilotOutputs& o, const LandingState&) { EXPECT_EQ(o.motors, MotorMode::kFly); }},
      {"hovering still cannot be a touch-down", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         in->v_W_mps.setZero();
         in->thrust_n = 5.0;  // light (a gust lifting it), still, but the reference is with it
         s->touchdown_since_ns = in->t_ns - 5 * kSec;
       },
       LandingPhase::kDescend, nullptr},
      {"descent timeout", LandingPhase::kDescend,
       [](PilotInputs* in, LandingState* s, PilotParams*) { s->since_ns = in->t_ns - 601 * kSec; }, LandingPhase::kFailed,
       [](const PilotOutputs&, const LandingState& s) { EXPECT_EQ(s.reason, Reason::kTimeout); }},
      {"back at approach height", LandingPhase::kRetryClimb,
       [](PilotInputs* in, LandingState*, PilotParams*) { in->traj_done = true; }, LandingPhase::kApproach, nullptr},
      {"charge current", LandingPhase::kWaitCharge,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         in->airborne = false;
         in->contact = true;
         in->charge_current_a = 5.8;
         s->charge_since_ns = in->t_ns - kSec;
       },
       LandingPhase::kDone, nullptr},
      {"no current: re-land", LandingPhase::kWaitCharge,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         in->airborne = false;
         in->contact = true;
         s->since_ns = in->t_ns - 6 * kSec;
       },
       LandingPhase::kLiftOff, [](const PilotOutputs&, const LandingState& s) { EXPECT_EQ(s.relands, 1); }},
      {"no current after re-lands", LandingPhase::kWaitCharge,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         in->airborne = false;
         s->relands = 2;
         s->since_ns = in->t_ns - 6 * kSec;
       },
       LandingPhase::kFailed, [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_EQ(s.reason, Reason::kNoChargeCurrent);
         EXPECT_EQ(o.motors, MotorMode::kOff);
       }},
      {"lift-off: idle first", LandingPhase::kLiftOff,
       [](PilotInputs* in, LandingState* s, PilotParams*) { s->since_ns = in->t_ns - kSec / 2; }, LandingPhase::kLiftOff,
       [](const PilotOutputs& o, const LandingState&) {
         EXPECT_EQ(o.motors, MotorMode::kIdle);
         EXPECT_FALSE(o.new_motion);
       }},
      {"lift-off: climb", LandingPhase::kLiftOff,
       [](PilotInputs* in, LandingState* s, PilotParams*) { s->since_ns = in->t_ns - 2 * kSec; }, LandingPhase::kLiftOff,
       [](const PilotOutputs& o, const LandingState& s) {
         EXPECT_EQ(o.motors, MotorMode::kFly);
         ASSERT_TRUE(o.new_motion);
         EXPECT_DOUBLE_EQ(o.motion.z_stop_m, 1.5);
         EXPECT_TRUE(o.motion.from_estimate);
         EXPECT_TRUE(s.climb_sent);
       }},
      {"lifted, vision", LandingPhase::kLiftOff,
       [](PilotInputs* in, LandingState* s, PilotParams*) {
         s->since_ns = in->t_ns - 5 * kSec;
         s->climb_sent = true;
         in->traj_done = true;
       },
       LandingPhase::kApproach, nullptr},
      {"lifted, GPS only", LandingPhase::kLiftOff,
       [](PilotInputs* in, LandingState* s, PilotParams* p) {
         s->since_ns = in->t_ns - 5 * kSec;
         s->climb_sent = true;
         in->traj_done = true;
         p->vision_landing = false;
       },
       LandingPhase::kDescend, nullptr},
  };
  for (const LandingCase& c : cases) {
    SCOPED_TRACE(c.name);
    PilotParams p;
    PilotInputs in = Hovering();
    LandingState s;
    s.phase = c.from;
    s.since_ns = in.t_ns - kSec;
    if (c.setup) c.setup(&in, &s, &p);
    PilotOutputs out;
    StepLanding(p, r, in, &s, &out);
    EXPECT_EQ(s.phase, c.to);
    EXPECT_EQ(s.invalid_transitions, 0);
    if (c.check) c.check(out, s);
    if (c.from != c.to) Taken("landing").insert({static_cast<int32_t>(c.from), static_cast<int32_t>(c.to)});
  }
  // The other phases' timeouts, one each.
  for (LandingPhase ph : {LandingPhase::kReturn, LandingPhase::kApproach, LandingPhase::kAlign, LandingPhase::kRetryClimb}) {
    PilotParams p;
    PilotInputs in = Hovering();
    LandingState s;
    s.phase = ph;
    s.since_ns = in.t_ns - 601 * kSec;
    PilotOutputs out;
    StepLanding(p, r, in, &s, &out);
    EXPECT_EQ(s.phase, LandingPhase::kFailed) << static_cast<int>(ph);
    Taken("landing").insert({static_cast<int32_t>(ph), static_cast<int32_t>(LandingPhase::kFailed)});
  }
  {
    // Lift-off that never reaches its height.
    PilotParams p;
    p.timeout_s = 10;
    PilotInputs in = Hovering();
    LandingState s;
    s.phase = LandingPhase::kLiftOff;
    s.climb_sent = true;
    s.since_ns = in.t_ns - 11 * kSec;
    PilotOutputs out;
    StepLanding(p, r, in, &s, &out);
    EXPECT_EQ(s.phase, LandingPhase::kFailed);
    Taken("landing").insert({static_cast<int32_t>(LandingPhase::kLiftOff), static_cast<int32_t>(LandingPhase::kFailed)});
  }
  ExpectCovered(kLandingSpec);
}

// The touch-down flag (AutopilotStatus.on_ground: the estimator fuses zero velocity on it) is
// set while a touch-down is being confirmed only, not through the wait for charge current and
// the re-landing's lift-off after it (campaign run 753 @ 3100000 climbed to 90 m on it).
TEST(Autopilots, TheTouchdownFlagDoesNotOutliveTheDescent) {
  const PilotParams p;
  const Route r = TestRoute();
  PilotInputs in = Hovering();
  OnGround(&in);
  LandingState s;
  s.phase = LandingPhase::kDescend;
  s.since_ns = in.t_ns;
  PilotOutputs out;
  StepLanding(p, r, in, &s, &out);
  EXPECT_TRUE(TouchdownBeingConfirmed(s));
  in.t_ns += kSec;
  out = {};
  StepLanding(p, r, in, &s, &out);
  ASSERT_EQ(s.phase, LandingPhase::kWaitCharge);
  EXPECT_FALSE(TouchdownBeingConfirmed(s));
  // No charge current: the re-landing lifts off, with the touch-down's time still in the state.
  in.airborne = false;
  in.contact = true;
  in.t_ns += 6 * kSec;
  out = {};
  StepLanding(p, r, in, &s, &out);
  ASSERT_EQ(s.phase, LandingPhase::kLiftOff);
  EXPECT_GE(s.touchdown_since_ns, 0);
  EXPECT_FALSE(TouchdownBeingConfirmed(s));

  EmergencyState e;
  e.phase = EmergencyPhase::kDone;
  e.touchdown_since_ns = in.t_ns;
  EXPECT_FALSE(TouchdownBeingConfirmed(e));
  e.phase = EmergencyPhase::kDescend;
  EXPECT_TRUE(TouchdownBeingConfirmed(e));
}

TEST(Autopilots, EmergencyTable) {
  const PilotParams p;
  {
    SCOPED_TRACE("descend in place on the estimate");
    PilotInputs in = Hovering();
    in.p_W_m = {7, 3, 9};
    EmergencyState s;
    PilotOutputs out;
    StepEmergency(p, in, &s, &out);
    EXPECT_EQ(s.phase, EmergencyPhase::kDescend);
    EXPECT_EQ(out.motors, MotorMode::kFly);
    ASSERT_TRUE(out.new_motion);
    EXPECT_DOUBLE_EQ(out.motion.v_z_mps, -0.5);
    EXPECT_TRUE(out.motion.track_xy);
    EXPECT_DOUBLE_EQ(out.motion.hold_p_W_m.x(), 7);
    Taken("emergency").insert({0, 1});
  }
  {
    SCOPED_TRACE("estimator failed: attitude-level descent");
    PilotInputs in = Hovering();
    in.nav_status = estimator::Status::kFailed;
    EmergencyState s;
    PilotOutputs out;
    StepEmergency(p, in, &s, &out);
    EXPECT_EQ(s.phase, EmergencyPhase::kDescend);
    EXPECT_EQ(out.motors, MotorMode::kDescend);
    EXPECT_FALSE(out.new_motion);
  }
  {
    SCOPED_TRACE("on the ground already");
    PilotInputs in = Hovering();
    in.airborne = false;
    EmergencyState s;
    PilotOutputs out;
    StepEmergency(p, in, &s, &out);
    EXPECT_EQ(s.phase, EmergencyPhase::kDone);
    EXPECT_EQ(out.motors, MotorMode::kOff);
    Taken("emergency").insert({0, 2});
  }
  {
    SCOPED_TRACE("the estimate fails on the way down");
    PilotInputs in = Hovering();
    EmergencyState s;
    s.phase = EmergencyPhase::kDescend;
    s.since_ns = in.t_ns - kSec;
    s.on_nav = true;
    in.nav_status = estimator::Status::kFailed;
    PilotOutputs out;
    StepEmergency(p, in, &s, &out);
    EXPECT_EQ(out.motors, MotorMode::kDescend);
  }
  {
    SCOPED_TRACE("touch-down on near-zero velocity");
    PilotInputs in = Hovering();
    OnGround(&in);
    EmergencyState s;
    s.phase = EmergencyPhase::kDescend;
    s.since_ns = in.t_ns - 10 * kSec;
    s.on_nav = true;
    s.touchdown_since_ns = in.t_ns - kSec;
    PilotOutputs out;
    StepEmergency(p, in, &s, &out);
    EXPECT_EQ(s.phase, EmergencyPhase::kDone);
    EXPECT_EQ(out.motors, MotorMode::kOff);
    Taken("emergency").insert({1, 2});
  }
  {
    SCOPED_TRACE("sinking is not a touch-down");
    PilotInputs in = Hovering();
    in.v_W_mps = {0, 0, -0.5};
    in.thrust_n = 5;
    in.z_ref_m = 0;
    EmergencyState s;
    s.phase = EmergencyPhase::kDescend;
    s.since_ns = in.t_ns - 10 * kSec;
    s.on_nav = true;
    s.touchdown_since_ns = in.t_ns - 5 * kSec;
    PilotOutputs out;
    StepEmergency(p, in, &s, &out);
    EXPECT_EQ(s.phase, EmergencyPhase::kDescend);
  }
  ExpectCovered(kEmergencySpec);
}

// ---- battery and health -------------------------------------------------------------------------

TEST(BatteryMonitor, SagCompensationKeepsTheStateOfChargeUnderLoad) {
  BatteryMonitorParams p;
  BatteryEstimate e;
  // A rested pack at 69.2 % (3.887 V per cell), then 15 A of hover: the terminal voltage sags
  // by I (R0 + R1) once the RC branch has settled.
  ASSERT_TRUE(StepBatteryMonitor(p, 0, 3 * 3.887, 0.0, &e));
  EXPECT_NEAR(e.soc, 0.692, 0.002);
  double v_rc = 0;
  for (int i = 1; i <= 200; ++i) {  // 10 s at 20 Hz
    const double dt = 0.05;
    v_rc = std::exp(-dt / p.tau_s) * v_rc + (1 - std::exp(-dt / p.tau_s)) * 15.0 * p.r1_ohm;
    const double v = 3 * 3.887 - 15.0 * p.r0_ohm - v_rc;
    ASSERT_TRUE(StepBatteryMonitor(p, i * 50'000'000LL, v, 15.0, &e));
  }
  // A raw voltage map would read the sagged 3.79 V per cell as ≈ 57 %.
  EXPECT_NEAR(e.soc_voltage, 0.692, 0.005);
  const double used = 15.0 * 10 / 3600 / p.capacity_ah;
  EXPECT_NEAR(e.soc, 0.692 - used, 0.003);
  const double raw = SocFromCellVoltage(p, (3 * 3.887 - 15.0 * (p.r0_ohm + p.r1_ohm)) / 3);
  EXPECT_LT(raw, 0.62);
}

TEST(BatteryMonitor, RefusesNonFiniteSamples) {
  BatteryMonitorParams p;
  BatteryEstimate e;
  EXPECT_FALSE(StepBatteryMonitor(p, 0, std::nan(""), 0, &e));
  EXPECT_FALSE(StepBatteryMonitor(p, 0, -1, 0, &e));
  EXPECT_FALSE(e.initialised);
  EXPECT_STREQ(CheckBatteryMonitorParams(p), "");
  p.ocv_v.pop_back();
  EXPECT_STRNE(CheckBatteryMonitorParams(p), "");
}

TEST(Health, ThresholdsPoliciesAndGeofence) {
  HealthParams p;
  HealthState s;
  HealthInputs in;
  in.t_ns = 10 * kSec;
  in.airborne = true;
  in.last_sample_ns = {in.t_ns, in.t_ns, in.t_ns, in.t_ns, in.t_ns, -1};
  in.power_t_ns = in.t_ns;
  in.voltage_v = 3 * 3.503;  // 26.9 % at rest
  in.estimator_status = 2;
  StepHealth(p, in, &s);
  EXPECT_TRUE(s.flags & kBatteryReturn);
  EXPECT_FALSE(s.flags & kBatteryLow);
  EXPECT_FALSE(s.flags & kPolicyFailure);  // the camera is not streaming: not judged
  // The GPS goes quiet for 2 s: its policy is "continue"; the baro's is "land".
  in.t_ns += 2 * kSec;
  in.last_sample_ns = {in.t_ns, in.t_ns - 2 * kSec, in.t_ns - 2 * kSec, in.t_ns, in.t_ns, -1};
  StepHealth(p, in, &s);
  EXPECT_EQ(s.timed_out, (1u << 1) | (1u << 2));
  EXPECT_TRUE(s.flags & kPolicyLand);
  EXPECT_FALSE(s.flags & kPolicyHold);
  // The IMU stops: failure. On the ground the same timeouts raise no policy.
  in.last_sample_ns[0] = in.t_ns - kSec;
  StepHealth(p, in, &s);
  EXPECT_TRUE(s.flags & kPolicyFailure);
  in.airborne = false;
  StepHealth(p, in, &s);
  EXPECT_FALSE(s.flags & (kPolicyFailure | kPolicyLand));
  // Outside the fence.
  in.airborne = true;
  in.last_sample_ns = {in.t_ns, in.t_ns, in.t_ns, in.t_ns, in.t_ns, -1};
  in.p_W_m = {200, 0, 5};
  StepHealth(p, in, &s);
  EXPECT_TRUE(s.flags & kGeofence);
  in.estimator_status = 4;
  StepHealth(p, in, &s);
  EXPECT_TRUE(s.flags & kEstimatorFailed);
}

TEST(Health, ChargeReachedAndPreflight) {
  HealthParams p;
  HealthState s;
  HealthInputs in;
  in.t_ns = kSec;
  in.last_sample_ns.fill(in.t_ns);
  in.power_t_ns = in.t_ns;
  in.voltage_v = 3 * 4.10;
  in.contact = true;
  in.charge_current_a = 6.0;
  StepHealth(p, in, &s);
  EXPECT_TRUE(s.flags & kCharging);
  EXPECT_TRUE(s.flags & kChargeReached);
  EXPECT_TRUE(s.flags & kBatteryTakeoffOk);
  HealthState low;
  in.voltage_v = 3 * 3.6;
  StepHealth(p, in, &low);
  EXPECT_FALSE(low.flags & kChargeReached);
  EXPECT_FALSE(low.flags & kBatteryTakeoffOk);
  in.charger_state = 4;  // the charger terminated (an aged pack): reached all the same
  StepHealth(p, in, &low);
  EXPECT_TRUE(low.flags & kChargeReached);
}

}  // namespace
}  // namespace roost::autonomy

namespace roost::autonomy {
namespace {

// docs/autonomy.dot is generated (`roost autonomy dot`); a table change must regenerate it.
TEST(Master, CommittedDiagramIsCurrent) {
  std::ifstream f("docs/autonomy.dot");
  ASSERT_TRUE(f) << "docs/autonomy.dot missing: run ./build/roost autonomy dot";
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), AutonomyDot()) << "docs/autonomy.dot is stale: run ./build/roost autonomy dot";
}

}  // namespace
TEST(FlightWindow, OpensAndClosesByLocalTimeAcrossDaysAndMidnight) {
  constexpr int64_t kHour = 3'600'000'000'000;
  FlightWindow w;
  EXPECT_TRUE(FlightWindowOpen(w, 0));  // default: always open
  EXPECT_TRUE(FlightWindowOpen(w, 17 * kHour));
  w = {6.0, 20.0, 12.0};                 // 06:00-20:00, starting at noon
  EXPECT_TRUE(FlightWindowOpen(w, 0));
  EXPECT_TRUE(FlightWindowOpen(w, 8 * kHour - 1));   // 19:59:59...
  EXPECT_FALSE(FlightWindowOpen(w, 8 * kHour));      // 20:00
  EXPECT_FALSE(FlightWindowOpen(w, 17 * kHour));     // 05:00 next day
  EXPECT_TRUE(FlightWindowOpen(w, 18 * kHour));      // 06:00 next day
  EXPECT_TRUE(FlightWindowOpen(w, (6 * 24 + 2) * kHour));   // day 7, 14:00
  EXPECT_FALSE(FlightWindowOpen(w, (6 * 24 + 10) * kHour)); // day 7, 22:00
  w = {22.0, 4.0, 0.0};                  // a night window across midnight
  EXPECT_TRUE(FlightWindowOpen(w, 2 * kHour));
  EXPECT_FALSE(FlightWindowOpen(w, 12 * kHour));
  EXPECT_TRUE(FlightWindowOpen(w, 23 * kHour));
}

// The estimate's uncertainty reaching the fence is a failure policy (emergency landing in
// place): 40 m from home with a 7 m horizontal sigma is past a 60 m fence at 3 sigma.
TEST(Health, PositionUncertaintyPastTheFenceIsFlagged) {
  HealthParams p;
  p.fence_sigmas = 3.0;  // off by default
  HealthState s;
  HealthInputs in;
  in.airborne = true;
  in.estimator_status = 3;
  in.fence_radius_m = 60.0;
  in.p_W_m = Eigen::Vector3d(40.0, 0.0, 10.0);
  in.sigma_h_m = 5.0;
  StepHealth(p, in, &s);
  EXPECT_FALSE(s.flags & kPositionUncertain);
  in.sigma_h_m = 7.0;
  StepHealth(p, in, &s);
  EXPECT_TRUE(s.flags & kPositionUncertain);
  in.airborne = false;  // on the ground it does not matter
  StepHealth(p, in, &s);
  EXPECT_FALSE(s.flags & kPositionUncertain);
  in.airborne = true;
  p.fence_sigmas = 0.0;  // off
  StepHealth(p, in, &s);
  EXPECT_FALSE(s.flags & kPositionUncertain);
}

}  // namespace roost::autonomy
