// The hostile-peer test (issue 11, "Bad input"): the real ldst-positioning, ldst-calibration and
// ldst-gateway processes on a random loopback DDS domain, and this test as a peer on the bus that
// publishes ldst/Observation samples no tracker should send: NaN/inf, latitude or longitude out
// of range, angles out of range, zero/negative/huge ranges, stamps going backwards or days in the
// future, duplicates, unknown tracker ids, and (through overbound_publisher, a raw writer of the
// same type with wider string bounds) ids over their IDL bound on the wire.
//
// "Unknown tracker id" here means: not in the "observations.trackers" allow-list of the
// services' config files (service/screen_config.hpp); this test lists only "tracker-1".
//
// Each hostile sample is a reference sighting of tracker-1 (unless its case is the tracker id),
// so that, were it accepted, positioning (include_references) would publish a TargetPosition, the
// gateway would store it and the calibration service would store a sighting. Checked: every one
// is rejected, counted (rejected_invalid and rejected.<field> in positioning and calibration,
// observations_rejected.<field> in the gateway) and logged by positioning naming the field;
// nothing downstream changes; the good samples around them go through (samples at the 63-byte
// bound included), so a dead pipeline cannot pass.

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "ldst/v1/ldst.grpc.pb.h"
#include "messages/messages.hpp"
#include "service_harness.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kDayNs = 86'400'000'000'000LL;
const std::string kTracker = "tracker-1";

/// A sample that every check accepts: tracker-1, near Shanghai, a 1 km range.
ldst_Observation Good(std::uint64_t sequence, std::int64_t stamp_ns, const std::string& reference,
                      const std::string& target = "T1") {
  Observation o;
  o.tracker_id = kTracker;
  o.observer = {31.2, 121.5, 12.0};
  o.attitude = {0.5, 0.01, 0.002};
  o.range_m = 1000.0;
  if (!reference.empty()) o.reference_id = reference;
  if (!target.empty() && reference.empty()) o.target_id = target;
  o.sigma = {0.02, 1e-4, 1e-4, 1e-4, 0.1};
  ldst_Observation idl{};
  EXPECT_TRUE(msg::ObservationToIdl(o, sequence, &idl, stamp_ns).ok());
  return idl;
}

struct HostileCase {
  std::string name;
  std::string field;  ///< the field the services must name
  std::function<void(ldst_Observation&)> mutate;
};

class HostilePeerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = JoinTestDomain(&participant_);
    observations_.emplace(MakeWriter<ldst_Observation>(*participant_));
    positions_.emplace(*participant_);
    statuses_.emplace(*participant_);
  }
  void TearDown() override {
    for (auto* p : {&positioning_, &calibration_, &gateway_}) {
      if (*p) {
        EXPECT_EQ((*p)->Stop(SIGTERM, 10s), 0) << (*p)->Stderr();
      }
    }
  }

  void StartServices() {
    const std::string screen =
        R"("observations": {"trackers": [")" + kTracker + R"("], "max_future_s": 3600})";
    WriteFile(dir_.File("positioning.json"),
              R"({"include_references": true, )"
              R"("reject_log_per_s": 1000, "status_period_ms": 200, )" +
                  screen + "}");
    WriteFile(dir_.File("calibration.json"), R"({"status_period_ms": 200, )" + screen + "}");
    WriteFile(dir_.File("gateway.json"), "{" + screen + "}");
    const std::vector<std::string> common = {"--domain", std::to_string(domain_), "--log-level",
                                             "debug"};
    auto args = [&](std::vector<std::string> a) {
      a.insert(a.end(), common.begin(), common.end());
      return a;
    };
    gateway_.emplace(test_paths::kGateway,
                     args({"--config", dir_.File("gateway.json"), "--listen", "127.0.0.1:0", "--db",
                           dir_.File("gateway.db")}),
                     dir_.File("gateway.log"));
    positioning_.emplace(test_paths::kPositioning,
                         args({"--config", dir_.File("positioning.json")}),
                         dir_.File("positioning.log"));
    calibration_.emplace(
        test_paths::kCalibration,
        args({"--config", dir_.File("calibration.json"), "--db", dir_.File("calibration.db")}),
        dir_.File("calibration.log"));
    ASSERT_TRUE(gateway_->WaitForLog("listening on 127.0.0.1:")) << gateway_->Stderr();
    const std::string log = gateway_->Stderr();
    const auto at = log.find("listening on 127.0.0.1:") + std::strlen("listening on 127.0.0.1:");
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(std::stoi(log.substr(at))),
                                   grpc::InsecureChannelCredentials());
    api_ = v1::TrackerApi::NewStub(channel_);
    // Our writer is transient-local: a reader matching late still gets every sample in order.
    ASSERT_TRUE(observations_->writer.WaitForReaders(3, kMaxWait).ok());
    ASSERT_TRUE(positioning_->WaitForWritersMatched({"observation_writers"}))
        << positioning_->Stderr();
    ASSERT_TRUE(calibration_->WaitForWritersMatched({"observation_writers"}))
        << calibration_->Stderr();
  }

  void Publish(const ldst_Observation& o) { ASSERT_TRUE(observations_->writer.Write(o).ok()); }

  std::optional<std::uint64_t> Counter(const std::string& kind, const std::string& name) {
    statuses_->Poll();
    return CounterValue(statuses_->samples(), kind, name);
  }
  /// Waits until counter `name` of `kind` reaches `value` (it may pass it: the caller checks).
  bool WaitCounter(const std::string& kind, const std::string& name, std::uint64_t value) {
    return WaitUntil([&] { return Counter(kind, name).value_or(0) >= value; }, kMaxWait, 20ms);
  }

  std::vector<v1::TargetPosition> StoredPositions() {
    v1::QueryTargetPositionsRequest request;
    request.set_tracker("trackers/" + kTracker);
    request.set_page_size(1000);
    v1::QueryTargetPositionsResponse response;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 10s);
    const grpc::Status status = api_->QueryTargetPositions(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return {response.target_positions().begin(), response.target_positions().end()};
  }

  std::vector<std::string> Trackers() {
    v1::ListTrackersRequest request;
    request.set_page_size(1000);
    v1::ListTrackersResponse response;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 10s);
    const grpc::Status status = api_->ListTrackers(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    std::vector<std::string> names;
    for (const v1::Tracker& t : response.trackers()) names.push_back(t.name());
    return names;
  }

  TempDir dir_;
  int domain_ = 0;
  std::optional<bus::Participant> participant_;
  std::optional<Endpoint<ldst_Observation>> observations_;
  std::optional<Collector<ldst_TargetPosition>> positions_;
  std::optional<Collector<ldst_ProcessStatus>> statuses_;
  std::optional<ChildProcess> positioning_, calibration_, gateway_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::TrackerApi::Stub> api_;
};

/// Log lines of `log` with event "observation_rejected" naming `field`.
int RejectionLines(const std::string& log, const std::string& field) {
  int n = 0;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("\"event\":\"observation_rejected\"") != std::string::npos &&
        line.find("\"field\":\"" + field + "\"") != std::string::npos)
      ++n;
  }
  return n;
}

