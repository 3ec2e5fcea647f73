// Per-frame output digests, computed identically when recording and when replaying.
#pragma once

#include <algorithm>
#include <cstdint>

#include "logs/log_types.h"
#include "runtime/graph.h"

namespace roost::logs {

class FrameDigester {
 public:
  explicit FrameDigester(size_t channels) { frame_.channel_digests.assign(channels, 0); }

  // Folds in every channel the stack wrote this tick. Allocation-free.
  void AddTick(int64_t tick, const Graph& stack) {
    for (const Channel* ch : stack.written()) {
      const uint64_t d = ch->type().digest(ch->data());
      uint64_t& cd = frame_.channel_digests[ch->index];
      cd = Mix(Mix(cd, static_cast<uint64_t>(tick)), d);
      chain_ = Mix(Mix(Mix(chain_, static_cast<uint64_t>(ch->index)), static_cast<uint64_t>(tick)), d);
    }
  }
  static bool IsFrameEnd(int64_t tick, int64_t period) { return (tick + 1) % period == 0; }
  // Completes the frame ending at `tick` and starts the next.
  const FrameDigest& Close(int64_t tick, int64_t period) {
    done_ = frame_;
    done_.first_tick = tick + 1 - period;
    done_.last_tick = tick;
    done_.digest = chain_;
    std::fill(frame_.channel_digests.begin(), frame_.channel_digests.end(), 0);
    chain_ = 0;
    return done_;
  }

 private:
  // A cheap 64-bit mix (the values are already XXH3 digests; this only chains them). Changing it
  // changes every recorded frame digest: logs made before would no longer replay bit-exact.
  static uint64_t Mix(uint64_t chain, uint64_t x) {
    uint64_t h = (chain ^ x) * 0x9e3779b97f4a7c15ULL;
    h ^= h >> 32;
    h *= 0xd6e8feb86659fd93ULL;
    return h ^ (h >> 32);
  }
  FrameDigest frame_;
  FrameDigest done_;
  uint64_t chain_ = 0;
};

}  // namespace roost::logs
