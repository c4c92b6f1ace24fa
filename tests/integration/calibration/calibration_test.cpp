// ldst-calibration as a real process on loopback DDS with a real SQLite file: this test publishes
// the catalog, reference sightings (sim::Simulate) and CalibrationRequests, and checks the
// replies (progress, OK with the report, every error status), the published
// CalibrationParameters (equal to the core estimators' output on the same sightings), rollback,
// continuous mode, calibration health (a knocked mount degrades the status), and that a restart
// loses neither sightings, catalog nor the current set.

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "estimation/batch_estimator.hpp"
#include "estimation/network_estimator.hpp"
#include "estimation/paper_estimator.hpp"
#include "estimation/sighting.hpp"
#include "estimation/untagged_network.hpp"
#include "io/json.hpp"
#include "messages/messages.hpp"
#include "service/status.hpp"
#include "service_harness.hpp"
#include "sim/association_score.hpp"
#include "sim/knock_scenario.hpp"
#include "sim/network_scenario.hpp"
#include "sim/simulator.hpp"
#include "sqlite/sqlite.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

constexpr std::int64_t kSessionStartNs = 1'700'000'000'000'000'000;
struct Reply {
  int status_code = 0;
  std::string message, calibration_id, result;
  bool progress = false;  ///< kind CALIBRATION_REPLY_PROGRESS
  ldst_CalibrationRunPhase phase = ldst_CALIBRATION_PHASE_COLLECTING;
  std::uint32_t collected = 0, needed = 0;
};

class CalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = JoinTestDomain(&participant_);
    observations_.emplace(MakeWriter<ldst_Observation>(*participant_));
    catalog_.emplace(MakeWriter<ldst_ReferencePoint>(*participant_));
    requests_.emplace(MakeWriter<ldst_CalibrationRequest>(*participant_));
    reply_log_.emplace(*participant_);
    calibration_log_.emplace(*participant_);
    status_log_.emplace(*participant_);
    tracker_ = "cal-" + std::to_string(::getpid());

    auto scenario = sim::PaperScenario(12);
    ASSERT_TRUE(scenario.ok());
    scenario->tracker_id = tracker_;
    auto run = sim::Simulate(*scenario, 21);
    ASSERT_TRUE(run.ok());
    run_ = std::move(run).value();
    for (std::size_t i = 0; i < run_.observations.size(); ++i) {
      const Observation& o = run_.observations[i];
      ldst_Observation idl;
      ASSERT_TRUE(
          msg::ObservationToIdl(o, i + 1, &idl, kSessionStartNs + std::llround(o.stamp_s * 1e9))
              .ok());
      (o.reference_id ? references_sent_ : targets_sent_).push_back(idl);
    }
    ASSERT_GE(references_sent_.size(), 150u);
  }
  void TearDown() override {
    if (service_) {
      EXPECT_EQ(service_->Stop(), 0) << "ldst-calibration did not exit 0 on SIGTERM\n"
                                     << service_->Stderr();
      service_.reset();
    }
  }

  void StartService(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--domain",    std::to_string(domain_),
                                     "--db",        dir_.File("calibration.db"),
                                     "--log-level", "debug"};
    args.insert(args.end(), extra.begin(), extra.end());
    service_.emplace(test_paths::kCalibration, args,
                     dir_.File("calibration-" + std::to_string(++starts_) + ".log"));
    ASSERT_TRUE(service_->started()) << service_->spawn_error();
    ASSERT_TRUE(requests_->writer.WaitForReaders(1, kMaxWait).ok()) << service_->Stderr();
    ASSERT_TRUE(observations_->writer.WaitForReaders(1, kMaxWait).ok()) << service_->Stderr();
    ASSERT_TRUE(reply_log_->reader().WaitForWriters(1, kMaxWait).ok()) << service_->Stderr();
    ASSERT_TRUE(calibration_log_->reader().WaitForWriters(1, kMaxWait).ok()) << service_->Stderr();
    // The service's readers know our writers too (each side matches at its own time).
    ASSERT_TRUE(service_->WaitForWritersMatched({"observation_writers", "request_writers"}))
        << service_->Stderr();
  }

  void PublishCatalog() {
    for (const ReferencePoint& r : run_.references) {
      ldst_ReferencePoint idl;
      ASSERT_TRUE(msg::ReferencePointToIdl(r, false, &idl).ok());
      ASSERT_TRUE(catalog_->writer.Write(idl).ok());
    }
    ASSERT_TRUE(catalog_->writer.WaitForReaders(1, kMaxWait).ok());
    ASSERT_TRUE(catalog_->writer.WaitForAcks(kMaxWait).ok());
    // Acknowledged: the sightings published next are screened against these points (the
    // service applies the catalog it has before the sightings it takes; CI under TSan once saw
    // "reference_id is not in the reference catalog" when it drained the two readers in turn).
  }

  /// Publishes reference sightings [first, first + count) (and the target sightings between them,
  /// which the service must ignore) and waits until the service acknowledged them.
  /// Publishes references [first, first + count), each after the target sightings taken before
  /// it that were not published yet: one tracker's samples in sequence order, as ingest sends
  /// them (the services reject a stamp that goes backwards, msg::ObservationScreen).
  void PublishReferences(std::size_t first, std::size_t count) {
    for (std::size_t i = first; i < first + count; ++i) {
      const ldst_Observation& reference = references_sent_.at(i);
      for (; next_target_ < targets_sent_.size() &&
             targets_sent_[next_target_].sequence < reference.sequence;
           ++next_target_) {
        ASSERT_TRUE(observations_->writer.Write(targets_sent_[next_target_]).ok());
      }
      ASSERT_TRUE(observations_->writer.Write(reference).ok());
    }
    ASSERT_TRUE(observations_->writer.WaitForAcks(kMaxWait).ok());
  }

  std::vector<Observation> ReferenceObservations(std::size_t first, std::size_t count) const {
    std::vector<Observation> out;
    for (std::size_t i = first; i < first + count; ++i)
      out.push_back(msg::ObservationFromIdl(references_sent_.at(i)));
    return out;
  }

  void Request(const std::string& request_id, const std::string& model, const std::string& params,
               std::int64_t window_start_ns = 0, std::int64_t window_end_ns = 0,
               std::uint32_t collect_count = 0, std::uint32_t timeout_ms = 0,
               std::string tracker = "") {
    ldst_CalibrationRequest request{};
    ASSERT_TRUE(bus::CopyToFixed(request.request_id, Unique(request_id)).ok());
    ASSERT_TRUE(bus::CopyToFixed(request.tracker_id, tracker.empty() ? tracker_ : tracker).ok());
    // A model outside the IDL enum cannot be sent (the writer refuses it: ldst_bus_unit_tests).
    request.model = msg::ModelToIdl(AttitudeModelFromName(model).value());
    request.params = bus::BorrowForWrite(params);
    request.window_start_ns = window_start_ns;
    request.window_end_ns = window_end_ns;
    request.collect_count = collect_count;
    request.timeout_ms = timeout_ms;
    request.created_ns = msg::NowNs();
    ASSERT_TRUE(requests_->writer.Write(request).ok());
  }
  /// A kind ACTIVATE request for `calibration_id`.
  void Activate(const std::string& request_id, const std::string& calibration_id) {
    ldst_CalibrationRequest request{};
    ASSERT_TRUE(bus::CopyToFixed(request.request_id, Unique(request_id)).ok());
    ASSERT_TRUE(bus::CopyToFixed(request.tracker_id, tracker_).ok());
    ASSERT_TRUE(bus::CopyToFixed(request.calibration_id, calibration_id).ok());
    request.kind = ldst_CALIBRATION_REQUEST_ACTIVATE;
    // Borrowed text must outlive the Write: a temporary std::string("") died at the end of
    // this statement (ASan: stack-use-after-scope in dds_write's strlen).
    const std::string no_params;
    request.params = bus::BorrowForWrite(no_params);
    request.created_ns = msg::NowNs();
    ASSERT_TRUE(requests_->writer.Write(request).ok());
  }

  /// Request ids unique on this host: "<tracker>:<name>".
  std::string Unique(const std::string& request_id) const { return tracker_ + ":" + request_id; }

  /// Publishes a tilt request of `kind` over `trackers` and the whole simulated session's
  /// window (a NETWORK run, or a RUN that must refuse the tracker list).
  void SendWindowRequest(const std::string& id, const std::vector<std::string>& trackers,
                         ldst_CalibrationRequestKind kind) {
    bus::Owned<ldst_CalibrationRequest> request;
    ASSERT_TRUE(bus::CopyToFixed(request.request_id, Unique(id)).ok());
    request.model = msg::ModelToIdl(AttitudeModel::kTilt);
    ASSERT_TRUE(bus::AssignDds(request.params, "").ok());
    request.kind = kind;
    request.window_start_ns = kSessionStartNs;
    request.window_end_ns = kSessionStartNs + 1'000'000'000'000LL;
    request.tracker_ids._buffer = dds_sequence_ldst_Id_allocbuf(trackers.size());
    request.tracker_ids._length = request.tracker_ids._maximum =
        static_cast<std::uint32_t>(trackers.size());
    request.tracker_ids._release = true;
    for (std::size_t i = 0; i < trackers.size(); ++i)
      ASSERT_TRUE(bus::CopyToFixed(request.tracker_ids._buffer[i], trackers[i]).ok());
    ASSERT_TRUE(requests_->writer.Write(request).ok());
  }

  std::vector<Reply> RepliesTo(const std::string& request_id) {
    reply_log_->Poll();
    std::vector<Reply> out;
    for (const auto& r : reply_log_->samples()) {
      if (bus::ViewFixed(r.request_id) != Unique(request_id)) continue;
      out.push_back({r.status_code, bus::FromDds(r.message), bus::FromFixed(r.calibration_id),
                     bus::FromDds(r.result), r.kind == ldst_CALIBRATION_REPLY_PROGRESS,
                     r.progress.phase, r.progress.sightings_collected,
                     r.progress.sightings_needed});
    }
    return out;
  }

  /// The final reply (kind FINAL) to `request_id`, waiting up to `timeout`.
  Reply Final(const std::string& request_id, std::chrono::milliseconds timeout = kMaxWait) {
    std::optional<Reply> found;
    WaitUntil(
        [&] {
          for (const Reply& r : RepliesTo(request_id))
            if (!r.progress) found = r;
          return found.has_value();
        },
        timeout);
    EXPECT_TRUE(found.has_value()) << "no final reply to " << request_id << "\n"
                                   << (service_ ? service_->Stderr() : "");
    return found.value_or(Reply{-100, "no reply", "", ""});
  }

  /// The CalibrationParameters received with this version for the tracker (waits for it).
  std::optional<msg::PublishedCalibration> Published(std::int64_t version,
                                                     const std::string& tracker = "") {
    std::optional<msg::PublishedCalibration> found;
    calibration_log_->WaitFor([&](const auto& samples) {
      for (const auto& s : samples) {
        if (bus::ViewFixed(s.tracker_id) == (tracker.empty() ? tracker_ : tracker) &&
            s.version == version) {
          found = msg::CalibrationFromIdl(s);
        }
      }
      return found.has_value();
    });
    return found;
  }

  std::optional<std::uint64_t> Counter(const std::string& name) {
    status_log_->Poll();
    return CounterValue(status_log_->samples(), "calibration", name);
  }

  /// The first column of the first row of `sql` on the service's SQLite file (-1 on failure).
  std::int64_t StoreInteger(const std::string& sql) {
    auto db = sqlite::Database::Open(dir_.File("calibration.db"));
    EXPECT_TRUE(db.ok()) << db.status().ToString();
    if (!db.ok()) return -1;
    auto statement = db->Prepare(sql);
    EXPECT_TRUE(statement.ok()) << statement.status().ToString();
    if (!statement.ok()) return -1;
    auto row = statement->Step();
    EXPECT_TRUE(row.ok() && *row) << sql;
    return row.ok() && *row ? statement->ColumnInt(0) : -1;
  }

  std::int64_t StampOf(std::size_t reference_index) const {
    return references_sent_.at(reference_index).stamp_ns;
  }

  TempDir dir_;
  int domain_ = 0;
  int starts_ = 0;
  std::string tracker_;
  sim::SimulatedRun run_;
  std::vector<ldst_Observation> references_sent_, targets_sent_;
  std::size_t next_target_ = 0;  ///< targets_sent_ before it are published
  std::optional<bus::Participant> participant_;
  std::optional<Endpoint<ldst_Observation>> observations_;
  std::optional<Endpoint<ldst_ReferencePoint>> catalog_;
  std::optional<Endpoint<ldst_CalibrationRequest>> requests_;
  std::optional<Collector<ldst_CalibrationReply>> reply_log_;
  std::optional<Collector<ldst_CalibrationParameters>> calibration_log_;
  std::optional<Collector<ldst_ProcessStatus>> status_log_;
  std::optional<ChildProcess> service_;
};

