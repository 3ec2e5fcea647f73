// Deterministic, distinct, non-zero values for every field of a message (tests and the interop
// tool): field k gets a value derived from k, so a swapped or misplaced field shows.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#include "modules/mavlink/core/codec.h"

namespace roost::mavlink::testing {

template <class T>
T SampleValue(int k) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(0.25 * k - 3.0 + 1.0 / 1024);
  } else if constexpr (std::is_signed_v<T>) {
    return static_cast<T>((k % 2 ? -1 : 1) * (k * 37 + 5) % std::numeric_limits<T>::max());
  } else if constexpr (sizeof(T) == 8) {
    return static_cast<T>(0x0102030405060708ULL * (k + 1));
  } else {
    return static_cast<T>((k * 53 + 7) % std::numeric_limits<T>::max());
  }
}

template <class M>
M Sample(bool with_extensions = true) {
  M m{};
  int k = static_cast<int>(M::kId % 7);
  M::Fields(m, [&](const char*, const char*, auto& f, bool ext) {
    using F = std::remove_cvref_t<decltype(f)>;
    if constexpr (std::is_arithmetic_v<F>) {
      f = ext && !with_extensions ? F{} : SampleValue<F>(++k);
    } else {
      for (auto& e : f)
        e = ext && !with_extensions ? std::remove_cvref_t<decltype(e)>{}
                                    : SampleValue<std::remove_cvref_t<decltype(e)>>(++k);
    }
  });
  return m;
}

}  // namespace roost::mavlink::testing
