// Campaign files: the shipped default parses, bad files are refused at file:line: key, and a
// run's draw depends on the file and its index alone.
#include "modules/sim/campaign.h"

#include <gtest/gtest.h>

#include "modules/sim/faults.h"
#include "runtime/config_error.h"

namespace roost::sim {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseCampaign(text, "c.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char kSmall[] = R"(campaign: t
runs: 50
seed_base: 7
sorties: 2
wind: {mean_mps: [0, 6], gust_mps: [0, 2]}
faults:
  - {type: gps_outage, probability: 0.5, phase: [mission, descent], sortie: [1, 2], start_s: [0, 5], duration_s: [5, 60]}
  - {type: motor_efficiency, probability: 0.3, phase: mission, motor: [0, 3], factor: [0.75, 0.95]}
  - {type: wind_gust, probability: 0.3, start_s: [10, 100], duration_s: 3, velocity_mps: [[-2, -2, 0], [2, 2, 0]]}
)";

TEST(Campaign, TheShippedDefaultParses) {
  const CampaignSpec s = LoadCampaign("config/campaigns/default.yaml");
  EXPECT_GE(s.runs, 100);
  std::set<std::string> types;
  for (const auto& f : s.faults) types.insert(f.type);
  for (const auto& t : FaultTypes()) EXPECT_TRUE(types.count(t)) << "default.yaml lacks fault type " << t;
}

TEST(Campaign, DrawsAreAFunctionOfTheIndexAndReadBackAsScenarios) {
  const CampaignSpec s = ParseCampaign(kSmall, "c.yaml");
  int with_faults = 0;
  for (int i = 0; i < s.runs; ++i) {
    const RunDraw a = DrawRun(s, i), b = DrawRun(s, i);
    EXPECT_EQ(ScenarioYaml(s, a), ScenarioYaml(s, b));
    EXPECT_EQ(a.seed, 7u + static_cast<uint64_t>(i));
    EXPECT_LE(a.wind_W_mps.norm(), 6.0 + 1e-12);
    EXPECT_LE(a.gust_sigma_mps, 2.0);
    with_faults += !a.faults.empty();
    const Scenario sc = ParseScenario(ScenarioYaml(s, a), "drawn.yaml");
    ASSERT_EQ(sc.faults.size(), a.faults.size());
    for (size_t k = 0; k < a.faults.size(); ++k) {
      EXPECT_EQ(sc.faults[k].type, a.faults[k].type);
      EXPECT_EQ(sc.faults[k].phase, a.faults[k].phase);
      // Values read back exactly (shortest round-trip printing).
      EXPECT_EQ(sc.faults[k].start_ns, static_cast<int64_t>(std::llround(a.faults[k].start_s * 1e9)));
      if (a.faults[k].type == "motor_efficiency") {
        EXPECT_GE(sc.faults[k].index, 0);
        EXPECT_LE(sc.faults[k].index, 3);
        EXPECT_GE(sc.faults[k].value, 0.75);
        EXPECT_LE(sc.faults[k].value, 0.95);
      }
    }
  }
  EXPECT_GT(with_faults, 20);
  EXPECT_LT(with_faults, 50);
  // Runs differ from each other.
  EXPECT_NE(ScenarioYaml(s, DrawRun(s, 1)) + FaultsJson(DrawRun(s, 1)), ScenarioYaml(s, DrawRun(s, 2)) + FaultsJson(DrawRun(s, 2)));
}

TEST(Campaign, AirframesAreDrawnInTurnAndLeaveTheOtherDrawsAlone) {
  const CampaignSpec plain = ParseCampaign(kSmall, "c.yaml");
  const CampaignSpec three = ParseCampaign(std::string(kSmall) + "airframes: 3\n", "c.yaml");
  EXPECT_EQ(DrawRun(plain, 4).airframe_seed, 0u);
  const RunDraw a0 = DrawRun(three, 0), a1 = DrawRun(three, 1), a3 = DrawRun(three, 3);
  EXPECT_NE(a0.airframe_seed, 0u);
  EXPECT_EQ(a0.airframe_seed, a3.airframe_seed);  // run 3 flies airframe 0 again
  EXPECT_NE(a0.airframe_seed, a1.airframe_seed);
  EXPECT_LT(a0.airframe_seed, uint64_t{1} << 63);  // a valid --airframe-seed
  EXPECT_EQ(ScenarioYaml(plain, DrawRun(plain, 3)), ScenarioYaml(three, a3));
  EXPECT_EQ(DrawRun(plain, 3).wind_W_mps, a3.wind_W_mps);
  EXPECT_NE(ErrorOf(std::string(kSmall) + "airframes: 1.5\n").find("airframes"), std::string::npos);
}

TEST(Campaign, CalibrateThenFlyNeedsDrawnAirframes) {
  const CampaignSpec c = ParseCampaign(std::string(kSmall) + "airframes: 2\ncalibrate: true\ncalibration_cache: /tmp/x\n", "c.yaml");
  EXPECT_TRUE(c.calibrate);
  EXPECT_EQ(c.calibration_cache, "/tmp/x");
  EXPECT_FALSE(ParseCampaign(kSmall, "c.yaml").calibrate);
  EXPECT_NE(ErrorOf(std::string(kSmall) + "calibrate: true\n").find("calibrate: needs airframes"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kSmall) + "airframes: 2\ncalibrate: often\n").find("calibrate: expected true or false"),
            std::string::npos);
}

TEST(Campaign, ChangingOneProbabilityKeepsTheOtherFaultsDraws) {
  CampaignSpec a = ParseCampaign(kSmall, "c.yaml");
  CampaignSpec b = a;
  b.faults[0].probability = 1.0;
  for (int i = 0; i < 20; ++i) {
    auto others = [](const RunDraw& d) {
      std::string s;
      for (const auto& f : d.faults) {
        if (f.spec != 0) s += f.type + ExactNumber(f.start_s) + ";";
      }
      return s;
    };
    EXPECT_EQ(others(DrawRun(a, i)), others(DrawRun(b, i)));
  }
}

TEST(Campaign, BadFilesNameFileLineAndKey) {
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"runs: 10\nfoo: 1\n", "c.yaml:2: foo: unknown key"},
      {"runs: ten\n", "c.yaml:1: runs: 'ten' is not a number"},
      {"runs: 2.5\n", "c.yaml:1: runs: expected a whole number"},
      {"runs: [1, 2]\n", "c.yaml:1: runs: expected a whole number"},
      {"wind: {mean_mps: [4, 2]}\n", "c.yaml:1: wind.mean_mps: range [lo, hi] with hi < lo"},
      {"wind: {mean_mps: [0, 60]}\n", "c.yaml:1: wind.mean_mps: outside [0, 30]"},
      {"faults:\n  - {type: gps_eclipse}\n", "c.yaml:2: faults[0].type: unknown fault type 'gps_eclipse'"},
      {"faults:\n  - {type: gps_outage, phase: landing}\n", "c.yaml:2: faults[0].phase: unknown phase 'landing'"},
      {"faults:\n  - {type: gps_outage, probability: 2}\n", "c.yaml:2: faults[0].probability: outside [0, 1]"},
      {"faults:\n  - {type: motor_efficiency, motor: [0, 5], factor: 0.9}\n",
       "c.yaml:2: faults[0].motor: value 5 outside [0, 3] (at the range's upper end)"},
      {"faults:\n  - {type: motor_efficiency, motor: 1, factor: [0.5, 1.5]}\n", "c.yaml:2: faults[0].factor: value 1.5 outside"},
      {"faults:\n  - {type: gps_outage, speed: 3}\n", "c.yaml:2: faults[0].speed: unknown"},
      {"faults:\n  - {type: gps_outage, sortie: 2}\n", "c.yaml:2: faults[0].sortie: needs a phase"},
      {"faults: {a: 1}\n", "c.yaml:1: faults: expected a list"},
      {"mission: [a, b]\n", "c.yaml:1: mission: expected a text value"},
      {"set: nonsense\n", "c.yaml:1: set: expected instance.param=value"},
      {"runs: [unclosed\n", "c.yaml:"},
      {"- 1\n", "c.yaml:1: a campaign is a YAML map"},
  };
  for (const Case& c : cases) {
    const std::string e = ErrorOf(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected '" << c.expect << "', got '" << e << "'\n" << c.text;
  }
}

}  // namespace
}  // namespace roost::sim