/// A tracker as the service's network run sets it up: the request's tilt model and the
/// default CalibrationConfig::lds.
NetworkTrackerSpec ServiceSpec(const std::string& tracker_id) {
  NetworkTrackerSpec spec;
  spec.tracker_id = tracker_id;
  spec.model = AttitudeModel::kTilt;
  spec.lds = {0.0015, 300.0, 0.005};
  return spec;
}

void ExpectSameParameters(const ParamVector& a, const ParamVector& b, double tolerance) {
  for (int i = 0; i < kParamCount; ++i)
    EXPECT_NEAR(a(i), b(i), tolerance) << ParamName(static_cast<Param>(i));
}

TEST_F(CalibrationTest, CollectRunRepliesWithProgressAndReportAndPublishesThePaperEstimate) {
  StartService();
  PublishCatalog();
  PublishReferences(0, 5);  // before the request: stored, but not part of the run
  Request("req-collect", "paper", "", 0, 0, 40, 15000);
  ASSERT_TRUE(WaitUntil([&] { return !RepliesTo("req-collect").empty(); })) << service_->Stderr();
  const Reply first = RepliesTo("req-collect").front();
  EXPECT_TRUE(first.progress);
  EXPECT_EQ(first.status_code, 0);
  EXPECT_EQ(first.message, "collecting 0/40");
  EXPECT_EQ(first.phase, ldst_CALIBRATION_PHASE_COLLECTING);
  EXPECT_EQ(first.collected, 0u);
  EXPECT_EQ(first.needed, 40u);
  PublishReferences(5, 20);
  std::this_thread::sleep_for(400ms);  // one progress interval
  PublishReferences(25, 30);           // 50 after the request; the run takes the first 40

  const Reply reply = Final("req-collect");
  ASSERT_EQ(reply.status_code, 0) << reply.message;
  EXPECT_EQ(reply.message, "");
  bool saw_partial = false, saw_estimating = false;
  for (const Reply& r : RepliesTo("req-collect")) {
    if (!r.progress) continue;
    saw_partial |= r.phase == ldst_CALIBRATION_PHASE_COLLECTING && r.collected > 0 &&
                   r.collected < 40 && r.message.rfind("collecting ", 0) == 0;
    saw_estimating |= r.phase == ldst_CALIBRATION_PHASE_ESTIMATING && r.collected == 40;
  }
  EXPECT_TRUE(saw_partial) << "no progress reply after the first sightings";
  EXPECT_TRUE(saw_estimating) << "no progress reply when the estimation started";

  auto result = io::ParseJson(reply.result);
  ASSERT_TRUE(result.ok()) << reply.result;
  EXPECT_EQ(result->GetString("format").value(), "ldst.calibration.v1");
  EXPECT_EQ(result->GetString("calibration_id").value(), reply.calibration_id);
  EXPECT_EQ(result->GetString("tracker_id").value(), tracker_);
  EXPECT_EQ(result->GetString("estimator").value(), "paper");
  EXPECT_EQ(result->GetNumber("version").value(), 1);
  EXPECT_EQ((*result->GetObject("report"))->GetNumber("sightings_used").value(), 40);

  // The same estimator on the same 40 sightings, in this process, gives the same numbers.
  auto sightings = PrepareReferenceSightings(ReferenceObservations(5, 40), run_.references);
  ASSERT_TRUE(sightings.ok());
  const EstimationSummary local = EstimatePaper(*sightings);
  ASSERT_TRUE(local.status.ok());
  auto published = Published(1);
  ASSERT_TRUE(published.has_value());
  EXPECT_EQ(published->calibration.calibration_id, reply.calibration_id);
  EXPECT_EQ(published->calibration.model, AttitudeModel::kPaper);
  EXPECT_EQ(published->sightings_used, 40u);
  EXPECT_EQ(published->calibration.estimated, MaskOf(local.estimated));
  ExpectSameParameters(published->calibration.values, local.estimate, 1e-12);
  EXPECT_NEAR((published->calibration.covariance - local.covariance).norm(), 0.0, 1e-15);
  EXPECT_NE(published->report_json.find("\"rank\""), std::string::npos) << published->report_json;
  // And it is near the truth: the paper's unknowns within 0.02 degree (0.35 m at 1 km).
  const Eigen::Vector3d truth = PaperUnknownsOf(run_.truth.front().errors);
  const Eigen::Vector3d estimate = PaperUnknownsOf(published->calibration.values);
  EXPECT_LT((truth - estimate).cwiseAbs().maxCoeff(), 0.02 * geo::kPi / 180)
      << estimate.transpose();

  ASSERT_TRUE(WaitUntil(
      [&] { return Counter("runs_ok") == 1u && Counter("sightings_stored") == 55u; }, 5000ms))
      << Counter("sightings_stored").value_or(0);
  EXPECT_EQ(Counter("requests"), 1u);
  EXPECT_EQ(Counter("calibrations_published"), 1u);
  EXPECT_EQ(Counter("runs_failed"), 0u);
}

TEST_F(CalibrationTest, WindowRunOverStoredSightingsUsesTheRobustBatchEstimatorForTilt) {
  StartService();
  PublishCatalog();
  PublishReferences(0, 150);
  // Window [stamp of #10, stamp of #110): exactly 100 stored sightings.
  Request("req-window", "tilt", R"({"loss": "cauchy"})", StampOf(10), StampOf(110));
  const Reply reply = Final("req-window");
  ASSERT_EQ(reply.status_code, 0) << reply.message;
  auto result = io::ParseJson(reply.result);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->GetString("estimator").value(), "batch");
  EXPECT_EQ(result->GetString("model").value(), "tilt");

  auto sightings = PrepareReferenceSightings(ReferenceObservations(10, 100), run_.references);
  ASSERT_TRUE(sightings.ok());
  BatchOptions options;
  options.model = AttitudeModel::kTilt;
  options.loss = RobustLoss::kCauchy;
  const EstimationSummary local = EstimateBatch(*sightings, options);
  auto published = Published(1);
  ASSERT_TRUE(published.has_value());
  EXPECT_EQ(published->sightings_used, static_cast<std::uint32_t>(local.sightings_used));
  EXPECT_EQ(published->rank, local.observability.rank);
  ExpectSameParameters(published->calibration.values, local.estimate, 1e-12);

  // "params" given with the paper model: the batch estimator on that set (as `ldst calibrate`).
  Request("req-window-2", "paper", R"({"params": ["+range_bias_m"]})", StampOf(10), StampOf(110));
  const Reply second = Final("req-window-2");
  ASSERT_EQ(second.status_code, 0) << second.message;
  auto second_result = io::ParseJson(second.result);
  EXPECT_EQ(second_result->GetString("estimator").value(), "batch");
  auto estimated = second_result->GetArray("estimated");
  ASSERT_TRUE(estimated.ok());
  EXPECT_EQ((*estimated)->size(), 4u);
  EXPECT_EQ(second_result->GetNumber("version").value(), 2);
}

