// Field reflection: the single definition of every message, parameter set and module state.
//
// A type is described once, in C++, by listing its fields with a stable field number, a name and
// optional metadata (unit, valid range, doc). Everything else is derived from that list: the
// per-field digest, the protobuf wire encoding, the parameter loader and (for logs) the protobuf
// schema. There is no hand-maintained .proto twin to keep in sync.
//
//   struct AccelSample {
//     int64_t t_ns = 0;
//     int32_t accel_counts = 0;
//     static constexpr std::string_view kTypeName = "roost.hover1d.AccelSample";
//     template <class S, class V> static void Fields(S& s, V&& v) {
//       v(1, "t_ns", s.t_ns, {.unit = "ns"});
//       v(2, "accel_counts", s.accel_counts, {.unit = "count", .doc = "LSB = scale"});
//     }
//   };
//
// Types that must stay free of runtime includes (module core/ libraries) are described from the
// outside by specialising roost::Reflection<T>.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roost {

struct FieldMeta {
  const char* unit = "";
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  const char* doc = "";
};

// Primary template: not reflected. Types with their own kTypeName and Fields() use the partial
// specialisation below; others specialise Reflection<T> from the outside.
template <class T>
struct Reflection {};

template <class T>
  requires requires { T::kTypeName; }
struct Reflection<T> {
  static constexpr std::string_view kTypeName = T::kTypeName;
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    T::Fields(s, v);
  }
};

template <class T>
concept Reflected = requires { Reflection<std::remove_cvref_t<T>>::kTypeName; };

template <class T>
concept Scalar = std::is_arithmetic_v<T>;

// Opaque bytes (protobuf `bytes`): snapshots, frames, files. A std::string is text (`string`).
struct Blob {
  std::string bytes;
  bool operator==(const Blob&) const = default;
};

template <class T>
struct IsStdArray : std::false_type {};
template <class T, size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {
  using Element = T;
  static constexpr size_t kSize = N;
};

// Variable-length repeated field. Allowed in snapshots, metadata and parameters; never in a
// message written in the 1 kHz path (it allocates).
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {
  using Element = T;
};

template <class T>
struct IsEigenFixed : std::false_type {};
template <class S, int R, int C, int O, int MR, int MC>
  requires(R > 0 && C > 0)
struct IsEigenFixed<Eigen::Matrix<S, R, C, O, MR, MC>> : std::true_type {
  using Element = S;
  static constexpr size_t kSize = static_cast<size_t>(R * C);
};

// Unit quaternions are stored and encoded as their 4 coefficients in Eigen's order (x, y, z, w).
template <class T>
struct IsEigenQuat : std::false_type {};
template <class S, int O>
struct IsEigenQuat<Eigen::Quaternion<S, O>> : std::true_type {};

// Number of elements of a fixed-size array field (std::array or fixed Eigen), else 0.
template <class T>
constexpr size_t FixedSize() {
  if constexpr (IsStdArray<T>::value) {
    return IsStdArray<T>::kSize;
  } else if constexpr (IsEigenFixed<T>::value) {
    return IsEigenFixed<T>::kSize;
  } else {
    return 0;
  }
}

// Visits every field of `s` (const or not) with v(number, name, field, meta).
template <Reflected T, class V>
void VisitFields(T& s, V&& v) {
  Reflection<std::remove_cv_t<T>>::Fields(s, v);
}

template <Reflected T>
constexpr std::string_view TypeName() {
  return Reflection<std::remove_cv_t<T>>::kTypeName;
}

}  // namespace roost
