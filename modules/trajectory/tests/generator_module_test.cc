// trajectory.generator through the runtime: a new request continues from where the last
// reference ended (no jump in the reference while flying), except when it asks to start at the
// estimate — a take-off, whose last reference is the previous landing's, below the ground and in
// the frame of an estimate re-initialised since.
#include <gtest/gtest.h>

#include "modules/estimator/msgs.h"
#include "modules/trajectory/msgs.h"
#include "modules/trajectory/trajectory_module.h"
#include "runtime/graph.h"

namespace roost::trajectory {
namespace {

struct Generator {
  std::unique_ptr<Graph> g;
  int64_t tick = 0;
  Generator() {
    ModuleRegistry r;
    RegisterModules(&r);
    g = Graph::Build(ParseSchedule(R"(
schedule: t
inputs: [{name: request, type: roost.trajectory.TrajectoryRequest}, {name: nav, type: roost.estimator.NavState}]
instances:
  - {name: trajectory, module: trajectory.generator, rate_hz: 20}
connections:
  - {from: input.request, to: trajectory.request}
  - {from: input.nav, to: trajectory.nav}
)", "t.yaml"), r, 1);
  }
  // Runs `seconds` with the estimate at nav, the request written on the first tick if given.
  const TrajectorySetpoint& Run(double seconds, const estimator::NavState& nav, const TrajectoryRequest* req) {
    for (int64_t k = 0; k < static_cast<int64_t>(seconds * 1000); ++k, ++tick) {
      g->BeginTick(tick);
      if (k == 0 && req) {
        TrajectoryRequest r = *req;
        r.t_ns = tick * 1'000'000;
        g->WriteInput(0, &r, tick);
      }
      g->WriteInput(1, &nav, tick);
      g->Step(tick);
    }
    return *g->FindValue<TrajectorySetpoint>("trajectory.setpoint");
  }
};

TrajectoryRequest Vertical(int32_t id, double v_z, double z_stop, bool from_estimate) {
  TrajectoryRequest r;
  r.id = id;
  r.kind = RequestKind::kVertical;
  r.v_z_mps = v_z;
  r.z_stop_m = z_stop;
  r.from_estimate = from_estimate;
  return r;
}

TEST(GeneratorModule, ATakeOffStartsAtTheEstimateNotAtThePreviousLandingsReference) {
  for (const bool from_estimate : {false, true}) {
    Generator gen;
    estimator::NavState nav;
    nav.status = 2;
    nav.p_WB_m = {0.02, -0.71, 1.0};  // the landing, as the estimate of that flight had it
    const TrajectoryRequest land = Vertical(1, -0.7, -0.25, false);
    const TrajectorySetpoint& sp = gen.Run(5.0, nav, &land);
    EXPECT_NEAR(sp.p_W_m.z(), -0.25, 1e-9);  // the descent ran to below the ground
    // Charging, then the estimator re-initialised on the pad: the same vehicle is now at (0, 0).
    nav.p_WB_m = {0.0, 0.0, 0.12};
    const TrajectoryRequest climb = Vertical(2, 1.0, 5.0, from_estimate);
    const TrajectorySetpoint& first = gen.Run(0.05, nav, &climb);
    if (from_estimate) {
      EXPECT_NEAR((first.p_W_m - nav.p_WB_m).norm(), 0.0, 1e-3) << first.p_W_m.transpose();
    } else {
      // Without it the climb continues the stale reference: 0.7 m off and below the ground.
      EXPECT_NEAR(first.p_W_m.y(), -0.71, 1e-9);
      EXPECT_LT(first.p_W_m.z(), -0.2);
    }
  }
}

TEST(GeneratorModule, ThePlanStepsWithAnEstimatorReset) {
  // A vertical descent and a waypoint plan, each with the estimate stepping (-3.5, 3.8, 0) m
  // on purpose halfway: the setpoint steps by the same amount, so the vehicle is not sent back
  // to the old frame's point.
  const Eigen::Vector3d dp(-3.5, 3.8, 0.0);
  for (const bool waypoints : {false, true}) {
    SCOPED_TRACE(waypoints ? "waypoints" : "vertical");
    Generator gen;
    estimator::NavState nav;
    nav.status = 2;
    nav.p_WB_m = {0.3, -0.2, 2.0};
    TrajectoryRequest req = Vertical(1, -0.5, -0.25, true);
    if (waypoints) {
      req.kind = RequestKind::kWaypoints;
      WaypointMsg w;
      w.p_W_m = {3.0, 1.0, 2.0};
      req.waypoints.push_back(w);
    }
    const Eigen::Vector3d before = gen.Run(1.0, nav, &req).p_W_m;
    nav.reset_counter = 1;
    nav.reset_dp_W_m = dp;
    nav.p_WB_m += dp;
    const Eigen::Vector3d after = gen.Run(0.05, nav, nullptr).p_W_m;
    // 50 ms more of the plan moves the setpoint by centimetres at most; the step is the reset.
    EXPECT_LT((after - before - dp).norm(), 0.1) << (after - before).transpose();
    // And a later state of the same plan stays in the new frame.
    const Eigen::Vector3d later = gen.Run(0.5, nav, nullptr).p_W_m;
    EXPECT_LT((later - after).norm(), 1.0);
  }
}

// A reset onto a pad fix moved the vehicle, not the frame: the plan over the pad stays (shifting
// it sent the landing off with each reset, campaign 4100000 run 32).
TEST(GeneratorModule, ThePlanStaysForAResetOntoThePad) {
  Generator gen;
  estimator::NavState nav;
  nav.status = 2;
  nav.p_WB_m = {0.3, -0.2, 2.0};
  TrajectoryRequest req = Vertical(1, -0.5, -0.25, true);
  const Eigen::Vector3d before = gen.Run(1.0, nav, &req).p_W_m;
  nav.reset_counter = 1;
  nav.reset_dp_W_m = {0.5, -4.2, 0.0};
  nav.reset_onto_pad = true;
  nav.p_WB_m += nav.reset_dp_W_m;
  const Eigen::Vector3d after = gen.Run(0.05, nav, nullptr).p_W_m;
  EXPECT_LT((after - before).head<2>().norm(), 1e-9) << (after - before).transpose();
  EXPECT_LT(std::abs(after.z() - before.z()), 0.05);  // 50 ms more of the 0.5 m/s descent
}

}  // namespace
}  // namespace roost::trajectory