TEST_F(HostilePeerTest, RejectsCountsAndLogsEveryHostileSampleAndNothingDownstreamChanges) {
  ASSERT_NO_FATAL_FAILURE(StartServices());
  const std::int64_t t0 = msg::NowNs() - 60'000 * kMs;  // a minute ago
  // Two good samples: a target sighting and a reference sighting.
  const ldst_Observation good1 = Good(1, t0, "");
  const ldst_Observation good2 = Good(2, t0 + 10 * kMs, "R1");
  Publish(good1);
  Publish(good2);
  ASSERT_TRUE(positions_->WaitForCount(2)) << positioning_->Stderr();
  ASSERT_TRUE(WaitCounter("calibration", "sightings_stored", 1)) << calibration_->Stderr();

  const std::string at_bound_id(63, 'b');
  const std::vector<HostileCase> cases = {
      {"nan latitude", "lat_deg", [](auto& o) { o.lat_deg = kNaN; }},
      {"latitude > 90", "lat_deg", [](auto& o) { o.lat_deg = 90.5; }},
      {"latitude < -90", "lat_deg", [](auto& o) { o.lat_deg = -91.0; }},
      {"inf longitude", "lon_deg", [](auto& o) { o.lon_deg = kInf; }},
      {"longitude > 180", "lon_deg", [](auto& o) { o.lon_deg = 180.5; }},
      {"longitude < -180", "lon_deg", [](auto& o) { o.lon_deg = -540.0; }},
      {"-inf height", "height_m", [](auto& o) { o.height_m = -kInf; }},
      {"nan heading", "heading_rad", [](auto& o) { o.heading_rad = kNaN; }},
      {"heading > 2 pi", "heading_rad", [](auto& o) { o.heading_rad = 7.0; }},
      {"pitch > pi/2", "pitch_rad", [](auto& o) { o.pitch_rad = 1.6; }},
      {"inf roll", "roll_rad", [](auto& o) { o.roll_rad = kInf; }},
      {"roll < -pi", "roll_rad", [](auto& o) { o.roll_rad = -3.2; }},
      {"nan range", "range_m", [](auto& o) { o.range_m = kNaN; }},
      {"zero range", "range_m", [](auto& o) { o.range_m = 0.0; }},
      {"negative range", "range_m", [](auto& o) { o.range_m = -5.0; }},
      {"huge range", "range_m", [](auto& o) { o.range_m = 2e6; }},
      {"inf range sigma", "sigma_range_m", [](auto& o) { o.sigma_range_m = kInf; }},
      {"nan position sigma", "sigma_position_m", [](auto& o) { o.sigma_position_m = kNaN; }},
      {"stamp backwards", "stamp_ns", [&](auto& o) { o.stamp_ns = good2.stamp_ns - 1000 * kMs; }},
      {"stamp 3 days ahead", "stamp_ns", [](auto& o) { o.stamp_ns = msg::NowNs() + 3 * kDayNs; }},
      {"stamp zero", "stamp_ns", [](auto& o) { o.stamp_ns = 0; }},
      {"stamp negative", "stamp_ns", [](auto& o) { o.stamp_ns = -5; }},
      {"duplicate", "sequence", [&](auto& o) { o = good2; }},
      {"old sequence, old stamp", "sequence",
       [&](auto& o) {
         o.sequence = 2;  // the last accepted one; a lower one is a restarted writer
         o.stamp_ns = good1.stamp_ns;
       }},
      {"unknown tracker", "tracker_id",
       [](auto& o) { ASSERT_TRUE(bus::CopyToFixed(o.tracker_id, "intruder-7").ok()); }},
      {"unknown tracker at the 63-byte bound", "tracker_id",
       [&](auto& o) { ASSERT_TRUE(bus::CopyToFixed(o.tracker_id, at_bound_id).ok()); }},
      {"empty tracker", "tracker_id", [](auto& o) { o.tracker_id[0] = '\0'; }},
  };
  std::uint64_t sequence = 3;
  std::int64_t stamp = good2.stamp_ns;
  std::map<std::string, std::uint64_t> per_field;
  for (const HostileCase& c : cases) {
    stamp += 10 * kMs;
    ldst_Observation o = Good(sequence++, stamp, "R1");
    c.mutate(o);
    Publish(o);
    ++per_field[c.field];
  }
  const std::uint64_t hostile = cases.size();

  // Over the IDL bound on the wire: a raw writer with string<255> ids (overbound_publisher.c).
  const std::uint64_t overbound_first = sequence;
  sequence += 4;
  stamp += 10 * kMs;
  ChildProcess overbound(test_paths::kOverboundPublisher,
                         {std::to_string(domain_), "3", kTracker, std::to_string(overbound_first),
                          std::to_string(stamp)},
                         dir_.File("overbound.log"));
  ASSERT_EQ(overbound.Wait(), 0) << overbound.Stderr();
  stamp += 10 * kMs;

  // Good samples after them, with ids at the bound: the pipeline is alive and nothing got stuck.
  ldst_Observation good3 = Good(sequence++, stamp += 10 * kMs, "");
  ASSERT_TRUE(bus::CopyToFixed(good3.target_id, at_bound_id).ok());
  const ldst_Observation good4 = Good(sequence++, stamp += 10 * kMs, "R1");
  Publish(good3);
  Publish(good4);
  ASSERT_TRUE(positions_->WaitForCount(4)) << positioning_->Stderr();
  ASSERT_TRUE(WaitCounter("calibration", "sightings_stored", 2)) << calibration_->Stderr();
  ASSERT_TRUE(WaitCounter("positioning", "observations_in", 4 + hostile)) << positioning_->Stderr();
  ASSERT_TRUE(WaitCounter("calibration", "observations_seen", 4 + hostile))
      << calibration_->Stderr();
  ASSERT_TRUE(WaitCounter("gateway", "observations_seen", 4 + hostile)) << gateway_->Stderr();
  std::this_thread::sleep_for(500ms);  // anything wrongly accepted would show by now
  statuses_->Poll();
  positions_->Poll();

  // No TargetPosition but the good ones (the 63-byte target id intact).
  std::vector<std::uint64_t> positioned;
  for (const auto& p : positions_->samples()) positioned.push_back(p.observation_sequence);
  EXPECT_EQ(positioned, (std::vector<std::uint64_t>{1, 2, good3.sequence, good4.sequence}));
  ASSERT_EQ(positions_->samples().size(), 4u);
  EXPECT_EQ(bus::FromFixed(positions_->samples()[2].target_id), at_bound_id);

  // Positioning: each counted under its field and logged naming it; the over-bound samples never
  // reached it (Cyclone drops a sample whose string exceeds the reader's bound when it
  // deserializes it: observations_in counts only the good and the hostile ones).
  EXPECT_EQ(Counter("positioning", "observations_in"), 4 + hostile);
  EXPECT_EQ(Counter("positioning", "rejected_invalid"), hostile);
  EXPECT_EQ(Counter("positioning", "positions_out"), 4u);
  for (const auto& [field, n] : per_field) {
    EXPECT_EQ(Counter("positioning", "rejected." + field), n) << field;
    EXPECT_EQ(Counter("calibration", "rejected." + field), n) << field;
    EXPECT_EQ(Counter("gateway", "observations_rejected." + field), n) << field;
    EXPECT_EQ(RejectionLines(positioning_->Stderr(), field), static_cast<int>(n)) << field;
  }
  // The sequence numbers the rejected and dropped samples took are a gap to positioning.
  EXPECT_EQ(Counter("positioning", "sequence_gaps"), hostile + 4);

  // Calibration: only the two good reference sightings stored.
  EXPECT_EQ(Counter("calibration", "sightings_stored"), 2u);
  EXPECT_EQ(Counter("calibration", "rejected_invalid"), hostile);
  EXPECT_NE(calibration_->Stderr().find("\"event\":\"sighting_rejected\""), std::string::npos);

  // Gateway: the four positions stored, tracker-1 the only tracker it knows.
  EXPECT_EQ(Counter("gateway", "observations_rejected"), hostile);
  ASSERT_TRUE(WaitUntil([&] { return StoredPositions().size() >= 4; }, kMaxWait, 50ms));
  EXPECT_EQ(StoredPositions().size(), 4u);
  EXPECT_EQ(Trackers(), std::vector<std::string>{"trackers/" + kTracker});
}

