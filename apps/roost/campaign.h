// Monte Carlo fault campaigns: outcome classification and the outcome lines (docs/CAMPAIGNS.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "modules/sim/campaign.h"

namespace roost::app {

enum class OutcomeClass : int32_t { kNominal = 0, kDegraded = 1, kFailure = 2, kUnsurvivable = 3 };
const char* OutcomeClassName(OutcomeClass c);

struct RunOutcome {
  int32_t run = 0;
  uint64_t seed = 0;
  OutcomeClass cls = OutcomeClass::kNominal;
  std::string reason;
  std::string digest, final_state;
  int32_t sorties = 0, off_pad = 0, emergency = 0, fallbacks = 0;
  double max_distance_m = 0;
  std::string fired = "[]", touchdowns = "[]";  // JSON arrays
};

// A run's class from its summary.json and its exit status (0 or 4 for a crash the run survived
// to report; anything else is a process error).
RunOutcome ClassifyRun(const sim::CampaignSpec& spec, const sim::RunDraw& d, const std::string& summary_json,
                       int exit_status);
// The copy-paste command that reproduces run `index`.
std::string RunCommand(const std::string& campaign_file, int32_t index, uint64_t seed_base);
// One outcome line (JSON, no timings: equal bytes however the campaign ran).
std::string OutcomeLine(const sim::CampaignSpec& spec, const sim::RunDraw& d, const RunOutcome& o);
// The summary table: classes, pad landings, outcomes per fault type and per phase, failures.
std::string CampaignSummary(const std::vector<std::string>& outcome_lines);
// Lines of an outcomes.jsonl; throws ConfigError naming file:line on a line that is not one.
std::vector<std::string> ReadOutcomeLines(const std::string& path);

// Fields of our own flat JSON (summary.json, outcome lines): the raw value text, a string's
// contents, a number.
std::string JsonRaw(const std::string& text, const std::string& key);
std::string JsonText(const std::string& text, const std::string& key);
double JsonNumber(const std::string& text, const std::string& key, double fallback);

void AddCampaignCommand(CLI::App& app);  // roost campaign FILE | merge | compare

}  // namespace roost::app
