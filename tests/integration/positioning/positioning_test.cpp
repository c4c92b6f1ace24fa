// ldst-positioning as a real process on loopback DDS: this test publishes Observations (made
// with sim::Simulate) and CalibrationParameters and checks the TargetPositions it publishes
// against LocateTarget, the late-joiner calibration, calibration switching, many trackers,
// validation, --help, bad config and SIGTERM. Each test has its own random domain id.

#include "model/positioning.hpp"

#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "messages/messages.hpp"
#include "service_harness.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

constexpr std::int64_t kSessionStartNs = 1'700'000'000'000'000'000;

class PositioningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = JoinTestDomain(&participant_);
    observations_.emplace(MakeWriter<ldst_Observation>(*participant_));
    calibrations_.emplace(MakeWriter<ldst_CalibrationParameters>(*participant_));
    position_log_.emplace(*participant_);
    status_log_.emplace(*participant_);
    tracker_ = "pos-" + std::to_string(::getpid());
  }
  void TearDown() override {
    if (service_) {
      EXPECT_EQ(service_->Stop(), 0) << "ldst-positioning did not exit 0 on SIGTERM\n"
                                     << service_->Stderr();
      service_.reset();
    }
  }

  void StartService(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--domain", std::to_string(domain_), "--log-level", "debug"};
    args.insert(args.end(), extra.begin(), extra.end());
    service_.emplace(test_paths::kPositioning, args, dir_.File("positioning.log"));
    ASSERT_TRUE(service_->started()) << service_->spawn_error();
    ASSERT_TRUE(observations_->writer.WaitForReaders(1, kMaxWait).ok()) << service_->Stderr();
    ASSERT_TRUE(position_log_->reader().WaitForWriters(1, kMaxWait).ok()) << service_->Stderr();
    // Matching is seen from each side at its own time: until the service's reader knows our
    // writer, what we write is not delivered to it (volatile). The service logs that moment.
    ASSERT_TRUE(service_->WaitForWritersMatched({"observation_writers"})) << service_->Stderr();
  }

  /// Simulated observations of paper condition `condition` for `tracker`, as topic samples with
  /// sequence 1, 2, ... and stamp_ns = session start + stamp_s.
  static std::vector<ldst_Observation> Simulated(const std::string& tracker, int condition,
                                                 std::uint64_t seed, std::size_t count) {
    auto scenario = sim::PaperScenario(condition);
    EXPECT_TRUE(scenario.ok());
    scenario->tracker_id = tracker;
    auto run = sim::Simulate(*scenario, seed);
    EXPECT_TRUE(run.ok()) << run.status().ToString();
    std::vector<ldst_Observation> out;
    for (std::size_t i = 0; i < run->observations.size() && out.size() < count; ++i) {
      const Observation& o = run->observations[i];
      ldst_Observation idl;
      EXPECT_TRUE(
          msg::ObservationToIdl(o, i + 1, &idl, kSessionStartNs + std::llround(o.stamp_s * 1e9))
              .ok());
      // Each OBS_* bit on some of the samples, so that carrying each over is checked.
      idl.flags = ldst_OBS_SIMULATED | (i % 3 == 1 ? ldst_OBS_POSE_EXTRAPOLATED : 0u) |
                  (i % 4 == 2 ? ldst_OBS_WEAK_SIGNAL : 0u);
      out.push_back(idl);
    }
    return out;
  }

  /// Publishes in chunks of 50 and waits for each chunk's positions before the next, so the
  /// live keep-last history of this reader (kTargetPositions, LiveDepth() per tracker) can never
  /// overflow.
  /// `include_references`: reference sightings are positioned too.
  void Publish(const std::vector<ldst_Observation>& samples, bool include_references = false) {
    std::size_t expected = OwnPositions();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      ASSERT_TRUE(observations_->writer.Write(samples[i]).ok());
      if (include_references || bus::ViewFixed(samples[i].reference_id).empty()) ++expected;
      if (i % 50 == 49 || i + 1 == samples.size()) {
        ASSERT_TRUE(WaitForOwnPositions(expected))
            << OwnPositions() << " of " << expected << " positions\n"
            << service_->Stderr();
      }
    }
  }

  /// Publishes a calibration and waits until the service's reader acknowledged it.
  void PublishCalibration(const msg::PublishedCalibration& calibration) {
    bus::Owned<ldst_CalibrationParameters> sample;
    ASSERT_TRUE(msg::CalibrationToIdl(calibration, &sample).ok());
    ASSERT_TRUE(calibrations_->writer.Write(sample).ok());
    if (service_) {
      ASSERT_TRUE(calibrations_->writer.WaitForReaders(1, kMaxWait).ok());
      ASSERT_TRUE(calibrations_->writer.WaitForAcks(kMaxWait).ok());
    }
  }

  static msg::PublishedCalibration MakeCalibration(const std::string& tracker,
                                                   const std::string& id, std::int64_t version,
                                                   double scale) {
    msg::PublishedCalibration p;
    p.calibration.tracker_id = tracker;
    p.calibration.calibration_id = id;
    p.calibration.model = AttitudeModel::kTilt;
    p.calibration.values(Index(Param::kPsiE)) = scale * 0.1 * geo::kPi / 180;
    p.calibration.values(Index(Param::kPsiU)) = -scale * 0.2 * geo::kPi / 180;
    p.calibration.values(Index(Param::kAlpha)) = -scale * 0.2 * geo::kPi / 180;
    p.calibration.values(Index(Param::kGamma)) = scale * 0.2 * geo::kPi / 180;
    for (Param q : {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma})
      p.calibration.covariance(Index(q), Index(q)) = std::pow(1e-5 * (1 + scale), 2);
    p.calibration.covariance(Index(Param::kPsiE), Index(Param::kAlpha)) = 1e-11;
    p.calibration.covariance(Index(Param::kAlpha), Index(Param::kPsiE)) = 1e-11;
    p.calibration.estimated = MaskOf({Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma});
    p.version = version;
    p.created_ns = msg::NowNs();
    p.report_json = "{}";
    p.rank = 4;
    p.sightings_used = 100;
    return p;
  }

  /// Checks one received position against LocateTarget of the observation it says it came from.
  static void ExpectMatches(const ldst_TargetPosition& got, const ldst_Observation& sent,
                            const msg::PublishedCalibration* calibration) {
    const Observation o = msg::ObservationFromIdl(sent);
    const TargetLocator locator(calibration ? calibration->calibration.values
                                            : ParamVector::Zero());
    // Uncalibrated positions carry the tracker's prior attitude and installation uncertainty
    // (the service's default uncalibrated_*_sigma_deg, 0.2 deg), not sensor noise alone.
    static const ParamMatrix kUncalibrated = UncalibratedCovariance(UncalibratedPrior{});
    LocateOptions options;
    options.calibration_covariance =
        calibration ? &calibration->calibration.covariance : &kUncalibrated;
    auto fix = LocateTarget(o, locator, options);
    ASSERT_TRUE(fix.ok());
    const Eigen::Vector3d ecef(got.ecef_x_m, got.ecef_y_m, got.ecef_z_m);
    EXPECT_LT((ecef - fix->ecef_m).norm(), 1e-6) << "sequence " << sent.sequence;
    EXPECT_NEAR(got.lat_deg, fix->geodetic.lat_deg, 1e-11);
    EXPECT_NEAR(got.lon_deg, fix->geodetic.lon_deg, 1e-11);
    EXPECT_NEAR(got.height_m, fix->geodetic.height_m, 1e-6);
    EXPECT_LT((msg::CovarianceOf(got) - fix->covariance_enu_m2).norm(), 1e-9);
    EXPECT_EQ(got.stamp_ns, sent.stamp_ns);
    EXPECT_EQ(bus::ViewFixed(got.tracker_id), bus::ViewFixed(sent.tracker_id));
    EXPECT_EQ(bus::ViewFixed(got.target_id), bus::ViewFixed(sent.target_id));
    EXPECT_TRUE(got.flags & ldst_TARGET_COVARIANCE_VALID);
    const auto carried = [&](std::uint32_t obs_bit, std::uint32_t target_bit) {
      EXPECT_EQ((got.flags & target_bit) != 0, (sent.flags & obs_bit) != 0)
          << "observation flags " << sent.flags << ", position flags " << got.flags;
    };
    carried(ldst_OBS_POSE_EXTRAPOLATED, ldst_TARGET_POSE_EXTRAPOLATED);
    carried(ldst_OBS_WEAK_SIGNAL, ldst_TARGET_WEAK_SIGNAL);
    carried(ldst_OBS_SIMULATED, ldst_TARGET_SIMULATED);
    if (calibration) {
      EXPECT_TRUE(got.flags & ldst_TARGET_CALIBRATED);
      EXPECT_EQ(bus::ViewFixed(got.calibration_id), calibration->calibration.calibration_id);
      EXPECT_EQ(got.calibration_version, calibration->version);
    } else {
      EXPECT_FALSE(got.flags & ldst_TARGET_CALIBRATED);
      EXPECT_EQ(bus::ViewFixed(got.calibration_id), "");
      EXPECT_EQ(got.calibration_version, 0);
    }
  }

  /// Positions received of this test's trackers (their ids start with tracker_): a stray
  /// process of another test on this host can never make a count come out right.
  std::size_t OwnPositions() {
    position_log_->Poll();
    std::size_t n = 0;
    for (const auto& p : position_log_->samples()) {
      const std::string_view id = bus::ViewFixed(p.tracker_id);
      n += id == tracker_ || (id.starts_with(tracker_) && id[tracker_.size()] == '-');
    }
    return n;
  }
  bool WaitForOwnPositions(std::size_t n) {
    return WaitUntil([&] { return OwnPositions() >= n; }, kMaxWait, 1ms);
  }

  static std::size_t Targets(const std::vector<ldst_Observation>& samples) {
    std::size_t n = 0;
    for (const auto& s : samples) n += bus::ViewFixed(s.reference_id).empty() ? 1 : 0;
    return n;
  }

  /// Positions received so far of `tracker` with observation_sequence in [first, last].
  std::map<std::uint64_t, ldst_TargetPosition> Received(const std::string& tracker,
                                                        std::uint64_t first, std::uint64_t last) {
    std::map<std::uint64_t, ldst_TargetPosition> out;
    for (const auto& p : position_log_->samples()) {
      if (bus::ViewFixed(p.tracker_id) == tracker && p.observation_sequence >= first &&
          p.observation_sequence <= last) {
        EXPECT_EQ(out.count(p.observation_sequence), 0u)
            << "duplicate position " << p.observation_sequence;
        out[p.observation_sequence] = p;
      }
    }
    return out;
  }

  /// Waits for the position of every target sighting in `sent`; checks each against LocateTarget.
  void ExpectAllPositioned(const std::vector<ldst_Observation>& sent,
                           const msg::PublishedCalibration* calibration) {
    const std::string tracker = bus::FromFixed(sent.front().tracker_id);
    const std::uint64_t first = sent.front().sequence, last = sent.back().sequence;
    const std::size_t expected = Targets(sent);
    ASSERT_TRUE(position_log_->WaitFor([&](const auto&) {
      return Received(tracker, first, last).size() >= expected;
    })) << "got "
        << Received(tracker, first, last).size() << " of " << expected << " positions\n"
        << service_->Stderr();
    const auto got = Received(tracker, first, last);
    EXPECT_EQ(got.size(), expected);
    for (const ldst_Observation& s : sent) {
      auto it = got.find(s.sequence);
      if (!bus::ViewFixed(s.reference_id).empty()) {
        EXPECT_EQ(it, got.end()) << "reference sighting " << s.sequence << " was positioned";
        continue;
      }
      ASSERT_NE(it, got.end()) << "no position for sequence " << s.sequence;
      ExpectMatches(it->second, s, calibration);
    }
  }

  std::optional<std::uint64_t> Counter(const std::string& name) {
    status_log_->Poll();
    return CounterValue(status_log_->samples(), "positioning", name);
  }

  TempDir dir_;
  int domain_ = 0;
  std::string tracker_;
  std::optional<bus::Participant> participant_;
  std::optional<Endpoint<ldst_Observation>> observations_;
  std::optional<Endpoint<ldst_CalibrationParameters>> calibrations_;
  std::optional<Collector<ldst_TargetPosition>> position_log_;
  std::optional<Collector<ldst_ProcessStatus>> status_log_;
  std::optional<ChildProcess> service_;
};

