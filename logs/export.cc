#include "logs/export.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>

#include <cstdio>

namespace roost::logs {

namespace pb = google::protobuf;

struct SchemaDecoder::Impl {
  pb::DescriptorPool pool;
  pb::DynamicMessageFactory factory{&pool};
  const pb::Descriptor* root = nullptr;
};

SchemaDecoder::SchemaDecoder() = default;
SchemaDecoder::~SchemaDecoder() = default;

bool SchemaDecoder::Init(const std::string& fds, const std::string& root, std::string* error) {
  impl_ = std::make_unique<Impl>();
  pb::FileDescriptorSet set;
  if (!set.ParseFromString(fds)) {
    *error = "schema " + root + ": FileDescriptorSet does not parse";
    return false;
  }
  for (const auto& f : set.file()) {
    if (!impl_->pool.BuildFile(f)) {
      *error = "schema " + root + ": file " + f.name() + " does not build";
      return false;
    }
  }
  impl_->root = impl_->pool.FindMessageTypeByName(root);
  if (!impl_->root) {
    *error = "schema " + root + ": message not found in its FileDescriptorSet";
    return false;
  }
  return true;
}

namespace {

std::string Text(const pb::Message& m, const pb::FieldDescriptor* f, int index) {
  const pb::Reflection* r = m.GetReflection();
  char b[64];
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      return (rep ? r->GetRepeatedBool(m, f, index) : r->GetBool(m, f)) ? "1" : "0";
    case pb::FieldDescriptor::CPPTYPE_INT32:
      return std::to_string(rep ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f));
    case pb::FieldDescriptor::CPPTYPE_INT64:
      return std::to_string(rep ? r->GetRepeatedInt64(m, f, index) : r->GetInt64(m, f));
    case pb::FieldDescriptor::CPPTYPE_UINT32:
      return std::to_string(rep ? r->GetRepeatedUInt32(m, f, index) : r->GetUInt32(m, f));
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      return std::to_string(rep ? r->GetRepeatedUInt64(m, f, index) : r->GetUInt64(m, f));
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      std::snprintf(b, sizeof b, "%.9g", rep ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f));
      return b;
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      std::snprintf(b, sizeof b, "%.17g", rep ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f));
      return b;
    case pb::FieldDescriptor::CPPTYPE_STRING: {
      const std::string s = rep ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
      if (f->type() == pb::FieldDescriptor::TYPE_BYTES) return "<" + std::to_string(s.size()) + " bytes>";
      std::string q = "\"";
      for (char c : s) q += c == '"' ? std::string("\"\"") : (c == '\n' ? std::string(" ") : std::string(1, c));
      return q + "\"";
    }
    default:
      return "";
  }
}

void FlattenInto(const pb::Message& m, const std::string& prefix, std::vector<std::string>* names,
                 std::vector<std::string>* values) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string name = prefix + f->name();
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      for (int k = 0; k < n; ++k) {
        const std::string nk = name + "[" + std::to_string(k) + "]";
        if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
          FlattenInto(r->GetRepeatedMessage(m, f, k), nk + ".", names, values);
        } else {
          names->push_back(nk);
          values->push_back(Text(m, f, k));
        }
      }
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      FlattenInto(r->GetMessage(m, f), name + ".", names, values);
    } else {
      names->push_back(name);
      values->push_back(Text(m, f, 0));
    }
  }
}

}  // namespace

bool SchemaDecoder::Flatten(std::string_view bytes, std::vector<std::string>* names,
                            std::vector<std::string>* values) const {
  std::unique_ptr<pb::Message> m(impl_->factory.GetPrototype(impl_->root)->New());
  if (!m->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return false;
  names->clear();
  values->clear();
  FlattenInto(*m, "", names, values);
  return true;
}

}  // namespace roost::logs
