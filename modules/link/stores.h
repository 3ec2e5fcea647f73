// The two SQLite stores of the payload link (issue 10), both WAL, both crash-safe at every
// statement boundary:
//   VehicleStore — onboard: captured records until the base acknowledges them, commands
//                  received from the base, the link's counters.
//   BaseStore    — landing-station computer: every record received (once: keyed by vehicle and
//                  record id), commands waiting for a vehicle, the link's counters.
// Exactly once: the base stores a record and the sender's counter in one transaction, then
// acknowledges; the vehicle deletes a record only on its acknowledgement. A crash anywhere
// leaves either the record pending onboard (sent again, ignored by the base's key if it was
// already stored) or stored at the base and deleted onboard.
// Errors throw ConfigError naming the file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "modules/io/msgs.h"
#include "modules/link/core/frame.h"

struct sqlite3;

namespace roost::link {

// A SQLite database with the link's bookkeeping: the sender counter (reserved in blocks, so a
// restart never reuses one) and the receive guard (last counter per peer).
class LinkDb {
 public:
  LinkDb(const std::string& path, const char* what, const char* schema_sql);
  ~LinkDb();
  LinkDb(const LinkDb&) = delete;
  LinkDb& operator=(const LinkDb&) = delete;
  const std::string& path() const { return path_; }
  // The next counter to send with; strictly increasing across restarts.
  uint64_t NextCounter();
  ReplayGuard LoadGuard() const;
  void SaveGuard(uint32_t sender, uint64_t counter);  // in the caller's transaction if one is open
  int64_t GetValue(const char* key, int64_t otherwise);
  void SetValue(const char* key, int64_t value);
  void Begin();
  void Commit();
  void Exec(const char* sql);
  ::sqlite3* db() { return db_; }
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  std::string path_;
  ::sqlite3* db_ = nullptr;
  uint64_t next_ = 0, block_end_ = 0;
};

struct Command {
  uint64_t id = 0;
  FrameType type = FrameType::kMissionEnd;
  std::string payload;  // the mission file text for kMissionPlan
};

class VehicleStore : public LinkDb {
 public:
  explicit VehicleStore(const std::string& path);
  // Stores a capture; returns its record id (also set in the stored record).
  uint64_t Add(io::PayloadRecord r);
  std::vector<io::PayloadRecord> Pending(int limit, uint64_t after_id = 0);
  int64_t PendingCount();
  // On the base's acknowledgement: delete the record and save the base's counter, atomically.
  void Acknowledge(uint64_t record_id, uint32_t base_sender, uint64_t counter);
  // A command from the base, kept once by its id; false if it was already there.
  bool AddCommand(const Command& c, uint32_t base_sender, uint64_t counter);
  std::vector<Command> Commands(uint64_t after_id = 0);
  // The last command passed on to the stack, kept so a restart does not pass it again.
  uint64_t ForwardedCommand() { return static_cast<uint64_t>(GetValue("forwarded_command", 0)); }
  void SetForwardedCommand(uint64_t id) { SetValue("forwarded_command", static_cast<int64_t>(id)); }
};

struct StoredRecord {
  io::PayloadRecord record;
  int64_t received_unix_s = 0;
};

class BaseStore : public LinkDb {
 public:
  explicit BaseStore(const std::string& path);
  // Stores the record unless (vehicle, record id) is already there, and saves the sender's
  // counter, atomically. True if it was new.
  bool Add(const io::PayloadRecord& r, uint32_t sender, uint64_t counter, int64_t now_unix_s);
  int64_t Count();
  std::vector<StoredRecord> All();
  // Commands for vehicles: queued by the operator, sent on every hello until acknowledged.
  uint64_t QueueCommand(FrameType type, const std::string& payload);
  std::vector<Command> Undelivered();
  void Delivered(uint64_t command_id, uint32_t sender, uint64_t counter);
};

}  // namespace roost::link
