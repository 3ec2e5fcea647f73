// Rate groups: which ticks a group fires on (DESIGN.md §2).
//
// Every group is an integer accumulator over the 1 kHz base tick: with rate/1000 reduced to
// num/den, each tick does `acc += num; if (acc >= den) { acc -= den; fire; }`. For 1000/200/20 Hz
// this is a plain divisor; for 60 Hz (3/50) it gives periods 17, 17, 16 ms, exactly 60 fires per
// second and a 50-tick hyperperiod shared by all groups, so per-slot load can be checked offline.
// A phase offset delays the group's first fire by `phase` ticks.
#pragma once

#include <cstdint>
#include <string>

namespace roost {

// Rates a schedule may use. Anything else is rejected by the schedule validator.
inline constexpr int32_t kAllowedRatesHz[] = {1000, 200, 60, 20};
bool IsAllowedRate(int32_t rate_hz);

// The base-tick pattern repeats every kHyperperiodTicks for all allowed rates.
inline constexpr int64_t kHyperperiodTicks = 50;

class RateGroupClock {
 public:
  // rate_hz must be an allowed rate; phase in [0, kHyperperiodTicks).
  RateGroupClock(int32_t rate_hz, int32_t phase_ticks);

  // Advances by one base tick; returns true when the group fires on `tick`. Must be called for
  // every tick in order, starting at tick 0 (or at the tick given to ResetTo).
  bool Advance(int64_t tick) {
    if (tick < phase_) return false;
    acc_ += num_;
    if (acc_ >= den_) {
      acc_ -= den_;
      dt_ns_ = (tick - last_fire_tick_) * 1'000'000;
      last_fire_tick_ = tick;
      return true;
    }
    return false;
  }

  // Pure function of the tick, equal to what Advance() returns; used to seek (replay from the
  // middle) and to check the accumulator offline.
  bool FiresAt(int64_t tick) const;

  // Puts the accumulator in the state it has just before `tick` is advanced.
  void ResetTo(int64_t tick);

  int32_t rate_hz() const { return rate_hz_; }
  int32_t phase() const { return phase_; }
  int64_t last_dt_ns() const { return dt_ns_; }
  int64_t nominal_period_ns() const { return 1'000'000'000 / rate_hz_; }

 private:
  int64_t LastFireBefore(int64_t tick) const;

  int32_t rate_hz_;
  int32_t phase_;
  int64_t num_;
  int64_t den_;
  int64_t acc_ = 0;
  int64_t last_fire_tick_ = 0;
  int64_t dt_ns_ = 0;
};

}  // namespace roost
