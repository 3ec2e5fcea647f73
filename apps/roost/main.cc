// roost: the one command-line tool, with git-style subcommands.
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/roost/campaign.h"
#include "apps/roost/commands.h"
#include "runtime/config_error.h"

int main(int argc, char** argv) {
  CLI::App app{"roost: onboard autonomy for a recharging rotorcraft on a deterministic tick runtime"};
  app.require_subcommand(1);
  roost::app::AddSimCommand(app);
  roost::app::AddRunCommand(app);
  roost::app::AddWorldCommand(app);
  roost::app::AddGcsCommand(app);
  roost::app::AddScheduleCommand(app);
  roost::app::AddAutonomyCommand(app);
  roost::app::AddModulesCommand(app);
  roost::app::AddBenchCommand(app);
  roost::app::AddReplayCommand(app);
  roost::app::AddLogCommand(app);
  roost::app::AddReportCommand(app);
  roost::app::AddCalibrateCommand(app);
  roost::app::AddBaseCommand(app);
  roost::app::AddLinkCommand(app);
  roost::app::AddCampaignCommand(app);
  roost::app::SetCommandLine(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const roost::ConfigError& e) {
    std::fprintf(stderr, "roost: error: %s\n", e.what());
    return 2;
  }
  return roost::app::ExitCode();
}
