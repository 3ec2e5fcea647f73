// Where Roost's shipped data is found: the schedules, configs (missions, scenarios, campaigns,
// calibrations) and report scripts that commands name by relative path
// ("schedules/roost_stack.yaml").
//
// A relative path is tried, in order:
//   1. as given, against the working directory (a checkout's root, or a user's own files);
//   2. under $ROOST_DATA, when set;
//   3. under <dir of the running binary>/../share/roost (the installed layout, GNUInstallDirs);
//   4. under <dir of the running binary>/share/roost (the build tree: build/roost beside
//      build/share/roost, a link to the source tree made by CMake).
// No path is compiled in, so an installed binary never falls back on the tree it was built from.
#pragma once

#include <string>
#include <vector>

namespace roost {

// The file to open for `path`: the first candidate that exists, else `path` unchanged (so the
// caller's "cannot open" error names what the user typed).
std::string ResolveDataFile(const std::string& path);

// The directories tried after the working directory, in order (for messages and `roost --version`).
std::vector<std::string> DataSearchDirs();

// "looked in: ., $ROOST_DATA=…, /usr/share/roost" — appended to a cannot-open error.
std::string DataSearchNote();

// Where a plugin named by file name alone is looked for: each entry of $ROOST_PLUGIN_PATH
// (':'-separated), then <dir of the running binary>/../lib/roost/plugins.
std::vector<std::string> PluginSearchDirs();

}  // namespace roost
