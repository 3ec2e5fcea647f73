#include "modules/io/home_store.h"

#include <deque>
#include <memory>

#include <sqlite3.h>

#include "runtime/config_error.h"
#include "runtime/io_facility.h"

namespace roost::io {
namespace {

void Exec(sqlite3* db, const std::string& path, const char* sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string e = msg ? msg : "?";
    sqlite3_free(msg);
    throw ConfigError(path + ": " + e);
  }
}

}  // namespace

HomeStore::HomeStore(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string e = db_ ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    db_ = nullptr;
    throw ConfigError(path + ": home store: " + e);
  }
  try {
    Exec(db_, path_, "PRAGMA journal_mode=WAL;");
    Exec(db_, path_,
         "CREATE TABLE IF NOT EXISTS home (id INTEGER PRIMARY KEY, t_ns INTEGER NOT NULL, lat_e7 INTEGER NOT NULL, "
         "lon_e7 INTEGER NOT NULL, alt_mm INTEGER NOT NULL, yaw_rad REAL NOT NULL);");
  } catch (...) {
    // A foreign or unreadable file: refused, and the handle closed (the destructor will not run).
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

HomeStore::~HomeStore() { sqlite3_close(db_); }

HomeRecord HomeStore::Load() const {
  HomeRecord r;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT t_ns, lat_e7, lon_e7, alt_mm, yaw_rad FROM home ORDER BY id DESC LIMIT 1;", -1,
                         &st, nullptr) != SQLITE_OK) {
    throw ConfigError(path_ + ": home store: " + sqlite3_errmsg(db_));
  }
  if (sqlite3_step(st) == SQLITE_ROW) {
    r.valid = true;
    r.t_ns = 0;  // the stored time belongs to another run; this record enters at tick 0
    r.lat_e7 = sqlite3_column_int(st, 1);
    r.lon_e7 = sqlite3_column_int(st, 2);
    r.alt_mm = sqlite3_column_int(st, 3);
    r.yaw_rad = static_cast<float>(sqlite3_column_double(st, 4));
  }
  sqlite3_finalize(st);
  return r;
}

void HomeStore::Save(const HomeRecord& r) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "INSERT INTO home (t_ns, lat_e7, lon_e7, alt_mm, yaw_rad) VALUES (?, ?, ?, ?, ?);", -1,
                         &st, nullptr) != SQLITE_OK) {
    throw ConfigError(path_ + ": home store: " + sqlite3_errmsg(db_));
  }
  sqlite3_bind_int64(st, 1, r.t_ns);
  sqlite3_bind_int(st, 2, r.lat_e7);
  sqlite3_bind_int(st, 3, r.lon_e7);
  sqlite3_bind_int(st, 4, r.alt_mm);
  sqlite3_bind_double(st, 5, r.yaw_rad);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) throw ConfigError(path_ + ": home store: " + sqlite3_errmsg(db_));
}

int64_t HomeStore::Count() const {
  sqlite3_stmt* st = nullptr;
  int64_t n = 0;
  if (sqlite3_prepare_v2(db_, "SELECT COUNT(*) FROM home;", -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
    n = sqlite3_column_int64(st, 0);
  }
  sqlite3_finalize(st);
  return n;
}

namespace {

struct HomeStoreParams {
  std::string path;  // "" = no database
  static constexpr std::string_view kTypeName = "roost.io.HomeStoreParams";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "path", s.path, {.doc = "SQLite file of the home store; empty: none (nothing stored, nothing read)"});
  }
};

// The database is read once at construction, before the first tick; each write runs on the
// runtime's I/O facility and its outcome is taken up one step later.
class HomeStoreModule final : public Module {
 public:
  explicit HomeStoreModule(ModuleInit& init) : p_(init.Params<HomeStoreParams>()), io_(init.io()) {
    if (!p_.path.empty()) {
      store_ = std::make_shared<HomeStore>(p_.path);
      loaded_ = store_->Load();
    }
    init.Declare("save", &save_);
    init.Declare("home", &home_);
    init.Declare("status", &status_);
  }
  void Step(const TickContext& ctx) override {
    if (!sent_) {  // the first step of its group (not tick 0: the group has a phase)
      sent_ = true;
      HomeRecord r = loaded_;
      r.t_ns = ctx.t_ns;
      home_.Write(r, ctx);
    }
    TakeUp(ctx);
    // A new record from the stack's sink: stored as it arrives (one per take-off).
    if (store_ && save_.seq() != saved_seq_) {
      saved_seq_ = save_.seq();
      if (save_.Get().valid) {
        auto error = std::make_shared<std::string>();
        const int64_t step_ticks = ctx.rate_hz > 0 ? 1000 / ctx.rate_hz : 1;
        IoFacility::Ticket t =
            io_.Post(ctx.tick, step_ticks, [store = store_, r = save_.Get(), error] {
              try {
                store->Save(r);
              } catch (const std::exception& e) {
                *error = e.what();
                if (error->empty()) *error = "home store write failed";
              }
            });
        pending_.push_back({t, std::move(error)});
      }
    }
  }

 private:
  // A failed write (disk full, a locked or corrupted file) is counted and named in the driver's
  // status; the vehicle flies on with the home it has.
  void TakeUp(const TickContext& ctx) {
    while (!pending_.empty() && io_.Ready(&pending_.front().ticket, ctx.tick)) {
      io::DriverStatus& st = status_.Mutable();
      ++st.operations;
      if (!pending_.front().error->empty()) {
        ++st.errors;
        ++st.lost;
        st.last_error = *pending_.front().error;
      }
      st.t_ns = ctx.t_ns;
      status_.Commit(ctx);
      pending_.pop_front();
    }
  }
  struct Pending {
    IoFacility::Ticket ticket;
    std::shared_ptr<std::string> error;
  };
  HomeStoreParams p_;
  IoFacility& io_;
  std::shared_ptr<HomeStore> store_;
  HomeRecord loaded_;
  int64_t saved_seq_ = 0;
  bool sent_ = false;
  std::deque<Pending> pending_;
  Input<HomeRecord> save_;
  Output<HomeRecord> home_;
  Output<DriverStatus> status_;
};

}  // namespace

void RegisterModules(ModuleRegistry* r) {
  r->Add({"io.home_store",
          "world/driver: the onboard home store (SQLite): the stored home into the input boundary at start, each new "
          "take-off point from the home sink into the database",
          &Make<HomeStoreModule>});
}

}  // namespace roost::io
