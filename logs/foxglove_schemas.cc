#include "logs/foxglove_schemas.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/duration.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/timestamp.pb.h>

#include <initializer_list>
#include <stdexcept>
#include <vector>

namespace roost::logs {

namespace pb = google::protobuf;

namespace {

// One field: number, name, type ("double", "fixed32", "string", "bytes", "bool", a message as
// ".foxglove.Pose", an enum as "enum .foxglove.LinePrimitive.Type"), repeated.
struct F {
  int number;
  const char* name;
  const char* type;
  bool repeated = false;
};
struct E {
  const char* name;
  std::vector<std::pair<const char*, int>> values;
};
struct M {
  const char* name;
  std::vector<F> fields;
  std::vector<E> enums;
};

constexpr const char* kTime = ".google.protobuf.Timestamp";
constexpr const char* kDuration = ".google.protobuf.Duration";

std::vector<M> Messages() {
  return {
      {"Vector3", {{1, "x", "double"}, {2, "y", "double"}, {3, "z", "double"}}, {}},
      {"Point3", {{1, "x", "double"}, {2, "y", "double"}, {3, "z", "double"}}, {}},
      {"Quaternion",
       {{1, "x", "double"}, {2, "y", "double"}, {3, "z", "double"}, {4, "w", "double"}},
       {}},
      {"Color",
       {{1, "r", "double"}, {2, "g", "double"}, {3, "b", "double"}, {4, "a", "double"}},
       {}},
      {"KeyValuePair", {{1, "key", "string"}, {2, "value", "string"}}, {}},
      {"Pose",
       {{1, "position", ".foxglove.Vector3"}, {2, "orientation", ".foxglove.Quaternion"}},
       {}},
      {"RawImage",
       {{1, "timestamp", kTime},
        {7, "frame_id", "string"},
        {2, "width", "fixed32"},
        {3, "height", "fixed32"},
        {4, "encoding", "string"},
        {5, "step", "fixed32"},
        {6, "data", "bytes"}},
       {}},
      {"FrameTransform",
       {{1, "timestamp", kTime},
        {2, "parent_frame_id", "string"},
        {3, "child_frame_id", "string"},
        {4, "translation", ".foxglove.Vector3"},
        {5, "rotation", ".foxglove.Quaternion"}},
       {}},
      {"FrameTransforms", {{1, "transforms", ".foxglove.FrameTransform", true}}, {}},
      {"PoseInFrame",
       {{1, "timestamp", kTime}, {2, "frame_id", "string"}, {3, "pose", ".foxglove.Pose"}},
       {}},
      {"PosesInFrame",
       {{1, "timestamp", kTime}, {2, "frame_id", "string"}, {3, "poses", ".foxglove.Pose", true}},
       {}},
      {"LocationFix",
       {{6, "timestamp", kTime},
        {7, "frame_id", "string"},
        {1, "latitude", "double"},
        {2, "longitude", "double"},
        {3, "altitude", "double"},
        {4, "position_covariance", "double", true},
        {5, "position_covariance_type", "enum .foxglove.LocationFix.PositionCovarianceType"},
        {10, "heading", "double"},
        {11, "velocity", ".foxglove.Vector3"},
        {8, "color", ".foxglove.Color"},
        {9, "metadata", ".foxglove.KeyValuePair", true}},
       {{"PositionCovarianceType",
         {{"UNKNOWN", 0}, {"APPROXIMATED", 1}, {"DIAGONAL_KNOWN", 2}, {"KNOWN", 3}}}}},
      {"ArrowPrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "shaft_length", "double"},
        {3, "shaft_diameter", "double"},
        {4, "head_length", "double"},
        {5, "head_diameter", "double"},
        {6, "color", ".foxglove.Color"}},
       {}},
      {"CubePrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "size", ".foxglove.Vector3"},
        {3, "color", ".foxglove.Color"}},
       {}},
      {"SpherePrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "size", ".foxglove.Vector3"},
        {3, "color", ".foxglove.Color"}},
       {}},
      {"CylinderPrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "size", ".foxglove.Vector3"},
        {3, "bottom_scale", "double"},
        {4, "top_scale", "double"},
        {5, "color", ".foxglove.Color"}},
       {}},
      {"LinePrimitive",
       {{1, "type", "enum .foxglove.LinePrimitive.Type"},
        {2, "pose", ".foxglove.Pose"},
        {3, "thickness", "double"},
        {4, "scale_invariant", "bool"},
        {5, "points", ".foxglove.Point3", true},
        {6, "color", ".foxglove.Color"},
        {7, "colors", ".foxglove.Color", true},
        {8, "indices", "fixed32", true}},
       {{"Type", {{"LINE_STRIP", 0}, {"LINE_LOOP", 1}, {"LINE_LIST", 2}}}}},
      {"TriangleListPrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "points", ".foxglove.Point3", true},
        {3, "color", ".foxglove.Color"},
        {4, "colors", ".foxglove.Color", true},
        {5, "indices", "fixed32", true}},
       {}},
      {"TextPrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "billboard", "bool"},
        {3, "font_size", "double"},
        {4, "scale_invariant", "bool"},
        {5, "color", ".foxglove.Color"},
        {6, "text", "string"}},
       {}},
      {"ModelPrimitive",
       {{1, "pose", ".foxglove.Pose"},
        {2, "scale", ".foxglove.Vector3"},
        {3, "color", ".foxglove.Color"},
        {4, "override_color", "bool"},
        {5, "url", "string"},
        {6, "media_type", "string"},
        {7, "data", "bytes"}},
       {}},
      {"SceneEntityDeletion",
       {{1, "timestamp", kTime},
        {2, "type", "enum .foxglove.SceneEntityDeletion.Type"},
        {3, "id", "string"}},
       {{"Type", {{"MATCHING_ID", 0}, {"ALL", 1}}}}},
      {"SceneEntity",
       {{1, "timestamp", kTime},
        {2, "frame_id", "string"},
        {3, "id", "string"},
        {4, "lifetime", kDuration},
        {5, "frame_locked", "bool"},
        {6, "metadata", ".foxglove.KeyValuePair", true},
        {7, "arrows", ".foxglove.ArrowPrimitive", true},
        {8, "cubes", ".foxglove.CubePrimitive", true},
        {9, "spheres", ".foxglove.SpherePrimitive", true},
        {10, "cylinders", ".foxglove.CylinderPrimitive", true},
        {11, "lines", ".foxglove.LinePrimitive", true},
        {12, "triangles", ".foxglove.TriangleListPrimitive", true},
        {13, "texts", ".foxglove.TextPrimitive", true},
        {14, "models", ".foxglove.ModelPrimitive", true}},
       {}},
      {"SceneUpdate",
       {{1, "deletions", ".foxglove.SceneEntityDeletion", true},
        {2, "entities", ".foxglove.SceneEntity", true}},
       {}},
  };
}

