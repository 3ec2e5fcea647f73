// The FileDescriptorSets derived from the C++ field lists are valid protobuf schemas, and
// libprotobuf's own parser decodes our wire bytes to the same values (every field kind).
#include "logs/schema.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <gtest/gtest.h>

#include "logs/export.h"
#include "logs/log_types.h"
#include "modules/io/msgs.h"
#include "runtime/wire.h"

namespace roost::logs {
namespace {

namespace pb = google::protobuf;

template <class T>
std::vector<std::pair<std::string, std::string>> Decoded(const T& value) {
  SchemaDecoder dec;
  std::string err;
  EXPECT_TRUE(dec.Init(FileDescriptorSetBytes(SchemaOf<T>()), std::string(TypeName<T>()), &err)) << err;
  std::vector<std::string> names, values;
  EXPECT_TRUE(dec.Flatten(wire::Encode(value), &names, &values));
  std::vector<std::pair<std::string, std::string>> out;
  for (size_t i = 0; i < names.size(); ++i) out.push_back({names[i], values[i]});
  return out;
}

std::string Field(const std::vector<std::pair<std::string, std::string>>& v, const std::string& n) {
  for (const auto& [k, x] : v) {
    if (k == n) return x;
  }
  return "(missing " + n + ")";
}

TEST(SchemaTest, LibprotobufDecodesOurEncoding) {
  io::ImuSample imu;
  imu.t_ns = 123'000'000;
  imu.accel_counts = {-2048, 0, 2047};
  imu.gyro_counts = {5, -6, 7};
  imu.accel_scale = 0.00478515625;
  imu.temperature_cdeg = -1234;
  const auto d = Decoded(imu);
  EXPECT_EQ(Field(d, "t_ns"), "123000000");
  EXPECT_EQ(Field(d, "accel_counts[0]"), "-2048");
  EXPECT_EQ(Field(d, "accel_counts[2]"), "2047");
  EXPECT_EQ(Field(d, "gyro_counts[1]"), "-6");
  EXPECT_EQ(Field(d, "accel_scale"), "0.0047851562500000003");  // %.17g of the nearest double
  EXPECT_EQ(Field(d, "temperature_cdeg"), "-1234");
}

TEST(SchemaTest, NestedRepeatedBytesStringsAndUnsigned) {
  SnapshotRecord s;
  s.next_tick = 5000;
  s.module_states = {Blob{std::string("\x00\x01\x02", 3)}, Blob{"xyz"}};
  s.channel_seqs = {1, -2, 3};
  s.state_digest = 0xfedcba9876543210ULL;
  auto d = Decoded(s);
  EXPECT_EQ(Field(d, "next_tick"), "5000");
  EXPECT_EQ(Field(d, "module_states[0]"), "<3 bytes>");
  EXPECT_EQ(Field(d, "channel_seqs[1]"), "-2");
  EXPECT_EQ(Field(d, "state_digest"), std::to_string(0xfedcba9876543210ULL));
  io::Command c;
  c.counter = 7;
  c.authenticated = true;
  c.payload = "mission: a";
  d = Decoded(c);
  EXPECT_EQ(Field(d, "payload"), "\"mission: a\"");
  EXPECT_EQ(Field(d, "authenticated"), "1");
}

TEST(SchemaTest, DescriptorSetHasProto3FilesDependenciesFirst) {
  pb::FileDescriptorSet set;
  ASSERT_TRUE(set.ParseFromString(FileDescriptorSetBytes(SchemaOf<LogMeta>())));
  ASSERT_EQ(set.file_size(), 1);
  EXPECT_EQ(set.file(0).syntax(), "proto3");
  EXPECT_EQ(set.file(0).package(), "roost.log");
  EXPECT_EQ(set.file(0).name(), "roost/log.proto");
}

TEST(SchemaTest, ProtoTextCarriesUnitsAndDocs) {
  const std::string text = ProtoText({SchemaOf<io::GpsFix>()}, "roost.io");
  EXPECT_NE(text.find("syntax = \"proto3\";"), std::string::npos);
  EXPECT_NE(text.find("  // [1e-7 deg] WGS84 latitude\n  sint32 lat_e7 = 3;"), std::string::npos) << text;
  EXPECT_NE(text.find("repeated sint32 vel_ned_mm_s = 6;"), std::string::npos);
}

// Schema evolution by field number (issue 22, old logs and new binaries): a LogMeta written
// before fields 20–21 (plugins) existed decodes with them empty, and one written by a newer
// Roost with fields this build does not know decodes with those skipped.
struct LogMetaBeforePlugins {  // LogMeta as the previous format wrote it (fields 1–19)
  LogMeta m;
  static constexpr std::string_view kTypeName = "roost.log.LogMeta";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    LogMeta::Fields(s.m, [&](int number, const char* name, auto& f, const FieldMeta& meta = {}) {
      if (number <= 19) v(number, name, f, meta);
    });
  }
};
struct LogMetaFromTheFuture {  // a newer LogMeta: one more field, number 40
  LogMeta m;
  std::string new_field = "from a newer Roost";
  static constexpr std::string_view kTypeName = "roost.log.LogMeta";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    LogMeta::Fields(s.m, v);
    v(40, "new_field", s.new_field);
  }
};

TEST(SchemaTest, LogMetaEvolvesByFieldNumber) {
  LogMeta full;
  full.git_hash = "0123456789ab";
  full.stack_schedule_yaml = "schedule: x\n";
  full.seed = 77;
  full.stack_channels = {"a.b", "c.d"};
  full.stack_plugins = {{"wind", "1.0.0", "/p/libroost_wind.so", 0x1234}};

  LogMetaBeforePlugins old;
  old.m = full;
  LogMeta from_old;
  ASSERT_TRUE(wire::Decode(wire::Encode(old), &from_old));
  EXPECT_EQ(from_old.git_hash, full.git_hash);
  EXPECT_EQ(from_old.seed, 77u);
  EXPECT_EQ(from_old.stack_channels, full.stack_channels);
  EXPECT_TRUE(from_old.stack_plugins.empty());

  LogMetaFromTheFuture newer;
  newer.m = full;
  LogMeta from_newer;
  ASSERT_TRUE(wire::Decode(wire::Encode(newer), &from_newer));
  EXPECT_EQ(from_newer.stack_schedule_yaml, full.stack_schedule_yaml);
  ASSERT_EQ(from_newer.stack_plugins.size(), 1u);
  EXPECT_EQ(from_newer.stack_plugins[0].file_xxh64, 0x1234u);
}

}  // namespace
}  // namespace roost::logs
