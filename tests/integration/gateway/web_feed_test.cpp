// The web view's live-feed queues (gateway/web/feed.hpp), its tickets (feed_tickets.hpp) and
// option checks: the bound per client (oldest dropped and counted), snapshot replacement, the
// client limit, the SSE framing and position JSON the page parses, and that a ticket works once,
// expires, and is bounded in number.
#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "gateway/web/feed.hpp"
#include "gateway/web/feed_tickets.hpp"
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

TEST(FeedTickets, ATicketWorksOnceForItsCaller) {
  FeedTickets tickets(4, milliseconds(1000));
  const auto t0 = FeedTickets::Clock::now();
  Result<std::string> a = tickets.Issue("Bearer alice-token-000001", t0);
  Result<std::string> b = tickets.Issue("", t0);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->size(), 64u);
  EXPECT_NE(*a, *b);
  Result<std::string> redeemed = tickets.Redeem(*a, t0 + milliseconds(999));
  ASSERT_TRUE(redeemed.ok()) << redeemed.status().ToString();
  EXPECT_EQ(*redeemed, "Bearer alice-token-000001");
  Result<std::string> replayed = tickets.Redeem(*a, t0 + milliseconds(999));
  EXPECT_EQ(replayed.status().code(), StatusCode::kUnauthenticated);
  EXPECT_NE(replayed.status().message().find("already used"), std::string::npos);
  EXPECT_EQ(tickets.Redeem(std::string(64, '0'), t0).status().code(), StatusCode::kUnauthenticated);
  Result<std::string> anonymous = tickets.Redeem(*b, t0);
  ASSERT_TRUE(anonymous.ok());
  EXPECT_EQ(*anonymous, "");
}

TEST(FeedTickets, AnExpiredTicketIsRefusedAndSpent) {
  FeedTickets tickets(4, milliseconds(1000));
  const auto t0 = FeedTickets::Clock::now();
  Result<std::string> a = tickets.Issue("Bearer x", t0);
  ASSERT_TRUE(a.ok());
  Result<std::string> late = tickets.Redeem(*a, t0 + milliseconds(1000));
  EXPECT_EQ(late.status().code(), StatusCode::kUnauthenticated);
  EXPECT_NE(late.status().message().find("expired"), std::string::npos);
  EXPECT_EQ(tickets.outstanding(), 0u);
}

TEST(FeedTickets, BoundedInNumberUntilTheyExpire) {
  FeedTickets tickets(2, milliseconds(1000));
  const auto t0 = FeedTickets::Clock::now();
  ASSERT_TRUE(tickets.Issue("a", t0).ok());
  ASSERT_TRUE(tickets.Issue("b", t0).ok());
  Result<std::string> full = tickets.Issue("c", t0 + milliseconds(999));
  EXPECT_EQ(full.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(full.status().message().find("2 feed tickets are outstanding"), std::string::npos);
  EXPECT_TRUE(tickets.Issue("c", t0 + milliseconds(1000)).ok());  // the first two expired
  EXPECT_EQ(tickets.outstanding(), 1u);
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
  o.max_clients = 8;
  o.feed_ticket_ttl_ms = 50;
  EXPECT_NE(ValidateWebOptions(o).message().find("http.feed_ticket_ttl_ms"), std::string::npos);
  o.feed_ticket_ttl_ms = 1000;
  o.max_feed_tickets = 0;
  EXPECT_NE(ValidateWebOptions(o).message().find("http.max_feed_tickets"), std::string::npos);
}

}  // namespace
}  // namespace ldst::gateway
