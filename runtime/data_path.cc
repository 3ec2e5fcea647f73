#include "runtime/data_path.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace roost {
namespace {

namespace fs = std::filesystem;

std::string ExeDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return exe.parent_path().string();
}

}  // namespace

std::vector<std::string> DataSearchDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("ROOST_DATA"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  const std::string exe_dir = ExeDir();
  if (!exe_dir.empty()) {
    dirs.push_back((fs::path(exe_dir) / ".." / "share" / "roost").lexically_normal().string());
    dirs.push_back((fs::path(exe_dir) / "share" / "roost").lexically_normal().string());
  }
  return dirs;
}

std::string ResolveDataFile(const std::string& path) {
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path, ec)) return path;
  for (const std::string& dir : DataSearchDirs()) {
    const fs::path candidate = fs::path(dir) / path;
    if (fs::exists(candidate, ec)) return candidate.string();
  }
  return path;
}

std::vector<std::string> PluginSearchDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("ROOST_PLUGIN_PATH"); env != nullptr) {
    std::string list = env;
    for (size_t start = 0; start <= list.size();) {
      const size_t end = std::min(list.find(':', start), list.size());
      if (end > start) dirs.push_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  const std::string exe_dir = ExeDir();
  if (!exe_dir.empty()) {
    dirs.push_back(
        (fs::path(exe_dir) / ".." / "lib" / "roost" / "plugins").lexically_normal().string());
  }
  return dirs;
}

std::string DataSearchNote() {
  std::string note = " (looked in the working directory";
  for (const std::string& d : DataSearchDirs()) note += ", " + d;
  return note + "; set ROOST_DATA to Roost's share/roost to look there)";
}

}  // namespace roost
