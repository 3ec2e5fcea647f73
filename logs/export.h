// Decoding any logged message through the schema embedded in the log itself (protobuf
// DynamicMessage over the Schema record's FileDescriptorSet), so a log from any build exports.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace roost::logs {

class SchemaDecoder {
 public:
  SchemaDecoder();
  ~SchemaDecoder();
  // `fds`: serialized FileDescriptorSet; `root`: full message name.
  bool Init(const std::string& fds, const std::string& root, std::string* error);
  // Flattened scalar leaves: names ("a.b[2]") and values as text. False on undecodable bytes.
  bool Flatten(std::string_view bytes, std::vector<std::string>* names,
               std::vector<std::string>* values) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roost::logs
