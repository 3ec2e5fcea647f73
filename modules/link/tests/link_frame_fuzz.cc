// libFuzzer entry for the link's frame parser: any byte stream, split at any point, must never
// crash, hang or be accepted without the key (see CMakeLists.txt for how to build it).
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "modules/link/core/frame.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  roost::link::Key key{};
  key[0] = 1;
  roost::link::ReplayGuard guard;
  roost::link::FrameParser parser(key, &guard);
  const size_t split = size ? data[0] % (size + 1) : 0;
  const char* p = reinterpret_cast<const char*>(data);
  parser.Feed(std::string_view(p, split));
  roost::link::Frame f;
  for (int pass = 0; pass < 2; ++pass) {
    for (;;) {
      const auto r = parser.Next(&f);
      if (r == roost::link::FrameParser::Result::kNeedMore) break;
      // Random bytes carrying a valid HMAC under a key they never saw: a forgery.
      if (r == roost::link::FrameParser::Result::kFrame) std::abort();
    }
    parser.Feed(std::string_view(p + split, size - split));
  }
  return 0;
}
