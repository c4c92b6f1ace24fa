// Process faults of issue 11: real processes on loopback (ldst-gateway, ldst-calibration,
// ldst-positioning with a state_file, ldst-ingest running the paper:12 simulator at --speed 2).
// After a first calibration, each service in turn (ingest, positioning, calibration, gateway) is
// SIGKILLed, left down 2 s (positioning 5 s) and restarted. For each restart it checks that
// - nothing acknowledged is lost: stored reference sightings, calibrations, runs and stored
//   positions counted before the kill are <= the counts after the restart;
// - the current calibration is back on the bus (a new transient-local reader gets it);
// - gRPC calls made meanwhile get OK with answers consistent with before (counts never go
//   down) or UNAVAILABLE / DEADLINE_EXCEEDED (retryable), never another error;
// - a calibration run in progress when the calibration service is killed ends in a terminal
//   state;
// - no target observation published from the kill until recovery + 1 s is lost (the
//   positioning restart too: its Observation reader is a replay reader, restart_marks.hpp);
// - no position is published twice (a TargetPosition replay reader here sees every position
//   each writer sent) and none is stored twice;
// and at the end SQLite's integrity_check passes on both stores. It prints, per restart:
//   fault_figures: <service> down_ms=... recovery_ms=... sent=... received=... lost=...
// sent = target observations published from the kill until recovery + 1 s, received = those
// stored by the gateway, lost = sent - received; and for the positioning restart
//   positioning_restart: down_ms=... published=... positioned=... stored=... missing=...
//   duplicated=...
// positioned = those of the sent ones with a position on the bus, missing = sent - positioned,
// duplicated = positions of them published or stored more than once.
#include <cstdio>
#include <map>
#include <utility>

#include "gateway_flow_fixture.hpp"
#include "sqlite/sqlite.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

bool StepsToRow(sqlite::Statement& s) {
  Result<bool> row = s.Step();
  return row.ok() && *row;
}

using Clock = std::chrono::steady_clock;
using Key = std::pair<std::uint64_t, std::int64_t>;  // observation sequence, stamp_ns

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Counts {
  std::int64_t sightings = 0;
  std::size_t calibrations = 0;
  std::size_t runs = 0;
  std::uint64_t positions = 0;
};

