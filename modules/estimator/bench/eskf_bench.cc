// Estimator cost: one 1 kHz propagation, one 200 Hz covariance step, each update, and the whole
// filter per simulated second against a baseline of the same loop with the sensors only.
#include <benchmark/benchmark.h>

#include "modules/estimator/core/eskf.h"
#include "modules/estimator/tests/synthetic.h"

namespace roost::estimator {
namespace {

// A filter in steady flight: initialised and 20 s into the test profile.
struct Flying {
  testing::SensorWorld w;
  testing::FlightProfile f;
  EskfParams p;
  EskfState s;
  int64_t tick = 0;
  Flying() {
    p.calibration = w.TrueCalibration();
    RequestInit(p, 0, InitHint{}, &s);
    for (; tick < 20'000; ++tick) w.Tick(f, tick, p, &s);
  }
};

void BM_FlightEkfImuPropagation(benchmark::State& state) {
  Flying fl;
  ImuMeas m = fl.s.ring[(fl.s.ring_head + fl.s.ring_count - 1) % kImuRing];
  for (auto _ : state) {
    m.t_ns += 1'000'000;  // no aiding: nominal step, output predictor, 1/5 covariance step
    AddImu(fl.p, m, &fl.s);
  }
  benchmark::DoNotOptimize(fl.s.x.p_WI_m);
}
BENCHMARK(BM_FlightEkfImuPropagation);

void BM_FlightEkfCovarianceStep(benchmark::State& state) {
  Flying fl;
  const Transition t = MakeTransition(fl.p, fl.s.x, Eigen::Vector3d(0.3, -0.2, 9.9),
                                      Eigen::Vector3d(0.1, 0.05, -0.2), 0.005);
  const ErrVec q = ProcessNoiseDiagonal(fl.p, 0.005);
  Cov P = fl.s.P;
  for (auto _ : state) {
    PropagateCovariance(t, q, &P);
    P *= 0.5;  // keep it bounded
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FlightEkfCovarianceStep);

// An aiding sample queued at the horizon, then the IMU sample that fuses it: subtract
// BM_FlightEkfImuPropagation (and the pause/resume overhead of BM_FlightEkfPauseBaseline) for
// the update alone (the re-propagation of the output predictor
// over the 150 ms delay buffer is part of every update's cost).
template <int kKind>
void BM_FlightEkfUpdate(benchmark::State& state) {
  Flying fl;
  ImuMeas m = fl.s.ring[(fl.s.ring_head + fl.s.ring_count - 1) % kImuRing];
  const EskfState s0 = fl.s;
  const ImuMeas m0 = m;
  for (auto _ : state) {
    // Every update starts from the same flight state (restored outside the timing): repeating
    // one IMU sample for minutes would fly the state off.
    state.PauseTiming();
    fl.s = s0;
    m = m0;
    state.ResumeTiming();
    m.t_ns += 1'000'000;
    const int64_t t_meas = m.t_ns - fl.p.fusion_delay_ns;
    const Eigen::Vector3d z = PredictGpsPos(fl.s.x);
    if (kKind == 0) AddGps(fl.p, {t_meas, z, fl.s.x.v_W_mps}, &fl.s);
    if (kKind == 1) AddBaro(fl.p, {t_meas, PredictBaro(fl.s.x)}, &fl.s);
    if (kKind == 2) AddMag(fl.p, {t_meas, PredictMag(fl.s.x) + fl.p.calibration.hard_iron_M_ut}, &fl.s);
    AddImu(fl.p, m, &fl.s);
  }
  benchmark::DoNotOptimize(fl.s.x.p_WI_m);
  // Every iteration must have fused (not gated out, not late): reported so the figure is honest.
  const int k = kKind == 0 ? 0 : (kKind == 1 ? 2 : 3);
  state.counters["fused"] = static_cast<double>(fl.s.health[k].accepted - s0.health[k].accepted);
}
void BM_FlightEkfPauseBaseline(benchmark::State& state) {
  Flying fl;
  const EskfState s0 = fl.s;
  const ImuMeas m0 = fl.s.ring[(fl.s.ring_head + fl.s.ring_count - 1) % kImuRing];
  for (auto _ : state) {
    state.PauseTiming();
    fl.s = s0;
    ImuMeas m = m0;
    state.ResumeTiming();
    m.t_ns += 1'000'000;
    AddImu(fl.p, m, &fl.s);
  }
}
BENCHMARK(BM_FlightEkfPauseBaseline);
BENCHMARK(BM_FlightEkfUpdate<0>)->Name("BM_FlightEkfUpdateGps");
BENCHMARK(BM_FlightEkfUpdate<1>)->Name("BM_FlightEkfUpdateBaro");
BENCHMARK(BM_FlightEkfUpdate<2>)->Name("BM_FlightEkfUpdateMag");

// One simulated second of flight (1000 IMU, 20 GPS, 20 baro, 60 mag samples); the baseline
// runs the same sensor models without the filter.
template <bool kFilter>
void BM_FlightEkfSimulatedSecond(benchmark::State& state) {
  Flying fl;
  EskfState idle;  // the baseline feeds an uninitialised filter: it returns at once
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i, ++fl.tick) fl.w.Tick(fl.f, fl.tick, fl.p, kFilter ? &fl.s : &idle);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                           benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FlightEkfSimulatedSecond<true>)->Name("BM_FlightEkfSimulatedSecond")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlightEkfSimulatedSecond<false>)->Name("BM_FlightEkfSimulatedSecondSensorsOnlyBaseline")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roost::estimator
