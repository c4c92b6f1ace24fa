// End to end on loopback DDS with the real processes: ldst-ingest (simulated trackers) ->
// ldst-positioning + ldst-calibration -> this test, which requests calibrations over the bus and
// checks target positions near 1 km against the simulation truth (sim::Simulate with the same
// scenario and seed as the ingest process): errors above 5 m before the calibration, below 2 m
// after it; two trackers in one domain never mix data or calibrations; a positioning service
// started after the calibration was published receives and applies it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "estimation/paper_estimator.hpp"
#include "io/json.hpp"
#include "messages/messages.hpp"
#include "scenario_json.hpp"
#include "service_harness.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

constexpr double kNearRangeM = 950.0;  // "near 1 km": the target's last 5 s of the session

/// A number member of a JSON object, NaN when absent.
double Number(const io::JsonValue* object, const char* key) {
  if (object == nullptr) return NAN;
  auto value = object->GetNumber(key);
  return value.ok() ? *value : NAN;
}
double Number(const io::JsonValue& object, const char* key) { return Number(&object, key); }

struct Truth {
  std::string tracker_id;
  sim::SimulatedRun run;
};

/// Errors (m) of a tracker's positions near 1 km against the truth, matched by observation
/// sequence (ingest numbers a session's observations 1, 2, ... in simulation order).
struct NearErrors {
  std::vector<double> errors_m;
  std::set<std::string> calibration_ids;
  std::set<std::int64_t> versions;
  double max() const {
    return errors_m.empty() ? NAN : *std::max_element(errors_m.begin(), errors_m.end());
  }
  double min() const {
    return errors_m.empty() ? NAN : *std::min_element(errors_m.begin(), errors_m.end());
  }
  /// The figure of the core's reproduction: the median 3D error near 1 km.
  double median() const {
    if (errors_m.empty()) return NAN;
    std::vector<double> sorted = errors_m;
    std::sort(sorted.begin(), sorted.end());
    return sorted[sorted.size() / 2];
  }
};