TEST_F(CalibrationTest, EveryErrorStatusWithAMessageNamingTheField) {
  StartService();
  PublishCatalog();
  PublishReferences(0, 10);
  const int kInvalid = static_cast<int>(StatusCode::kInvalidArgument);
  struct Case {
    const char* id;
    const char* model;
    const char* params;
    std::uint32_t collect;
    const char* needle;
  };
  for (const Case& c : std::vector<Case>{
           {"bad-json", "tilt", "{\"loss\": ", 10, "params: not JSON"},
           {"bad-loss", "tilt", R"({"loss": "l2"})", 10, "params.loss"},
           {"bad-param", "tilt", R"({"params": ["psi_x_rad"]})", 10,
            "params.params[0]: unknown parameter"},
           {"bad-member", "tilt", R"({"estimatr": "batch"})", 10,
            "params.estimatr: unknown member"},
           {"bad-estimator", "tilt", R"({"estimator": "magic"})", 10, "params.estimator"},
           {"no-count", "tilt", "", 0, "collect_count"},
           {"calibration-id", "tilt", R"({"calibration_id": "cal-1"})", 10,
            "params.calibration_id: unknown member"}}) {
    Request(c.id, c.model, c.params, 0, 0, c.collect, 5000);
    const Reply reply = Final(c.id);
    EXPECT_EQ(reply.status_code, kInvalid) << c.id << ": " << reply.message;
    EXPECT_NE(reply.message.find(c.needle), std::string::npos) << c.id << ": " << reply.message;
    EXPECT_EQ(reply.calibration_id, "");
  }
  Activate("activate-no-id", "");
  EXPECT_EQ(Final("activate-no-id").status_code, kInvalid);
  EXPECT_NE(Final("activate-no-id").message.find("calibration_id: required"), std::string::npos);
  Request("bad-window", "tilt", "", StampOf(5), StampOf(2));
  EXPECT_EQ(Final("bad-window").status_code, kInvalid);

  // One sighting: FAILED_PRECONDITION with the observability report, for both estimators.
  const int kPrecondition = static_cast<int>(StatusCode::kFailedPrecondition);
  Request("one-paper", "paper", "", StampOf(3), StampOf(4));
  const Reply one_paper = Final("one-paper");
  EXPECT_EQ(one_paper.status_code, kPrecondition) << one_paper.message;
  EXPECT_NE(one_paper.message.find("observability: rank"), std::string::npos) << one_paper.message;
  Request("one-tilt", "tilt", "", StampOf(3), StampOf(4));
  const Reply one_tilt = Final("one-tilt");
  EXPECT_EQ(one_tilt.status_code, kPrecondition) << one_tilt.message;
  EXPECT_NE(one_tilt.message.find("too few reference sightings: 1 usable"), std::string::npos)
      << one_tilt.message;
  EXPECT_NE(one_tilt.message.find("undetermined"), std::string::npos) << one_tilt.message;

  // Unknown activate id: NOT_FOUND.
  Activate("activate-unknown", "cal-000000000000");
  const Reply unknown = Final("activate-unknown");
  EXPECT_EQ(unknown.status_code, static_cast<int>(StatusCode::kNotFound)) << unknown.message;
  EXPECT_NE(unknown.message.find("cal-000000000000"), std::string::npos);

  // A second request while the first collects: ABORTED; the first then times out.
  Request("collecting", "paper", "", 0, 0, 5, 1500);
  ASSERT_TRUE(WaitUntil([&] { return !RepliesTo("collecting").empty(); }));
  Request("second", "tilt", "", StampOf(0), StampOf(9));
  const Reply second = Final("second");
  EXPECT_EQ(second.status_code, static_cast<int>(StatusCode::kAborted)) << second.message;
  EXPECT_NE(second.message.find("collecting 0/5"), std::string::npos) << second.message;
  // Another tracker is not blocked by it.
  Request("other-tracker", "tilt", "", StampOf(0), StampOf(9), 0, 0, tracker_ + "-other");
  EXPECT_EQ(Final("other-tracker").status_code, kPrecondition);  // it has no sightings
  const Reply timed_out = Final("collecting", 5000ms);
  EXPECT_EQ(timed_out.status_code, kPrecondition);
  EXPECT_EQ(timed_out.message, "timed out after 1500 ms with 0 of 5 sightings");

  ASSERT_TRUE(WaitUntil([&] { return Counter("runs_failed") == 15u; }, 5000ms))
      << Counter("runs_failed").value_or(0);
  EXPECT_EQ(Counter("runs_ok"), 0u);
  EXPECT_EQ(Counter("calibrations_published"), 0u);
  calibration_log_->Poll();
  EXPECT_TRUE(calibration_log_->samples().empty());
}

