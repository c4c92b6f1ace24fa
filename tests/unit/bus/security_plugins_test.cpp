// bus/security_plugins.hpp against the Cyclone DDS this test runs on: the folder found holds the
// three plugins deploy/cyclonedds/secure.xml loads (the DDS Security e2e test loads them
// through it).

#include "bus/security_plugins.hpp"

#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

namespace ldst::bus {
namespace {

TEST(SecurityPlugins, TheFolderBesideTheLoadedLibddscHoldsThePlugins) {
  const std::string dir = DdsSecurityPluginDir();
  ASSERT_FALSE(dir.empty()) << "no libdds_security_auth.so beside the libddsc of this process";
  for (const char* plugin : {"auth", "crypto", "ac"}) {
    const std::string file = dir + "/libdds_security_" + plugin + ".so";
    EXPECT_EQ(::access(file.c_str(), R_OK), 0) << file;
  }
}

}  // namespace
}  // namespace ldst::bus
