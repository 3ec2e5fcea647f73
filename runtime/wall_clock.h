// The wall clock, for tools that report how long something took (never read inside a tick).
// Clock reads live in runtime/ only; the determinism lint enforces it.
#pragma once

#include <time.h>

#include <cstdint>

namespace roost {

inline int64_t WallClockNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Calendar time (UTC seconds since 1970), for stamping what a tool received.
inline int64_t UnixTimeS() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec);
}

}  // namespace roost
