// The committed .proto files in logs/proto/ are exactly what the C++ field lists generate: a
// change of a message definition that is not regenerated (`roost log schema`) fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/roost/commands.h"

namespace roost {
namespace {

TEST(LogSchemaTest, CommittedProtoFilesAreCurrent) {
  const auto files = app::ProtoFiles();
  ASSERT_GE(files.size(), 3u);
  for (const auto& [name, text] : files) {
    std::ifstream in("logs/proto/" + name);
    ASSERT_TRUE(in) << "logs/proto/" << name << " missing: run `roost log schema`";
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), text) << "logs/proto/" << name << " is stale: run `roost log schema`";
  }
  size_t on_disk = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator("logs/proto")) {
    on_disk += e.path().extension() == ".proto";
  }
  EXPECT_EQ(on_disk, files.size()) << "logs/proto holds a .proto no type generates";
}

}  // namespace
}  // namespace roost