class FaultsKill : public GatewayFlow {
 protected:
  void StartBusLog() {
    log_bus_ = std::make_unique<TestBus>(domain_);
    observation_topic_.emplace(log_bus_->Topic<ldst_Observation>());
    calibration_topic_.emplace(log_bus_->Topic<ldst_CalibrationParameters>());
    position_topic_.emplace(log_bus_->Topic<ldst_TargetPosition>());
    observations_.emplace(
        bus::Reader<ldst_Observation>::Create(log_bus_->participant, *observation_topic_).value());
    // A replay reader: it also gets what a restarted positioning wrote before this reader
    // matched its new writer, so every position each writer sent is counted once per send.
    positions_.emplace(
        bus::Reader<ldst_TargetPosition>::CreateReplay(log_bus_->participant, *position_topic_)
            .value());
    test_observation_readers_ = 1;  // StartIngest's session waits for this reader too
  }
  /// Target observations seen on the bus, with the time they were taken here.
  void PollBus() {
    for (const auto& o : Drain(*observations_)) {
      if (!bus::ViewFixed(o.reference_id).empty()) continue;
      sent_.emplace_back(Clock::now(), Key{o.sequence, o.stamp_ns});
    }
    for (const auto& p : Drain(*positions_)) {
      if (bus::ViewFixed(p.tracker_id) == "tracker-1")
        ++published_[Key{p.observation_sequence, p.stamp_ns}];
    }
  }
  /// ldst-positioning with its restart marks in the test folder (the same file each start).
  ChildProcess& StartPositioning() {
    return StartService("positioning", test_paths::kPositioning,
                        {"--state-file", (dir_ / "positioning.marks").string()});
  }
  std::int64_t StoredSightings() {
    auto db = sqlite::Database::Open((dir_ / "calibration.db").string());
    if (!db.ok()) return -1;
    auto s = db->Prepare("SELECT count(*) FROM reference_sightings");
    if (!s.ok() || !StepsToRow(*s)) return -1;
    return s->ColumnInt(0);
  }
  template <typename Request, typename Response, typename Call>
  grpc::Status Paged(Request request, Call call, std::size_t* count) {
    *count = 0;
    request.set_page_size(1000);
    for (;;) {
      Response page;
      const grpc::Status status = call(request, &page);
      if (!status.ok()) return status;
      *count += PageSize(page);
      if (page.next_page_token().empty()) return status;
      request.set_page_token(page.next_page_token());
    }
  }
  static std::size_t PageSize(const v1::ListCalibrationsResponse& p) {
    return static_cast<std::size_t>(p.calibrations_size());
  }
  static std::size_t PageSize(const v1::ListCalibrationRunsResponse& p) {
    return static_cast<std::size_t>(p.calibration_runs_size());
  }
  /// The API's counts; a non-ok status when the gateway does not answer.
  grpc::Status ApiCounts(Counts* c) {
    v1::GetTrackerRequest get;
    get.set_name("trackers/tracker-1");
    v1::Tracker tracker;
    grpc::Status s = api().GetTracker(Ctx(1s).get(), get, &tracker);
    if (!s.ok()) return s;
    c->positions = tracker.target_positions_stored();
    v1::ListCalibrationsRequest calibrations;
    calibrations.set_parent("trackers/tracker-1");
    s = Paged<v1::ListCalibrationsRequest, v1::ListCalibrationsResponse>(
        calibrations,
        [&](const auto& r, auto* p) { return api().ListCalibrations(Ctx(1s).get(), r, p); },
        &c->calibrations);
    if (!s.ok()) return s;
    v1::ListCalibrationRunsRequest runs;
    runs.set_parent("trackers/tracker-1");
    return Paged<v1::ListCalibrationRunsRequest, v1::ListCalibrationRunsResponse>(
        runs,
        [&](const auto& r, auto* p) { return api().ListCalibrationRuns(Ctx(1s).get(), r, p); },
        &c->runs);
  }
  Counts AllCounts() {
    Counts c;
    EXPECT_TRUE(Eventually([&] { return ApiCounts(&c).ok(); }, 15s));
    c.sightings = StoredSightings();
    return c;
  }
  /// The CalibrationParameters a new transient-local reader gets for tracker-1 (version, or 0).
  std::int64_t CalibrationOnBus() {
    auto reader =
        bus::Reader<ldst_CalibrationParameters>::Create(log_bus_->participant, *calibration_topic_);
    if (!reader.ok()) return 0;
    std::int64_t version = 0;
    Eventually(
        [&] {
          for (const auto& c : Drain(*reader))
            if (bus::ViewFixed(c.tracker_id) == "tracker-1") version = c.version;
          return version != 0;
        },
        2s);
    return version;
  }
  /// Every stored position of tracker-1 by (sequence, stamp): how many rows each.
  std::map<Key, std::size_t> StoredKeys() {
    std::map<Key, std::size_t> out;
    for (const auto& p : StoredPositions("tracker-1"))
      ++out[Key{p.observation_sequence(), p.time().seconds() * 1'000'000'000LL + p.time().nanos()}];
    return out;
  }
  static std::string IntegrityCheck(const fs::path& path) {
    auto db = sqlite::Database::Open(path.string());
    if (!db.ok()) return db.status().ToString();
    auto check = db->Prepare("PRAGMA integrity_check");
    if (!check.ok() || !StepsToRow(*check)) return "integrity_check did not run";
    return check->ColumnText(0);
  }

  struct Phase {
    std::string service;
    Clock::time_point kill, restart, recovered;
    Counts before, after;
    int grpc_ok = 0, grpc_retryable = 0, grpc_wrong = 0;
  };
  /// Probes the API while `service` is down: OK answers must not show fewer positions than
  /// before the kill; errors must be retryable.
  void Probe(Phase* phase, Clock::duration down) {
    const auto until = Clock::now() + down;
    while (Clock::now() < until) {
      PollBus();
      Counts c;
      const grpc::Status s = ApiCounts(&c);
      if (s.ok()) {
        ++phase->grpc_ok;
        if (c.positions < phase->before.positions || c.runs < phase->before.runs ||
            c.calibrations < phase->before.calibrations)
          ++phase->grpc_wrong;
      } else if (s.error_code() == grpc::StatusCode::UNAVAILABLE ||
                 s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
        ++phase->grpc_retryable;
      } else {
        ++phase->grpc_wrong;
        ADD_FAILURE() << phase->service << " down: " << s.error_code() << " " << s.error_message();
      }
      std::this_thread::sleep_for(100ms);
    }
  }

  /// A client of the killed gateway's address meanwhile: only retryable errors.
  void ProbeDeadGateway(Phase* phase, int port, Clock::duration down) {
    auto stub = v1::TrackerApi::NewStub(grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                                            grpc::InsecureChannelCredentials()));
    const auto until = Clock::now() + down;
    while (Clock::now() < until) {
      PollBus();
      v1::GetTrackerRequest get;
      get.set_name("trackers/tracker-1");
      v1::Tracker tracker;
      const grpc::Status s = stub->GetTracker(Ctx(500ms).get(), get, &tracker);
      if (s.error_code() == grpc::StatusCode::UNAVAILABLE ||
          s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
        ++phase->grpc_retryable;
      } else {
        ++phase->grpc_wrong;
        ADD_FAILURE() << "killed gateway answered " << s.error_code() << " " << s.error_message();
      }
      std::this_thread::sleep_for(100ms);
    }
  }

  std::unique_ptr<TestBus> log_bus_;
  std::optional<bus::Topic<ldst_Observation>> observation_topic_;
  std::optional<bus::Topic<ldst_CalibrationParameters>> calibration_topic_;
  std::optional<bus::Topic<ldst_TargetPosition>> position_topic_;
  std::optional<bus::Reader<ldst_Observation>> observations_;
  std::optional<bus::Reader<ldst_TargetPosition>> positions_;
  std::vector<std::pair<Clock::time_point, Key>> sent_;
  std::map<Key, std::size_t> published_;  ///< TargetPositions of tracker-1 seen, per key
};

TEST_F(FaultsKill, EachServiceKilledAndRestartedLosesNothingAcknowledged) {
  StartBusLog();
  StartGatewayProcess();
  StartCalibration();
  WaitForHeartbeat(StartPositioning());
  CreateScenarioReferences();
  StartIngest("2");
  // A first calibration: the current one must be back on the bus after each restart.
  v1::CalibrationRun first;
  ASSERT_TRUE(CreateRun(CollectRequest("tracker-1", 20, 30000), &first).ok());
  const v1::CalibrationRun calibrated = Watch(first.name(), 40s).back();
  ASSERT_EQ(calibrated.state(), v1::CalibrationRun::SUCCEEDED) << calibrated.error_message();
  const std::int64_t current_version = Current("tracker-1").version();
  ASSERT_GT(current_version, 0);

  std::vector<Phase> phases;
  for (const std::string service : {"ingest", "positioning", "calibration", "gateway"}) {
    Phase phase;
    phase.service = service;
    PollBus();
    phase.before = AllCounts();
    std::string in_progress;
    if (service == "calibration") {
      v1::CalibrationRun run;  // collects far more than it can get: in progress when killed
      ASSERT_TRUE(CreateRun(CollectRequest("tracker-1", 100000, 5000), &run).ok());
      in_progress = run.name();
      ++phase.before.runs;
    }
    const int old_port = gateway_.port;
    phase.kill = Clock::now();
    if (service == "gateway") {
      StopGatewayProcess(SIGKILL);
    } else {
      ASSERT_NE(services_[service], nullptr);
      services_[service]->Stop(SIGKILL);
      services_[service].reset();
    }
    if (service == "gateway") {
      ProbeDeadGateway(&phase, old_port, 2s);
    } else {
      Probe(&phase, service == "positioning" ? 5s : 2s);
    }
    phase.restart = Clock::now();
    const std::uint64_t stored_at_restart = phase.before.positions;
    if (service == "ingest") StartIngest("2");
    if (service == "positioning") WaitForHeartbeat(StartPositioning());
    if (service == "calibration") StartCalibration();
    if (service == "gateway") StartGatewayProcess();
    // Recovered: the service's work is visible again.
    Counts now;
    ASSERT_TRUE(Eventually(
        [&] {
          PollBus();
          if (!ApiCounts(&now).ok()) return false;
          if (service == "calibration") return CalibrationOnBus() == current_version;
          // The gateway: answering, with the positions of its outage caught up from the
          // replay window; ingest, positioning: new positions stored again.
          if (service == "gateway") return now.positions > stored_at_restart + 10;
          return now.positions > stored_at_restart;
        },
        20s))
        << service << " did not recover";
    phase.recovered = Clock::now();
    if (!in_progress.empty()) {
      const v1::CalibrationRun ended = Watch(in_progress, 30s).back();
      EXPECT_TRUE(ended.state() == v1::CalibrationRun::FAILED ||
                  ended.state() == v1::CalibrationRun::SUCCEEDED)
          << v1::CalibrationRun::State_Name(ended.state());
    }
    EXPECT_EQ(CalibrationOnBus(), current_version) << "after the " << service << " restart";
    std::this_thread::sleep_for(1s);
    PollBus();
    phase.after = AllCounts();
    phases.push_back(phase);
  }
  services_["ingest"]->Stop(SIGTERM);
  services_["ingest"].reset();
  std::this_thread::sleep_for(1500ms);  // the gateway's store flushes
  PollBus();

  const std::map<Key, std::size_t> stored = StoredKeys();
  for (const Phase& p : phases) {
    std::size_t sent = 0, received = 0, positioned = 0, duplicated = 0;
    for (const auto& [at, key] : sent_) {
      if (at < p.kill || at > p.recovered + 1s) continue;
      ++sent;
      const auto row = stored.find(key);
      received += row != stored.end();
      const auto bus = published_.find(key);
      positioned += bus != published_.end();
      if (row != stored.end()) duplicated += row->second - 1;
      if (bus != published_.end()) duplicated += bus->second - 1;
    }
    const std::size_t lost = sent - received;
    std::printf(
        "fault_figures: %s down_ms=%.0f recovery_ms=%.0f sent=%zu received=%zu lost=%zu "
        "grpc_ok=%d grpc_retryable=%d grpc_wrong=%d sightings=%lld->%lld calibrations=%zu->%zu "
        "runs=%zu->%zu positions=%llu->%llu\n",
        p.service.c_str(), MsBetween(p.kill, p.restart), MsBetween(p.restart, p.recovered), sent,
        received, lost, p.grpc_ok, p.grpc_retryable, p.grpc_wrong,
        static_cast<long long>(p.before.sightings), static_cast<long long>(p.after.sightings),
        p.before.calibrations, p.after.calibrations, p.before.runs, p.after.runs,
        static_cast<unsigned long long>(p.before.positions),
        static_cast<unsigned long long>(p.after.positions));
    if (p.service == "positioning") {
      std::printf(
          "positioning_restart: down_ms=%.0f published=%zu positioned=%zu stored=%zu missing=%zu "
          "duplicated=%zu\n",
          MsBetween(p.kill, p.restart), sent, positioned, received, sent - positioned, duplicated);
      EXPECT_GT(sent, 0u) << "no observation published during the positioning outage";
      EXPECT_EQ(sent - positioned, 0u) << "observations of the positioning outage unpositioned";
    }
    EXPECT_EQ(lost, 0u) << p.service << " restart: observations published meanwhile not stored";
    EXPECT_EQ(duplicated, 0u) << p.service << " restart: positions published or stored twice";
    EXPECT_LE(p.before.sightings, p.after.sightings) << p.service;
    EXPECT_LE(p.before.calibrations, p.after.calibrations) << p.service;
    EXPECT_LE(p.before.runs, p.after.runs) << p.service;
    EXPECT_LE(p.before.positions, p.after.positions) << p.service;
    EXPECT_EQ(p.grpc_wrong, 0) << p.service;
  }
  std::size_t published_twice = 0, stored_twice = 0;
  for (const auto& [key, n] : published_) published_twice += n - 1;
  for (const auto& [key, n] : stored) stored_twice += n - 1;
  std::printf("positions_once: published=%zu published_twice=%zu stored=%zu stored_twice=%zu\n",
              published_.size(), published_twice, stored.size(), stored_twice);
  EXPECT_EQ(published_twice, 0u) << "a position published twice (over the whole run)";
  EXPECT_EQ(stored_twice, 0u) << "a position stored twice (over the whole run)";
  EXPECT_GT(phases.back().grpc_retryable, 0) << "the killed gateway was never probed";
  EXPECT_EQ(IntegrityCheck(dir_ / "gateway.db"), "ok");
  EXPECT_EQ(IntegrityCheck(dir_ / "calibration.db"), "ok");
}

}  // namespace
}  // namespace ldst::gateway_test
