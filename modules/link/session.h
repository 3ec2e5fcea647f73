// The payload link's two ends over loopback TCP (issue 10): the vehicle's downlink while it is
// landed, and the base station's server. Both are single-threaded and poll with timeouts;
// either can be killed at any moment (see stores.h for why nothing is lost or doubled).
// Every frame is authenticated (core/frame.h); rejected ones are counted and dropped, never
// acted on, and a connection that sends garbage is closed after kMaxRejectsPerConnection.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "modules/link/core/frame.h"
#include "modules/link/stores.h"

namespace roost::link {

constexpr int kMaxRejectsPerConnection = 64;

// A pre-shared key file: 64 hex digits, the file mode 0600 (no group or other access).
// Throws ConfigError naming the file and what is wrong.
Key LoadKeyFile(const std::string& path);
// Writes a new random key (libsodium) with mode 0600; refuses to overwrite.
void WriteNewKeyFile(const std::string& path);

struct LinkCounters {
  int64_t records_sent = 0;      // including resends
  int64_t records_acked = 0;     // vehicle: deleted onboard; base: acknowledged
  int64_t records_new = 0;       // base: stored for the first time
  int64_t records_duplicate = 0; // base: already stored (a resend after a lost ack)
  int64_t commands = 0;          // vehicle: commands received; base: commands delivered
  ParseCounters parse;           // rejected frames by reason
  std::string error;             // why the session ended early, "" if it completed
};

// A monotonic clock in ns, passed in by the caller (the runtime's WallClockNs in the tools and
// drivers, a fake one in tests): no clock is read outside runtime/.
using NowNs = int64_t (*)();

// Vehicle side: connects to the base on 127.0.0.1:port and sends every pending record (up to
// `window` unacknowledged at a time), takes the base's commands into the store, and returns
// when nothing is pending, on error, after timeout_ms of silence, or when the whole session has
// lasted deadline_ms (a peer trickling a byte at a time resets the silence but not this).
// deadline_ms 0 or no clock: no session deadline.
LinkCounters RunDownlink(VehicleStore* store, const Key& key, uint32_t vehicle_id, int port, int window = 8,
                         int timeout_ms = 5000, int deadline_ms = 0, NowNs now_ns = nullptr);

// A listening socket on 127.0.0.1:port (0: any free port, returned in *bound_port).
int OpenListener(int port, int* bound_port);
// Base side: serves connections on the listener one at a time until *stop is set or
// max_sessions have ended (0: no limit). Returns the counters summed over sessions.
// now_unix_s stamps each record's arrival (the runtime's clock, passed in: no clock is read
// outside runtime/). A connection is closed after session_deadline_ms (with now_ns), so one
// slow or hostile peer cannot hold the base from the others.
LinkCounters RunBaseServer(BaseStore* store, const Key& key, uint32_t base_id, int listen_fd,
                           const std::atomic<bool>* stop, int64_t (*now_unix_s)(), int max_sessions = 0,
                           int session_deadline_ms = 0, NowNs now_ns = nullptr);

}  // namespace roost::link
