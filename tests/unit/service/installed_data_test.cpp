// service/installed_data.hpp from a binary run in its build tree: no <prefix>/share/ldst beside
// it, so the data paths are the source tree's, and they exist. (An installed binary, relocated
// into a prefix, is run by tests/e2e/install.)

#include "service/installed_data.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "service/process.hpp"

namespace ldst::service {
namespace {

std::string SourceTree() {
  const char* dir = std::getenv("LDST_SOURCE_DIR");  // set by ctest
  return dir == nullptr ? std::string() : std::filesystem::canonical(dir).string();
}

TEST(InstalledData, ABuildTreeBinaryUsesTheSourceTreesFiles) {
  ASSERT_FALSE(SourceTree().empty()) << "LDST_SOURCE_DIR unset (ctest sets it)";
  EXPECT_FALSE(InstalledDataDir().has_value());
  const std::string loopback = DataPath(kLoopbackDdsConfig);
  EXPECT_TRUE(std::filesystem::is_regular_file(loopback)) << loopback;
  EXPECT_EQ(std::filesystem::canonical(loopback).string(),
            SourceTree() + "/deploy/cyclonedds/loopback.xml");
  EXPECT_EQ(DefaultCycloneDdsUri(), "file://" + loopback);
  const std::string web = DataPath(kWebPage);
  EXPECT_TRUE(std::filesystem::is_regular_file(web + "/index.html")) << web;
}

}  // namespace
}  // namespace ldst::service