pb::FieldDescriptorProto::Type ScalarType(const std::string& t) {
  if (t == "double") return pb::FieldDescriptorProto::TYPE_DOUBLE;
  if (t == "fixed32") return pb::FieldDescriptorProto::TYPE_FIXED32;
  if (t == "string") return pb::FieldDescriptorProto::TYPE_STRING;
  if (t == "bytes") return pb::FieldDescriptorProto::TYPE_BYTES;
  if (t == "bool") return pb::FieldDescriptorProto::TYPE_BOOL;
  throw std::logic_error("foxglove schema: unknown type " + t);
}

}  // namespace

struct FoxgloveSchemas::Impl {
  pb::DescriptorPool pool;
  pb::DynamicMessageFactory factory{&pool};
  std::string fds;
};

FoxgloveSchemas::FoxgloveSchemas() : impl_(std::make_unique<Impl>()) {
  pb::FileDescriptorSet set;
  pb::FileDescriptorProto timestamp, duration;
  pb::Timestamp::descriptor()->file()->CopyTo(&timestamp);
  pb::Duration::descriptor()->file()->CopyTo(&duration);
  pb::FileDescriptorProto file;
  file.set_name("foxglove/roost_views.proto");
  file.set_package("foxglove");
  file.set_syntax("proto3");
  file.add_dependency(timestamp.name());
  file.add_dependency(duration.name());
  for (const M& m : Messages()) {
    pb::DescriptorProto* d = file.add_message_type();
    d->set_name(m.name);
    for (const E& e : m.enums) {
      pb::EnumDescriptorProto* ed = d->add_enum_type();
      ed->set_name(e.name);
      for (const auto& [n, v] : e.values) {
        pb::EnumValueDescriptorProto* ev = ed->add_value();
        ev->set_name(n);
        ev->set_number(v);
      }
    }
    for (const F& f : m.fields) {
      pb::FieldDescriptorProto* fd = d->add_field();
      fd->set_name(f.name);
      fd->set_number(f.number);
      fd->set_label(f.repeated ? pb::FieldDescriptorProto::LABEL_REPEATED
                               : pb::FieldDescriptorProto::LABEL_OPTIONAL);
      const std::string t = f.type;
      if (t.rfind("enum ", 0) == 0) {
        fd->set_type(pb::FieldDescriptorProto::TYPE_ENUM);
        fd->set_type_name(t.substr(5));
      } else if (t[0] == '.') {
        fd->set_type(pb::FieldDescriptorProto::TYPE_MESSAGE);
        fd->set_type_name(t);
      } else {
        fd->set_type(ScalarType(t));
      }
    }
  }
  for (const pb::FileDescriptorProto* f : {&timestamp, &duration, &file}) {
    if (impl_->pool.BuildFile(*f) == nullptr)
      throw std::logic_error("foxglove schema: " + f->name() + " does not build");
    *set.add_file() = *f;
  }
  impl_->fds = set.SerializeAsString();
}

