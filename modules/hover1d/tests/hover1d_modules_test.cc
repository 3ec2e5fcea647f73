// The hover1d adapters through the runtime: parameters from YAML, ports, and no allocation in
// the 1 kHz modules' step().
#include <gtest/gtest.h>

#include "modules/hover1d/hover1d_modules.h"
#include "modules/hover1d/msgs.h"
#include "runtime/config_error.h"
#include "runtime/graph.h"
#include "runtime/testing/alloc_counter.h"

namespace roost::hover1d {
namespace {

ModuleRegistry Registry() {
  ModuleRegistry r;
  RegisterModules(&r);
  return r;
}

TEST(Hover1dModulesTest, EveryModuleDeclaresPortsAndLoadsDefaults) {
  const ModuleRegistry r = Registry();
  ASSERT_EQ(r.all().size(), 6u);
  for (const auto& spec : r.all()) {
    ModuleInit init("x", spec.type, YAML::Node(), {"t.yaml", "x.params"});
    auto m = spec.factory(init);
    EXPECT_FALSE(init.ports().empty()) << spec.type;
    EXPECT_FALSE(init.params_schema().empty()) << spec.type;
  }
}

TEST(Hover1dModulesTest, OneKilohertzModulesDoNotAllocateInStep) {
  const ModuleRegistry r = Registry();
  auto g = Graph::Build(ParseSchedule(R"(
schedule: t
inputs: [{name: thrust, type: roost.hover1d.ThrustCmd},
         {name: altimeter, type: roost.hover1d.AltimeterSample}]
instances:
  - {name: plant, module: hover1d.plant, rate_hz: 1000}
  - {name: est, module: hover1d.estimator, rate_hz: 1000}
connections:
  - {from: input.thrust, to: plant.thrust}
  - {from: plant.accel, to: est.accel}
  - {from: input.altimeter, to: est.altimeter}
)",
                                                "t.yaml"),
                        r, 5);
  const ThrustCmd cmd{0, 20.0};
  for (int64_t t = 0; t < 600; ++t) {
    g->BeginTick(t);
    g->WriteInput(0, &cmd, t);
    g->Step(t);
  }
  testing::ScopedAllocCounter allocs;
  for (int64_t t = 600; t < 3000; ++t) {
    g->BeginTick(t);
    g->WriteInput(0, &cmd, t);
    if (t % 50 == 0) {
      const AltimeterSample h{t * 1'000'000, 100};
      g->WriteInput(1, &h, t);
    }
    g->Step(t);
  }
  EXPECT_EQ(allocs.count(), 0);
}

TEST(Hover1dModulesTest, SeedDependsOnInstanceName) {
  ModuleInit a("plant", "hover1d.plant", YAML::Node(), {"", ""}, 1);
  ModuleInit b("plant2", "hover1d.plant", YAML::Node(), {"", ""}, 1);
  ModuleInit c("plant", "hover1d.plant", YAML::Node(), {"", ""}, 2);
  EXPECT_NE(a.seed(), b.seed());
  EXPECT_NE(a.seed(), c.seed());
  ModuleInit a2("plant", "hover1d.plant", YAML::Node(), {"", ""}, 1);
  EXPECT_EQ(a.seed(), a2.seed());
}

}  // namespace
}  // namespace roost::hover1d
