// Estimator cost: one 1 kHz propagation, one 200 Hz covariance step, and the whole filter per
// simulated second against baselines of the same loop (sensors only; IMU only).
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
  const ErrVec q = ProcessNoiseDiagonal(fl.p, 0.005, fl.p.gust_sigma_mps);
  Cov P = fl.s.P;
  for (auto _ : state) {
    PropagateCovariance(t, q, &P);
    P *= 0.5;  // keep it bounded
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FlightEkfCovarianceStep);

// One simulated second of flight (1000 IMU, 20 GPS, 20 baro, 60 mag samples); the baseline
// runs the same sensor models without the filter.
// One simulated second of flight (1000 IMU, 20 GPS, 20 baro, 60 mag samples). Baselines in
// the same run: the sensor models alone (filter uninitialised), and the filter on the IMU only;
// (full − IMU only) / 100 is the average cost of one update including the output transfer.
enum class Feed { kAll, kImuOnly, kNone };
template <Feed kFeed>
void BM_FlightEkfSimulatedSecond(benchmark::State& state) {
  Flying fl;
  fl.w.feed_aiding = kFeed == Feed::kAll;
  EskfState idle;  // kNone feeds an uninitialised filter: it returns at once
  // Every iteration flies the same second from the same snapshot (the copy is in every variant):
  // left running, an IMU-only filter would drift to its failure limit and stop working.
  const testing::SensorWorld w0 = fl.w;
  const EskfState s0 = fl.s;
  const int64_t t0 = fl.tick;
  for (auto _ : state) {
    fl.w = w0;
    fl.s = s0;
    fl.tick = t0;
    for (int i = 0; i < 1000; ++i, ++fl.tick) {
      fl.w.Tick(fl.f, fl.tick, fl.p, kFeed == Feed::kNone ? &idle : &fl.s);
    }
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                           benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FlightEkfSimulatedSecond<Feed::kAll>)->Name("BM_FlightEkfSimulatedSecond")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlightEkfSimulatedSecond<Feed::kImuOnly>)->Name("BM_FlightEkfSimulatedSecondImuOnly")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlightEkfSimulatedSecond<Feed::kNone>)->Name("BM_FlightEkfSimulatedSecondSensorsOnlyBaseline")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roost::estimator
