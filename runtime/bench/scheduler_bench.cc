// Dispatch overhead of the tick runtime (issue: ≤ 20 ns per module call, ≤ 100 ns per tick for
// an empty 4-group graph). Baselines in the same run: a bare virtual call through the same
// container, so the figure is read against what the machine does anyway.
#include <benchmark/benchmark.h>

#include <string>

#include "runtime/graph.h"
#include "runtime/schedule.h"

namespace roost {
namespace {

struct Empty {
  int32_t v = 0;
  static constexpr std::string_view kTypeName = "roost.bench.Empty";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "v", s.v);
  }
};

class NopModule final : public Module {
 public:
  explicit NopModule(ModuleInit&) {}
  void Step(const TickContext& ctx) override { benchmark::DoNotOptimize(ctx.tick); }
};

// Reads an input and writes an output: a port round trip per call.
class RelayModule final : public Module {
 public:
  explicit RelayModule(ModuleInit& init) {
    init.Declare("in", &in_);
    init.Declare("out", &out_);
  }
  void Step(const TickContext& ctx) override { out_.Write({in_.Get().v + 1}, ctx); }

 private:
  Input<Empty> in_;
  Output<Empty> out_;
};

class SourceModule final : public Module {
 public:
  explicit SourceModule(ModuleInit& init) { init.Declare("out", &out_); }
  void Step(const TickContext& ctx) override {
    out_.Write({static_cast<int32_t>(ctx.tick)}, ctx);
  }

 private:
  Output<Empty> out_;
};

ModuleRegistry BenchRegistry() {
  ModuleRegistry r;
  r.Add({"bench.nop", "", &Make<NopModule>});
  r.Add({"bench.relay", "", &Make<RelayModule>});
  r.Add({"bench.source", "", &Make<SourceModule>});
  return r;
}

std::unique_ptr<Graph> NopGraph(int per_group, bool four_groups) {
  std::string y = "schedule: bench\ninstances:\n";
  const int rates[] = {1000, 200, 60, 20};
  for (int g = 0; g < (four_groups ? 4 : 1); ++g) {
    for (int i = 0; i < per_group; ++i) {
      y += "  - {name: n" + std::to_string(g) + "_" + std::to_string(i) +
           ", module: bench.nop, rate_hz: " + std::to_string(rates[g]) + "}\n";
    }
  }
  static const ModuleRegistry reg = BenchRegistry();
  return Graph::Build(ParseSchedule(y, "bench.yaml"), reg);
}

// Per module call: 64 empty modules in the 1 kHz group; time per tick / 64.
void BM_ModuleCall(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto g = NopGraph(n, false);
  int64_t t = 0;
  for (auto _ : state) {
    g->BeginTick(t);
    g->Step(t);
    ++t;
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["ns_per_call"] = benchmark::Counter(
      static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate |
                                                        benchmark::Counter::kInvert);
}
BENCHMARK(BM_ModuleCall)->Arg(64);

// Baseline: the same number of virtual calls through a plain vector, no scheduler.
void BM_BaselineVirtualCall(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<Module>> mods;
  ModuleInit init("x", "bench.nop", YAML::Node(), {"", ""});
  for (int i = 0; i < n; ++i) mods.push_back(std::make_unique<NopModule>(init));
  std::vector<Module*> ptrs;
  for (auto& m : mods) ptrs.push_back(m.get());
  int64_t t = 0;
  for (auto _ : state) {
    const TickContext ctx{t, t * 1'000'000, 1'000'000, 1000};
    for (Module* m : ptrs) m->Step(ctx);
    ++t;
  }
  state.counters["ns_per_call"] = benchmark::Counter(
      static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate |
                                                        benchmark::Counter::kInvert);
}
BENCHMARK(BM_BaselineVirtualCall)->Arg(64);

// Per tick: an empty 4-group graph (one empty module per group), the scheduler's own cost.
void BM_EmptyTick4Groups(benchmark::State& state) {
  auto g = NopGraph(1, true);
  int64_t t = 0;
  for (auto _ : state) {
    g->BeginTick(t);
    g->Step(t);
    ++t;
  }
  state.counters["ns_per_tick"] = benchmark::Counter(
      static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EmptyTick4Groups);

// Per tick with ports: a source and a chain of relays at 1 kHz, plus the per-tick digest of
// every written channel (what the log recorder will request).
void BM_RelayChainTick(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::string y = "schedule: bench\ninstances:\n  - {name: src, module: bench.source, rate_hz: 1000}\n";
  std::string c = "connections:\n";
  for (int i = 0; i < n; ++i) {
    y += "  - {name: r" + std::to_string(i) + ", module: bench.relay, rate_hz: 1000}\n";
    c += "  - {from: " + (i == 0 ? std::string("src") : "r" + std::to_string(i - 1)) +
         ".out, to: r" + std::to_string(i) + ".in}\n";
  }
  static const ModuleRegistry reg = BenchRegistry();
  auto g = Graph::Build(ParseSchedule(y + c, "bench.yaml"), reg);
  const bool digest = state.range(1) != 0;
  int64_t t = 0;
  uint64_t d = 0;
  for (auto _ : state) {
    g->BeginTick(t);
    g->Step(t);
    if (digest) d ^= g->TickDigest();
    ++t;
  }
  benchmark::DoNotOptimize(d);
  state.counters["ns_per_tick"] = benchmark::Counter(
      static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RelayChainTick)->Args({16, 0})->Args({16, 1});

}  // namespace
}  // namespace roost
