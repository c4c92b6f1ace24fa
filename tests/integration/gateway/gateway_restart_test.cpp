// The fault test of issue 14: real processes on loopback (ldst-gateway, ldst-calibration,
// ldst-positioning, ldst-ingest running the paper:12 simulator at --speed 3), the gateway and
// then the calibration service SIGKILLed for 5 s each during the steady run. It checks that
// every position whose observation was published is stored exactly once (by observation
// sequence: none missing, none twice), that the calibration service stored every reference
// sighting (those of its outage included), that a run created during the calibration outage
// reaches SUCCEEDED after the service returns, and that a run created with no calibration
// service at all ends FAILED/UNAVAILABLE within its timeout. It prints the figures:
//   restart_figures: published=... stored=... duplicated=... missing=... catch_up_ms=...
#include <cstdio>
#include <map>
#include <set>

#include "gateway_flow_fixture.hpp"
#include "sqlite/sqlite.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

class GatewayRestart : public GatewayFlow {
 protected:
  /// What the bus carried, seen by this test's own live readers (alive throughout).
  struct BusLog {
    std::set<std::uint64_t> positions;   // observation_sequence of every TargetPosition
    std::set<std::uint64_t> targets;     // sequences of target Observations
    std::set<std::uint64_t> references;  // sequences of reference Observations
  };
  void StartBusLog() {
    log_bus_ = std::make_unique<TestBus>(domain_);
    position_topic_.emplace(log_bus_->Topic<ldst_TargetPosition>());
    observation_topic_.emplace(log_bus_->Topic<ldst_Observation>());
    positions_.emplace(
        bus::Reader<ldst_TargetPosition>::Create(log_bus_->participant, *position_topic_).value());
    observations_.emplace(
        bus::Reader<ldst_Observation>::Create(log_bus_->participant, *observation_topic_).value());
    test_observation_readers_ = 1;  // StartIngest's session waits for this reader too
  }
  const BusLog& PollBus() {
    for (std::size_t n = 1; n > 0;) {
      const auto taken = Drain(*positions_);
      for (const auto& p : taken) log_.positions.insert(p.observation_sequence);
      n = taken.size();
    }
    for (std::size_t n = 1; n > 0;) {
      const auto taken = Drain(*observations_);
      for (const auto& o : taken)
        (bus::ViewFixed(o.reference_id).empty() ? log_.targets : log_.references)
            .insert(o.sequence);
      n = taken.size();
    }
    return log_;
  }
  std::uint64_t StoredCount() {
    v1::GetTrackerRequest get;
    get.set_name("trackers/tracker-1");
    v1::Tracker tracker;
    if (!api().GetTracker(Ctx().get(), get, &tracker).ok()) return 0;
    return tracker.target_positions_stored();
  }
  /// Every stored position of tracker-1: observation_sequence -> rows.
  std::map<std::uint64_t, int> StoredBySequence() {
    std::map<std::uint64_t, int> rows;
    for (const auto& p : StoredPositions("tracker-1")) ++rows[p.observation_sequence()];
    return rows;
  }
  /// Sequences of the reference sightings in the calibration service's store.
  std::set<std::uint64_t> StoredSightings() {
    std::set<std::uint64_t> out;
    auto db = sqlite::Database::Open((dir_ / "calibration.db").string());
    EXPECT_TRUE(db.ok()) << db.status().ToString();
    if (!db.ok()) return out;
    auto s = db->Prepare("SELECT sequence FROM reference_sightings WHERE tracker_id = 'tracker-1'");
    EXPECT_TRUE(s.ok());
    if (!s.ok()) return out;
    (void)s->ForEachRow([&](const sqlite::Statement& r) {
      out.insert(static_cast<std::uint64_t>(r.ColumnInt(0)));
    });
    return out;
  }
  v1::CalibrationRun Final(const std::string& name, std::chrono::milliseconds timeout) {
    std::vector<v1::CalibrationRun> states = Watch(name, timeout);
    return states.empty() ? v1::CalibrationRun() : states.back();
  }

  std::unique_ptr<TestBus> log_bus_;
  std::optional<bus::Topic<ldst_TargetPosition>> position_topic_;
  std::optional<bus::Topic<ldst_Observation>> observation_topic_;
  std::optional<bus::Reader<ldst_TargetPosition>> positions_;
  std::optional<bus::Reader<ldst_Observation>> observations_;
  BusLog log_;
};

