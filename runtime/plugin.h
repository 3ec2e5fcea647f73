// Module plugins: shared libraries, named by a schedule's `plugins:` list, that add module types
// to the registry a graph is built from (examples/custom_module shows one, built against the
// installed SDK with find_package(Roost)).
//
// A plugin is compiled against Roost's headers and links none of Roost's libraries: its
// references to the runtime (ModuleRegistry::Add, parameter loading, message types) bind to the
// `roost` executable, which exports its symbols for this. So one runtime exists in the process,
// and a message type shared with the built-in modules is one type. A plugin built for another
// Roost version or plugin ABI is refused at load, naming the file.
//
// Identity: every loaded plugin is recorded (name, version, path, XXH64 of the file's bytes) in
// the log header; `roost replay` loads the recorded file and refuses to replay if its hash differs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/module.h"
#include "runtime/version.h"

namespace roost {

// Bumped when ModuleInit, Module, ports or the registry change shape.
inline constexpr int kPluginAbi = 1;

struct PluginInfo {
  int abi;                    // kPluginAbi the plugin was compiled with
  const char* roost_version;  // kRoostVersion the plugin was compiled with
  const char* name;           // "geofence"
  const char* version;        // the plugin's own version, "1.0.0"
  void (*register_modules)(ModuleRegistry* registry);
};

// What the log records of a loaded plugin.
struct LoadedPlugin {
  std::string name;
  std::string version;
  std::string path;         // absolute
  uint64_t file_xxh64 = 0;  // of the shared library's bytes

  // "geofence 1.0.0 (/abs/libroost_geofence.so, xxh64 0123456789abcdef)"
  std::string Describe() const;
};

// Loads the shared library at `path` (dlopen, kept loaded for the process's life; loading the
// same file again reuses it) and adds its module types to *registry. Throws ConfigError naming
// the file when it cannot be opened, lacks the entry point, was built for another ABI or Roost
// version, or registers a type that already exists.
LoadedPlugin LoadPlugin(const std::string& path, ModuleRegistry* registry);

// XXH64 of a file's bytes; false when it cannot be read.
bool HashFile(const std::string& path, uint64_t* xxh64);

}  // namespace roost

// Defines the entry point a plugin exports. In one .cc of the plugin:
//   ROOST_PLUGIN("geofence", "1.0.0", &geofence::RegisterModules)
#define ROOST_PLUGIN(NAME, VERSION, REGISTER)                                                \
  extern "C" __attribute__((visibility("default"))) const ::roost::PluginInfo*               \
  roost_plugin_info() {                                                                      \
    static const ::roost::PluginInfo info{::roost::kPluginAbi, ::roost::kRoostVersion, NAME, \
                                          VERSION, REGISTER};                                \
    return &info;                                                                            \
  }
