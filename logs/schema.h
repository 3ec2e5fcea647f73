// Protobuf schemas derived from the C++ field lists (runtime/schema_def.h): the serialized
// FileDescriptorSet an MCAP Schema record carries (encoding "protobuf"), and .proto text with
// units and docs as comments (committed under logs/proto/ and checked to be current).
#pragma once

#include <string>

#include "runtime/schema_def.h"

namespace roost::logs {

// Serialized google.protobuf.FileDescriptorSet holding the root message and its dependencies,
// one file per package ("roost/hover1d.proto"), dependencies first.
std::string FileDescriptorSetBytes(const SchemaDef& schema);

// proto3 source for every message of the given schemas, grouped by package.
std::string ProtoText(const std::vector<SchemaDef>& schemas, const std::string& package);

}  // namespace roost::logs
