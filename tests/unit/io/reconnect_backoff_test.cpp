// io::ReconnectBackoff: the delays of ldst-ingest's TCP/serial inputs and ldst-cot's TCP outputs.
#include "io/reconnect_backoff.hpp"

#include <chrono>

#include <gtest/gtest.h>

namespace ldst::io {
namespace {

using std::chrono::milliseconds;

TEST(ReconnectBackoff, DoublesPerFailureUpToTheMaximumAndResetsWhenReached) {
  ReconnectBackoff backoff(0.2, 1.0);
  const ReconnectBackoff::Clock::time_point t0{};
  EXPECT_TRUE(backoff.at_initial());
  EXPECT_EQ(backoff.Failed(t0), milliseconds(200));
  EXPECT_EQ(backoff.retry_at(), t0 + milliseconds(200));
  EXPECT_FALSE(backoff.at_initial());
  EXPECT_EQ(backoff.Failed(t0), milliseconds(400));
  EXPECT_EQ(backoff.Failed(t0), milliseconds(800));
  EXPECT_EQ(backoff.Failed(t0), milliseconds(1000));  // capped
  EXPECT_EQ(backoff.Failed(t0 + milliseconds(5)), milliseconds(1000));
  EXPECT_EQ(backoff.retry_at(), t0 + milliseconds(1005));
  backoff.Reached();
  EXPECT_TRUE(backoff.at_initial());
  EXPECT_EQ(backoff.Failed(t0), milliseconds(200));
  EXPECT_DOUBLE_EQ(ReconnectBackoff::Seconds(milliseconds(1500)), 1.5);
}

TEST(ReconnectBackoff, ALossRetriesAfterTheCurrentDelayWithoutDoublingIt) {
  ReconnectBackoff backoff(0.5, 4.0);
  const ReconnectBackoff::Clock::time_point t0{};
  backoff.Reached();
  EXPECT_EQ(backoff.Lost(t0), milliseconds(500));
  EXPECT_EQ(backoff.retry_at(), t0 + milliseconds(500));
  EXPECT_TRUE(backoff.at_initial());
  EXPECT_EQ(backoff.Failed(t0), milliseconds(500));  // the reconnect then fails: 0.5 s, then 1 s
  EXPECT_EQ(backoff.Failed(t0), milliseconds(1000));
}

}  // namespace
}  // namespace ldst::io
