// libFuzzer target of the MAVLink parser (scripts/fuzz_parsers.sh): any byte stream, in any
// split, with or without a signing key, gives frames that are known, within their length and
// that re-pack to the same payload; never a crash or a sanitizer report.
#include <cstdlib>
#include <cstring>

#include "modules/mavlink/core/codec.h"

using namespace roost::mavlink;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  SigningKey key;
  for (size_t i = 0; i < key.secret.size(); ++i) key.secret[i] = static_cast<uint8_t>(i);
  Parser::Options o;
  if (data[0] & 1) o.key = &key;
  o.require_signed = (data[0] & 3) == 3;
  Parser p(o);
  const size_t chunk = 1 + data[1] % 64;  // feed in pieces: a frame split anywhere
  const uint64_t now =
      SigningTimestamp(1'766'300'000'000'000'000LL);  // mavlink_tool signs near this
  size_t frames = 0;
  for (size_t at = 2; at < size; at += chunk) {
    const size_t n = at + chunk <= size ? chunk : size - at;
    p.Feed(data + at, n, now, [&](const Frame& f) {
      ++frames;
      const MessageInfo* info = FindMessage(f.header.msgid);
      if (info == nullptr || f.header.len > info->max_length) std::abort();
      if (o.require_signed && !f.is_signed) std::abort();
      uint8_t out[kMaxFrame];
      const size_t len = PackFrame(*info, f.payload.data(), f.header.len, f.header.seq,
                                   f.header.sysid, f.header.compid, nullptr, 0, out);
      Parser q;
      size_t again = 0;
      q.Feed(out, len, now, [&](const Frame& g) {
        ++again;
        if (std::memcmp(g.payload.data(), f.payload.data(), kMaxPayload) != 0) std::abort();
      });
      if (again != 1) std::abort();
    });
  }
  if (p.stats().frames != frames) std::abort();
  return 0;
}
