#include "modules/link/stores.h"

#include <sqlite3.h>

#include "runtime/config_error.h"
#include "runtime/wire.h"

namespace roost::link {
namespace {

constexpr uint64_t kCounterBlock = 1000;

// A prepared statement that finalises itself.
class Stmt {
 public:
  Stmt(LinkDb* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db->db(), sql, -1, &st_, nullptr) != SQLITE_OK) db->Fail(sql);
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt& Bind(int i, int64_t v) {
    sqlite3_bind_int64(st_, i, v);
    return *this;
  }
  Stmt& Bind(int i, const std::string& v) {
    sqlite3_bind_blob(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  bool Row() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) db_->Fail("step");
    return false;
  }
  void Run() { Row(); }
  int64_t Int(int c) { return sqlite3_column_int64(st_, c); }
  std::string Bytes(int c) {
    const void* p = sqlite3_column_blob(st_, c);
    return std::string(static_cast<const char*>(p), static_cast<size_t>(sqlite3_column_bytes(st_, c)));
  }

 private:
  LinkDb* db_;
  sqlite3_stmt* st_ = nullptr;
};

const char* kLinkSchema =
    "CREATE TABLE IF NOT EXISTS link_kv (key TEXT PRIMARY KEY, value INTEGER NOT NULL);"
    "CREATE TABLE IF NOT EXISTS link_guard (sender INTEGER PRIMARY KEY, counter INTEGER NOT NULL);";

}  // namespace

LinkDb::LinkDb(const std::string& path, const char* what, const char* schema_sql) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string e = db_ ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    db_ = nullptr;
    throw ConfigError(path + ": " + what + ": " + e);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    Exec("PRAGMA journal_mode=WAL;");
    Exec("PRAGMA synchronous=FULL;");  // an acknowledged record must survive a power cut
    Exec(kLinkSchema);
    Exec(schema_sql);
  } catch (...) {
    sqlite3_close(db_);  // refused (a foreign file): the destructor will not run
    db_ = nullptr;
    throw;
  }
}

LinkDb::~LinkDb() { sqlite3_close(db_); }

void LinkDb::Fail(const std::string& what) const {
  throw ConfigError(path_ + ": " + what + ": " + (db_ ? sqlite3_errmsg(db_) : "closed"));
}

void LinkDb::Exec(const char* sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string e = msg ? msg : "?";
    sqlite3_free(msg);
    throw ConfigError(path_ + ": " + e);
  }
}

void LinkDb::Begin() { Exec("BEGIN IMMEDIATE;"); }
void LinkDb::Commit() { Exec("COMMIT;"); }

int64_t LinkDb::GetValue(const char* key, int64_t otherwise) {
  Stmt q(this, "SELECT value FROM link_kv WHERE key = ?;");
  q.Bind(1, std::string(key));
  return q.Row() ? q.Int(0) : otherwise;
}

void LinkDb::SetValue(const char* key, int64_t value) {
  Stmt w(this, "INSERT OR REPLACE INTO link_kv (key, value) VALUES (?, ?);");
  w.Bind(1, std::string(key)).Bind(2, value).Run();
}

uint64_t LinkDb::NextCounter() {
  if (next_ >= block_end_) {
    // Reserve the next block before using any of it: after a crash the unused rest is skipped.
    const int64_t base = GetValue("counter_next", 1);
    SetValue("counter_next", base + static_cast<int64_t>(kCounterBlock));
    next_ = static_cast<uint64_t>(base);
    block_end_ = next_ + kCounterBlock;
  }
  return next_++;
}

ReplayGuard LinkDb::LoadGuard() const {
  ReplayGuard g;
  Stmt q(const_cast<LinkDb*>(this), "SELECT sender, counter FROM link_guard;");
  while (q.Row()) g.Accept(static_cast<uint32_t>(q.Int(0)), static_cast<uint64_t>(q.Int(1)));
  return g;
}

void LinkDb::SaveGuard(uint32_t sender, uint64_t counter) {
  Stmt w(this, "INSERT OR REPLACE INTO link_guard (sender, counter) VALUES (?, ?);");
  w.Bind(1, sender).Bind(2, static_cast<int64_t>(counter)).Run();
}

// ---- vehicle -------------------------------------------------------------------------------------

VehicleStore::VehicleStore(const std::string& path)
    : LinkDb(path, "onboard payload store",
             "CREATE TABLE IF NOT EXISTS records (id INTEGER PRIMARY KEY AUTOINCREMENT, t_ns INTEGER NOT NULL, "
             "sortie INTEGER NOT NULL, waypoint INTEGER NOT NULL, record BLOB NOT NULL);"
             "CREATE TABLE IF NOT EXISTS commands (id INTEGER PRIMARY KEY, type INTEGER NOT NULL, "
             "payload BLOB NOT NULL);") {}

uint64_t VehicleStore::Add(io::PayloadRecord r) {
  Begin();
  int64_t id = 1;
  {
    Stmt q(this, "SELECT seq FROM sqlite_sequence WHERE name = 'records';");
    if (q.Row()) id = q.Int(0) + 1;
  }
  r.record_id = static_cast<uint64_t>(id);
  Stmt w(this, "INSERT INTO records (id, t_ns, sortie, waypoint, record) VALUES (?, ?, ?, ?, ?);");
  w.Bind(1, id).Bind(2, r.t_ns).Bind(3, r.sortie).Bind(4, r.waypoint).Bind(5, wire::Encode(r)).Run();
  Commit();
  return r.record_id;
}

