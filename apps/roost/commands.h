// Subcommands of the roost CLI. Each Add* registers one subcommand and its callback.
#pragma once

#include <CLI/CLI.hpp>

namespace roost::app {

void AddSimCommand(CLI::App& app);       // roost sim
void AddRunCommand(CLI::App& app);       // roost run
void AddScheduleCommand(CLI::App& app);  // roost schedule check|slots
void AddModulesCommand(CLI::App& app);   // roost modules
void AddBenchCommand(CLI::App& app);     // roost bench scheduler

// Exit status set by the subcommand that ran (0 on success).
int ExitCode();
void SetExitCode(int code);

}  // namespace roost::app
