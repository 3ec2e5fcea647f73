#include "modules/mavlink/core/codec.h"

#include <sodium.h>

#include <string>

namespace roost::mavlink {

uint16_t CrcAccumulate(uint8_t byte, uint16_t crc) {
  uint8_t t = byte ^ static_cast<uint8_t>(crc & 0xFF);
  t ^= static_cast<uint8_t>(t << 4);
  return static_cast<uint16_t>((crc >> 8) ^ (static_cast<uint16_t>(t) << 8) ^
                               (static_cast<uint16_t>(t) << 3) ^ (static_cast<uint16_t>(t) >> 4));
}

uint16_t Crc(const uint8_t* data, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) crc = CrcAccumulate(data[i], crc);
  return crc;
}

namespace detail {

MessageInfo ComputeInfo(uint32_t id, const char* name, const FieldRef* fields, size_t n) {
  MessageInfo info;
  info.id = id;
  info.name = name;
  auto text = [](const std::string& s, uint16_t crc) {
    for (char c : s) crc = CrcAccumulate(static_cast<uint8_t>(c), crc);
    return crc;
  };
  uint16_t crc = text(std::string(name) + " ", 0xFFFF);
  size_t base = 0, total = 0;
  for (size_t i = 0; i < n; ++i) {
    const FieldRef& f = fields[i];
    const size_t bytes = static_cast<size_t>(f.elem_size) * f.count;
    total += bytes;
    if (f.extension) continue;
    base += bytes;
    crc = text(std::string(f.type) + " ", crc);
    crc = text(std::string(f.name) + " ", crc);
    if (f.count > 1) crc = CrcAccumulate(f.count, crc);
  }
  info.crc_extra = static_cast<uint8_t>((crc & 0xFF) ^ (crc >> 8));
  info.base_length = static_cast<uint8_t>(base);
  info.max_length = static_cast<uint8_t>(total);
  return info;
}

}  // namespace detail

namespace {

const std::array<MessageInfo, 10>& Table() {
  static const std::array<MessageInfo, 10> t = {
      InfoOf<Heartbeat>(),           InfoOf<CommandLong>(),    InfoOf<CommandAck>(),
      InfoOf<SetAttitudeTarget>(),   InfoOf<AttitudeTarget>(), InfoOf<SetPositionTargetLocalNed>(),
      InfoOf<HilActuatorControls>(), InfoOf<HilSensor>(),      InfoOf<HilGps>(),
      InfoOf<HilStateQuaternion>()};
  return t;
}

// SHA-256(secret, header, payload, crc, link id, timestamp), first 6 bytes.
void Signature(const SigningKey& key, const uint8_t* frame, size_t upto_link_id, uint8_t out[6]) {
  crypto_hash_sha256_state st;
  crypto_hash_sha256_init(&st);
  crypto_hash_sha256_update(&st, key.secret.data(), key.secret.size());
  crypto_hash_sha256_update(&st, frame, upto_link_id + 7);  // ... link id (1) and timestamp (6)
  uint8_t h[crypto_hash_sha256_BYTES];
  crypto_hash_sha256_final(&st, h);
  std::memcpy(out, h, 6);
}

}  // namespace

