// Reading the calibration tools' YAML files with errors that name the file, line and key.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "runtime/config_error.h"

namespace roost::app {

inline YAML::Node LoadYaml(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot read");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

template <class T>
T Required(const YAML::Node& n, const std::string& key, const std::string& file) {
  if (!n[key]) throw ConfigError(file + ": " + key + ": required");
  try {
    return n[key].as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(file + ":" + std::to_string(n[key].Mark().line + 1) + ": " + key +
                      ": not a valid value");
  }
}

}  // namespace roost::app
