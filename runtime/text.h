// Human-readable views of reflected values: one line of `name=value` pairs, and the first field
// where two values differ (replay divergence reports name the field and both values).
#pragma once

#include <cstdio>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "runtime/digest.h"
#include "runtime/reflect.h"

namespace roost {
namespace text_detail {

inline uint64_t DigestOfBytes(const std::string& s) { return XXH3_64bits(s.data(), s.size()); }

template <class T>
std::string ScalarText(T v) {
  char b[48];
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_floating_point_v<T>) {
    std::snprintf(b, sizeof b, "%.17g", static_cast<double>(v));
  } else if constexpr (std::is_signed_v<T>) {
    std::snprintf(b, sizeof b, "%lld", static_cast<long long>(v));
  } else {
    std::snprintf(b, sizeof b, "%llu", static_cast<unsigned long long>(v));
  }
  return b;
}

template <class T>
bool BitsEqual(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Calls leaf(path, a_text, b_text, equal) for every scalar leaf of a and b, in field order.
template <class T, class Leaf>
void Walk(const std::string& path, const T& a, const T& b, Leaf&& leaf) {
  if constexpr (Scalar<T>) {
    leaf(path, a, b);
  } else if constexpr (std::is_enum_v<T>) {
    using U = std::underlying_type_t<T>;
    leaf(path, static_cast<U>(a), static_cast<U>(b));
  } else if constexpr (std::is_same_v<T, std::string>) {
    leaf(path, a, b);
  } else if constexpr (std::is_same_v<T, Blob>) {
    leaf(path + ".size", a.bytes.size(), b.bytes.size());
    leaf(path + ".digest", DigestOfBytes(a.bytes), DigestOfBytes(b.bytes));
  } else if constexpr (IsEigenQuat<T>::value) {
    Walk(path, a.coeffs(), b.coeffs(), leaf);
  } else if constexpr (IsVector<T>::value) {
    const size_t n = std::max(a.size(), b.size());
    if (a.size() != b.size()) leaf(path + ".size", a.size(), b.size());
    for (size_t i = 0; i < n && i < a.size() && i < b.size(); ++i) {
      Walk(path + "[" + std::to_string(i) + "]", a[i], b[i], leaf);
    }
  } else if constexpr (IsStdArray<T>::value || IsEigenFixed<T>::value) {
    for (size_t i = 0; i < FixedSize<T>(); ++i) {
      Walk(path + "[" + std::to_string(i) + "]", a.data()[i], b.data()[i], leaf);
    }
  } else {
    // Pairs the fields of a and b by visiting both in lockstep through an index.
    int index = 0;
    VisitFields(a, [&](int, const char* name, const auto& fa, const FieldMeta& = {}) {
      int j = 0;
      VisitFields(b, [&](int, const char*, const auto& fb, const FieldMeta& = {}) {
        if constexpr (std::is_same_v<std::decay_t<decltype(fa)>, std::decay_t<decltype(fb)>>) {
          if (j == index) Walk(path.empty() ? name : path + "." + name, fa, fb, leaf);
        }
        ++j;
      });
      ++index;
    });
  }
}

// Same leaf order as Walk, without building paths (allocation-free): f(scalar or string).
template <class T, class F>
void WalkLeaves(const T& v, F&& f) {
  if constexpr (Scalar<T>) {
    f(v);
  } else if constexpr (std::is_enum_v<T>) {
    f(static_cast<std::underlying_type_t<T>>(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    f(v);
  } else if constexpr (std::is_same_v<T, Blob>) {
    f(v.bytes.size());
    f(DigestOfBytes(v.bytes));
  } else if constexpr (IsEigenQuat<T>::value) {
    WalkLeaves(v.coeffs(), f);
  } else if constexpr (IsVector<T>::value) {
    for (const auto& e : v) WalkLeaves(e, f);
  } else if constexpr (IsStdArray<T>::value || IsEigenFixed<T>::value) {
    for (size_t i = 0; i < FixedSize<T>(); ++i) WalkLeaves(v.data()[i], f);
  } else {
    VisitFields(v, [&](int, const char*, const auto& x, const FieldMeta& = {}) { WalkLeaves(x, f); });
  }
}

}  // namespace text_detail

// Value of scalar leaf number `index` (ForEachLeaf order) as a double; NaN for strings or a
// missing index. Allocation-free, for per-tick use (log rotation triggers).
template <Reflected T>
double LeafValue(const T& v, int index) {
  double out = std::numeric_limits<double>::quiet_NaN();
  int i = 0;
  text_detail::WalkLeaves(v, [&](const auto& x) {
    if constexpr (!std::is_same_v<std::decay_t<decltype(x)>, std::string>) {
      if (i == index) out = static_cast<double>(x);
    }
    ++i;
  });
  return out;
}

// True when every floating-point leaf is finite. Allocation-free (the input boundary checks every
// sample with it).
template <Reflected T>
bool AllFinite(const T& v) {
  bool ok = true;
  text_detail::WalkLeaves(v, [&](const auto& x) {
    using X = std::decay_t<decltype(x)>;
    if constexpr (std::is_floating_point_v<X>) ok = ok && std::isfinite(x);
  });
  return ok;
}

// The path of the first non-finite floating-point leaf ("" if none); allocates, for reports.
template <Reflected T>
std::string FirstNonFinite(const T& v) {
  std::string out;
  text_detail::Walk("", v, v, [&](const std::string& path, const auto& a, const auto&) {
    using X = std::decay_t<decltype(a)>;
    if constexpr (std::is_floating_point_v<X>) {
      if (out.empty() && !std::isfinite(a)) out = path + "=" + text_detail::ScalarText(a);
    }
  });
  return out;
}

// "t_ns=1000 z_m=0.5 ..." (scalar leaves, arrays flattened).
template <Reflected T>
std::string ToText(const T& v) {
  std::string out;
  text_detail::Walk("", v, v, [&](const std::string& path, const auto& a, const auto&) {
    if (!out.empty()) out += ' ';
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, std::string>) {
      out += path + "=\"" + a + "\"";
    } else {
      out += path + "=" + text_detail::ScalarText(a);
    }
  });
  return out;
}

// The first field whose bits differ, as "path: recorded A, replayed B"; "" when equal.
template <Reflected T>
std::string FirstDifference(const T& a, const T& b) {
  std::string out;
  text_detail::Walk("", a, b, [&](const std::string& path, const auto& x, const auto& y) {
    if (!out.empty()) return;
    using X = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<X, std::string>) {
      if (x != y) out = path + ": \"" + x + "\" vs \"" + y + "\"";
    } else if (!text_detail::BitsEqual(x, y)) {
      out = path + ": " + text_detail::ScalarText(x) + " vs " + text_detail::ScalarText(y);
    }
  });
  return out;
}

// Per-leaf numeric values, for CSV export and difference summaries.
template <Reflected T, class F>
void ForEachLeaf(const T& v, F&& f) {
  text_detail::Walk("", v, v, [&](const std::string& path, const auto& a, const auto&) {
    using X = std::decay_t<decltype(a)>;
    if constexpr (std::is_same_v<X, std::string>) {
      f(path, a, 0.0, false);
    } else {
      f(path, text_detail::ScalarText(a), static_cast<double>(a), true);
    }
  });
}

}  // namespace roost
