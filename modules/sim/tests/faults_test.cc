#include "modules/sim/faults.h"

#include <gtest/gtest.h>

#include "runtime/config_error.h"

namespace roost::sim {
namespace {

std::string ErrorOf(const std::string& file) {
  try {
    LoadScenario("modules/sim/tests/data/" + file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ScenarioTest, ShippedScenariosLoad) {
  const Scenario s = LoadScenario("config/scenarios/everything.yaml");
  EXPECT_EQ(s.faults.size(), FaultTypes().size());  // one of every type
  EXPECT_NO_THROW(LoadScenario("config/scenarios/gps_outage.yaml"));
}

TEST(ScenarioTest, BadScenariosNameFileLineAndKey) {
  EXPECT_EQ(ErrorOf("bad_key.yaml"),
            "modules/sim/tests/data/bad_key.yaml:4: faults[1].velocity: unknown parameter "
            "(known: duration_s, start_s, type, velocity_mps)");
  EXPECT_EQ(ErrorOf("bad_value.yaml"),
            "modules/sim/tests/data/bad_value.yaml:5: faults[0].motor: value 7 outside [0, 3]");
  EXPECT_NE(ErrorOf("bad_type.yaml").find("bad_type.yaml:3: faults[0].type: unknown fault type "
                                          "'gps_eclipse' (known: gps_outage, gps_jump"),
            std::string::npos)
      << ErrorOf("bad_type.yaml");
  EXPECT_EQ(ErrorOf("no_start.yaml"), "modules/sim/tests/data/no_start.yaml:3: faults[0].start_s: required");
  EXPECT_EQ(ErrorOf("bad_unit.yaml"),
            "modules/sim/tests/data/bad_unit.yaml:3: faults[0].extra_resistance_ohm: '50 mohm' is "
            "not a valid number");
  EXPECT_EQ(ErrorOf("missing.yaml"), "modules/sim/tests/data/missing.yaml: cannot open scenario file");
}

TEST(ScenarioTest, FaultsAreActiveExactlyInTheirWindow) {
  const Scenario s = ParseScenario(R"(
faults:
  - {type: gps_outage, start_s: 1, duration_s: 0.5}
  - {type: motor_efficiency, start_s: 2, motor: 3, factor: 0.5}
  - {type: motor_efficiency, start_s: 3, motor: 3, factor: 0.5}
)",
                                   "inline.yaml");
  FaultState f;
  EvaluateFaults(s, 999'999'999, &f);
  EXPECT_FALSE(f.gps_outage);
  EvaluateFaults(s, 1'000'000'000, &f);
  EXPECT_TRUE(f.gps_outage);
  EvaluateFaults(s, 1'499'999'999, &f);
  EXPECT_TRUE(f.gps_outage);
  EvaluateFaults(s, 1'500'000'000, &f);
  EXPECT_FALSE(f.gps_outage);
  EvaluateFaults(s, 2'500'000'000, &f);
  EXPECT_EQ(f.motor_efficiency[3], 0.5);
  EvaluateFaults(s, 9'000'000'000'000, &f);  // "forever"
  EXPECT_EQ(f.motor_efficiency[3], 0.25);
  EXPECT_EQ(f.motor_efficiency[0], 1.0);
}

}  // namespace
}  // namespace roost::sim
