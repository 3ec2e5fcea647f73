// MAVLink 2 framing (mavlink.io "Serialization", "Message Signing"): payload serialisation in
// wire order with zero-trimmed payloads and extensions, CRC-16/MCRF4XX with CRC_EXTRA, signing
// (SHA-256 over key, header, payload, CRC, link id and 48-bit timestamp; first 6 bytes), and a
// byte-stream parser that drops and counts what is bad. Pure: no runtime, no OS; time comes in
// as an argument; no allocation after construction.
//
// Wire order: the definition's non-extension fields sorted (stably) by element size, largest
// first; then the extension fields in definition order. CRC_EXTRA: CRC over the message name,
// then per non-extension field in wire order its type name, its name and, for an array, its
// length as one byte (each string followed by a space), folded as (crc & 0xFF) ^ (crc >> 8).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "modules/mavlink/core/messages.h"

namespace roost::mavlink {

inline constexpr uint8_t kStx = 0xFD;        // MAVLink 2
inline constexpr uint8_t kStxV1 = 0xFE;      // MAVLink 1 (counted, not decoded)
inline constexpr size_t kHeaderLen = 10;     // STX .. msgid
inline constexpr size_t kSignatureLen = 13;  // link id, timestamp (6), signature (6)
inline constexpr size_t kMaxPayload = 255;
inline constexpr size_t kMaxFrame = kHeaderLen + kMaxPayload + 2 + kSignatureLen;
inline constexpr uint8_t kIncompatSigned = 0x01;

uint16_t CrcAccumulate(uint8_t byte, uint16_t crc);
uint16_t Crc(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);

struct MessageInfo {
  uint32_t id = 0;
  const char* name = "";
  uint8_t crc_extra = 0;
  uint8_t base_length = 0;  // the non-extension fields (a MAVLink 1 payload)
  uint8_t max_length = 0;   // with the extensions
};

// Every message Roost knows, by id (nullptr for another id).
const MessageInfo* FindMessage(uint32_t id);
// The table, for tools and tests.
const MessageInfo* Messages(size_t* count);

namespace detail {

template <class T>
struct Elem {
  using type = T;
  static constexpr size_t kCount = 1;
};
template <class T, size_t N>
struct Elem<std::array<T, N>> {
  using type = T;
  static constexpr size_t kCount = N;
};

// One field as the codec sees it: element size and count, where it lives, extension or not.
struct FieldRef {
  const char* name;
  const char* type;
  uint8_t elem_size;
  uint8_t count;
  bool extension;
  void* ptr;
};

template <class M>
struct Layout {
  std::array<FieldRef, 32> fields{};
  size_t n = 0;
  explicit Layout(M& m) {
    M::Fields(m, [this](const char* name, const char* type, auto& member, bool ext) {
      using E = Elem<std::remove_cvref_t<decltype(member)>>;
      fields[n++] = {name,
                     type,
                     static_cast<uint8_t>(sizeof(typename E::type)),
                     static_cast<uint8_t>(E::kCount),
                     ext,
                     static_cast<void*>(&member)};
    });
    // Wire order: stable sort of the base fields by element size (descending), extensions after.
    for (size_t i = 1; i < n; ++i) {
      for (size_t j = i; j > 0; --j) {
        const FieldRef& a = fields[j - 1];
        const FieldRef& b = fields[j];
        const bool swap = !a.extension && !b.extension ? a.elem_size < b.elem_size
                                                       : (a.extension && !b.extension);
        if (!swap) break;
        std::swap(fields[j - 1], fields[j]);
      }
    }
  }
};

MessageInfo ComputeInfo(uint32_t id, const char* name, const FieldRef* fields, size_t n);

// Little-endian element copy (the wire is little-endian whatever the host is).
inline void PutLe(uint8_t* out, const void* v, size_t size) {
  uint64_t x = 0;
  std::memcpy(&x, v, size);
  for (size_t i = 0; i < size; ++i) out[i] = static_cast<uint8_t>(x >> (8 * i));
}
inline void GetLe(const uint8_t* in, void* v, size_t size) {
  uint64_t x = 0;
  for (size_t i = 0; i < size; ++i) x |= static_cast<uint64_t>(in[i]) << (8 * i);
  std::memcpy(v, &x, size);
}

}  // namespace detail

template <class M>
const MessageInfo& InfoOf() {
  static const MessageInfo info = [] {
    M m{};
    detail::Layout<M> l(m);
    return detail::ComputeInfo(M::kId, M::kName, l.fields.data(), l.n);
  }();
  return info;
}

// The payload in wire order, not trimmed; returns its length (InfoOf<M>().max_length).
template <class M>
size_t EncodePayload(const M& msg, uint8_t* out) {
  M copy = msg;
  detail::Layout<M> l(copy);
  size_t at = 0;
  for (size_t i = 0; i < l.n; ++i) {
    const detail::FieldRef& f = l.fields[i];
    for (size_t k = 0; k < f.count; ++k) {
      detail::PutLe(out + at, static_cast<const uint8_t*>(f.ptr) + k * f.elem_size, f.elem_size);
      at += f.elem_size;
    }
  }
  return at;
}

// From a payload of any length (MAVLink 2 trims trailing zeros; a shorter one is zero-extended).
template <class M>
void DecodePayload(const uint8_t* payload, size_t len, M* msg) {
  uint8_t full[kMaxPayload] = {};
  std::memcpy(full, payload, len < kMaxPayload ? len : kMaxPayload);
  detail::Layout<M> l(*msg);
  size_t at = 0;
  for (size_t i = 0; i < l.n; ++i) {
    const detail::FieldRef& f = l.fields[i];
    for (size_t k = 0; k < f.count; ++k) {
      detail::GetLe(full + at, static_cast<uint8_t*>(f.ptr) + k * f.elem_size, f.elem_size);
      at += f.elem_size;
    }
  }
}

// A pre-shared signing key and the link id this end signs with.
struct SigningKey {
  std::array<uint8_t, 32> secret{};
  uint8_t link_id = 0;
};

// The 48-bit signing timestamp: units of 10 µs since 2015-01-01 00:00 UTC.
inline constexpr uint64_t kSigningEpochUnixS = 1420070400;
uint64_t SigningTimestamp(int64_t unix_time_ns);

struct FrameHeader {
  uint8_t len = 0;
  uint8_t incompat_flags = 0;
  uint8_t compat_flags = 0;
  uint8_t seq = 0;
  uint8_t sysid = 0;
  uint8_t compid = 0;
  uint32_t msgid = 0;
};

// A received, checked frame.
struct Frame {
  FrameHeader header;
  std::array<uint8_t, kMaxPayload> payload{};
  bool is_signed = false;
  uint8_t link_id = 0;
  uint64_t timestamp = 0;  // signing timestamp (10 µs units), when signed