const MessageInfo* FindMessage(uint32_t id) {
  for (const MessageInfo& m : Table()) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

const MessageInfo* Messages(size_t* count) {
  *count = Table().size();
  return Table().data();
}

uint64_t SigningTimestamp(int64_t unix_time_ns) {
  const int64_t since = unix_time_ns - static_cast<int64_t>(kSigningEpochUnixS) * 1'000'000'000;
  return since > 0 ? static_cast<uint64_t>(since / 10'000) : 0;
}

size_t PackFrame(const MessageInfo& info, const uint8_t* payload, size_t payload_len, uint8_t seq,
                 uint8_t sysid, uint8_t compid, const SigningKey* key, uint64_t timestamp,
                 uint8_t* out) {
  // MAVLink 2 drops trailing zero bytes of the payload, but always sends at least one.
  size_t len = payload_len;
  while (len > 1 && payload[len - 1] == 0) --len;
  out[0] = kStx;
  out[1] = static_cast<uint8_t>(len);
  out[2] = key != nullptr ? kIncompatSigned : 0;
  out[3] = 0;
  out[4] = seq;
  out[5] = sysid;
  out[6] = compid;
  out[7] = static_cast<uint8_t>(info.id & 0xFF);
  out[8] = static_cast<uint8_t>((info.id >> 8) & 0xFF);
  out[9] = static_cast<uint8_t>((info.id >> 16) & 0xFF);
  std::memcpy(out + kHeaderLen, payload, len);
  uint16_t crc = Crc(out + 1, kHeaderLen - 1 + len);
  crc = CrcAccumulate(info.crc_extra, crc);
  out[kHeaderLen + len] = static_cast<uint8_t>(crc & 0xFF);
  out[kHeaderLen + len + 1] = static_cast<uint8_t>(crc >> 8);
  size_t n = kHeaderLen + len + 2;
  if (key != nullptr) {
    out[n] = key->link_id;
    for (int i = 0; i < 6; ++i) out[n + 1 + i] = static_cast<uint8_t>(timestamp >> (8 * i));
    Signature(*key, out, n, out + n + 7);
    n += kSignatureLen;
  }
  return n;
}

void Parser::Consume(size_t n) {
  std::memmove(buf_.data(), buf_.data() + n, have_ - n);
  have_ -= n;
}

Parser::Step Parser::Examine(uint64_t now) {
  if (have_ == 0) return {Action::kNeedMore, 0};
  if (buf_[0] != kStx) {
    if (buf_[0] == kStxV1) ++stats_.mavlink1;
    ++stats_.bytes_skipped;
    return {Action::kDrop, 1};
  }
  if (have_ < kHeaderLen) return {Action::kNeedMore, 0};
  const uint8_t len = buf_[1];
  const uint8_t incompat = buf_[2];
  const uint32_t msgid =
      buf_[7] | (static_cast<uint32_t>(buf_[8]) << 8) | (static_cast<uint32_t>(buf_[9]) << 16);
  // A rejected candidate gives up its STX only: a real frame may start inside it.
  auto reject = [this](uint64_t* counter) {
    ++*counter;
    ++stats_.bytes_skipped;
    return Step{Action::kDrop, 1};
  };
  if ((incompat & ~kIncompatSigned) != 0) return reject(&stats_.bad_flags);
  const MessageInfo* info = FindMessage(msgid);
  if (info == nullptr) return reject(&stats_.unknown_msgid);
  // Zero length is out of the spec (the first payload byte is always sent) but some senders
  // trim an all-zero payload to nothing (node-mavlink 2.3): the CRC still decides.
  if (len > info->max_length) return reject(&stats_.bad_length);
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const size_t total = kHeaderLen + len + 2 + (is_signed ? kSignatureLen : 0);
  if (have_ < total) return {Action::kNeedMore, 0};
  uint16_t crc = Crc(buf_.data() + 1, kHeaderLen - 1 + len);
  crc = CrcAccumulate(info->crc_extra, crc);
  if (buf_[kHeaderLen + len] != (crc & 0xFF) || buf_[kHeaderLen + len + 1] != (crc >> 8)) {
    return reject(&stats_.crc_errors);
  }
  // A frame whose CRC holds is a frame: from here a rejection drops all of it.
  auto drop_frame = [this, total](uint64_t* counter) {
    ++*counter;
    stats_.bytes_skipped += total;
    return Step{Action::kDrop, total};
  };
  frame_.header = {len, incompat, buf_[3], buf_[4], buf_[5], buf_[6], msgid};
  frame_.is_signed = is_signed;
  frame_.link_id = 0;
  frame_.timestamp = 0;
  if (is_signed) {
    const size_t at = kHeaderLen + len + 2;
    frame_.link_id = buf_[at];
    for (int i = 0; i < 6; ++i)
      frame_.timestamp |= static_cast<uint64_t>(buf_[at + 1 + i]) << (8 * i);
    if (opt_.key != nullptr) {
      uint8_t sig[6];
      Signature(*opt_.key, buf_.data(), at, sig);
      if (std::memcmp(sig, buf_.data() + at + 7, 6) != 0) return drop_frame(&stats_.bad_signature);
      if (!CheckSignature(now)) return drop_frame(&stats_.replayed);
    }
  } else if (opt_.require_signed) {
    return drop_frame(&stats_.unsigned_rejected);
  }
  std::memset(frame_.payload.data(), 0, frame_.payload.size());
  std::memcpy(frame_.payload.data(), buf_.data() + kHeaderLen, len);
  CountSequence();
  ++stats_.frames;
  return {Action::kDeliver, total};
}

// Replay protection per (system, component, link): strictly increasing timestamps; a new
// stream only near the local time.
bool Parser::CheckSignature(uint64_t now) {
  const FrameHeader& h = frame_.header;
  for (size_t i = 0; i < n_streams_; ++i) {
    Stream& s = streams_[i];
    if (s.sysid != h.sysid || s.compid != h.compid || s.link_id != frame_.link_id) continue;
    if (frame_.timestamp <= s.last_timestamp) return false;
    s.last_timestamp = frame_.timestamp;
    return true;
  }
  const uint64_t skew = frame_.timestamp > now ? frame_.timestamp - now : now - frame_.timestamp;
  if (skew > opt_.max_new_stream_skew) return false;
  if (n_streams_ == streams_.size()) {
    ++stats_.streams_full;
    return false;
  }
  streams_[n_streams_++] = {h.sysid, h.compid, frame_.link_id, frame_.timestamp};
  return true;
}

void Parser::CountSequence() {
  const FrameHeader& h = frame_.header;
  for (size_t i = 0; i < n_seqs_; ++i) {
    Sequence& s = seqs_[i];
    if (s.sysid != h.sysid || s.compid != h.compid) continue;
    stats_.seq_gaps += static_cast<uint8_t>(h.seq - s.last_seq - 1);
    s.last_seq = h.seq;
    return;
  }
  if (n_seqs_ < seqs_.size()) seqs_[n_seqs_++] = {h.sysid, h.compid, h.seq};
}

}  // namespace roost::mavlink