FoxgloveSchemas::~FoxgloveSchemas() = default;

const std::string& FoxgloveSchemas::file_descriptor_set() const { return impl_->fds; }

std::unique_ptr<pb::Message> FoxgloveSchemas::New(const std::string& full_name) const {
  const pb::Descriptor* d = impl_->pool.FindMessageTypeByName(full_name);
  if (d == nullptr) return nullptr;
  return std::unique_ptr<pb::Message>(impl_->factory.GetPrototype(d)->New());
}

namespace fox {
namespace {
const pb::FieldDescriptor* Field(pb::Message* m, const char* name) {
  const pb::FieldDescriptor* f = m->GetDescriptor()->FindFieldByName(name);
  if (f == nullptr)
    throw std::logic_error(std::string("foxglove: ") + m->GetDescriptor()->full_name() +
                           " has no field " + name);
  return f;
}
}  // namespace

pb::Message* Sub(pb::Message* m, const char* field) {
  return m->GetReflection()->MutableMessage(m, Field(m, field));
}
pb::Message* Add(pb::Message* m, const char* field) {
  return m->GetReflection()->AddMessage(m, Field(m, field));
}
void Set(pb::Message* m, const char* field, double v) {
  m->GetReflection()->SetDouble(m, Field(m, field), v);
}
void Set(pb::Message* m, const char* field, const std::string& v) {
  m->GetReflection()->SetString(m, Field(m, field), v);
}
void SetU32(pb::Message* m, const char* field, uint32_t v) {
  m->GetReflection()->SetUInt32(m, Field(m, field), v);
}
void SetBool(pb::Message* m, const char* field, bool v) {
  m->GetReflection()->SetBool(m, Field(m, field), v);
}
void SetEnum(pb::Message* m, const char* field, int v) {
  m->GetReflection()->SetEnumValue(m, Field(m, field), v);
}
void AddDouble(pb::Message* m, const char* field, double v) {
  m->GetReflection()->AddDouble(m, Field(m, field), v);
}

void SetTime(pb::Message* m, const char* field, int64_t t_ns) {
  pb::Message* t = Sub(m, field);
  const int64_t s = t_ns >= 0 ? t_ns / 1'000'000'000 : -((-t_ns + 999'999'999) / 1'000'000'000);
  t->GetReflection()->SetInt64(t, Field(t, "seconds"), s);
  t->GetReflection()->SetInt32(t, Field(t, "nanos"),
                               static_cast<int32_t>(t_ns - s * 1'000'000'000));
}
namespace {
// A sub-message of doubles, named field by field (Vector3, Quaternion, Color).
void SetDoubles(pb::Message* m, const char* field,
                std::initializer_list<std::pair<const char*, double>> values) {
  pb::Message* sub = Sub(m, field);
  for (const auto& [name, v] : values) Set(sub, name, v);
}
}  // namespace

void SetVec3(pb::Message* m, const char* field, double x, double y, double z) {
  SetDoubles(m, field, {{"x", x}, {"y", y}, {"z", z}});
}
void SetQuat(pb::Message* m, const char* field, double x, double y, double z, double w) {
  SetDoubles(m, field, {{"x", x}, {"y", y}, {"z", z}, {"w", w}});
}
void SetColor(pb::Message* m, const char* field, double r, double g, double b, double a) {
  SetDoubles(m, field, {{"r", r}, {"g", g}, {"b", b}, {"a", a}});
}
void SetPose(pb::Message* m, const char* field, const double p[3], const double q[4]) {
  pb::Message* pose = Sub(m, field);
  SetVec3(pose, "position", p[0], p[1], p[2]);
  SetQuat(pose, "orientation", q[0], q[1], q[2], q[3]);
}
}  // namespace fox

}  // namespace roost::logs