  template <class M>
  bool Decode(M* msg) const {
    if (header.msgid != M::kId) return false;
    DecodePayload(payload.data(), header.len, msg);
    return true;
  }
};

// Serialises a whole frame (payload zero-trimmed, signed when `key` is given with `timestamp`)
// into out[kMaxFrame]; returns its length.
size_t PackFrame(const MessageInfo& info, const uint8_t* payload, size_t payload_len, uint8_t seq,
                 uint8_t sysid, uint8_t compid, const SigningKey* key, uint64_t timestamp,
                 uint8_t* out);

template <class M>
size_t Pack(const M& msg, uint8_t seq, uint8_t sysid, uint8_t compid, uint8_t* out,
            const SigningKey* key = nullptr, uint64_t timestamp = 0) {
  uint8_t payload[kMaxPayload];
  const size_t n = EncodePayload(msg, payload);
  return PackFrame(InfoOf<M>(), payload, n, seq, sysid, compid, key, timestamp, out);
}

// What the parser dropped, by reason. Every byte that is not part of a good frame is counted in
// bytes_skipped; each bad frame candidate also by its reason.
struct ParserStats {
  uint64_t frames = 0;         // good frames delivered
  uint64_t bytes_skipped = 0;  // not the start of a good frame
  uint64_t crc_errors = 0;
  uint64_t unknown_msgid = 0;      // no CRC_EXTRA to check it with: dropped
  uint64_t bad_length = 0;         // longer than the message can be
  uint64_t bad_flags = 0;          // incompatibility flags this parser does not know
  uint64_t mavlink1 = 0;           // MAVLink 1 frames (STX 0xFE), not accepted
  uint64_t unsigned_rejected = 0;  // signing required, frame unsigned
  uint64_t bad_signature = 0;
  uint64_t replayed = 0;      // timestamp not newer than the stream's last, or too far off
  uint64_t streams_full = 0;  // a new signed stream with no room to track it
  uint64_t seq_gaps = 0;      // frames lost between two received ones (by sequence number)
};

class Parser {
 public:
  struct Options {
    const SigningKey* key = nullptr;  // verify signatures with this key
    bool require_signed = false;      // drop unsigned frames (needs key)
    // A new stream's first timestamp must be within this of the local one (spec: one minute).
    uint64_t max_new_stream_skew = 6'000'000;
  };
  Parser() : Parser(Options{}) {}
  explicit Parser(const Options& o) : opt_(o) {}

  // Feeds bytes; calls on_frame(const Frame&) for each good frame. `now` is the local signing
  // timestamp (SigningTimestamp of the wall clock), used only for new signed streams.
  template <class F>
  void Feed(const uint8_t* data, size_t n, uint64_t now, F&& on_frame) {
    for (size_t i = 0; i < n; ++i) {
      buf_[have_++] = data[i];
      for (;;) {
        const Step s = Examine(now);
        if (s.action == Action::kNeedMore) break;
        if (s.action == Action::kDeliver) on_frame(frame_);
        Consume(s.bytes);
      }
    }
  }
  const ParserStats& stats() const { return stats_; }

 private:
  enum class Action { kNeedMore, kDeliver, kDrop };
  struct Step {
    Action action;
    size_t bytes;  // to consume from the front of buf_
  };
  Step Examine(uint64_t now);  // what to do with the front of buf_
  void Consume(size_t n);
  bool CheckSignature(uint64_t now);  // replay protection of frame_
  void CountSequence();

  Options opt_;
  ParserStats stats_;
  std::array<uint8_t, kMaxFrame + 1> buf_{};
  size_t have_ = 0;
  Frame frame_;
  struct Stream {
    uint8_t sysid, compid, link_id;
    uint64_t last_timestamp;
  };
  std::array<Stream, 32> streams_{};
  size_t n_streams_ = 0;
  struct Sequence {
    uint8_t sysid, compid, last_seq;
  };
  std::array<Sequence, 32> seqs_{};
  size_t n_seqs_ = 0;
};

}  // namespace roost::mavlink
