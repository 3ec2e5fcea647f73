// libFuzzer entries for the hand-written configuration parsers: mission, scenario, campaign and
// schedule files. Any text must give a parse or a ConfigError naming the file, never another
// exception (a yaml-cpp one once aborted `roost base send-mission` and threw out of a tick), a
// crash, or a sanitizer report. One binary per parser, chosen by ROOST_FUZZ_PARSER
// (tests/CMakeLists.txt, ROOST_FUZZ=ON with clang; scripts/fuzz_parsers.sh runs them).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "runtime/config_error.h"

#if ROOST_FUZZ_PARSER == 1
#include "modules/mission/mission_file.h"
#elif ROOST_FUZZ_PARSER == 2
#include "modules/sim/faults.h"
#elif ROOST_FUZZ_PARSER == 3
#include "modules/sim/campaign.h"
#include "modules/sim/faults.h"
#elif ROOST_FUZZ_PARSER == 4
#include "runtime/schedule.h"
#else
#error "ROOST_FUZZ_PARSER: 1 mission, 2 scenario, 3 campaign, 4 schedule"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
#if ROOST_FUZZ_PARSER == 1
    roost::mission::ParseMission(text, "fuzz.yaml", roost::mission::SiteOrigin{}, roost::trajectory::Limits{});
#elif ROOST_FUZZ_PARSER == 2
    roost::sim::ParseScenario(text, "fuzz.yaml");
#elif ROOST_FUZZ_PARSER == 3
    const roost::sim::CampaignSpec s = roost::sim::ParseCampaign(text, "fuzz.yaml");
    // A parsed campaign must draw and write scenarios the world accepts.
    for (int32_t i = 0; i < 3 && i < s.runs; ++i) {
      roost::sim::ParseScenario(roost::sim::ScenarioYaml(s, roost::sim::DrawRun(s, i)), "drawn.yaml");
    }
#elif ROOST_FUZZ_PARSER == 4
    roost::ParseSchedule(text, "fuzz.yaml");
#endif
  } catch (const roost::ConfigError& e) {
    // The one allowed failure; it must say where.
    if (std::string(e.what()).find("fuzz.yaml") == std::string::npos &&
        std::string(e.what()).find("drawn.yaml") == std::string::npos) {
      std::abort();
    }
  }
  return 0;
}