TEST_F(PositioningTest, UncalibratedPositionsEqualLocateTarget) {
  StartService();
  const auto sent = Simulated(tracker_, 5, 7, 400);  // paper:5 has reference sightings too
  ASSERT_GT(sent.size() - Targets(sent), 0u);
  Publish(sent);
  ExpectAllPositioned(sent, nullptr);
  ASSERT_TRUE(
      WaitUntil([&] { return Counter("positions_out").value_or(0) == Targets(sent); }, 5000ms));
  EXPECT_EQ(Counter("observations_in"), sent.size());
  EXPECT_EQ(Counter("references_skipped"), sent.size() - Targets(sent));
  EXPECT_EQ(Counter(tracker_ + "/positions_out"), Targets(sent));
  EXPECT_EQ(Counter("rejected_invalid"), 0u);
  EXPECT_EQ(Counter("sequence_gaps"), 0u);
}

TEST_F(PositioningTest, CalibrationPublishedBeforeStartIsReceivedAndApplied) {
  const auto calibration = MakeCalibration(tracker_, "cal-late-joiner", 3, 1.0);
  PublishCalibration(calibration);  // no positioning service yet: only the writer keeps it
  StartService();
  ASSERT_TRUE(calibrations_->writer.WaitForReaders(1, kMaxWait).ok());
  ASSERT_TRUE(calibrations_->writer.WaitForAcks(kMaxWait).ok());
  ASSERT_TRUE(service_->WaitForLog("\"calibration_applied\"", 5000ms)) << service_->Stderr();
  const auto sent = Simulated(tracker_, 12, 3, 300);
  Publish(sent);
  ExpectAllPositioned(sent, &calibration);
  EXPECT_TRUE(WaitUntil([&] { return Counter("calibrations_applied") == 1u; }, 5000ms));
}

