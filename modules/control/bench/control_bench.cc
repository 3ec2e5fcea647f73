// Controller cost per tick: the 1 kHz attitude + rate + mixer chain and the 200 Hz position loop.
#include <benchmark/benchmark.h>

#include "modules/control/core/control.h"

namespace roost::control {
namespace {

void BM_FlightControlAttitudeTick(benchmark::State& state) {
  VehicleModel m;
  AttitudeGains g;
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Vector3d w(0.1, -0.2, 0.05);
  for (auto _ : state) {
    const AttitudeCommand c = AttitudeControl(m, g, Eigen::Vector3d(1.0, -0.5, 0.3), 0.7, Eigen::Vector3d::Zero(), q);
    const Eigen::Vector3d tau = RateControl(m, g, c.omega_ref_B_radps, w);
    const MixerOutput o = Mix(m, c.thrust_n, tau);
    benchmark::DoNotOptimize(o);
    w.x() += 1e-9;
  }
}
BENCHMARK(BM_FlightControlAttitudeTick);

void BM_FlightControlPositionTick(benchmark::State& state) {
  PositionGains g;
  PositionState s;
  Reference r;
  r.p_W_m = Eigen::Vector3d(1, 2, 5);
  r.v_W_mps = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector3d p(0.9, 2.1, 5.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(PositionControl(g, 9.80665, 0.005, r, p, r.v_W_mps, &s));
    p.x() += 1e-9;
  }
}
BENCHMARK(BM_FlightControlPositionTick);

}  // namespace
}  // namespace roost::control
