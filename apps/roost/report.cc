// `roost report RUN_DIR`: the paper's figures from a run's logs. The logged channels the figures
// need are exported to CSV under RUN_DIR/report/, then Debian's python3 with matplotlib
// (apps/report/report.py) draws them as PNG files with an HTML index.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/roost/commands.h"
#include "modules/autonomy/core/master.h"
#include "replay/replay.h"
#include "runtime/config_error.h"
#include "runtime/data_path.h"

namespace roost::app {

void AddReportCommand(CLI::App& app) {
  auto* dir = Keep<std::string>();
  auto* python = Keep<std::string>("/usr/bin/python3");
  CLI::App* cmd = app.add_subcommand(
      "report", "Draw a run's figures (master timeline with battery, touch-down scatter with the 2 sigma "
                "ellipse, trajectories, tag height error against altitude) as PNG with an HTML index");
  cmd->add_option("run_dir", *dir, "run directory of roost sim (logs and summary.json)")->required();
  cmd->add_option("--python", *python, "python3 with matplotlib (Debian's python3-matplotlib)")->capture_default_str();
  auto* keep_csv = Keep<bool>(false);
  cmd->add_flag("--csv", *keep_csv, "also keep the exported channels as CSV in the report directory (large: "
                                   "about 85 MB per flight hour)");
  cmd->callback([dir, python, keep_csv] {
    namespace fs = std::filesystem;
    std::string err;
    const auto files = replay::LogFilesOf(*dir, &err);
    if (files.empty()) throw ConfigError(*dir + ": no logs (" + err + ")");
    if (!fs::exists(*dir + "/summary.json")) throw ConfigError(*dir + "/summary.json: missing (written by roost sim)");
    const std::string out = *dir + "/report";
    // The figures are drawn from CSV exports; they stay only with --csv.
    const std::string data = *keep_csv ? out : out + "/.data";
    fs::create_directories(data);
    const std::vector<std::string> channels = {"master.status", "health.report", "estimator.nav", "vision.pad",
                                               "pilots.status"};
    std::vector<FILE*> csv(channels.size(), nullptr);
    std::vector<uint64_t> rows(channels.size(), 0);
    for (size_t c = 0; c < channels.size(); ++c) {
      csv[c] = std::fopen((data + "/" + channels[c] + ".csv").c_str(), "w");
      if (!csv[c]) throw ConfigError(data + "/" + channels[c] + ".csv: cannot create");
    }
    // Each log file is read once (camera frames make them large) and all channels come out of it.
    for (size_t i = 0; i < files.size(); ++i) {
      const std::string& path = files[i];
      std::error_code ec;
      std::fprintf(stderr, "report: reading %s (%zu of %zu, %.0f MB)\n", path.c_str(), i + 1, files.size(),
                   static_cast<double>(fs::file_size(path, ec)) / 1e6);
      logs::LogFile log;
      if (!log.Open(path, &err)) throw ConfigError(err);
      for (size_t c = 0; c < channels.size(); ++c) rows[c] += ExportChannelCsv(log, path, channels[c], csv[c], rows[c] == 0);
    }
    for (size_t c = 0; c < channels.size(); ++c) {
      std::fclose(csv[c]);
      std::printf("exported %llu rows of %s\n", static_cast<unsigned long long>(rows[c]), channels[c].c_str());
    }
    {
      // The state names for the timeline's axis, from the master's own table.
      std::string names = "{\"master_states\": [";
      for (int i = 0; i < autonomy::kMasterStates; ++i) {
        names += std::string(i ? ", " : "") + "\"" + autonomy::MasterStateName(static_cast<autonomy::MasterState>(i)) + "\"";
      }
      names += "]}\n";
      WriteTextFile(data + "/names.json", names);
    }
    const std::string script = ResolveDataFile("apps/report/report.py");
    if (!fs::exists(script)) throw ConfigError("report: apps/report/report.py not found" + DataSearchNote());
    const std::string command = *python + " '" + script + "' '" + *dir + "' '" + data + "'";
    std::fprintf(stderr, "report: drawing the figures\n");
    const int rc = std::system(command.c_str());
    if (!*keep_csv) fs::remove_all(data);
    if (rc != 0) {
      throw ConfigError("report: '" + command + "' failed (exit " + std::to_string(rc) +
                        "); is python3-matplotlib installed (scripts/setup.sh)?");
    }
    std::printf("report: %s/index.html\n", out.c_str());
  });
}

}  // namespace roost::app