TEST_F(PositioningTest, NewCalibrationAppliesFromTheNextObservationAndStaleOnesAreIgnored) {
  StartService();
  const auto sent = Simulated(tracker_, 12, 4, 800);
  const std::vector<ldst_Observation> part1(sent.begin(), sent.begin() + 200),
      part2(sent.begin() + 200, sent.begin() + 400), part3(sent.begin() + 400, sent.begin() + 600),
      part4(sent.begin() + 600, sent.end());
  Publish(part1);
  ExpectAllPositioned(part1, nullptr);

  const auto v1 = MakeCalibration(tracker_, "cal-v1", 1, 1.0);
  PublishCalibration(v1);
  Publish(part2);
  ExpectAllPositioned(part2, &v1);

  const auto v2 = MakeCalibration(tracker_, "cal-v2", 2, 0.5);
  PublishCalibration(v2);
  Publish(part3);
  ExpectAllPositioned(part3, &v2);

  // Same version, other id, created before v2 (a reordered or replayed older set): ignored.
  auto stale = MakeCalibration(tracker_, "cal-stale", 2, 3.0);
  stale.created_ns = v2.created_ns - 1'000'000'000;
  PublishCalibration(stale);
  const std::vector<ldst_Observation> part4a(part4.begin(), part4.begin() + 100),
      part4b(part4.begin() + 100, part4.end());
  Publish(part4a);
  ExpectAllPositioned(part4a, &v2);
  ASSERT_TRUE(service_->WaitForLog("\"calibration_ignored\"", 5000ms)) << service_->Stderr();

  // A lower version created later with a new id: the calibration store was reset and numbers
  // from 1 again. It replaces v2 (with a warning) instead of being ignored for good.
  auto after_reset = MakeCalibration(tracker_, "cal-after-reset", 1, 0.7);
  after_reset.created_ns = v2.created_ns + 1'000'000'000;
  PublishCalibration(after_reset);
  Publish(part4b);
  ExpectAllPositioned(part4b, &after_reset);
  ASSERT_TRUE(service_->WaitForLog("\"calibration_applied_after_reset\"", 5000ms))
      << service_->Stderr();
  EXPECT_TRUE(WaitUntil(
      [&] {
        return Counter("calibrations_applied") == 3u && Counter("calibrations_ignored") == 1u;
      },
      5000ms));
}

