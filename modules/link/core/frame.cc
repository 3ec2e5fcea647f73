#include "modules/link/core/frame.h"

#include <cstring>

#include <sodium.h>

namespace roost::link {
namespace {

void PutU32(std::string* s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
uint32_t U32(const char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(p[i])) << (8 * i);
  return v;
}
uint64_t U64(const char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(p[i])) << (8 * i);
  return v;
}

void Tag(const Key& key, const char* data, size_t n, unsigned char* out) {
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key.data(), key.size());
  crypto_auth_hmacsha256_update(&st, reinterpret_cast<const unsigned char*>(data), n);
  crypto_auth_hmacsha256_final(&st, out);
}

}  // namespace

bool KnownType(uint8_t t) { return t >= 1 && t <= 7; }

const char* TypeName(FrameType t) {
  switch (t) {
    case FrameType::kHello: return "hello";
    case FrameType::kRecord: return "record";
    case FrameType::kAck: return "ack";
    case FrameType::kMissionPlan: return "mission-plan";
    case FrameType::kMissionEnd: return "mission-end";
    case FrameType::kDone: return "done";
    case FrameType::kCommandAck: return "command-ack";
  }
  return "?";
}

void PutU64(std::string* s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

bool GetU64(std::string_view s, size_t at, uint64_t* v) {
  if (at + 8 > s.size()) return false;
  *v = U64(s.data() + at);
  return true;
}

std::string EncodeFrame(const Frame& f, const Key& key) {
  std::string s;
  s.reserve(kHeaderSize + f.payload.size() + kTagSize);
  s.push_back('R');
  s.push_back('L');
  s.push_back(static_cast<char>(kVersion));
  s.push_back(static_cast<char>(f.type));
  PutU32(&s, f.sender);
  PutU64(&s, f.counter);
  PutU32(&s, static_cast<uint32_t>(f.payload.size()));
  s += f.payload;
  unsigned char tag[kTagSize];
  Tag(key, s.data(), s.size(), tag);
  s.append(reinterpret_cast<const char*>(tag), kTagSize);
  return s;
}

bool ReplayGuard::Fresh(uint32_t sender, uint64_t counter) const {
  const auto it = last_.find(sender);
  return it == last_.end() || counter > it->second;
}

uint64_t ReplayGuard::Last(uint32_t sender) const {
  const auto it = last_.find(sender);
  return it == last_.end() ? 0 : it->second;
}

void FrameParser::Compact() {
  if (pos_ > 0 && (pos_ > 65536 || pos_ == buf_.size())) {
    buf_.erase(0, pos_);
    pos_ = 0;
  }
}

void FrameParser::Resync() {
  size_t next = buf_.find("RL", pos_ + 1);
  if (next == std::string::npos) next = buf_.size() - (buf_.back() == 'R' ? 1 : 0);
  counters_.skipped_bytes += next - pos_;
  pos_ = next;
}

FrameParser::Result FrameParser::Next(Frame* out, std::string* why) {
  for (;;) {
    Compact();
    const size_t avail = buf_.size() - pos_;
    if (avail < kHeaderSize) return Result::kNeedMore;
    const char* h = buf_.data() + pos_;
    const uint32_t length = U32(h + 16);
    if (h[0] != 'R' || h[1] != 'L' || static_cast<uint8_t>(h[2]) != kVersion || !KnownType(static_cast<uint8_t>(h[3])) ||
        length > kMaxPayload) {
      // Not a frame start: drop one byte and look for the next magic.
      ++counters_.malformed;
      Resync();
      if (why) *why = "malformed header";
      return Result::kRejected;
    }
    const size_t total = kHeaderSize + length + kTagSize;
    if (avail < total) return Result::kNeedMore;
    unsigned char tag[kTagSize];
    Tag(key_, h, kHeaderSize + length, tag);
    const bool tag_ok =
        sodium_memcmp(tag, reinterpret_cast<const unsigned char*>(h + kHeaderSize + length), kTagSize) == 0;
    Frame f;
    f.type = static_cast<FrameType>(static_cast<uint8_t>(h[3]));
    f.sender = U32(h + 4);
    f.counter = U64(h + 8);
    if (!tag_ok) {
      // A wrong key or a changed byte. The length may itself be the damaged field, so only the
      // header is skipped and the search for the next frame starts inside this one.
      ++counters_.bad_tag;
      Resync();
      if (why) *why = "authentication failed";
      return Result::kRejected;
    }
    pos_ += total;
    if (!guard_->Fresh(f.sender, f.counter)) {
      ++counters_.replayed;
      if (why) {
        *why = "replayed: counter " + std::to_string(f.counter) + " of sender " + std::to_string(f.sender) +
               " not above " + std::to_string(guard_->Last(f.sender));
      }
      return Result::kRejected;
    }
    guard_->Accept(f.sender, f.counter);
    f.payload.assign(h + kHeaderSize, length);
    ++counters_.frames;
    *out = std::move(f);
    return Result::kFrame;
  }
}

}  // namespace roost::link