TEST_F(CalibrationTest, ActivateRollsBackToAnEarlierCalibrationUnderANewVersion) {
  StartService();
  PublishCatalog();
  PublishReferences(0, 120);
  // The reader keeps the last calibration per tracker (kCalibration): read each before the next.
  Request("run-paper", "paper", "", StampOf(0), StampOf(100));
  const Reply first = Final("run-paper");
  ASSERT_EQ(first.status_code, 0) << first.message;
  auto v1 = Published(1);
  ASSERT_TRUE(v1.has_value());
  Request("run-euler", "euler", "", StampOf(0), StampOf(100));
  const Reply second = Final("run-euler");
  ASSERT_EQ(second.status_code, 0) << second.message;
  ASSERT_NE(first.calibration_id, second.calibration_id);
  ASSERT_TRUE(Published(2).has_value());

  Activate("rollback", first.calibration_id);
  const Reply rollback = Final("rollback");
  ASSERT_EQ(rollback.status_code, 0) << rollback.message;
  EXPECT_EQ(rollback.calibration_id, first.calibration_id);
  auto result = io::ParseJson(rollback.result);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->GetNumber("version").value(), 3);
  auto v3 = Published(3);
  ASSERT_TRUE(v3.has_value());
  EXPECT_EQ(v3->calibration.calibration_id, first.calibration_id);
  EXPECT_EQ(v3->calibration.model, AttitudeModel::kPaper);
  ExpectSameParameters(v3->calibration.values, v1->calibration.values, 0.0);
  EXPECT_EQ(v3->created_ns, v1->created_ns);
}

TEST_F(CalibrationTest, RestartKeepsSightingsCatalogAndRepublishesTheCurrentCalibration) {
  StartService();
  PublishCatalog();
  PublishReferences(0, 120);
  Request("before-restart", "paper", "", StampOf(0), StampOf(60));
  const Reply before = Final("before-restart");
  ASSERT_EQ(before.status_code, 0) << before.message;
  auto v1 = Published(1);
  ASSERT_TRUE(v1.has_value());
  ASSERT_EQ(service_->Stop(), 0) << service_->Stderr();
  service_.reset();

  // The SQLite file holds every sighting and catalog entry, and the current version.
  {
    const auto count = [&](const std::string& sql) { return StoreInteger(sql); };
    EXPECT_EQ(count("SELECT count(*) FROM reference_sightings"), 120);
    EXPECT_EQ(count("SELECT count(*) FROM reference_points WHERE deleted = 0"), 2);
    EXPECT_EQ(
        count("SELECT version FROM current_calibrations WHERE tracker_id = '" + tracker_ + "'"), 1);
    EXPECT_EQ(count("SELECT count(*) FROM reference_sightings WHERE stamp_ns = " +
                    std::to_string(StampOf(7)) +
                    " AND sequence = " + std::to_string(references_sent_[7].sequence)),
              1);
  }

  // The catalog writer of this test goes away too: the restarted service has only its store.
  catalog_.reset();
  calibration_log_->Clear();
  StartService();
  auto republished = Published(1);
  ASSERT_TRUE(republished.has_value()) << service_->Stderr();
  EXPECT_EQ(republished->calibration.calibration_id, v1->calibration.calibration_id);
  ExpectSameParameters(republished->calibration.values, v1->calibration.values, 0.0);
  EXPECT_NEAR((republished->calibration.covariance - v1->calibration.covariance).norm(), 0.0, 0.0);
  EXPECT_EQ(republished->report_json, v1->report_json);
  ASSERT_TRUE(WaitUntil([&] { return Counter("calibrations_republished") == 1u; }, 5000ms));

  // A window over sightings stored before the restart, with the stored catalog.
  Request("after-restart", "paper", "", StampOf(0), StampOf(120));
  const Reply after = Final("after-restart");
  ASSERT_EQ(after.status_code, 0) << after.message;
  auto result = io::ParseJson(after.result);
  EXPECT_EQ((*result->GetObject("report"))->GetNumber("sightings_used").value(), 120);
  EXPECT_EQ(result->GetNumber("version").value(), 2);
  ASSERT_TRUE(Published(2).has_value());
}

TEST_F(CalibrationTest, ARepeatedRequestIsTheSameRunAndAnOutagesSightingsAreCollectedAfter) {
  StartService();
  PublishCatalog();
  Request("repeat", "paper", "", 0, 0, 30, 20000);
  ASSERT_TRUE(WaitUntil([&] { return !RepliesTo("repeat").empty(); })) << service_->Stderr();
  // The same request again while it collects (a gateway re-sending it): its progress again,
  // neither ABORTED nor a second run.
  Request("repeat", "paper", "", 0, 0, 30, 20000);
  ASSERT_TRUE(WaitUntil([&] { return RepliesTo("repeat").size() >= 2; })) << service_->Stderr();
  for (const Reply& r : RepliesTo("repeat")) {
    EXPECT_TRUE(r.progress) << r.message;
    EXPECT_EQ(r.message, "collecting 0/30");
  }
  PublishReferences(0, 30);
  const Reply done = Final("repeat");
  ASSERT_EQ(done.status_code, 0) << done.message;
  // Once more after it finished: the same final reply, no new calibration.
  const std::size_t replies = RepliesTo("repeat").size();
  Request("repeat", "paper", "", 0, 0, 30, 20000);
  ASSERT_TRUE(WaitUntil([&] { return RepliesTo("repeat").size() > replies; }));
  const Reply again = RepliesTo("repeat").back();
  EXPECT_FALSE(again.progress);
  EXPECT_EQ(again.status_code, 0);
  EXPECT_EQ(again.calibration_id, done.calibration_id);
  EXPECT_EQ(again.result, done.result);
  ASSERT_TRUE(WaitUntil([&] { return Counter("requests_repeated") == 2u; }, 5000ms))
      << Counter("requests_repeated").value_or(0);
  EXPECT_EQ(Counter("runs_ok"), 1u);
  EXPECT_EQ(Counter("calibrations_published"), 1u);

  // The service is down while 20 more reference sightings are published: they are replayed
  // (Observation is transient-local) and stored once it is back; the 30 stored before are not
  // stored twice.
  ASSERT_EQ(service_->Stop(), 0) << service_->Stderr();
  service_.reset();
  PublishReferences(30, 20);
  StartService();
  ASSERT_TRUE(WaitUntil([&] { return Counter("sightings_stored") == 20u; }, 10000ms))
      << Counter("sightings_stored").value_or(0) << " stored, "
      << Counter("observations_seen").value_or(0) << " observations seen\n"
      << service_->Stderr();
  Request("outage-window", "tilt", "", StampOf(30), StampOf(49) + 1);
  const Reply window = Final("outage-window");
  ASSERT_EQ(window.status_code, 0) << window.message;
  auto result = io::ParseJson(window.result);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ((*result->GetObject("report"))->GetNumber("sightings_used").value(), 20);
}