TEST_F(PositioningTest, ManyTrackersAtOnceKeepTheirOwnCalibrations) {
  StartService();
  const std::vector<std::string> trackers = {tracker_ + "-a", tracker_ + "-b", tracker_ + "-c"};
  std::vector<msg::PublishedCalibration> calibrations = {
      MakeCalibration(trackers[0], "cal-a", 1, 1.0), MakeCalibration(trackers[1], "cal-b", 5, 2.0)};
  for (const auto& c : calibrations) PublishCalibration(c);  // trackers[2] stays uncalibrated
  std::vector<std::vector<ldst_Observation>> sent;
  for (std::size_t t = 0; t < trackers.size(); ++t)
    sent.push_back(Simulated(trackers[t], 12, 10 + t, 300));
  // Interleaved, as three ingest processes would publish; in rounds of 30 whose positions are
  // awaited before the next (this reader keeps the last 100 per target).
  std::size_t expected = 0;
  for (std::size_t i = 0; i < 300; ++i) {
    for (std::size_t t = 0; t < trackers.size(); ++t) {
      ASSERT_TRUE(observations_->writer.Write(sent[t][i]).ok());
      if (bus::ViewFixed(sent[t][i].reference_id).empty()) ++expected;
    }
    if (i % 30 == 29) {
      ASSERT_TRUE(WaitForOwnPositions(expected)) << service_->Stderr();
    }
  }
  ExpectAllPositioned(sent[0], &calibrations[0]);
  ExpectAllPositioned(sent[1], &calibrations[1]);
  ExpectAllPositioned(sent[2], nullptr);
  ASSERT_TRUE(WaitUntil([&] { return Counter(trackers[2] + "/positions_out") == Targets(sent[2]); },
                        5000ms));
  for (std::size_t t = 0; t < trackers.size(); ++t) {
    EXPECT_EQ(Counter(trackers[t] + "/observations_in"), sent[t].size());
    EXPECT_EQ(Counter(trackers[t] + "/sequence_gaps"), 0u);
  }
}