class BusE2eTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = JoinTestDomain(&participant_);
    position_log_.emplace(*participant_);
    calibration_log_.emplace(*participant_);
    reply_log_.emplace(*participant_);
    requests_.emplace(MakeWriter<ldst_CalibrationRequest>(*participant_));
    prefix_ = "e2e-" + std::to_string(::getpid());
  }
  void TearDown() override {
    for (auto& [name, process] : services_) {
      if (process->running()) {
        EXPECT_EQ(process->Stop(), 0) << name << " did not exit 0 on SIGTERM\n"
                                      << process->Stderr();
      }
    }
    services_.clear();
  }

  ChildProcess& Start(const std::string& name, const std::string& binary,
                      std::vector<std::string> args) {
    args.insert(args.end(), {"--domain", std::to_string(domain_)});
    auto process = std::make_unique<ChildProcess>(binary, args, dir_.File(name + ".log"));
    EXPECT_TRUE(process->started()) << process->spawn_error();
    ChildProcess& ref = *process;
    services_.emplace_back(name, std::move(process));
    return ref;
  }
  ChildProcess& StartPositioning(const std::string& name) {
    ChildProcess& p = Start(name, test_paths::kPositioning, {});
    EXPECT_TRUE(p.WaitForLog("\"event\":\"started\"")) << p.Stderr();
    return p;
  }
  ChildProcess& StartCalibration() {
    ChildProcess& c =
        Start("calibration", test_paths::kCalibration, {"--db", dir_.File("calibration.db")});
    EXPECT_TRUE(c.WaitForLog("\"event\":\"started\"")) << c.Stderr();
    EXPECT_TRUE(requests_->writer.WaitForReaders(1, kMaxWait).ok());
    EXPECT_TRUE(reply_log_->reader().WaitForWriters(1, kMaxWait).ok());
    return c;
  }
  /// The Observation readers an ingest session waits for: the running positioning and
  /// calibration services (each matches in its own discovery, so one may come later).
  std::string ObservationReaders() const {
    const auto n = std::count_if(services_.begin(), services_.end(), [](const auto& s) {
      return (s.first.starts_with("positioning") || s.first == "calibration") &&
             s.second->running();
    });
    return std::to_string(std::max<std::ptrdiff_t>(n, 1));
  }
  /// One simulated session through the real ldst-ingest; waits for it to exit 0 while taking
  /// positions as they come.
  void RunIngest(const std::string& name, const std::string& tracker, const std::string& scenario,
                 std::uint64_t seed) {
    const std::string readers = ObservationReaders();
    ChildProcess& ingest =
        Start(name, test_paths::kIngest,
              {"--tracker", tracker, "--source", "sim", "--scenario", scenario, "--seed",
               std::to_string(seed), "--speed", "50", "--publish-references", "--exit-when-done",
               "--wait-for-readers", readers});
    ASSERT_TRUE(WaitUntil(
        [&] {
          position_log_->Poll();
          reply_log_->Poll();
          return !ingest.running();
        },
        kMaxWait, 1ms))
        << "ldst-ingest still running\n"
        << ingest.Stderr();
    ASSERT_EQ(ingest.Wait(), 0) << ingest.Stderr();
  }
  /// Runs several ingest processes at once: {name, tracker, scenario, seed} each.
  void RunIngests(const std::vector<std::array<std::string, 4>>& sessions) {
    std::vector<ChildProcess*> running;
    const std::string readers = ObservationReaders();
    for (const auto& [name, tracker, scenario, seed] : sessions) {
      running.push_back(
          &Start(name, test_paths::kIngest,
                 {"--tracker", tracker, "--scenario", scenario, "--seed", seed, "--speed", "50",
                  "--publish-references", "--exit-when-done", "--wait-for-readers", readers}));
    }
    ASSERT_TRUE(WaitUntil(
        [&] {
          position_log_->Poll();
          reply_log_->Poll();
          return std::none_of(running.begin(), running.end(),
                              [](ChildProcess* p) { return p->running(); });
        },
        kMaxWait, 1ms));
    for (ChildProcess* p : running) ASSERT_EQ(p->Wait(), 0) << p->Stderr();
  }

  static Truth Simulated(const std::string& tracker, const std::string& scenario_spec,
                         std::uint64_t seed) {
    auto scenario = cli::LoadScenario(scenario_spec);
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    scenario->tracker_id = tracker;
    auto run = sim::Simulate(*scenario, seed);
    EXPECT_TRUE(run.ok()) << run.status().ToString();
    return {tracker, std::move(run).value()};
  }

  /// The near-1-km errors of the positions received since `from` (an index into the log).
  NearErrors Errors(const Truth& truth, std::size_t from) {
    NearErrors out;
    std::optional<std::int64_t> session_start_ns;
    const auto& samples = position_log_->samples();
    for (std::size_t i = from; i < samples.size(); ++i) {
      const ldst_TargetPosition& p = samples[i];
      if (bus::ViewFixed(p.tracker_id) != truth.tracker_id) continue;
      EXPECT_GE(p.observation_sequence, 1u);
      EXPECT_LE(p.observation_sequence, truth.run.truth.size());
      if (p.observation_sequence < 1 || p.observation_sequence > truth.run.truth.size()) continue;
      const sim::TruthRow& t = truth.run.truth[p.observation_sequence - 1];
      EXPECT_EQ(t.reference_id, "") << "a reference sighting was positioned";
      EXPECT_EQ(bus::ViewFixed(p.target_id), t.target_id);
      // The sequence -> truth pairing must agree with the stamps: one session start for all.
      const std::int64_t start = p.stamp_ns - std::llround(t.stamp_s * 1e9);
      if (!session_start_ns) session_start_ns = start;
      EXPECT_NEAR(static_cast<double>(start - *session_start_ns), 0.0, 1000.0)
          << "sequence " << p.observation_sequence;
      if (t.range_m < kNearRangeM) continue;
      out.errors_m.push_back(
          (Eigen::Vector3d(p.ecef_x_m, p.ecef_y_m, p.ecef_z_m) - t.point_ecef_m).norm());
      out.calibration_ids.insert(bus::FromFixed(p.calibration_id));
      out.versions.insert(p.calibration_version);
    }
    return out;
  }

  /// Waits until the position of the tracker's last target sighting arrived.
  void WaitForLastPosition(const Truth& truth, std::size_t from) {
    std::uint64_t last = 0;
    for (std::size_t i = 0; i < truth.run.truth.size(); ++i)
      if (truth.run.truth[i].reference_id.empty()) last = i + 1;
    ASSERT_TRUE(position_log_->WaitFor([&](const auto& samples) {
      for (std::size_t i = from; i < samples.size(); ++i)
        if (bus::ViewFixed(samples[i].tracker_id) == truth.tracker_id &&
            samples[i].observation_sequence == last)
          return true;
      return false;
    })) << "no position for the last target sighting (sequence "
        << last << ") of " << truth.tracker_id;
  }

  void Request(const std::string& request_id, const std::string& tracker, const std::string& model,
               std::uint32_t collect_count) {
    ldst_CalibrationRequest request{};
    ASSERT_TRUE(bus::CopyToFixed(request.request_id, request_id).ok());
    ASSERT_TRUE(bus::CopyToFixed(request.tracker_id, tracker).ok());
    request.model = msg::ModelToIdl(AttitudeModelFromName(model).value());
    std::string params;
    request.params = bus::BorrowForWrite(params);
    request.collect_count = collect_count;
    request.timeout_ms = 20000;
    request.created_ns = msg::NowNs();
    ASSERT_TRUE(requests_->writer.Write(request).ok());
    // The first progress reply says the run is collecting: sightings from now on count.
    ASSERT_TRUE(reply_log_->WaitFor([&](const auto& replies) {
      for (const auto& r : replies)
        if (bus::ViewFixed(r.request_id) == request_id) return true;
      return false;
    })) << "no reply to "
        << request_id;
  }

  struct FinalReply {
    int status_code = -100;
    std::string message, calibration_id;
    io::JsonValue result;
  };
  FinalReply Final(const std::string& request_id) {
    FinalReply out;
    reply_log_->WaitFor([&](const auto& replies) {
      for (const auto& r : replies) {
        if (bus::ViewFixed(r.request_id) != request_id || r.kind == ldst_CALIBRATION_REPLY_PROGRESS)
          continue;
        out.status_code = r.status_code;
        out.message = bus::FromDds(r.message);
        out.calibration_id = bus::FromFixed(r.calibration_id);
        auto parsed = io::ParseJson(bus::ViewDds(r.result));
        if (parsed.ok()) out.result = std::move(parsed).value();
        return true;
      }
      return false;
    });
    return out;
  }

  std::optional<msg::PublishedCalibration> LatestCalibration(const std::string& tracker) {
    calibration_log_->Poll();
    std::optional<msg::PublishedCalibration> found;
    for (const auto& s : calibration_log_->samples())
      if (bus::ViewFixed(s.tracker_id) == tracker) found = msg::CalibrationFromIdl(s);
    return found;
  }

  TempDir dir_;
  int domain_ = 0;
  std::string prefix_;
  std::optional<bus::Participant> participant_;
  std::optional<Endpoint<ldst_CalibrationRequest>> requests_;
  std::optional<Collector<ldst_TargetPosition>> position_log_;
  std::optional<Collector<ldst_CalibrationParameters>> calibration_log_;
  std::optional<Collector<ldst_CalibrationReply>> reply_log_;
  std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> services_;
};