TEST_F(GatewayRestart, KilledGatewayAndCalibrationLoseNothingAndNoRunStaysPending) {
  StartBusLog();
  StartGatewayProcess();
  StartCalibration();
  WaitForHeartbeat(StartService("positioning", test_paths::kPositioning, {}));
  CreateScenarioReferences();
  ChildProcess& ingest = StartIngest("3");  // the 100 s session in about 33 s

  // ---- the gateway: SIGKILL, 5 s down, back; it catches up from the replay window ----------
  ASSERT_TRUE(Eventually([&] { return PollBus().positions.size() >= 60; }, 15s));
  StopGatewayProcess(SIGKILL);
  std::this_thread::sleep_for(5s);
  const std::size_t published_before_restart = PollBus().positions.size();
  const auto restart = Clock::now();
  StartGatewayProcess();
  ASSERT_TRUE(Eventually([&] { return StoredCount() >= published_before_restart; }, 20s))
      << StoredCount() << " of " << published_before_restart;
  const double catch_up_ms = MsSince(restart);

  // ---- the calibration service: SIGKILL, a run created while it is down, back after 5 s ------
  ChildProcess* calibration = services_["calibration"].get();
  ASSERT_NE(calibration, nullptr);
  calibration->Stop(SIGKILL);
  services_["calibration"].reset();
  const auto down = Clock::now();
  v1::CalibrationRun during;
  ASSERT_TRUE(CreateRun(CollectRequest("tracker-1", 20, 60000), &during).ok());
  EXPECT_EQ(during.state(), v1::CalibrationRun::PENDING);
  std::this_thread::sleep_for(5s - (Clock::now() - down));
  StartCalibration();
  const v1::CalibrationRun done = Final(during.name(), 60s);
  EXPECT_EQ(done.state(), v1::CalibrationRun::SUCCEEDED) << done.error_message() << "\n"
                                                         << services_["calibration"]->Stderr();

  // ---- the session ends; everything published is stored once ----------------------------
  ASSERT_EQ(ingest.Wait(60s), 0) << ingest.Stderr();
  services_["ingest"].reset();
  const std::size_t published = [&] {
    std::size_t n = 0;
    Eventually(
        [&] {
          std::this_thread::sleep_for(500ms);
          const std::size_t now = PollBus().positions.size();
          const bool settled = now == n && StoredCount() >= now;
          n = now;
          return settled;
        },
        20s);
    return n;
  }();
  const std::map<std::uint64_t, int> stored = StoredBySequence();
  std::size_t duplicated = 0, missing = 0, unexpected = 0;
  for (const auto& [seq, rows] : stored) {
    duplicated += static_cast<std::size_t>(rows - 1);
    if (log_.positions.count(seq) == 0) ++unexpected;
  }
  for (std::uint64_t seq : log_.positions) missing += stored.count(seq) == 0 ? 1 : 0;
  ASSERT_TRUE(Eventually([&] {
    const std::set<std::uint64_t> sightings = StoredSightings();
    return std::includes(sightings.begin(), sightings.end(), log_.references.begin(),
                         log_.references.end());
  })) << "reference sightings published but not in the calibration store";
  const std::size_t sightings_stored = StoredSightings().size();

  // ---- no calibration service at all: the run ends FAILED/UNAVAILABLE within its timeout ---
  StopService("calibration");
  const auto created = Clock::now();
  v1::CalibrationRun lonely;
  ASSERT_TRUE(CreateRun(CollectRequest("tracker-1", 20, 2000), &lonely).ok());
  const v1::CalibrationRun ended = Final(lonely.name(), 20s);
  const double ended_ms = MsSince(created);
  EXPECT_EQ(ended.state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(ended.error_code(), static_cast<int>(grpc::StatusCode::UNAVAILABLE))
      << ended.error_message();
  EXPECT_LT(ended_ms, 2000 + 1500) << "the gateway checks its runs every 100 ms";

  std::printf(
      "restart_figures: published=%zu stored=%zu duplicated=%zu missing=%zu unexpected=%zu "
      "catch_up_ms=%.0f (gateway down 5 s; %zu positions published before its restart)\n"
      "restart_figures: target_observations=%zu reference_sightings_published=%zu "
      "reference_sightings_stored=%zu run_during_outage=%s run_without_service=%s/%d after "
      "%.0f ms (timeout 2000 ms): %s\n",
      published, stored.size(), duplicated, missing, unexpected, catch_up_ms,
      published_before_restart, log_.targets.size(), log_.references.size(), sightings_stored,
      v1::CalibrationRun::State_Name(done.state()).c_str(),
      v1::CalibrationRun::State_Name(ended.state()).c_str(), ended.error_code(), ended_ms,
      ended.error_message().c_str());
  EXPECT_GT(published, 600u);
  EXPECT_EQ(published, log_.targets.size()) << "one position per target observation";
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(duplicated, 0u);
  EXPECT_EQ(unexpected, 0u);
  EXPECT_EQ(stored.size(), published);
}

}  // namespace
}  // namespace ldst::gateway_test
