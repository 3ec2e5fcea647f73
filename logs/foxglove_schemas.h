// Foxglove's well-known message types (foxglove.RawImage, FrameTransforms, PoseInFrame,
// LocationFix, SceneUpdate and what they contain) as protobuf descriptors, so that
// `roost log export --format foxglove` writes views Foxglove's image, 3D and map panels show
// natively. The field table here was written from Foxglove's schema reference; it is checked
// field by field against the npm package @foxglove/schemas (its own protobuf generator) by
// tests/mcap_conformance/foxglove_views.mjs, which also decodes every view message.
#pragma once

#include <memory>
#include <string>

namespace google::protobuf {
class Message;
class Descriptor;
}  // namespace google::protobuf

namespace roost::logs {

class FoxgloveSchemas {
 public:
  FoxgloveSchemas();
  ~FoxgloveSchemas();
  // The FileDescriptorSet (MCAP Schema data, encoding "protobuf") that defines every foxglove.*
  // type with its google.protobuf dependencies; the same for each schema record.
  const std::string& file_descriptor_set() const;
  // A new empty message of `full_name` ("foxglove.RawImage"); null for an unknown name.
  std::unique_ptr<google::protobuf::Message> New(const std::string& full_name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Helpers for filling dynamic messages by field name (the export is not on any tick path).
namespace fox {
void SetTime(google::protobuf::Message* m, const char* field, int64_t t_ns);
void SetVec3(google::protobuf::Message* m, const char* field, double x, double y, double z);
void SetQuat(google::protobuf::Message* m, const char* field, double x, double y, double z,
             double w);
void SetColor(google::protobuf::Message* m, const char* field, double r, double g, double b,
              double a);
void SetPose(google::protobuf::Message* m, const char* field, const double p[3],
             const double q_xyzw[4]);
google::protobuf::Message* Sub(google::protobuf::Message* m,
                               const char* field);  // singular message
google::protobuf::Message* Add(google::protobuf::Message* m,
                               const char* field);  // repeated message
void Set(google::protobuf::Message* m, const char* field, double v);
void Set(google::protobuf::Message* m, const char* field, const std::string& v);  // string or bytes
void SetU32(google::protobuf::Message* m, const char* field, uint32_t v);
void SetBool(google::protobuf::Message* m, const char* field, bool v);
void SetEnum(google::protobuf::Message* m, const char* field, int v);
void AddDouble(google::protobuf::Message* m, const char* field, double v);
}  // namespace fox

}  // namespace roost::logs