TEST_F(BusE2eTest, SimulatedTrackerIsCalibratedOverTheBusAndLatePositioningReceivesIt) {
  const std::string tracker = prefix_ + "-a";
  const Truth truth = Simulated(tracker, "paper:12", 12);
  ChildProcess& positioning = StartPositioning("positioning-1");
  ChildProcess& calibration = StartCalibration();
  ASSERT_TRUE(position_log_->reader().WaitForWriters(1, kMaxWait).ok());

  // 1. Uncalibrated: the paper's condition 12 is several metres off at 1 km.
  std::size_t from = position_log_->samples().size();
  RunIngest("ingest-1", tracker, "paper:12", 12);
  WaitForLastPosition(truth, from);
  const NearErrors before = Errors(truth, from);
  ASSERT_GE(before.errors_m.size(), 20u);
  EXPECT_GT(before.min(), 5.0) << "uncalibrated error at ~1 km, max " << before.max();
  EXPECT_EQ(before.calibration_ids, (std::set<std::string>{""}));

  // 2. A calibration run over the bus: the next 100 reference sightings.
  Request(prefix_ + "-e2e-run-1", tracker, "paper", 100);
  RunIngest("ingest-2", tracker, "paper:12", 12);
  const FinalReply reply = Final(prefix_ + "-e2e-run-1");
  ASSERT_EQ(reply.status_code, 0) << reply.message << "\n" << calibration.Stderr();
  ASSERT_FALSE(reply.calibration_id.empty());
  EXPECT_EQ(Number(reply.result, "version"), 1);
  EXPECT_EQ(Number(reply.result.Find("report"), "sightings_used"), 100);
  ASSERT_TRUE(WaitUntil([&] { return LatestCalibration(tracker).has_value(); }));
  EXPECT_EQ(LatestCalibration(tracker)->calibration.calibration_id, reply.calibration_id);

  // 3. Calibrated: below 2 m at ~1 km, and the positions say which calibration.
  ASSERT_TRUE(positioning.WaitForLog("\"calibration_applied\"")) << positioning.Stderr();
  from = position_log_->samples().size();
  RunIngest("ingest-3", tracker, "paper:12", 12);
  WaitForLastPosition(truth, from);
  const NearErrors after = Errors(truth, from);
  ASSERT_GE(after.errors_m.size(), 20u);
  EXPECT_LT(after.median(), 2.0) << "calibrated error at ~1 km, min " << after.min() << ", max "
                                 << after.max();
  EXPECT_LT(after.max(), 3.0);
  EXPECT_EQ(after.calibration_ids, (std::set<std::string>{reply.calibration_id}));
  EXPECT_EQ(after.versions, (std::set<std::int64_t>{1}));
  std::printf(
      "error near 1 km (m): uncalibrated median %.2f [%.2f, %.2f], calibrated median %.2f [%.2f, "
      "%.2f]\n",
      before.median(), before.min(), before.max(), after.median(), after.min(), after.max());

  // 4. A positioning service started after the calibration was published receives it.
  ASSERT_EQ(positioning.Stop(), 0) << positioning.Stderr();
  ChildProcess& late = StartPositioning("positioning-late");
  ASSERT_TRUE(late.WaitForLog("\"calibration_applied\"")) << late.Stderr();
  ASSERT_TRUE(position_log_->reader().WaitForWriters(1, kMaxWait).ok());
  from = position_log_->samples().size();
  RunIngest("ingest-4", tracker, "paper:12", 12);
  WaitForLastPosition(truth, from);
  const NearErrors late_errors = Errors(truth, from);
  ASSERT_GE(late_errors.errors_m.size(), 20u);
  EXPECT_LT(late_errors.median(), 2.0);
  EXPECT_LT(late_errors.max(), 3.0);
  EXPECT_EQ(late_errors.calibration_ids, (std::set<std::string>{reply.calibration_id}));
}