TEST_F(CalibrationTest, ContinuousModePublishesEveryNUpdates) {
  WriteFile(
      dir_.File("continuous.json"),
      R"({"continuous": {"enabled": true, "model": "paper", "publish_every": 20, "random_walk_psd": 1e-12}})");
  StartService({"--config", dir_.File("continuous.json")});
  PublishCatalog();
  // 20 at a time: the reader keeps only the newest calibration per tracker.
  std::vector<std::uint32_t> used;
  for (std::int64_t version = 1; version <= 3; ++version) {
    PublishReferences(static_cast<std::size_t>(version - 1) * 20, 20);
    const auto published = Published(version);
    ASSERT_TRUE(published.has_value()) << service_->Stderr();
    used.push_back(published->sightings_used);
  }
  PublishReferences(60, 5);
  EXPECT_EQ(used, (std::vector<std::uint32_t>{20, 40, 60}));
  const auto v3 = Published(3);
  const Eigen::Vector3d truth = PaperUnknownsOf(run_.truth.front().errors);
  EXPECT_LT((truth - PaperUnknownsOf(v3->calibration.values)).cwiseAbs().maxCoeff(),
            0.02 * geo::kPi / 180);
  ASSERT_TRUE(WaitUntil([&] { return Counter("continuous_updates") == 65u; }, 5000ms));
}