// The tracker_id binding without DDS Security (common/bus/tracker_partition.hpp): a writer in
// tracker-2's partition sending tracker-1's id is rejected by all three services, counted under
// rejected.tracker_id and logged naming the field; tracker-1's own partition goes through.
TEST_F(HostilePeerTest, AWriterInATrackersPartitionSendsOnlyThatTrackersId) {
  ASSERT_NO_FATAL_FAILURE(StartServices());
  auto topic = bus::Topic<ldst_Observation>::Create(*participant_);
  ASSERT_TRUE(topic.ok()) << topic.status().ToString();
  auto own = bus::Writer<ldst_Observation>::Create(*participant_, *topic, kTracker);
  auto other = bus::Writer<ldst_Observation>::Create(*participant_, *topic, "tracker-2");
  ASSERT_TRUE(own.ok() && other.ok()) << own.status().ToString() << other.status().ToString();
  ASSERT_TRUE(own->WaitForReaders(3, kMaxWait).ok());
  ASSERT_TRUE(other->WaitForReaders(3, kMaxWait).ok());
  // An id the partition cannot carry is refused before DDS sees it.
  EXPECT_EQ(bus::Writer<ldst_Observation>::Create(*participant_, *topic, "a*").status().code(),
            StatusCode::kInvalidArgument);

  const std::int64_t t0 = msg::NowNs() - 60'000 * kMs;
  ASSERT_TRUE(own->Write(Good(1, t0, "R1")).ok());
  ASSERT_TRUE(other->Write(Good(2, t0 + 10 * kMs, "R1")).ok());  // a reference sighting
  ASSERT_TRUE(other->Write(Good(3, t0 + 20 * kMs, "")).ok());    // a target sighting
  ASSERT_TRUE(own->Write(Good(4, t0 + 30 * kMs, "")).ok());
  ASSERT_TRUE(positions_->WaitForCount(2)) << positioning_->Stderr();
  ASSERT_TRUE(WaitCounter("positioning", "observations_in", 4)) << positioning_->Stderr();
  ASSERT_TRUE(WaitCounter("calibration", "observations_seen", 4)) << calibration_->Stderr();
  ASSERT_TRUE(WaitCounter("gateway", "observations_seen", 4)) << gateway_->Stderr();
  std::this_thread::sleep_for(500ms);  // anything wrongly accepted would show by now
  positions_->Poll();

  std::vector<std::uint64_t> positioned;
  for (const auto& p : positions_->samples()) positioned.push_back(p.observation_sequence);
  EXPECT_EQ(positioned, (std::vector<std::uint64_t>{1, 4}));
  EXPECT_EQ(Counter("positioning", "rejected.tracker_id"), 2u);
  EXPECT_EQ(Counter("calibration", "rejected.tracker_id"), 2u);
  EXPECT_EQ(Counter("gateway", "observations_rejected.tracker_id"), 2u);
  EXPECT_EQ(RejectionLines(positioning_->Stderr(), "tracker_id"), 2) << positioning_->Stderr();
  EXPECT_NE(
      positioning_->Stderr().find(R"(its writer publishes in tracker \"tracker-2\"'s partition)"),
      std::string::npos)
      << positioning_->Stderr();
  ASSERT_TRUE(WaitCounter("calibration", "sightings_stored", 1)) << calibration_->Stderr();
  EXPECT_EQ(Counter("calibration", "sightings_stored"), 1u);
  ASSERT_TRUE(WaitUntil([&] { return StoredPositions().size() >= 2; }, kMaxWait, 50ms));
  EXPECT_EQ(StoredPositions().size(), 2u);
}

