#include "runtime/rate_group.h"

#include <numeric>
#include <stdexcept>

namespace roost {
namespace {

int64_t FloorDiv(int64_t a, int64_t b) {
  int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

}  // namespace

bool IsAllowedRate(int32_t rate_hz) {
  for (int32_t r : kAllowedRatesHz) {
    if (r == rate_hz) return true;
  }
  return false;
}

RateGroupClock::RateGroupClock(int32_t rate_hz, int32_t phase_ticks)
    : rate_hz_(rate_hz), phase_(phase_ticks) {
  if (!IsAllowedRate(rate_hz)) throw std::invalid_argument("rate not in {1000,200,60,20}");
  if (phase_ticks < 0 || phase_ticks >= kHyperperiodTicks) {
    throw std::invalid_argument("phase outside [0, 50)");
  }
  const int64_t g = std::gcd<int64_t>(rate_hz, 1000);
  num_ = rate_hz / g;
  den_ = 1000 / g;
  ResetTo(0);
}

// With the accumulator starting at den - num, the fire count up to relative tick j is
// 1 + floor(j*num/den), so tick j fires iff floor(j*num/den) != floor((j-1)*num/den). The
// start value makes the first fire land on the phase tick itself.
bool RateGroupClock::FiresAt(int64_t tick) const {
  if (tick < phase_) return false;
  const int64_t j = tick - phase_;
  return FloorDiv(j * num_, den_) != FloorDiv((j - 1) * num_, den_);
}

int64_t RateGroupClock::LastFireBefore(int64_t tick) const {
  // Extends the pattern to negative relative ticks so the first dt is the pattern's period.
  const int64_t j0 = tick - phase_;
  for (int64_t j = j0 - 1; j >= j0 - den_; --j) {
    if (FloorDiv(j * num_, den_) != FloorDiv((j - 1) * num_, den_)) return j + phase_;
  }
  return tick - den_;
}

void RateGroupClock::ResetTo(int64_t tick) {
  const int64_t rel = tick < phase_ ? 0 : tick - phase_;
  // Accumulator value before relative tick `rel` is advanced.
  acc_ = ((den_ - num_) + rel * num_) % den_;
  last_fire_tick_ = LastFireBefore(tick < phase_ ? phase_ : tick);
  // The dt the group last reported, so a reset accumulator is indistinguishable from a run one.
  dt_ns_ = tick <= phase_ ? 0 : (last_fire_tick_ - LastFireBefore(last_fire_tick_)) * 1'000'000;
}

}  // namespace roost
