// The one error type of configuration loading (schedules, parameters, missions). It is thrown
// only while a graph is being built, never inside a tick, and its message always names the file,
// and where known the line and key, that is wrong.
//
// Exceptions are a deliberate exception to Google style here: yaml-cpp reports through them, and
// load-time code that unwinds on the first bad key stays short and keeps every message specific.
#pragma once

#include <stdexcept>
#include <string>

namespace roost {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace roost