std::vector<io::PayloadRecord> VehicleStore::Pending(int limit, uint64_t after_id) {
  std::vector<io::PayloadRecord> out;
  Stmt q(this, "SELECT id, record FROM records WHERE id > ? ORDER BY id LIMIT ?;");
  q.Bind(1, static_cast<int64_t>(after_id)).Bind(2, limit);
  while (q.Row()) {
    io::PayloadRecord r;
    if (!wire::Decode(q.Bytes(1), &r)) Fail("record " + std::to_string(q.Int(0)) + " does not decode");
    out.push_back(std::move(r));
  }
  return out;
}

int64_t VehicleStore::PendingCount() {
  Stmt q(this, "SELECT COUNT(*) FROM records;");
  q.Row();
  return q.Int(0);
}

void VehicleStore::Acknowledge(uint64_t record_id, uint32_t base_sender, uint64_t counter) {
  Begin();
  Stmt(this, "DELETE FROM records WHERE id = ?;").Bind(1, static_cast<int64_t>(record_id)).Run();
  SaveGuard(base_sender, counter);
  Commit();
}

bool VehicleStore::AddCommand(const Command& c, uint32_t base_sender, uint64_t counter) {
  Begin();
  Stmt w(this, "INSERT OR IGNORE INTO commands (id, type, payload) VALUES (?, ?, ?);");
  w.Bind(1, static_cast<int64_t>(c.id)).Bind(2, static_cast<int64_t>(c.type)).Bind(3, c.payload).Run();
  const bool added = sqlite3_changes(db()) > 0;
  SaveGuard(base_sender, counter);
  Commit();
  return added;
}

std::vector<Command> VehicleStore::Commands(uint64_t after_id) {
  std::vector<Command> out;
  Stmt q(this, "SELECT id, type, payload FROM commands WHERE id > ? ORDER BY id;");
  q.Bind(1, static_cast<int64_t>(after_id));
  while (q.Row()) out.push_back({static_cast<uint64_t>(q.Int(0)), static_cast<FrameType>(q.Int(1)), q.Bytes(2)});
  return out;
}

// ---- base ----------------------------------------------------------------------------------------

BaseStore::BaseStore(const std::string& path)
    : LinkDb(path, "base station store",
             "CREATE TABLE IF NOT EXISTS records (vehicle INTEGER NOT NULL, record_id INTEGER NOT NULL, "
             "received_unix_s INTEGER NOT NULL, t_ns INTEGER NOT NULL, sortie INTEGER NOT NULL, "
             "waypoint INTEGER NOT NULL, record BLOB NOT NULL, PRIMARY KEY (vehicle, record_id));"
             "CREATE TABLE IF NOT EXISTS outbox (id INTEGER PRIMARY KEY AUTOINCREMENT, type INTEGER NOT NULL, "
             "payload BLOB NOT NULL, delivered INTEGER NOT NULL DEFAULT 0);") {}

bool BaseStore::Add(const io::PayloadRecord& r, uint32_t sender, uint64_t counter, int64_t now_unix_s) {
  Begin();
  Stmt w(this,
         "INSERT OR IGNORE INTO records (vehicle, record_id, received_unix_s, t_ns, sortie, waypoint, record) "
         "VALUES (?, ?, ?, ?, ?, ?, ?);");
  w.Bind(1, sender).Bind(2, static_cast<int64_t>(r.record_id)).Bind(3, now_unix_s).Bind(4, r.t_ns);
  w.Bind(5, r.sortie).Bind(6, r.waypoint).Bind(7, wire::Encode(r)).Run();
  const bool added = sqlite3_changes(db()) > 0;
  SaveGuard(sender, counter);
  Commit();
  return added;
}

int64_t BaseStore::Count() {
  Stmt q(this, "SELECT COUNT(*) FROM records;");
  q.Row();
  return q.Int(0);
}

std::vector<StoredRecord> BaseStore::All() {
  std::vector<StoredRecord> out;
  Stmt q(this, "SELECT vehicle, record_id, received_unix_s, record FROM records ORDER BY vehicle, record_id;");
  while (q.Row()) {
    StoredRecord s;
    if (!wire::Decode(q.Bytes(3), &s.record)) {
      Fail("record " + std::to_string(q.Int(1)) + " of vehicle " + std::to_string(q.Int(0)) + " does not decode");
    }
    s.received_unix_s = q.Int(2);
    out.push_back(std::move(s));
  }
  return out;
}

uint64_t BaseStore::QueueCommand(FrameType type, const std::string& payload) {
  Stmt w(this, "INSERT INTO outbox (type, payload) VALUES (?, ?);");
  w.Bind(1, static_cast<int64_t>(type)).Bind(2, payload).Run();
  return static_cast<uint64_t>(sqlite3_last_insert_rowid(db()));
}

std::vector<Command> BaseStore::Undelivered() {
  std::vector<Command> out;
  Stmt q(this, "SELECT id, type, payload FROM outbox WHERE delivered = 0 ORDER BY id;");
  while (q.Row()) out.push_back({static_cast<uint64_t>(q.Int(0)), static_cast<FrameType>(q.Int(1)), q.Bytes(2)});
  return out;
}

void BaseStore::Delivered(uint64_t command_id, uint32_t sender, uint64_t counter) {
  Begin();
  Stmt(this, "UPDATE outbox SET delivered = 1 WHERE id = ?;").Bind(1, static_cast<int64_t>(command_id)).Run();
  SaveGuard(sender, counter);
  Commit();
}

}  // namespace roost::link
