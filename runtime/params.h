// Parameters: typed structs with defaults and units (see reflect.h), loaded from YAML overrides
// and validated once, at graph build time. Errors name the file, line and full key.
//
//   struct Gains {
//     double kp = 2.0;
//     static constexpr std::string_view kTypeName = "roost.hover1d.Gains";
//     template <class S, class V> static void Fields(S& s, V&& v) {
//       v(1, "kp", s.kp, {.unit = "1/s", .min = 0, .max = 100});
//     }
//     std::string Validate() const;  // optional cross-field check; "" when valid
//   };
#pragma once

#include <cmath>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "runtime/config_error.h"
#include "runtime/reflect.h"

namespace roost {

// Where a YAML node came from, for messages: "schedules/x.yaml:12: ekf.params.gps.sigma_m".
struct ParamContext {
  std::string file;
  std::string key_prefix;
};

namespace params_detail {

std::string Where(const ParamContext& ctx, const YAML::Node& n, const std::string& key);

template <class T>
void Load(const YAML::Node& n, T* v, const ParamContext& ctx, const std::string& key,
          const FieldMeta& meta);

template <class T>
void LoadScalar(const YAML::Node& n, T* v, const ParamContext& ctx, const std::string& key,
                const FieldMeta& meta) {
  if (!n.IsScalar()) throw ConfigError(Where(ctx, n, key) + ": expected a scalar");
  double as_double = 0;
  try {
    if constexpr (std::is_same_v<T, bool>) {
      *v = n.as<bool>();
      return;
    } else if constexpr (std::is_floating_point_v<T>) {
      as_double = n.as<double>();
      if (!std::isfinite(as_double)) {
        throw ConfigError(Where(ctx, n, key) + ": value '" + n.Scalar() + "' is not finite");
      }
      *v = static_cast<T>(as_double);
    } else {
      const long long x = n.as<long long>();
      if (x < static_cast<long long>(std::numeric_limits<T>::min()) ||
          static_cast<unsigned long long>(x) >
              static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
        throw ConfigError(Where(ctx, n, key) + ": value " + n.Scalar() + " out of integer range");
      }
      *v = static_cast<T>(x);
      as_double = static_cast<double>(x);
    }
  } catch (const YAML::BadConversion&) {
    throw ConfigError(Where(ctx, n, key) + ": '" + n.Scalar() + "' is not a valid " +
                      (std::is_floating_point_v<T> ? "number" : "integer"));
  }
  if (as_double < meta.min || as_double > meta.max) {
    std::ostringstream os;
    os << Where(ctx, n, key) << ": value " << n.Scalar() << " outside [" << meta.min << ", "
       << meta.max << "]" << (meta.unit[0] ? std::string(" ") + meta.unit : "");
    throw ConfigError(os.str());
  }
}

template <Reflected T>
void LoadStruct(const YAML::Node& n, T* v, const ParamContext& ctx, const std::string& key) {
  if (!n.IsMap()) throw ConfigError(Where(ctx, n, key) + ": expected a map of parameters");
  std::set<std::string> known;
  VisitFields(*v, [&](int, const char* name, auto& f, const FieldMeta& meta = {}) {
    known.insert(name);
    const YAML::Node child = n[name];
    if (child) Load(child, &f, ctx, key.empty() ? name : key + "." + name, meta);
  });
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!known.count(k)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      throw ConfigError(Where(ctx, kv.first, key.empty() ? k : key + "." + k) +
                        ": unknown parameter (known: " + list + ")");
    }
  }
  if constexpr (requires { v->Validate(); }) {
    const std::string err = v->Validate();
    if (!err.empty()) throw ConfigError(Where(ctx, n, key) + ": " + err);
  }
}

