// Trajectory generation for 50 waypoints (planning, corridor splitting, time allocation and the
// feasibility check), and one 20 Hz sample with flatness.
#include <cmath>

#include <benchmark/benchmark.h>

#include "modules/trajectory/core/trajectory.h"

namespace roost::trajectory {
namespace {

std::vector<Waypoint> Fifty(bool hover_every_fifth) {
  std::vector<Waypoint> w;
  for (int i = 0; i < 50; ++i) {
    // A deterministic wander over a 100 m box (no RNG needed).
    const double a = 0.7 * i;
    w.push_back({Eigen::Vector3d(40 * std::sin(a) + 0.3 * i, 40 * std::cos(1.3 * a), 6 + 3 * std::sin(0.5 * a)),
                 a, (hover_every_fifth && i % 5 == 4) ? 2.0 : 0.0});
  }
  return w;
}

void BM_FlightTrajectoryPlan50(benchmark::State& state) {
  const std::vector<Waypoint> w = Fifty(state.range(0) != 0);
  Limits l;
  Trajectory t;
  Feasibility f;
  for (auto _ : state) {
    const bool ok = Plan({Eigen::Vector3d(0, 0, 5), 0.0, 0.0}, w, l, &t, &f);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["segments"] = static_cast<double>(t.segments.size());
  state.counters["duration_s"] = t.duration_s;
}
BENCHMARK(BM_FlightTrajectoryPlan50)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_FlightTrajectorySample(benchmark::State& state) {
  Limits l;
  Trajectory t;
  Feasibility f;
  Plan({Eigen::Vector3d(0, 0, 5), 0.0, 0.0}, Fifty(true), l, &t, &f);
  double time = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Evaluate(t, time, 9.80665));
    time = std::fmod(time + 0.05, t.duration_s);
  }
}
BENCHMARK(BM_FlightTrajectorySample);

}  // namespace
}  // namespace roost::trajectory
