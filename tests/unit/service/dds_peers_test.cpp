// service/dds_peers.hpp: peer hosts parsed as Cyclone writes them, real name resolution
// (/etc/hosts "localhost"; the reserved TLD ".invalid" never resolves), and the wait that retries
// until a stop signal arrives.

#include "service/dds_peers.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace ldst::service {
namespace {

using namespace std::chrono_literals;

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class PeerEnvironment : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const std::string& v : DdsPeerVariables()) ::unsetenv(v.c_str());
  }
  void TearDown() override { SetUp(); }
};

TEST(PeerHost, TakesTheHostOfACyclonePeerAddress) {
  EXPECT_EQ(PeerHost("central"), "central");
  EXPECT_EQ(PeerHost("central:7410"), "central");
  EXPECT_EQ(PeerHost("10.20.0.1"), "10.20.0.1");
  EXPECT_EQ(PeerHost("[fe80::1]:7410"), "fe80::1");
  EXPECT_EQ(PeerHost("fe80::1"), "fe80::1");
}

TEST(ResolveError, EmptyForAResolvableNameTheErrorOtherwise) {
  EXPECT_EQ(ResolveError("localhost"), "");
  EXPECT_EQ(ResolveError("127.0.0.1"), "");
  EXPECT_NE(ResolveError("ldst-no-such-host.invalid"), "");
}

TEST_F(PeerEnvironment, ResolvableOrUnsetPeersDoNotWait) {
  ::setenv("LDST_ADDRESS", "127.0.0.1", 1);
  ::setenv("LDST_CENTRAL", "localhost", 1);
  std::ostringstream log;
  Logger logger("test", LogLevel::kDebug, &log);
  StopSignalsHeld stop;
  EXPECT_TRUE(WaitForDdsPeerNames(&logger, &stop, {1ms, 1ms}));
  EXPECT_EQ(log.str(), "");
}

TEST_F(PeerEnvironment, AnUnresolvableNameIsRetriedWithALineEachAttemptUntilStopped) {
  ::setenv("LDST_CENTRAL", "ldst-no-such-host.invalid:7410", 1);
  std::ostringstream log;
  Logger logger("test", LogLevel::kDebug, &log);
  StopSignalsHeld stop;  // before the thread: it inherits the held signals
  std::thread stopper([] {
    std::this_thread::sleep_for(300ms);
    ::kill(::getpid(), SIGTERM);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const bool resolved = WaitForDdsPeerNames(&logger, &stop, {20ms, 40ms});
  const auto waited = std::chrono::steady_clock::now() - t0;
  stopper.join();
  EXPECT_FALSE(resolved);
  EXPECT_GE(waited, 250ms);
  const std::string text = log.str();
  // 20 + 40 + 40 + ... ms apart over ~300 ms: several attempts, each logged once, bounded.
  EXPECT_GE(Count(text, "\"dds_peer_unresolved\""), 3u) << text;
  EXPECT_LE(Count(text, "\"dds_peer_unresolved\""), 12u) << text;
  EXPECT_NE(text.find("\"variable\":\"LDST_CENTRAL\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"name\":\"ldst-no-such-host.invalid\""), std::string::npos) << text;
}

}  // namespace
}  // namespace ldst::service