TEST_F(PositioningTest, InvalidObservationsAreCountedAndLoggedWithTheFieldNeverPublished) {
  StartService();
  auto sent = Simulated(tracker_, 12, 5, 40);
  std::vector<ldst_Observation> targets;
  for (const auto& s : sent)
    if (bus::ViewFixed(s.reference_id).empty()) targets.push_back(s);
  ASSERT_GE(targets.size(), 7u);
  targets.resize(7);
  for (std::size_t i = 0; i < targets.size(); ++i) targets[i].sequence = i + 1;
  targets[0].range_m = std::nan("");
  targets[1].lat_deg = 95.0;
  targets[2].sigma_range_m = -1.0;
  targets[3].pitch_rad = 2.0;
  targets[4].stamp_ns = 0;
  std::memset(targets[5].tracker_id, 0, sizeof targets[5].tracker_id);
  // targets[6] is valid: it is published, so the service went on after the bad ones.
  for (const auto& t : targets) ASSERT_TRUE(observations_->writer.Write(t).ok());
  ASSERT_TRUE(WaitForOwnPositions(1)) << service_->Stderr();
  std::this_thread::sleep_for(200ms);
  const auto positioned = Received(tracker_, 1, 7);
  ASSERT_EQ(positioned.size(), 1u);
  EXPECT_EQ(positioned.begin()->first, 7u);
  ASSERT_TRUE(WaitUntil([&] { return Counter("rejected_invalid") == 6u; }, 5000ms))
      << service_->Stderr();
  EXPECT_EQ(Counter(tracker_ + "/rejected_invalid"), 5u);  // one had no tracker id
  EXPECT_EQ(Counter("positions_out"), 1u);
  const std::string log = service_->Stderr();
  for (const char* field :
       {"range_m", "lat_deg", "sigma_range_m", "pitch_rad", "stamp_ns", "tracker_id"}) {
    EXPECT_NE(log.find("\"event\":\"observation_rejected\""), std::string::npos);
    EXPECT_NE(log.find(std::string("\"field\":\"") + field + "\""), std::string::npos)
        << field << "\n"
        << log;
  }
}

