// Integer time for the tick runtime (DESIGN.md §2).
//
// The base tick is 1 kHz; the tick counter is an int64 and time is int64 nanoseconds,
// t_ns = tick * 1'000'000. No floating-point time exists anywhere in the loop: a module that
// needs seconds converts its own dt_ns once, at the point of use.
#pragma once

#include <cstdint>

namespace roost {

inline constexpr int64_t kBaseRateHz = 1000;
inline constexpr int64_t kNsPerTick = 1'000'000;
inline constexpr int64_t kNsPerSecond = 1'000'000'000;

constexpr int64_t TickToNs(int64_t tick) { return tick * kNsPerTick; }

// The context every module receives in step(). It is the only source of time a module has.
class PartRunner;  // runtime/parts.h

struct TickContext {
  int64_t tick = 0;   // base-rate tick index, 0 at start of run
  int64_t t_ns = 0;   // tick * kNsPerTick
  int64_t dt_ns = 0;  // time since this module's group last fired (16 or 17 ms at 60 Hz)
  int32_t rate_hz = 0;  // nominal rate of the group being stepped
  // Where a LET job's module may run parts of its work in parallel (runtime/parts.h); null
  // elsewhere (the parts then run in order). Placement only: never changes a result.
  const PartRunner* parts = nullptr;

  // Seconds as a double, for the module's own arithmetic; never accumulated as time.
  double dt_s() const { return static_cast<double>(dt_ns) * 1e-9; }
};

}  // namespace roost