TEST(HostilePeerConfig, BadObservationsMembersExitTwoNamingTheMember) {
  TempDir dir;
  const struct {
    const char* binary;
    const char* kind;
    bool has_db;
  } services[] = {{test_paths::kPositioning, "positioning", false},
                  {test_paths::kCalibration, "calibration", true},
                  {test_paths::kGateway, "gateway", true}};
  const struct {
    const char* json;
    const char* member;
  } bad[] = {{R"({"observations": {"max_future_s": -1}})", "observations.max_future_s"},
             {R"({"observations": {"trackers": [""]}})", "observations.trackers"},
             {R"({"observations": {"max_trackers": 0}})", "observations.max_trackers"},
             {R"({"observations": {"allow": []}})", "observations.allow"}};
  int n = 0;
  for (const auto& service : services) {
    for (const auto& b : bad) {
      const std::string config = dir.File("bad-" + std::to_string(++n) + ".json");
      WriteFile(config, b.json);
      std::vector<std::string> args = {"--config", config, "--domain", "0"};
      if (service.has_db) args.insert(args.end(), {"--db", dir.File("x.db")});
      ChildProcess p(service.binary, args, dir.File("bad-" + std::to_string(n) + ".log"));
      EXPECT_EQ(p.Wait(), 2) << service.kind << " " << b.json << "\n" << p.Stderr();
      EXPECT_NE(p.Stderr().find(b.member), std::string::npos)
          << service.kind << " " << b.json << "\n"
          << p.Stderr();
    }
  }
}

}  // namespace
}  // namespace ldst::testing
