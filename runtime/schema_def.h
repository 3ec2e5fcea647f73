// The schema of a reflected type as plain data: every message reachable from it, with protobuf
// field types, units and docs. logs/ turns it into a FileDescriptorSet (MCAP Schema records) and
// into .proto text; nothing here depends on protobuf.
#pragma once

#include <string>
#include <vector>

#include "runtime/reflect.h"

namespace roost {

struct FieldDef {
  std::string name;
  int number = 0;
  std::string proto_type;  // "double", "sint64", "bool", "string", "bytes", or a message name
  bool is_message = false;
  bool repeated = false;
  std::string unit;
  std::string doc;
};

struct MessageDef {
  std::string full_name;  // "roost.hover1d.AccelSample"
  std::vector<FieldDef> fields;
};

struct SchemaDef {
  std::string root;                   // full name of the root message
  std::vector<MessageDef> messages;   // root first, then dependencies in first-use order
};

namespace schema_detail {

template <class T>
std::string ScalarProtoType() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_same_v<T, float>) return "float";
  else if constexpr (std::is_same_v<T, double>) return "double";
  else if constexpr (std::is_signed_v<T>) return sizeof(T) <= 4 ? "sint32" : "sint64";
  else return sizeof(T) <= 4 ? "uint32" : "uint64";
}

template <Reflected T>
void Describe(SchemaDef* s);

template <class T>
void Field(SchemaDef* s, FieldDef* f) {
  if constexpr (Scalar<T>) {
    f->proto_type = ScalarProtoType<T>();
  } else if constexpr (std::is_enum_v<T>) {
    f->proto_type = ScalarProtoType<std::underlying_type_t<T>>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    f->proto_type = "string";
  } else if constexpr (std::is_same_v<T, Blob>) {
    f->proto_type = "bytes";
  } else if constexpr (IsEigenQuat<T>::value) {
    Field<Eigen::Matrix<typename T::Scalar, 4, 1>>(s, f);
    if (f->doc.empty()) f->doc = "quaternion x, y, z, w";
  } else if constexpr (IsVector<T>::value || IsStdArray<T>::value || IsEigenFixed<T>::value) {
    using E = std::remove_cv_t<std::remove_reference_t<decltype(*std::declval<T&>().data())>>;
    f->repeated = true;
    Field<E>(s, f);
  } else {
    f->proto_type = std::string(TypeName<T>());
    f->is_message = true;
    Describe<T>(s);
  }
}

template <Reflected T>
void Describe(SchemaDef* s) {
  const std::string name(TypeName<T>());
  for (const auto& m : s->messages) {
    if (m.full_name == name) return;
  }
  s->messages.push_back({name, {}});
  const size_t index = s->messages.size() - 1;
  std::vector<FieldDef> fields;
  const T probe{};
  VisitFields(probe, [&](int number, const char* fname, const auto& f, const FieldMeta& meta = {}) {
    FieldDef d;
    d.name = fname;
    d.number = number;
    d.unit = meta.unit;
    d.doc = meta.doc;
    Field<std::decay_t<decltype(f)>>(s, &d);
    fields.push_back(d);
  });
  s->messages[index].fields = std::move(fields);
}

}  // namespace schema_detail

template <Reflected T>
SchemaDef SchemaOf() {
  SchemaDef s;
  s.root = std::string(TypeName<T>());
  schema_detail::Describe<T>(&s);
  return s;
}

}  // namespace roost
