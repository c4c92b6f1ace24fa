// The replay window overrun, end to end: real processes on loopback (ldst-gateway,
// ldst-positioning, ldst-ingest running the paper:12 simulator at --speed 3) with a site replay
// window configured small (LDST_REPLAY_WINDOW_S=1, LDST_REPLAY_RATE_HZ=4: 4 positions per
// tracker). The gateway is SIGKILLed for 5 s, far longer than the window: after its restart
// the positions of the outage beyond the window are missing, and the gateway records the hole
// as a gap, visible through ListPositionGaps and the tracker's position_gaps counter. It
// prints the figures:
//   gap_figures: published=... stored=... missing=... gaps=... window=4
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "gateway_flow_fixture.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

constexpr int kWindowDepth = 4;  // ceil(1 s * 4 Hz)

class GatewayGap : public GatewayFlow {
 protected:
  void SetUp() override {
    // Inherited by every process this test starts (and read by its own participants).
    ::setenv(bus::kReplayWindowVariable, "1", 1);
    ::setenv(bus::kReplayRateVariable, "4", 1);
    GatewayFlow::SetUp();
  }
  void TearDown() override {
    GatewayFlow::TearDown();
    ::unsetenv(bus::kReplayWindowVariable);
    ::unsetenv(bus::kReplayRateVariable);
  }