TEST_F(BusE2eTest, TwoTrackersInOneDomainNeverMixDataOrCalibrations) {
  // Tracker B: another place, other errors and its own reference points (ids are catalog keys).
  WriteFile(dir_.File("tracker-b.json"), R"({
    "name": "e2e-b", "observer": {"lat_deg": 30.5, "lon_deg": 101.25, "height_m": 12},
    "references": [{"reference_id": "B1", "range_m": 250, "azimuth_deg": 40, "elevation_deg": 1},
                   {"reference_id": "B2", "range_m": 220, "azimuth_deg": 140, "elevation_deg": -0.5}],
    "errors": {"psi_e_rad": 0.0026, "psi_u_rad": -0.0044, "alpha_rad": -0.0026, "gamma_rad": 0.0026}
  })");
  const std::string tracker_a = prefix_ + "-a", tracker_b = prefix_ + "-b";
  const std::string scenario_b = dir_.File("tracker-b.json");
  // Other seeds too: their noise differs as well.
  const Truth truth_a = Simulated(tracker_a, "paper:12", 5),
              truth_b = Simulated(tracker_b, scenario_b, 6);
  StartPositioning("positioning");
  ChildProcess& calibration = StartCalibration();
  ASSERT_TRUE(position_log_->reader().WaitForWriters(1, kMaxWait).ok());

  Request(prefix_ + "-e2e-a", tracker_a, "paper", 100);
  Request(prefix_ + "-e2e-b", tracker_b, "paper", 100);
  std::size_t from = position_log_->samples().size();
  RunIngests({{"ingest-a", tracker_a, "paper:12", "5"}, {"ingest-b", tracker_b, scenario_b, "6"}});
  WaitForLastPosition(truth_a, from);
  WaitForLastPosition(truth_b, from);
  // Every position matches its own tracker's truth (checked in Errors()); the calibrations
  // arrive during this session, so near 1 km positions may already carry them.
  const NearErrors first_a = Errors(truth_a, from), first_b = Errors(truth_b, from);
  ASSERT_GE(first_a.errors_m.size(), 10u);
  ASSERT_GE(first_b.errors_m.size(), 10u);

  const FinalReply reply_a = Final(prefix_ + "-e2e-a"), reply_b = Final(prefix_ + "-e2e-b");
  ASSERT_EQ(reply_a.status_code, 0) << reply_a.message << "\n" << calibration.Stderr();
  ASSERT_EQ(reply_b.status_code, 0) << reply_b.message << "\n" << calibration.Stderr();
  EXPECT_NE(reply_a.calibration_id, reply_b.calibration_id);
  EXPECT_EQ(reply_a.result.GetStringOr("tracker_id", "").value(), tracker_a);
  EXPECT_EQ(reply_b.result.GetStringOr("tracker_id", "").value(), tracker_b);
  for (const auto& [errors, id] : {std::pair{&first_a, &reply_a.calibration_id},
                                   std::pair{&first_b, &reply_b.calibration_id}}) {
    for (const std::string& used : errors->calibration_ids)
      EXPECT_TRUE(used.empty() || used == *id) << used;
  }
  ASSERT_TRUE(
      WaitUntil([&] { return LatestCalibration(tracker_a) && LatestCalibration(tracker_b); }));
  // Each estimate is its own tracker's truth (a mixed data set would fit neither).
  for (const auto& [truth, reply] :
       {std::pair{&truth_a, &reply_a}, std::pair{&truth_b, &reply_b}}) {
    const auto published = LatestCalibration(truth->tracker_id);
    EXPECT_EQ(published->calibration.calibration_id, reply->calibration_id);
    EXPECT_EQ(published->version, 1);
    EXPECT_EQ(Number(reply->result.Find("report"), "sightings_used"), 100);
    const Eigen::Vector3d expected = PaperUnknownsOf(truth->run.truth.front().errors);
    const Eigen::Vector3d got = PaperUnknownsOf(published->calibration.values);
    EXPECT_LT((expected - got).cwiseAbs().maxCoeff(), 0.02 * geo::kPi / 180)
        << truth->tracker_id << ": " << got.transpose() << " vs " << expected.transpose();
  }

  from = position_log_->samples().size();
  RunIngests(
      {{"ingest-a2", tracker_a, "paper:12", "5"}, {"ingest-b2", tracker_b, scenario_b, "6"}});
  WaitForLastPosition(truth_a, from);
  WaitForLastPosition(truth_b, from);
  const NearErrors after_a = Errors(truth_a, from), after_b = Errors(truth_b, from);
  ASSERT_GE(after_a.errors_m.size(), 10u);
  ASSERT_GE(after_b.errors_m.size(), 10u);
  EXPECT_LT(after_a.median(), 2.0) << after_a.max();
  EXPECT_LT(after_b.median(), 2.0) << after_b.max();
  std::printf(
      "calibrated error near 1 km (m): tracker A median %.2f max %.2f, tracker B median %.2f max "
      "%.2f\n",
      after_a.median(), after_a.max(), after_b.median(), after_b.max());
  EXPECT_EQ(after_a.calibration_ids, (std::set<std::string>{reply_a.calibration_id}));
  EXPECT_EQ(after_b.calibration_ids, (std::set<std::string>{reply_b.calibration_id}));
}

}  // namespace
}  // namespace ldst::testing