TEST_F(CalibrationTest, CommonTargetSightingsOfEveryTrackerAreStoredApartFromReferences) {
  StartService();
  // Ten target sightings flagged OBS_COMMON_TARGET (as ingest makes them from tgt= lines), of
  // two trackers, and ten plain target sightings that the service ignores.
  const std::string other = tracker_ + "-b";
  std::size_t flagged = 0;
  for (std::size_t i = 0; i < 20; ++i) {
    ldst_Observation idl = targets_sent_.at(i);
    if (i % 2 == 0) {
      ASSERT_TRUE(bus::CopyToFixed(idl.target_id, "mast-3").ok());
      idl.flags |= ldst_OBS_COMMON_TARGET;
      if (i % 4 == 0) {
        ASSERT_TRUE(bus::CopyToFixed(idl.tracker_id, other).ok());
      }
      ++flagged;
    }
    ASSERT_TRUE(observations_->writer.Write(idl).ok());
  }
  ASSERT_TRUE(observations_->writer.WaitForAcks(kMaxWait).ok());
  ASSERT_TRUE(
      WaitUntil([&] { return Counter("common_target_sightings_stored") == flagged; }, 5000ms))
      << service_->Stderr();
  EXPECT_EQ(Counter("common_target_sightings_received"), flagged);
  EXPECT_EQ(Counter("sightings_received"), 0u);
  ASSERT_EQ(service_->Stop(), 0) << service_->Stderr();
  service_.reset();

  const auto count = [&](const std::string& sql) { return StoreInteger(sql); };
  EXPECT_EQ(count("SELECT count(*) FROM reference_sightings"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM common_target_sightings WHERE target_id = 'mast-3'"),
            static_cast<std::int64_t>(flagged));
  EXPECT_EQ(
      count("SELECT count(*) FROM common_target_sightings WHERE tracker_id = '" + other + "'"), 5);
  EXPECT_EQ(count("SELECT count(DISTINCT tracker_id) FROM common_target_sightings"), 2);
}

// A NETWORK request (issue 13) over the stored common-target sightings of three trackers: one
// new calibration per tracker, published together, and the targets in the reply; a NETWORK
// request with a tracker that sighted nothing fails and publishes nothing (all or none).
TEST_F(CalibrationTest, NetworkRunCalibratesEveryTrackerOrNone) {
  StartService();
  sim::NetworkFamily family;
  family.trackers = 3;
  family.targets = 10;
  auto scenario = sim::NetworkFamilyScenario(family, 5);
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  auto run = sim::SimulateNetwork(*scenario, 5);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  std::map<std::string, std::uint64_t> sequence;
  for (const Observation& o : run->observations) {
    ldst_Observation idl;
    ASSERT_TRUE(msg::ObservationToIdl(o, ++sequence[o.tracker_id], &idl,
                                      kSessionStartNs + std::llround(o.stamp_s * 1e9))
                    .ok());
    ASSERT_TRUE(observations_->writer.Write(idl).ok());
  }
  ASSERT_TRUE(observations_->writer.WaitForAcks(kMaxWait).ok());
  ASSERT_TRUE(WaitUntil(
      [&] { return Counter("common_target_sightings_stored") == run->observations.size(); },
      5000ms))
      << service_->Stderr();

  const std::vector<std::string> trackers = {"trk-a", "trk-b", "trk-c"};
  SendWindowRequest("net-ok", trackers, ldst_CALIBRATION_REQUEST_NETWORK);
  const Reply ok = Final("net-ok", 20000ms);
  ASSERT_EQ(ok.status_code, 0) << ok.message << "\n" << service_->Stderr();
  Result<io::JsonValue> result = io::ParseJson(ok.result);
  ASSERT_TRUE(result.ok()) << ok.result;
  ASSERT_NE(result->Find("report"), nullptr);
  // The service ran the network estimator over exactly the sightings sent: the same estimate
  // as EstimateNetwork offline on them.
  NetworkProblem problem;
  for (const std::string& t : trackers) {
    problem.trackers.push_back(ServiceSpec(t));
  }
  problem.sightings = run->observations;
  const NetworkSolution offline = EstimateNetwork(problem);
  ASSERT_TRUE(offline.IsSolutionUsable()) << offline.Report();
  for (std::size_t k = 0; k < trackers.size(); ++k) {
    const std::string& t = trackers[k];
    ASSERT_NE(result->Find("trackers")->Find(t), nullptr) << ok.result;
    const auto published = Published(1, t);
    ASSERT_TRUE(published.has_value()) << t;
    const Calibration expected = offline.trackers[k].summary.ToCalibration("", t);
    ExpectSameParameters(published->calibration.values, expected.values, 1e-9);
  }
  reply_log_->Poll();
  for (const auto& r : reply_log_->samples()) {
    if (bus::ViewFixed(r.request_id) != Unique("net-ok") || r.kind != ldst_CALIBRATION_REPLY_FINAL)
      continue;
    ASSERT_EQ(r.calibrations._length, 3u);
    EXPECT_EQ(bus::ViewFixed(r.calibrations._buffer[1].tracker_id), "trk-b");
    EXPECT_EQ(r.calibrations._buffer[1].version, 1);
    EXPECT_EQ(r.targets._length, 10u);
  }
  EXPECT_EQ(StoreInteger("SELECT count(*) FROM current_calibrations"), 3);

  SendWindowRequest("net-ghost", {"trk-a", "trk-ghost"}, ldst_CALIBRATION_REQUEST_NETWORK);
  const Reply ghost = Final("net-ghost", 20000ms);
  EXPECT_EQ(ghost.status_code, static_cast<int>(StatusCode::kFailedPrecondition));
  EXPECT_NE(ghost.message.find("trk-ghost"), std::string::npos) << ghost.message;
  EXPECT_EQ(StoreInteger("SELECT count(*) FROM calibrations"), 3);
  EXPECT_EQ(StoreInteger("SELECT max(version) FROM current_calibrations"), 1);

  SendWindowRequest("run-with-trackers", trackers, ldst_CALIBRATION_REQUEST_RUN);
  const Reply bad = Final("run-with-trackers");
  EXPECT_EQ(bad.status_code, static_cast<int>(StatusCode::kInvalidArgument));
  EXPECT_NE(bad.message.find("tracker"), std::string::npos) << bad.message;
}

// Calibration health (issue 24, sim/knock_scenario.hpp): after a calibration from a session,
// undisturbed live reference sightings leave the process RUNNING; after a 0.25 deg knock of the
// LDS mount it goes DEGRADED within five sightings, naming the tracker and the reason in
// ProcessStatus.message and .trackers, and counts health_alarms (also per tracker); a new
// calibration from the knocked sightings clears it.
TEST_F(CalibrationTest, KnockedMountDegradesTheStatusWithinFiveSightings) {
  sim::KnockSettings settings = sim::DefaultKnockSettings(Param::kAlpha, 0.25);
  settings.base.tracker_id = tracker_;
  settings.before_s = 40.0;
  settings.after_s = 40.0;
  const sim::KnockRun knock = sim::SimulateKnock(settings, 5).value();
  std::vector<ldst_Observation> session, live;
  std::uint64_t sequence = 0;
  for (const std::vector<Observation>* part : {&knock.calibration, &knock.live}) {
    for (const Observation& o : *part) {
      ldst_Observation idl;
      ASSERT_TRUE(msg::ObservationToIdl(o, ++sequence, &idl,
                                        kSessionStartNs + std::llround(o.stamp_s * 1e9))
                      .ok());
      (part == &knock.calibration ? session : live).push_back(idl);
    }
  }
  auto publish = [&](const std::vector<ldst_Observation>& all, std::size_t first, std::size_t end) {
    for (std::size_t i = first; i < end; ++i)
      ASSERT_TRUE(observations_->writer.Write(all.at(i)).ok());
    ASSERT_TRUE(observations_->writer.WaitForAcks(kMaxWait).ok());
  };
  // The latest calibration heartbeat once health_tests reached `tests`.
  auto after_tests = [&](std::uint64_t tests) -> const ldst_ProcessStatus* {
    const bool reached = WaitUntil([&] {
      const std::optional<std::uint64_t> done = Counter("health_tests");
      return done && *done >= tests;
    });
    return reached ? &status_log_->samples().back() : nullptr;
  };
  WriteFile(dir_.File("health.json"), R"({"status_period_ms": 100})");
  StartService({"--config", dir_.File("health.json")});
  run_.references = knock.references;
  PublishCatalog();

  // The session and its calibration: until it is current nothing is tested.
  publish(session, 0, session.size());
  Request("health-session", "tilt", "", session.front().stamp_ns, session.back().stamp_ns + 1);
  ASSERT_EQ(Final("health-session").status_code, 0);
  EXPECT_EQ(Counter("health_tests").value_or(0), 0u);

  // Undisturbed live sightings: tested, no alarm, RUNNING with no tracker listed.
  publish(live, 0, knock.knock_index);
  const ldst_ProcessStatus* status = after_tests(knock.knock_index);
  ASSERT_NE(status, nullptr) << service_->Stderr();
  EXPECT_EQ(Counter("health_alarms"), 0u) << service_->Stderr();
  EXPECT_EQ(status->state, static_cast<std::int32_t>(service::ProcessState::kRunning));
  EXPECT_EQ(status->trackers._length, 0u);

  // The knocked sightings one by one, until the alarm.
  std::size_t delay = 0;
  for (std::size_t k = 0; k < 10 && delay == 0; ++k) {
    publish(live, knock.knock_index + k, knock.knock_index + k + 1);
    ASSERT_NE(after_tests(knock.knock_index + k + 1), nullptr) << service_->Stderr();
    if (Counter("health_alarms").value_or(0) > 0) delay = k + 1;
  }
  ASSERT_GE(delay, 1u) << "no alarm in 10 knocked sightings\n" << service_->Stderr();
  EXPECT_LE(delay, 5u);
  EXPECT_EQ(Counter(tracker_ + "/health_alarms"), 1u);
  ASSERT_TRUE(WaitUntil([&] {
    status_log_->Poll();
    status = &status_log_->samples().back();
    return status->state == static_cast<std::int32_t>(service::ProcessState::kDegraded);
  })) << service_->Stderr();
  const std::string message = bus::FromDds(status->message);
  EXPECT_NE(message.find(tracker_ + ": calibration health"), std::string::npos) << message;
  ASSERT_EQ(status->trackers._length, 1u);
  const ldst_TrackerHealth& listed = status->trackers._buffer[0];
  EXPECT_EQ(bus::ViewFixed(listed.tracker_id), tracker_);
  EXPECT_EQ(listed.state, static_cast<std::int32_t>(service::ProcessState::kDegraded));
  EXPECT_NE(bus::ViewFixed(listed.reason).find("recalibrate"), std::string::npos);
  EXPECT_TRUE(service_->WaitForLog("calibration_health_alarm"));

  // A new calibration from the knocked mount's sightings clears it.
  publish(live, knock.knock_index + delay, live.size());
  Request("health-after-knock", "tilt", "", live[knock.knock_index].stamp_ns,
          live.back().stamp_ns + 1);
  ASSERT_EQ(Final("health-after-knock").status_code, 0);
  ASSERT_TRUE(WaitUntil([&] {
    status_log_->Poll();
    status = &status_log_->samples().back();
    return status->state == static_cast<std::int32_t>(service::ProcessState::kRunning) &&
           status->trackers._length == 0;
  })) << service_->Stderr();
  EXPECT_TRUE(service_->WaitForLog("calibration_health_cleared"));
}

TEST(CalibrationProcess, HelpBadConfigAndUnusableStore) {
  TempDir dir;
  {
    ChildProcess help(test_paths::kCalibration, {"--help"}, dir.File("help.log"));
    EXPECT_EQ(help.Wait(), 0);
    for (const char* word : {"--config", "--domain", "--log-level", "--db", "min_sightings",
                             "continuous", "publish_every", "random_walk_psd", "calibration_id",
                             "false_alarm_probability", "health_alarms"})
      EXPECT_NE(help.Stderr().find(word), std::string::npos) << word;
  }
  WriteFile(dir.File("typo.json"), R"({"continuous": {"enabeld": true}})");
  {
    ChildProcess bad(test_paths::kCalibration, {"--config", dir.File("typo.json")},
                     dir.File("typo.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("calibration.continuous.enabeld: unknown member"),
              std::string::npos)
        << bad.Stderr();
  }
  WriteFile(dir.File("model.json"), R"({"continuous": {"enabled": true, "model": "wobble"}})");
  {
    ChildProcess bad(test_paths::kCalibration, {"--config", dir.File("model.json")},
                     dir.File("model.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("calibration.continuous.model"), std::string::npos) << bad.Stderr();
  }
  WriteFile(dir.File("health.json"), R"({"health": {"false_alarm_probability": 0.5}})");
  {
    ChildProcess bad(test_paths::kCalibration, {"--config", dir.File("health.json")},
                     dir.File("health.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("calibration.health.false_alarm_probability"), std::string::npos)
        << bad.Stderr();
  }
  WriteFile(dir.File("min.json"), R"({"min_sightings": 0})");
  {
    ChildProcess bad(test_paths::kCalibration, {"--config", dir.File("min.json")},
                     dir.File("min.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("calibration.min_sightings"), std::string::npos) << bad.Stderr();
  }
  {
    ChildProcess bad(
        test_paths::kCalibration,
        {"--db", dir.File("no/such/dir/cal.db"), "--domain", std::to_string(RandomDomain())},
        dir.File("db.log"));
    EXPECT_EQ(bad.Wait(), 1);
    EXPECT_NE(bad.Stderr().find("startup_failed"), std::string::npos) << bad.Stderr();
  }
}

// Targets of opportunity (issue 24): an untagged session (OBS_COMMON_TARGET without a
// target_id) through the service: stored, then a NETWORK window run associates the sightings
// and calibrates every tracker; the reply's result says what the association did per round, the
// counters count it, and the estimate is EstimateUntaggedNetwork's offline on the same
// sightings.
TEST_F(CalibrationTest, NetworkRunAssociatesUntaggedSightings) {
  StartService();
  sim::UntaggedSession session;
  session.surveyed = 0;  // no catalog: the common rotation is held at its prior
  auto run = sim::SimulateUntaggedSession(session, 4);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  std::map<std::string, std::uint64_t> sequence;
  std::vector<Observation> sent;
  for (Observation o : run->run.observations) {
    ASSERT_FALSE(o.target_id.has_value());
    o.common_target = true;  // untagged: the flag without a target_id
    ldst_Observation idl;
    const std::int64_t stamp_ns = kSessionStartNs + std::llround(o.stamp_s * 1e9);
    ASSERT_TRUE(msg::ObservationToIdl(o, ++sequence[o.tracker_id], &idl, stamp_ns).ok());
    ASSERT_NE(idl.flags & ldst_OBS_COMMON_TARGET, 0u);
    ASSERT_TRUE(observations_->writer.Write(idl).ok());
    o.stamp_s = static_cast<double>(stamp_ns) * 1e-9;  // as the store gives it back
    sent.push_back(o);
  }
  ASSERT_TRUE(observations_->writer.WaitForAcks(kMaxWait).ok());
  ASSERT_TRUE(
      WaitUntil([&] { return Counter("common_target_sightings_stored") == sent.size(); }, 5000ms))
      << service_->Stderr();
  EXPECT_EQ(StoreInteger("SELECT count(*) FROM common_target_sightings WHERE target_id = ''"),
            static_cast<std::int64_t>(sent.size()));

  const std::vector<std::string> trackers = {"trk-a", "trk-b", "trk-c"};
  SendWindowRequest("net-untagged", trackers, ldst_CALIBRATION_REQUEST_NETWORK);
  const Reply ok = Final("net-untagged", 20000ms);
  ASSERT_EQ(ok.status_code, 0) << ok.message << "\n" << service_->Stderr();
  Result<io::JsonValue> result = io::ParseJson(ok.result);
  ASSERT_TRUE(result.ok()) << ok.result;
  const io::JsonValue* rounds = result->Find("association");
  ASSERT_NE(rounds, nullptr) << ok.result;
  const std::string text = io::WriteJson(*rounds, 0);
  for (const char* key : {"pairs_gated", "associated", "clutter", "changed"})
    EXPECT_NE(text.find(key), std::string::npos) << text;

  // Offline on the same sightings (the service's order: tracker by tracker, by time).
  NetworkProblem problem;
  for (const std::string& t : trackers) {
    problem.trackers.push_back(ServiceSpec(t));
    for (const Observation& o : sent)
      if (o.tracker_id == t) problem.sightings.push_back(o);
  }
  const UntaggedNetworkSolution offline = EstimateUntaggedNetwork(problem);
  ASSERT_TRUE(offline.solution.IsSolutionUsable()) << offline.Report();
  const AssociationStats& last = offline.rounds.back().stats;
  EXPECT_GT(last.associated, 0);
  EXPECT_GT(last.clutter, 0);
  EXPECT_TRUE(WaitUntil(
      [&] {
        return Counter("network_sightings_associated") ==
                   static_cast<std::uint64_t>(last.associated) &&
               Counter("network_sightings_clutter") == static_cast<std::uint64_t>(last.clutter);
      },
      5000ms))
      << last.ToString() << "\n"
      << service_->Stderr();
  for (std::size_t k = 0; k < trackers.size(); ++k) {
    const auto published = Published(1, trackers[k]);
    ASSERT_TRUE(published.has_value()) << trackers[k];
    ExpectSameParameters(published->calibration.values,
                         offline.solution.trackers[k].summary.estimate, 1e-9);
  }
}

}  // namespace
}  // namespace ldst::testing
