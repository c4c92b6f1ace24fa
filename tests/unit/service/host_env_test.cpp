// service/host_env.hpp: the EnvironmentFile syntax of /etc/ldst/host.env, and a real file loaded
// into the process's environment (the environment wins).

#include "service/host_env.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace ldst::service {
namespace {

TEST(ParseEnvironmentFile, ReadsAssignmentsSkipsCommentsAndUnquotes) {
  auto parsed = ParseEnvironmentFile(
      "# comment\n\n; also a comment\nLDST_DOMAIN=7\n  LDST_SITE = north \nEMPTY=\n"
      "Q=\"a b\"\nS='c'\nURI=file:///usr/share/ldst/cyclonedds/loopback.xml\r\n",
      "host.env");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  const EnvironmentAssignments expected{
      {"LDST_DOMAIN", "7"}, {"LDST_SITE", "north"},
      {"EMPTY", ""},        {"Q", "a b"},
      {"S", "c"},           {"URI", "file:///usr/share/ldst/cyclonedds/loopback.xml"}};
  EXPECT_EQ(*parsed, expected);
}

TEST(ParseEnvironmentFile, RefusesALineThatIsNotAnAssignmentNamingTheLine) {
  auto no_equals = ParseEnvironmentFile("A=1\nexport B\n", "/etc/ldst/host.env");
  ASSERT_FALSE(no_equals.ok());
  EXPECT_EQ(no_equals.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_equals.status().message().find("/etc/ldst/host.env:2"), std::string::npos)
      << no_equals.status().message();
  EXPECT_FALSE(ParseEnvironmentFile("1A=x\n", "f").ok());
  EXPECT_FALSE(ParseEnvironmentFile("A-B=x\n", "f").ok());
  EXPECT_FALSE(ParseEnvironmentFile("=x\n", "f").ok());
}

class HostEnvFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "ldst-host-env-test." + std::to_string(::getpid());
    for (const char* name : kNames) ::unsetenv(name);
  }
  void TearDown() override {
    for (const char* name : kNames) ::unsetenv(name);
    std::remove(path_.c_str());
  }
  void Write(const std::string& text) { std::ofstream(path_) << text; }
  static constexpr const char* kNames[] = {"LDST_HOST_ENV_TEST_A", "LDST_HOST_ENV_TEST_B",
                                           "LDST_HOST_ENV_TEST_C"};
  std::string path_;
};

TEST_F(HostEnvFile, SetsWhatTheEnvironmentLacksAndKeepsWhatItHas) {
  Write(
      "LDST_HOST_ENV_TEST_A=from-file\nLDST_HOST_ENV_TEST_B=from-file\n"
      "LDST_HOST_ENV_TEST_C=first\nLDST_HOST_ENV_TEST_C=second\n");
  ASSERT_EQ(::setenv("LDST_HOST_ENV_TEST_B", "from-env", 1), 0);
  auto loaded = LoadHostEnvironment(path_);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_TRUE(loaded->found);
  EXPECT_STREQ(std::getenv("LDST_HOST_ENV_TEST_A"), "from-file");
  EXPECT_STREQ(std::getenv("LDST_HOST_ENV_TEST_B"), "from-env");
  EXPECT_STREQ(std::getenv("LDST_HOST_ENV_TEST_C"), "second");  // the later line, as systemd
  EXPECT_EQ(loaded->set,
            (std::vector<std::string>{"LDST_HOST_ENV_TEST_A", "LDST_HOST_ENV_TEST_C"}));
  EXPECT_EQ(loaded->kept, std::vector<std::string>{"LDST_HOST_ENV_TEST_B"});
}

TEST_F(HostEnvFile, AnEmptyVariableInTheEnvironmentCountsAsSet) {
  Write("LDST_HOST_ENV_TEST_A=from-file\n");
  ASSERT_EQ(::setenv("LDST_HOST_ENV_TEST_A", "", 1), 0);
  auto loaded = LoadHostEnvironment(path_);
  ASSERT_TRUE(loaded.ok());
  EXPECT_STREQ(std::getenv("LDST_HOST_ENV_TEST_A"), "");
}

TEST_F(HostEnvFile, AMissingFileIsNoInstalledHostAndSetsNothing) {
  auto loaded = LoadHostEnvironment(path_ + ".missing");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_FALSE(loaded->found);
  EXPECT_TRUE(loaded->set.empty());
}

TEST_F(HostEnvFile, AMalformedFileSetsNothingAndNamesTheFile) {
  Write("LDST_HOST_ENV_TEST_A=1\nnot an assignment\n");
  auto loaded = LoadHostEnvironment(path_);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find(path_ + ":2"), std::string::npos);
  EXPECT_EQ(std::getenv("LDST_HOST_ENV_TEST_A"), nullptr);
}

}  // namespace
}  // namespace ldst::service