template <class T>
void Load(const YAML::Node& n, T* v, const ParamContext& ctx, const std::string& key,
          const FieldMeta& meta) {
  if constexpr (Scalar<T>) {
    LoadScalar(n, v, ctx, key, meta);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!n.IsScalar()) throw ConfigError(Where(ctx, n, key) + ": expected a string");
    *v = n.Scalar();
  } else if constexpr (IsEigenQuat<T>::value) {
    Load(n, &v->coeffs(), ctx, key, meta);
    v->normalize();
  } else if constexpr (IsVector<T>::value) {
    if (!n.IsSequence()) throw ConfigError(Where(ctx, n, key) + ": expected a list");
    v->clear();
    for (size_t i = 0; i < n.size(); ++i) {
      typename T::value_type e{};
      Load(n[i], &e, ctx, key + "[" + std::to_string(i) + "]", meta);
      v->push_back(std::move(e));
    }
  } else if constexpr (IsStdArray<T>::value || IsEigenFixed<T>::value) {
    const size_t size = FixedSize<T>();
    if (!n.IsSequence() || n.size() != size) {
      throw ConfigError(Where(ctx, n, key) + ": expected a list of " + std::to_string(size) +
                        " values");
    }
    for (size_t i = 0; i < size; ++i) {
      Load(n[i], &v->data()[i], ctx, key + "[" + std::to_string(i) + "]", meta);
    }
  } else {
    LoadStruct(n, v, ctx, key);
  }
}

template <class T>
void Emit(YAML::Emitter& e, const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    e << (v ? "true" : "false");
  } else if constexpr (std::is_floating_point_v<T>) {
    e << YAML::Precision(17) << static_cast<double>(v);
  } else if constexpr (Scalar<T>) {
    e << static_cast<long long>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    e << v;
  } else if constexpr (IsEigenQuat<T>::value) {
    Emit(e, v.coeffs());
  } else if constexpr (IsVector<T>::value) {
    e << YAML::Flow << YAML::BeginSeq;
    for (const auto& x : v) Emit(e, x);
    e << YAML::EndSeq;
  } else if constexpr (IsStdArray<T>::value || IsEigenFixed<T>::value) {
    const size_t size = FixedSize<T>();
    e << YAML::Flow << YAML::BeginSeq;
    for (size_t i = 0; i < size; ++i) Emit(e, v.data()[i]);
    e << YAML::EndSeq;
  } else {
    e << YAML::BeginMap;
    VisitFields(v, [&](int, const char* name, const auto& f, const FieldMeta& = {}) {
      e << YAML::Key << name << YAML::Value;
      Emit(e, f);
    });
    e << YAML::EndMap;
  }
}

}  // namespace params_detail

// Returns defaults overridden by `overrides` (a YAML map, or null for all defaults).
template <Reflected P>
P LoadParams(const YAML::Node& overrides, const ParamContext& ctx) {
  P p{};
  if (overrides && !overrides.IsNull()) {
    params_detail::LoadStruct(overrides, &p, ctx, "");
  } else if constexpr (requires { p.Validate(); }) {
    const std::string err = p.Validate();
    if (!err.empty()) throw ConfigError(ctx.file + ": " + ctx.key_prefix + ": defaults: " + err);
  }
  return p;
}

namespace params_detail {
template <class T>
void Schema(const T& v, const std::string& key, const FieldMeta& meta, std::string* out) {
  if constexpr (Reflected<T>) {
    VisitFields(v, [&](int, const char* name, const auto& f, const FieldMeta& m = {}) {
      Schema(f, key.empty() ? name : key + "." + name, m, out);
    });
  } else {
    std::ostringstream os;
    os << "  " << key << " = ";
    if constexpr (std::is_floating_point_v<T>) {
      os << std::setprecision(12) << v;  // for people; ParamsToYaml keeps all 17 digits
    } else {
      YAML::Emitter e;
      e << YAML::Flow;
      Emit(e, v);
      os << e.c_str();
    }
    if (meta.unit[0]) os << " [" << meta.unit << "]";
    if (std::isfinite(meta.min) || std::isfinite(meta.max)) {
      os << "  range " << meta.min << " .. " << meta.max;
    }
    if (meta.doc[0]) os << "  -- " << meta.doc;
    *out += os.str() + "\n";
  }
}
}  // namespace params_detail

// One line per parameter: key = default [unit]  range lo .. hi  -- doc.
template <Reflected P>
std::string ParamsSchema(const P& p) {
  std::string out;
  params_detail::Schema(p, "", FieldMeta{}, &out);
  return out;
}

// The effective values as YAML, for the log header and `roost modules`.
template <Reflected P>
std::string ParamsToYaml(const P& p) {
  YAML::Emitter e;
  params_detail::Emit(e, p);
  return e.c_str();
}

}  // namespace roost
