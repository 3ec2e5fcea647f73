#include "runtime/plugin.h"

#include <dlfcn.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include <xxhash.h>

#include "runtime/config_error.h"
#include "runtime/data_path.h"

namespace roost {

std::string LoadedPlugin::Describe() const {
  char h[17];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(file_xxh64));
  return name + " " + version + " (" + path + ", xxh64 " + h + ")";
}

bool HashFile(const std::string& path, uint64_t* xxh64) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  XXH64_state_t* st = XXH64_createState();
  XXH64_reset(st, 0);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    XXH64_update(st, buf.data(), static_cast<size_t>(in.gcount()));
  }
  *xxh64 = XXH64_digest(st);
  XXH64_freeState(st);
  return true;
}

LoadedPlugin LoadPlugin(const std::string& path, ModuleRegistry* registry) {
  LoadedPlugin p;
  p.path = path;
  if (!HashFile(path, &p.file_xxh64)) {
    std::string where;
    if (path.find('/') == std::string::npos) {
      where = " (looked in ROOST_PLUGIN_PATH";
      for (const std::string& d : PluginSearchDirs()) where += ", " + d;
      where += ", and beside the schedule)";
    }
    throw ConfigError(path + ": cannot read plugin file" + where);
  }
  // RTLD_NOW: an unresolved symbol is an error here, not a crash in the middle of a flight.
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (h == nullptr) {
    const char* e = dlerror();
    throw ConfigError(path + ": cannot load plugin: " + (e ? e : "?") +
                      " (a plugin runs inside the roost binary it was built for)");
  }
  using InfoFn = const PluginInfo* (*)();
  auto info_fn = reinterpret_cast<InfoFn>(dlsym(h, "roost_plugin_info"));
  if (info_fn == nullptr) {
    throw ConfigError(path +
                      ": not a Roost plugin (no roost_plugin_info; define it with ROOST_PLUGIN)");
  }
  const PluginInfo* info = info_fn();
  if (info == nullptr || info->abi != kPluginAbi) {
    throw ConfigError(path + ": plugin ABI " + std::to_string(info ? info->abi : -1) +
                      ", this roost takes " + std::to_string(kPluginAbi) +
                      ": rebuild the plugin against this Roost");
  }
  if (std::strcmp(info->roost_version, kRoostVersion) != 0) {
    throw ConfigError(path + ": plugin built against Roost " + info->roost_version + ", this is " +
                      kRoostVersion + ": rebuild the plugin against this Roost");
  }
  p.name = info->name ? info->name : "";
  p.version = info->version ? info->version : "";
  ModuleRegistry mine;
  info->register_modules(&mine);
  for (const ModuleSpec& spec : mine.all()) {
    if (registry->Find(spec.type)) {
      throw ConfigError(path + ": plugin '" + p.name + "' registers module type '" + spec.type +
                        "', which already exists");
    }
    registry->Add(spec);
  }
  return p;
}

}  // namespace roost
