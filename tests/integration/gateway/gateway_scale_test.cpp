// The scale test of issue 25 ("No tracker refused, no stream stalled"): 200 simulated trackers
// on one host, real processes on loopback (two ldst-ingest processes of 100 trackers each
// running the paper:12 simulator, one ldst-positioning for all of them, ldst-calibration and
// ldst-gateway). The site's replay window is sized for 100 trackers (LDST_REPLAY_MAX_TRACKERS),
// so the gateway's and the calibration service's replay readers carry twice the trackers they
// were sized for. It checks that
//   - the gateway stores every position of every one of the 200 trackers (a DDS instance limit
//     on the replay reader refuses the 101st tracker's first sample, and since one reliable
//     writer carries every tracker's positions, everything behind it waits: the old bug);
//   - the calibration service stores every reference sighting of every tracker;
//   - both count the 100 trackers beyond the window (replay_trackers_over_window) and log each
//     (replay_window_trackers_exceeded): nothing refused, nothing silent;
//   - an ingest configured with more trackers than the window is sized for stops at start-up
//     with an error naming config.trackers and LDST_REPLAY_MAX_TRACKERS.
// It prints
//   scale_figures: trackers=200 published=... stored=... references_stored=... seconds=...
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "gateway_flow_fixture.hpp"
#include "sqlite/sqlite.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kTrackers = 200;
constexpr int kWindowTrackers = 100;  // LDST_REPLAY_MAX_TRACKERS of the test's site
constexpr int kPerIngest = 100;

std::string TrackerId(int i) {
  char id[16];
  std::snprintf(id, sizeof id, "trk-%03d", i);
  return id;
}

class GatewayScale : public GatewayFlow {
 protected:
  void SetUp() override {
    GatewayFlow::SetUp();
    // Every child inherits the site's window: sized for kWindowTrackers trackers.
    ::setenv(bus::kReplayMaxTrackersVariable, std::to_string(kWindowTrackers).c_str(), 1);
  }
  void TearDown() override {
    GatewayFlow::TearDown();
    ::unsetenv(bus::kReplayMaxTrackersVariable);
  }

  /// An ingest config simulating trackers [first, first + count) (paper:12, seed = index + 1).
  std::string IngestConfig(int first, int count, const std::string& name) {
    std::string trackers;
    for (int i = first; i < first + count; ++i) {
      if (!trackers.empty()) trackers += ",\n    ";
      trackers += "{\"tracker_id\": \"" + TrackerId(i) +
                  "\", \"sim\": {\"scenario\": \"paper:12\", \"seed\": " + std::to_string(i + 1) +
                  ", \"speed\": 2}}";
    }
    const fs::path path = dir_ / (name + ".json");
    std::ofstream(path) << "{\"exit_when_done\": true, \"wait_for_readers\": 4,\n"
                           " \"wait_for_readers_s\": 60,\n \"trackers\": [\n    "
                        << trackers << "]}\n";
    return path.string();
  }

  /// target_positions_stored of every tracker (ListTrackers, all pages).
  std::map<std::string, std::uint64_t> Stored() {
    std::map<std::string, std::uint64_t> out;
    v1::ListTrackersRequest request;
    request.set_page_size(1000);
    for (;;) {
      v1::ListTrackersResponse page;
      if (!api().ListTrackers(Ctx().get(), request, &page).ok()) break;
      for (const v1::Tracker& t : page.trackers()) {
        const std::string name = t.name();
        out[name.substr(name.rfind('/') + 1)] = t.target_positions_stored();
      }
      if (page.next_page_token().empty()) break;
      request.set_page_token(page.next_page_token());
    }
    return out;
  }

  /// The latest counters of the process of `kind`, from its ProcessStatus heartbeats.
  std::map<std::string, std::uint64_t> Counters(const std::string& kind) {
    for (auto& s : Drain(*status_reader_)) {
      std::map<std::string, std::uint64_t> c;
      for (std::uint32_t i = 0; i < s.counters._length; ++i)
        c[bus::FromFixed(s.counters._buffer[i].name)] = s.counters._buffer[i].value;
      latest_[bus::FromFixed(s.process_kind)] = std::move(c);
    }
    return latest_[kind];
  }

  std::int64_t ReferenceSightingsStored() {
    auto db = sqlite::Database::Open((dir_ / "calibration.db").string());
    if (!db.ok()) return -1;
    auto s = db->Prepare("SELECT COUNT(*) FROM reference_sightings");
    if (!s.ok()) return -1;
    std::int64_t n = -1;
    (void)s->ForEachRow([&](const sqlite::Statement& r) { n = r.ColumnInt(0); });
    return n;
  }

