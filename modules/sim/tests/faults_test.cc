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
            "(known: duration_s, phase, sortie, start_s, type, velocity_mps)");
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
  // The file as typed, then where it was looked for (runtime/data_path.h).
  EXPECT_EQ(ErrorOf("missing.yaml").rfind("modules/sim/tests/data/missing.yaml: cannot open scenario file "
                                          "(looked in the working directory", 0),
            0u)
      << ErrorOf("missing.yaml");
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
  FaultTriggers trig;
  auto EvaluateFaults = [&trig](const Scenario& sc, int64_t t, FaultState* o) { sim::EvaluateFaults(sc, t, &trig, o); };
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
  EXPECT_EQ(f.fired_mask, 0b111u);
  EXPECT_EQ(f.active_mask, 0b110u);
}

// A fault tied to a phase starts its clock when the world first sees that sortie in that
// phase, and never fires if the phase never comes.
TEST(ScenarioTest, PhaseRelativeFaultsStartWhenTheirPhaseBegins) {
  const Scenario s = ParseScenario(R"(
faults:
  - {type: gps_outage, phase: descent, sortie: 2, start_s: 1, duration_s: 2}
  - {type: tag_occlusion, phase: approach, sortie: 5, start_s: 0, fraction: 1}
)",
                                   "inline.yaml");
  ASSERT_EQ(s.faults[0].phase, static_cast<int32_t>(SortiePhase::kDescent));
  FaultTriggers trig;
  FaultState f;
  auto at = [&](double t_s, SortiePhase ph, int32_t sortie) {
    const int64_t t = static_cast<int64_t>(t_s * 1e9);
    UpdateTriggers(s, t, ph, sortie, &trig);
    EvaluateFaults(s, t, &trig, &f);
  };
  at(10, SortiePhase::kDescent, 1);  // the first sortie's descent: not this fault's
  EXPECT_FALSE(f.gps_outage);
  at(100, SortiePhase::kMission, 2);
  at(200, SortiePhase::kDescent, 2);  // clock starts here
  EXPECT_FALSE(f.gps_outage);
  EXPECT_EQ(f.phase, static_cast<int32_t>(SortiePhase::kDescent));
  EXPECT_EQ(f.sortie, 2);
  at(201, SortiePhase::kDescent, 2);
  EXPECT_TRUE(f.gps_outage);
  at(202.5, SortiePhase::kPad, 2);  // the window holds whatever the phase is now
  EXPECT_TRUE(f.gps_outage);
  at(203, SortiePhase::kPad, 2);
  EXPECT_FALSE(f.gps_outage);
  EXPECT_EQ(f.fired_mask, 1u);
  EXPECT_EQ(f.tag_occlusion, 0.0);
}

TEST(ScenarioTest, PhaseClassificationFromMasterStateAndGeometry) {
  const PhaseParams p;
  EXPECT_EQ(ClassifyPhase(1, 0, 0, p), SortiePhase::kPad);
  EXPECT_EQ(ClassifyPhase(2, 0, 2, p), SortiePhase::kTakeoff);
  EXPECT_EQ(ClassifyPhase(4, 20, 6, p), SortiePhase::kMission);
  EXPECT_EQ(ClassifyPhase(5, 20, 6, p), SortiePhase::kReturn);
  EXPECT_EQ(ClassifyPhase(5, 1, 4, p), SortiePhase::kApproach);
  EXPECT_EQ(ClassifyPhase(7, 1, 2, p), SortiePhase::kDescent);
  EXPECT_EQ(ClassifyPhase(8, 1, 2, p), SortiePhase::kEmergency);
  EXPECT_EQ(ClassifyPhase(10, 1, 0, p), SortiePhase::kPad);
}

// Found by tests/fuzz (scenario_fuzz): a map where the scenario's name belongs threw yaml-cpp's
// TypedBadConversion out of the parser.
TEST(ScenarioTest, ValuesOfTheWrongKindAreConfigErrors) {
  for (const char* text : {"scenario: {type: wind_gust}\n", "faults:\n  - {type: [gps_outage], start_s: 1}\n",
                           "[a]: 1\n", "commands:\n  - {at_s: 1, command: [x]}\n"}) {
    try {
      ParseScenario(text, "k.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("k.yaml:"), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioTest, PhaseErrorsNameTheKey) {
  auto err = [](const std::string& text) {
    try {
      ParseScenario(text, "p.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("faults:\n  - {type: gps_outage, phase: landing, start_s: 1}\n").find("p.yaml:2: faults[0].phase: unknown phase 'landing'"),
            std::string::npos);
  EXPECT_NE(err("faults:\n  - {type: gps_outage, sortie: 2, start_s: 1}\n").find("faults[0].sortie: needs a phase"),
            std::string::npos);
}

}  // namespace
}  // namespace roost::sim