  std::vector<v1::PositionGap> Gaps() {
    v1::ListPositionGapsRequest request;
    request.set_parent("trackers/tracker-1");
    request.set_page_size(100);
    v1::ListPositionGapsResponse response;
    const grpc::Status status = api().ListPositionGaps(Ctx().get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return {response.position_gaps().begin(), response.position_gaps().end()};
  }
  v1::Tracker Tracker() {
    v1::GetTrackerRequest get;
    get.set_name("trackers/tracker-1");
    v1::Tracker tracker;
    (void)api().GetTracker(Ctx().get(), get, &tracker);
    return tracker;
  }
  std::set<std::uint64_t> Stored() {
    std::set<std::uint64_t> out;
    for (const auto& p : StoredPositions("tracker-1")) out.insert(p.observation_sequence());
    return out;
  }
};

TEST_F(GatewayGap, AnOutageLongerThanTheReplayWindowIsRecordedAsAGap) {
  ASSERT_EQ(bus::ReplayWindowFromEnvironment().value().Depth(), kWindowDepth);
  // This test's own live reader: every position published.
  TestBus log_bus(domain_);
  auto topic = log_bus.Topic<ldst_TargetPosition>();
  auto published_reader = bus::Reader<ldst_TargetPosition>::Create(log_bus.participant, topic);
  ASSERT_TRUE(published_reader.ok()) << published_reader.status().ToString();
  std::set<std::uint64_t> published;
  auto poll = [&] {
    for (const auto& p : Drain(*published_reader)) published.insert(p.observation_sequence);
    return published.size();
  };

  StartGatewayProcess();
  WaitForHeartbeat(StartService("positioning", test_paths::kPositioning, {}));
  ChildProcess& ingest = StartIngest("3");
  ASSERT_TRUE(
      Eventually([&] { return poll() >= 40 && Tracker().target_positions_stored() >= 40; }, 20s));
  StopGatewayProcess(SIGKILL);
  const std::size_t before_kill = poll();
  // Poll throughout: this reader is live (keep-last LiveDepth()), it must not fall behind.
  for (auto until = std::chrono::steady_clock::now() + 5s;
       std::chrono::steady_clock::now() < until;)
    std::this_thread::sleep_for(50ms), poll();
  const std::size_t during_outage = poll() - before_kill;
  ASSERT_GT(during_outage, 3u * kWindowDepth) << "the outage must overrun the window";
  StartGatewayProcess();

  ASSERT_TRUE(Eventually([&] { return poll() > 0 && !ingest.running(); }, 60s)) << ingest.Stderr();
  ASSERT_EQ(ingest.Wait(1s), 0) << ingest.Stderr();
  services_["ingest"].reset();
  std::vector<v1::PositionGap> gaps;
  ASSERT_TRUE(Eventually(
      [&] {
        poll();
        gaps = Gaps();
        return !gaps.empty() && Tracker().position_gaps() == gaps.size();
      },
      20s))
      << gaps.size() << " gaps, counter " << Tracker().position_gaps();
  std::this_thread::sleep_for(1s);
  poll();
  const std::set<std::uint64_t> stored = Stored();
  std::set<std::uint64_t> missing;
  for (std::uint64_t seq : published)
    if (stored.count(seq) == 0) missing.insert(seq);

  std::printf(
      "gap_figures: published=%zu stored=%zu missing=%zu gaps=%zu window=%d "
      "published_during_outage=%zu\n",
      published.size(), stored.size(), missing.size(), gaps.size(), kWindowDepth, during_outage);
  for (const v1::PositionGap& g : gaps) {
    std::printf("gap_figures: gap last_stored=%llu next=%llu lost=%llu start=%lld end=%lld\n",
                static_cast<unsigned long long>(g.last_stored_observation_sequence()),
                static_cast<unsigned long long>(g.next_observation_sequence()),
                static_cast<unsigned long long>(g.lost_observation_sequence()),
                static_cast<long long>(g.start_time().seconds()),
                static_cast<long long>(g.end_time().seconds()));
  }

  // The outage lost positions, and every lost one lies inside a recorded gap.
  // (More may be missing than the outage published: the gateway's replay reader has the
  // window's depth too, 4 here, and loses what it cannot take in time; those holes are gaps.)
  EXPECT_GT(missing.size(), 0u);
  for (std::uint64_t seq : missing) {
    bool covered = false;
    for (const v1::PositionGap& g : gaps)
      covered |= seq > g.last_stored_observation_sequence() && seq < g.next_observation_sequence();
    EXPECT_TRUE(covered) << "lost position " << seq << " is in no gap record";
  }
  // Each gap names a position known lost, and stored positions bound it.
  for (const v1::PositionGap& g : gaps) {
    EXPECT_EQ(missing.count(g.lost_observation_sequence()), 1u) << g.DebugString();
    EXPECT_EQ(stored.count(g.next_observation_sequence()), 1u) << g.DebugString();
    if (g.last_stored_observation_sequence() != 0) {
      EXPECT_EQ(stored.count(g.last_stored_observation_sequence()), 1u) << g.DebugString();
    }
    EXPECT_LT(g.start_time().seconds(), g.end_time().seconds() + 1);
  }
  // What was not lost is stored once: stored = published - missing.
  EXPECT_EQ(stored.size() + missing.size(), published.size());

  // The operator's view of the same records: `ldstctl gaps list`, one CSV row per gap, oldest
  // first, with the sequences of ListPositionGaps.
  auto ctl = ChildProcess::Start(test_paths::kLdstctl,
                                 {"gaps", "list", "--tracker", "tracker-1", "--all", "--format",
                                  "csv", "--server", "127.0.0.1:" + std::to_string(gateway_.port)},
                                 dir_ / "ldstctl-gaps", false);
  ASSERT_NE(ctl, nullptr);
  ASSERT_EQ(ctl->Wait(20s), 0) << ctl->Stderr();
  std::istringstream csv(ctl->Stdout());
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "tracker,start_time,end_time,last_stored_observation_sequence,"
            "next_observation_sequence,lost_observation_sequence,detect_time");
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(csv, line);) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    rows.push_back(fields);
  }
  ASSERT_EQ(rows.size(), gaps.size()) << ctl->Stdout();
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 7u) << ctl->Stdout();
    EXPECT_EQ(rows[i][0], "trackers/tracker-1");
    EXPECT_EQ(rows[i][3], std::to_string(gaps[i].last_stored_observation_sequence()));
    EXPECT_EQ(rows[i][4], std::to_string(gaps[i].next_observation_sequence()));
    EXPECT_EQ(rows[i][5], std::to_string(gaps[i].lost_observation_sequence()));
  }
}

}  // namespace
}  // namespace ldst::gateway_test