  std::map<std::string, std::map<std::string, std::uint64_t>> latest_;
};

TEST_F(GatewayScale, TwoHundredTrackersAreAllStoredAndThoseBeyondTheWindowAreCounted) {
  // What each tracker's session publishes: its target sightings (each one position) and its
  // reference sightings.
  std::map<std::string, std::uint64_t> expected;
  std::int64_t expected_references = 0;
  std::uint64_t expected_positions = 0;
  const sim::Scenario scenario = sim::PaperScenario(12).value();
  for (int i = 0; i < kTrackers; ++i) {
    const sim::SimulatedRun run =
        sim::Simulate(scenario, static_cast<std::uint64_t>(i + 1)).value();
    std::uint64_t targets = 0;
    for (const Observation& o : run.observations) {
      if (o.reference_id.has_value() && !o.reference_id->empty())
        ++expected_references;
      else
        ++targets;
    }
    expected[TrackerId(i)] = targets;
    expected_positions += targets;
  }

  StartGatewayProcess();
  StartCalibration();
  WaitForHeartbeat(StartService("positioning", test_paths::kPositioning, {}));
  CreateScenarioReferences();
  const auto t0 = Clock::now();
  ChildProcess& a =
      StartService("ingest-a", test_paths::kIngest, {"--config", IngestConfig(0, kPerIngest, "a")});
  ChildProcess& b = StartService("ingest-b", test_paths::kIngest,
                                 {"--config", IngestConfig(kPerIngest, kPerIngest, "b")});
  // The 100 s sessions at speed 2 take about 50 s once every reader matched.
  EXPECT_EQ(a.Wait(150s), 0) << a.Stderr().substr(0, 4000);
  EXPECT_EQ(b.Wait(30s), 0) << b.Stderr().substr(0, 4000);

  std::map<std::string, std::uint64_t> stored;
  const bool all = Eventually(
      [&] {
        stored = Stored();
        return stored == expected;
      },
      60s);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::uint64_t total = 0;
  int complete = 0;
  for (const auto& [tracker, n] : stored) {
    total += n;
    if (expected.count(tracker) != 0 && expected[tracker] == n) ++complete;
  }
  EXPECT_TRUE(all) << complete << " of " << kTrackers << " trackers complete; " << stored.size()
                   << " trackers with " << total << " of " << expected_positions
                   << " positions stored";
  std::int64_t references = 0;
  EXPECT_TRUE(Eventually(
      [&] { return (references = ReferenceSightingsStored()) == expected_references; }, 30s))
      << references << " of " << expected_references << " reference sightings stored";

  // Nothing beyond the window refused, and nothing silent: counted and logged, once each.
  for (const char* kind : {"gateway", "calibration"}) {
    std::map<std::string, std::uint64_t> c;
    EXPECT_TRUE(Eventually(
        [&] {
          c = Counters(kind);
          return c["replay_trackers"] == kTrackers &&
                 c["replay_trackers_over_window"] == kTrackers - kWindowTrackers;
        },
        10s))
        << kind << ": replay_trackers=" << c["replay_trackers"]
        << " replay_trackers_over_window=" << c["replay_trackers_over_window"];
  }
  const std::string log = gateway_.process->Stderr();
  std::size_t warnings = 0;
  for (std::size_t at = 0; (at = log.find("replay_window_trackers_exceeded", at)) != log.npos; ++at)
    ++warnings;
  EXPECT_EQ(warnings, static_cast<std::size_t>(kTrackers - kWindowTrackers));

  std::printf(
      "scale_figures: trackers=%d published=%llu stored=%llu references_stored=%lld "
      "seconds=%.1f\n",
      kTrackers, static_cast<unsigned long long>(expected_positions),
      static_cast<unsigned long long>(total), static_cast<long long>(references), seconds);
}

TEST_F(GatewayScale, AnIngestWithMoreTrackersThanTheWindowStopsAtStartUp) {
  ChildProcess& ingest = StartService("ingest", test_paths::kIngest,
                                      {"--config", IngestConfig(0, kWindowTrackers + 1, "over")});
  EXPECT_EQ(ingest.Wait(30s), 2);
  const std::string err = ingest.Stderr();
  EXPECT_NE(err.find("config.trackers: 101 trackers"), std::string::npos) << err;
  EXPECT_NE(err.find(bus::kReplayMaxTrackersVariable), std::string::npos) << err;
  services_["ingest"].reset();
}

}  // namespace
}  // namespace ldst::gateway_test
