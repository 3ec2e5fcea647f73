// The payload link's frame: every message between the vehicle and the base station (issue 10),
// authenticated in the spirit of MAVLink 2 signing. Pure library (libsodium only).
//
// Wire layout, little-endian, 20-byte header + payload + 32-byte tag:
//   0  magic 'R' 'L'         2  version (1)        3  type (FrameType)
//   4  sender id (u32)       8  counter (u64)      16 payload length (u32, ≤ kMaxPayload)
//   20 payload               20+n  HMAC-SHA256(key, bytes 0 .. 20+n−1)
// The counter is strictly increasing per sender over the key's lifetime (persisted by the
// sender, see CounterBlock); the receiver keeps the last accepted counter per sender
// (ReplayGuard), so a replayed, reordered or rolled-back frame is rejected.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace roost::link {

constexpr size_t kHeaderSize = 20;
constexpr size_t kTagSize = 32;
constexpr size_t kKeySize = 32;
constexpr uint32_t kMaxPayload = 4u << 20;  // 4 MiB: a thermal image is ≈ 40 kB
constexpr uint8_t kVersion = 1;

enum class FrameType : uint8_t {
  kHello = 1,        // sender's pending count; opens a downlink
  kRecord = 2,       // one payload record (vehicle → base)
  kAck = 3,          // record stored (base → vehicle): payload = record id
  kMissionPlan = 4,  // a new mission file (base → vehicle)
  kMissionEnd = 5,   // end the campaign, stay landed (base → vehicle)
  kDone = 6,         // nothing more pending (either way)
  kCommandAck = 7,   // a command received (vehicle → base): payload = command id
};
bool KnownType(uint8_t t);
const char* TypeName(FrameType t);

using Key = std::array<uint8_t, kKeySize>;

struct Frame {
  FrameType type = FrameType::kHello;
  uint32_t sender = 0;
  uint64_t counter = 0;
  std::string payload;
};

// The whole frame, tag included.
std::string EncodeFrame(const Frame& f, const Key& key);

// What the parser did with the bytes it was given, counted, never thrown.
struct ParseCounters {
  uint64_t frames = 0;       // authenticated and in order
  uint64_t malformed = 0;    // bad magic, version, type or length: resynchronised
  uint64_t bad_tag = 0;      // wrong key or tampered
  uint64_t replayed = 0;     // counter not above the sender's last
  uint64_t skipped_bytes = 0;
};

// Last accepted counter per sender. Callers persist it with what the frame changed.
class ReplayGuard {
 public:
  bool Fresh(uint32_t sender, uint64_t counter) const;
  void Accept(uint32_t sender, uint64_t counter) { last_[sender] = counter; }
  uint64_t Last(uint32_t sender) const;
  const std::map<uint32_t, uint64_t>& all() const { return last_; }

 private:
  std::map<uint32_t, uint64_t> last_;
};

// Incremental parser of a byte stream (TCP): Feed bytes, then take frames until kNeedMore.
// A malformed header drops one byte and searches for the next magic; a frame with a bad tag or
// a stale counter is dropped whole. Nothing it is given can make it crash or allocate more than
// one frame's worth.
class FrameParser {
 public:
  enum class Result { kNeedMore, kFrame, kRejected };
  explicit FrameParser(const Key& key, ReplayGuard* guard) : key_(key), guard_(guard) {}
  void Feed(std::string_view bytes) { buf_.append(bytes); }
  // kFrame fills *out and accepts its counter into the guard; kRejected says why in *why.
  Result Next(Frame* out, std::string* why = nullptr);
  const ParseCounters& counters() const { return counters_; }
  size_t buffered() const { return buf_.size() - pos_; }

 private:
  void Compact();
  void Resync();  // to the next possible magic after the current position
  Key key_;
  ReplayGuard* guard_;
  std::string buf_;
  size_t pos_ = 0;
  ParseCounters counters_;
};

// Little-endian helpers for payloads.
void PutU64(std::string* s, uint64_t v);
bool GetU64(std::string_view s, size_t at, uint64_t* v);

}  // namespace roost::link
