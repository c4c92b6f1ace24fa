// The web view's live-feed queues (gateway/web/feed.hpp) and option checks: the bound per
// client (oldest dropped and counted), snapshot replacement, the client limit, and the SSE
// framing and position JSON the page parses.
#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "gateway/web/feed.hpp"
#include "gateway/web/options.hpp"
#include "io/json.hpp"

namespace ldst::gateway {
namespace {

using std::chrono::milliseconds;

v1::TargetPosition PositionWithSequence(std::uint64_t sequence) {
  v1::TargetPosition p;
  p.set_tracker("trackers/t-1");
  p.set_target_id("T\"1");  // a quote: the JSON must escape it
  p.set_lat_deg(45.123456789012345);
  p.set_lon_deg(-120.5);
  p.set_sigma_east_m(0.1 + 0.2);  // not a short decimal: must round-trip exactly
  p.set_observation_sequence(sequence);
  return p;
}

/// The data line of `event` in an SSE frame, parsed.
io::JsonValue EventData(const std::string& frame, const std::string& event) {
  const std::string head = "event: " + event + "\ndata: ";
  const std::size_t at = frame.find(head);
  EXPECT_NE(at, std::string::npos) << frame;
  if (at == std::string::npos) return {};
  const std::size_t begin = at + head.size();
  Result<io::JsonValue> json = io::ParseJson(frame.substr(begin, frame.find('\n', begin) - begin));
  EXPECT_TRUE(json.ok()) << json.status().ToString();
  return json.ok() ? *json : io::JsonValue{};
}

TEST(WebFeed, ASlowClientLosesTheOldestPositionsCounted) {
  service::Counters counters;
  EventFeed feed(4, 3, &counters);
  std::shared_ptr<FeedClient> client = feed.Add();
  ASSERT_NE(client, nullptr);
  int dropped = 0;
  for (std::uint64_t s = 1; s <= 5; ++s)
    dropped += client->PushPosition(PositionJson(PositionWithSequence(s))) ? 1 : 0;
  EXPECT_EQ(dropped, 2);
  std::string frame;
  ASSERT_TRUE(client->Next(&frame, milliseconds(10)));
  const io::JsonValue data = EventData(frame, "positions");
  EXPECT_EQ(data.Find("dropped")->AsNumber(), 2);
  const io::JsonValue& positions = *data.Find("positions");
  ASSERT_EQ(positions.size(), 3u);
  EXPECT_EQ(positions[0].Find("observation_sequence")->AsNumber(), 3);  // 1 and 2 went
  EXPECT_EQ(positions[2].Find("observation_sequence")->AsNumber(), 5);
  EXPECT_EQ(positions[0].Find("target_id")->AsString(), "T\"1");
  EXPECT_EQ(positions[0].Find("lat_deg")->AsNumber(), 45.123456789012345);
  EXPECT_EQ(positions[0].Find("sigma_east_m")->AsNumber(), 0.1 + 0.2);
  // Nothing new: a keep-alive comment after the wait.
  ASSERT_TRUE(client->Next(&frame, milliseconds(10)));
  EXPECT_EQ(frame, ": keep-alive\n\n");
}

TEST(WebFeed, ASnapshotReplacesOneNotYetSent) {
  service::Counters counters;
  EventFeed feed(4, 8, &counters);
  std::shared_ptr<FeedClient> client = feed.Add();
  client->PushSnapshot("runs", R"({"n":1})");
  client->PushSnapshot("runs", R"({"n":2})");
  client->PushSnapshot("trackers", R"({"t":3})");
  std::string frame;
  ASSERT_TRUE(client->Next(&frame, milliseconds(10)));
  EXPECT_EQ(EventData(frame, "runs").Find("n")->AsNumber(), 2);
  EXPECT_EQ(EventData(frame, "trackers").Find("t")->AsNumber(), 3);
  EXPECT_EQ(frame.find("\"n\":1"), std::string::npos);
}

TEST(WebFeed, ClientLimitAndClose) {
  service::Counters counters;
  EventFeed feed(2, 8, &counters);
  std::shared_ptr<FeedClient> a = feed.Add(), b = feed.Add();
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(feed.Add(), nullptr);
  EXPECT_EQ(counters.Value("web_feed_clients_refused"), 1u);
  feed.Remove(a);
  EXPECT_NE(feed.Add(), nullptr);
  feed.Close();
  std::string frame;
  EXPECT_FALSE(b->Next(&frame, milliseconds(1000)));  // at once, not after the wait
  EXPECT_EQ(feed.Add(), nullptr);
}

TEST(WebOptions, BadValuesAreNamed) {
  WebOptions o;
  EXPECT_TRUE(ValidateWebOptions(o).ok());
  o.listen = "127.0.0.1:99999";
  EXPECT_NE(ValidateWebOptions(o).message().find("http.listen"), std::string::npos);
  o.listen = "127.0.0.1:8080";
  EXPECT_TRUE(ValidateWebOptions(o).ok());
  o.max_clients = 0;
  EXPECT_NE(ValidateWebOptions(o).message().find("http.max_clients"), std::string::npos);
  o.max_clients = 30;
  EXPECT_NE(ValidateWebOptions(o).message().find("http.threads"), std::string::npos);
}

}  // namespace
}  // namespace ldst::gateway
