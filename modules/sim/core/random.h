// Seeded random numbers with a fixed engine and our own distribution code (DESIGN.md §3 rule 6).
//
// std::*_distribution is implementation-defined, so the same seed could give other samples on
// another standard library; here the engine (xoshiro256**, seeded through SplitMix64) and the
// transforms (53-bit uniform, Marsaglia polar normal) are ours and give the same bits everywhere
// any CPU (the polar transform's log through modules/math). Pure C++: usable from any module core.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "modules/math/core/dmath.h"

namespace roost::sim {

inline uint64_t SplitMix64(uint64_t* x) {
  uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Mixes a run seed with a stream identifier (e.g. a hash of the instance name), so that every
// noise source has its own independent stream and adding one source does not shift the others.
inline uint64_t MixSeed(uint64_t seed, uint64_t stream) {
  uint64_t x = seed ^ (stream * 0xd1342543de82ef95ULL);
  return SplitMix64(&x);
}

struct RngState {
  std::array<uint64_t, 4> s = {1, 2, 3, 4};
  bool has_spare = false;
  double spare = 0.0;
};

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { Seed(seed); }
  void Seed(uint64_t seed) {
    uint64_t x = seed;
    for (auto& w : st_.s) w = SplitMix64(&x);
    st_.has_spare = false;
    st_.spare = 0.0;
  }
  uint64_t NextU64() {
    uint64_t* s = st_.s.data();
    const uint64_t result = Rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = Rotl(s[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Standard normal, Marsaglia polar method (one log and one sqrt per pair).
  double Normal() {
    if (st_.has_spare) {
      st_.has_spare = false;
      return st_.spare;
    }
    double u, v, s;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * dmath::Log(s) / s);
    st_.spare = v * m;
    st_.has_spare = true;
    return u * m;
  }
  double Normal(double sigma) { return sigma * Normal(); }

  const RngState& state() const { return st_; }
  void set_state(const RngState& s) { st_ = s; }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  RngState st_;
};

// The generator of a model that keeps its RngState: seeded from `seed` until the model is
// initialised, resumed from `state` after that. The caller stores r.state() back.
inline Rng ResumeRng(uint64_t seed, bool initialised, const RngState& state) {
  Rng r;
  if (initialised) {
    r.set_state(state);
  } else {
    r.Seed(seed);
  }
  return r;
}

}  // namespace roost::sim

