// The onboard home store: the home position (the take-off point on the pad) kept in SQLite, so a
// vehicle that reboots mid-campaign comes home to where it last took off. Written only through
// the stack's `home` output sink and read once at start into its input boundary (`input.home`),
// so a replay never touches the database and a flight replays without it.
#pragma once

#include <string>

#include "modules/io/msgs.h"
#include "runtime/module.h"

struct sqlite3;

namespace roost::io {

// The database (WAL journal, one row per stored home, the newest wins). Throws ConfigError
// naming the file on an unreadable or foreign database.
class HomeStore {
 public:
  explicit HomeStore(const std::string& path);
  ~HomeStore();
  HomeStore(const HomeStore&) = delete;
  HomeStore& operator=(const HomeStore&) = delete;
  // The newest record, or one with valid = false.
  HomeRecord Load() const;
  void Save(const HomeRecord& r);
  int64_t Count() const;

 private:
  std::string path_;
  ::sqlite3* db_ = nullptr;
};

// io.home_store (a driver in the world graph): emits the stored home on its first step and
// writes each new record from the stack's `home` sink. `path` "" keeps no database.
void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::io
