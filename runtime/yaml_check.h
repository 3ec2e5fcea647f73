// Checked reading of hand-written YAML files (missions, campaigns): every problem is a
// ConfigError "file:line: key: message", and no yaml-cpp exception escapes a check. (Parameter
// structs have their own loader, runtime/params.h; this is for files with a shape of their own.)
#pragma once

#include <cmath>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "runtime/config_error.h"

namespace roost {

class YamlChecker {
 public:
  explicit YamlChecker(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    throw ConfigError(file_ + ":" + std::to_string(line) + ": " + key + ": " + msg);
  }
  // A finite number.
  double Number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(n, key, "not a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(n, key, "'" + n.Scalar() + "' is not a number");
    }
    if (!std::isfinite(v)) Fail(n, key, "not a finite number");
    return v;
  }
  // A scalar text value (a list or a map where text belongs is refused with its key).
  std::string Text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(n, key, "expected a text value");
    return n.Scalar();
  }
  // The key node itself (yaml-cpp marks some flow values at the line of their parent).
  YAML::Node KeyNode(const YAML::Node& map, const std::string& key) const {
    for (const auto& kv : map) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.first;
    }
    return map;
  }
  // Every key of `map` is text and in `allowed`.
  void Keys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& path) const {
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) Fail(kv.first, path.empty() ? "(key)" : path, "a key must be text");
      const std::string k = kv.first.Scalar();
      if (!allowed.count(k)) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        Fail(kv.first, path.empty() ? k : path + "." + k, "unknown key (allowed: " + known + ")");
      }
    }
  }

 private:
  std::string file_;
};

}  // namespace roost