TEST_F(PositioningTest, IncludeReferencesFlagPublishesReferenceSightingsToo) {
  StartService({"--include-references", "1"});
  const auto sent = Simulated(tracker_, 5, 8, 200);
  Publish(sent, /*include_references=*/true);
  ASSERT_TRUE(WaitForOwnPositions(sent.size())) << OwnPositions() << " of " << sent.size();
  std::size_t references = 0;
  for (const auto& [sequence, p] : Received(tracker_, 1, sent.size())) {
    const ldst_Observation& o = sent.at(sequence - 1);
    ExpectMatches(p, o, nullptr);
    references += bus::ViewFixed(o.reference_id).empty() ? 0 : 1;
  }
  EXPECT_EQ(references, sent.size() - Targets(sent));
  EXPECT_GT(references, 0u);
}

TEST(PositioningProcess, HelpBadFlagsBadConfigAndSigterm) {
  TempDir dir;
  {
    ChildProcess help(test_paths::kPositioning, {"--help"}, dir.File("help.log"));
    EXPECT_EQ(help.Wait(), 0);
    const std::string text = help.Stderr();
    for (const char* word : {"--config", "--domain", "--log-level", "--include-references",
                             "take_batch", "include_references", "status_period_ms"})
      EXPECT_NE(text.find(word), std::string::npos) << word << "\n" << text;
  }
  {
    ChildProcess bad(test_paths::kPositioning, {"--domain", "x"}, dir.File("flag.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("--domain"), std::string::npos) << bad.Stderr();
  }
  WriteFile(dir.File("unknown.json"), R"({"take_batch": 10, "tkae_batch": 3})");
  {
    ChildProcess bad(test_paths::kPositioning, {"--config", dir.File("unknown.json")},
                     dir.File("unknown.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("positioning.tkae_batch: unknown member"), std::string::npos)
        << bad.Stderr();
  }
  WriteFile(dir.File("type.json"), R"({"include_references": "yes"})");
  {
    ChildProcess bad(test_paths::kPositioning, {"--config", dir.File("type.json")},
                     dir.File("type.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("positioning.include_references"), std::string::npos)
        << bad.Stderr();
  }
  WriteFile(dir.File("range.json"), R"({"take_batch": 0})");
  {
    ChildProcess bad(test_paths::kPositioning, {"--config", dir.File("range.json")},
                     dir.File("range.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("positioning.take_batch"), std::string::npos) << bad.Stderr();
  }
  WriteFile(dir.File("prior.json"), R"({"uncalibrated_attitude_sigma_deg": -0.5})");
  {
    ChildProcess bad(test_paths::kPositioning, {"--config", dir.File("prior.json")},
                     dir.File("prior.log"));
    EXPECT_EQ(bad.Wait(), 2);
    EXPECT_NE(bad.Stderr().find("positioning.uncalibrated_attitude_sigma_deg"), std::string::npos)
        << bad.Stderr();
  }
  {
    ChildProcess bad(test_paths::kPositioning, {"--config", dir.File("missing.json")},
                     dir.File("missing.log"));
    EXPECT_EQ(bad.Wait(), 2);
  }
  WriteFile(dir.File("good.json"),
            R"({"log_level": "warn", "take_batch": 64, "status_period_ms": 200})");
  ChildProcess service(test_paths::kPositioning,
                       {"--config", dir.File("good.json"), "--domain",
                        std::to_string(RandomDomain()), "--log-level", "info"},
                       dir.File("run.log"));
  ASSERT_TRUE(service.WaitForLog("\"event\":\"started\"", 10000ms))
      << service.Stderr();  // --log-level wins
  EXPECT_NE(service.Stderr().find("\"take_batch\":64"), std::string::npos) << service.Stderr();
  EXPECT_EQ(service.Stop(), 0) << service.Stderr();
  EXPECT_NE(service.Stderr().find("\"event\":\"stopping\""), std::string::npos);
}

}  // namespace
}  // namespace ldst::testing
