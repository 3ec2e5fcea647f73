// 64-bit digests of reflected values, computed field by field (never over struct padding), with
// xxHash's XXH3 (DESIGN.md §3 rule 5). Floating-point fields are hashed by their bit pattern, so
// -0.0 and 0.0 differ and a NaN payload change is visible: replay compares bits, not values.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

#define XXH_STATIC_LINKING_ONLY  // XXH3_state_t by value
#include <xxhash.h>

#include "runtime/reflect.h"

namespace roost {

// Small values (the common case) are buffered and hashed in one XXH3_64bits call; the
// streaming state is set up only when a value outgrows the buffer. Both paths give the same
// hash for the same bytes.
class Digester {
 public:
  void AddBytes(const void* data, size_t n) {
    if (len_ + n > sizeof(buf_)) Flush();
    if (n > sizeof(buf_)) {
      StartStreaming();
      XXH3_64bits_update(&state_, data, n);
      return;
    }
    std::memcpy(buf_ + len_, data, n);
    len_ += n;
  }

  template <class T>
  void Add(const T& value) {
    if constexpr (Scalar<T>) {
      AddBytes(&value, sizeof(T));  // x86-64 little-endian; the only target for bit-exact replay
    } else if constexpr (std::is_enum_v<T>) {
      Add(static_cast<std::underlying_type_t<T>>(value));
    } else if constexpr (IsStdArray<T>::value) {
      if constexpr (Scalar<typename T::value_type>) {
        AddBytes(value.data(), sizeof(typename T::value_type) * value.size());  // the same bytes, at once
      } else {
        for (const auto& e : value) Add(e);
      }
    } else if constexpr (IsEigenQuat<T>::value) {
      Add(value.coeffs());
    } else if constexpr (IsEigenFixed<T>::value) {
      if constexpr (Scalar<typename T::Scalar>) {
        // A fixed-size matrix is packed, so its coefficients are the same bytes as one block.
        AddBytes(value.data(), sizeof(typename T::Scalar) * static_cast<size_t>(value.size()));
      } else {
        for (Eigen::Index i = 0; i < value.size(); ++i) Add(value.data()[i]);
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      const uint64_t n = value.size();
      Add(n);
      AddBytes(value.data(), value.size());
    } else if constexpr (std::is_same_v<T, Blob>) {
      Add(value.bytes);
    } else if constexpr (IsVector<T>::value) {
      const uint64_t n = value.size();
      Add(n);
      if constexpr (Scalar<typename T::value_type> && !std::is_same_v<typename T::value_type, bool>) {
        AddBytes(value.data(), sizeof(typename T::value_type) * value.size());
      } else {
        for (const auto& e : value) Add(e);
      }
    } else {
      static_assert(Reflected<T>, "Digester: field type has no reflection");
      VisitFields(value, [this](int, const char*, const auto& f, const FieldMeta& = {}) { Add(f); });
    }
  }

  uint64_t Finish() {
    if (!streaming_) return XXH3_64bits(buf_, len_);
    Flush();
    return XXH3_64bits_digest(&state_);
  }

 private:
  void StartStreaming() {
    if (streaming_) return;
    XXH3_64bits_reset(&state_);
    streaming_ = true;
  }
  void Flush() {
    StartStreaming();
    if (len_ > 0) XXH3_64bits_update(&state_, buf_, len_);
    len_ = 0;
  }

  unsigned char buf_[512];
  size_t len_ = 0;
  bool streaming_ = false;
  XXH3_state_t state_;
};

template <class T>
uint64_t DigestOf(const T& value) {
  Digester d;
  d.Add(value);
  return d.Finish();
}

}  // namespace roost
