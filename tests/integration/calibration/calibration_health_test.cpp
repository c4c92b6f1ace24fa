// Calibration health through the real ldst-calibration process on loopback DDS (issue 24): the
// service calibrates a tracker from a simulated session (sim/knock_scenario.hpp), then tests the
// tracker's live reference sightings against that calibration. Undisturbed sightings leave it
// RUNNING; after a 0.25 deg knock of the LDS mount the process goes DEGRADED within five
// sightings, naming the tracker and the reason in ProcessStatus.message and .trackers, and counts
// health_alarms (also per tracker); a new calibration from the knocked sightings clears it.

#include <gtest/gtest.h>

#include "messages/messages.hpp"
#include "service/status.hpp"
#include "service_harness.hpp"
#include "sim/knock_scenario.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

constexpr std::int64_t kSessionStartNs = 1'700'000'000'000'000'000;

class CalibrationHealthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = JoinTestDomain(&participant_);
    observations_.emplace(MakeWriter<ldst_Observation>(*participant_));
    catalog_.emplace(MakeWriter<ldst_ReferencePoint>(*participant_));
    requests_.emplace(MakeWriter<ldst_CalibrationRequest>(*participant_));
    reply_log_.emplace(*participant_);
    status_log_.emplace(*participant_);
    tracker_ = "health-" + std::to_string(::getpid());
    sim::KnockSettings settings = sim::DefaultKnockSettings(Param::kAlpha, 0.25);
    settings.base.tracker_id = tracker_;
    settings.before_s = 40.0;
    settings.after_s = 40.0;
    auto run = sim::SimulateKnock(settings, 5);
    ASSERT_TRUE(run.ok()) << run.status().ToString();
    run_ = std::move(run).value();
    std::uint64_t sequence = 0;
    for (const std::vector<Observation>* part : {&run_.calibration, &run_.live}) {
      for (const Observation& o : *part) {
        ldst_Observation idl;
        ASSERT_TRUE(msg::ObservationToIdl(o, ++sequence, &idl,
                                          kSessionStartNs + std::llround(o.stamp_s * 1e9))
                        .ok());
        (part == &run_.calibration ? session_ : live_).push_back(idl);
      }
    }
    WriteFile(dir_.File("calibration.json"), R"({"status_period_ms": 100})");
    service_.emplace(test_paths::kCalibration,
                     std::vector<std::string>{
                         "--domain", std::to_string(domain_), "--db", dir_.File("calibration.db"),
                         "--config", dir_.File("calibration.json"), "--log-level", "debug"},
                     dir_.File("calibration.log"));
    ASSERT_TRUE(service_->started()) << service_->spawn_error();
    ASSERT_TRUE(requests_->writer.WaitForReaders(1, kMaxWait).ok()) << service_->Log();
    ASSERT_TRUE(observations_->writer.WaitForReaders(1, kMaxWait).ok()) << service_->Log();
    ASSERT_TRUE(reply_log_->reader().WaitForWriters(1, kMaxWait).ok()) << service_->Log();
    ASSERT_TRUE(service_->WaitForWritersMatched({"observation_writers", "request_writers"}))
        << service_->Log();
    for (const ReferencePoint& r : run_.references) {
      ldst_ReferencePoint idl;
      ASSERT_TRUE(msg::ReferencePointToIdl(r, false, &idl).ok());
      ASSERT_TRUE(catalog_->writer.Write(idl).ok());
    }
    ASSERT_TRUE(catalog_->writer.WaitForReaders(1, kMaxWait).ok());
    ASSERT_TRUE(catalog_->writer.WaitForAcks(kMaxWait).ok());
  }
  void TearDown() override {
    if (service_) {
      EXPECT_EQ(service_->Terminate(), 0) << service_->Log();
      service_.reset();
    }
  }

  void Publish(const std::vector<ldst_Observation>& all, std::size_t first, std::size_t count) {
    for (std::size_t i = first; i < first + count; ++i)
      ASSERT_TRUE(observations_->writer.Write(all.at(i)).ok());
    ASSERT_TRUE(observations_->writer.WaitForAcks(kMaxWait).ok());
  }

  /// A window RUN over [start, end) (tilt model); the final reply's status code.
  int Calibrate(const std::string& id, std::int64_t start_ns, std::int64_t end_ns) {
    ldst_CalibrationRequest request{};
    const std::string request_id = tracker_ + ":" + id, params;
    EXPECT_TRUE(bus::CopyToFixed(request.request_id, request_id).ok());
    EXPECT_TRUE(bus::CopyToFixed(request.tracker_id, tracker_).ok());
    EXPECT_TRUE(bus::CopyToFixed(request.model, "tilt").ok());
    request.params = bus::BorrowForWrite(params);
    request.window_start_ns = start_ns;
    request.window_end_ns = end_ns;
    request.created_ns = msg::NowNs();
    EXPECT_TRUE(requests_->writer.Write(request).ok());
    std::optional<int> code;
    reply_log_->WaitFor([&](const auto& samples) {
      for (const auto& r : samples) {
        if (bus::ViewFixed(r.request_id) == request_id && r.kind == ldst_CALIBRATION_REPLY_FINAL)
          code = r.status_code;
      }
      return code.has_value();
    });
    EXPECT_TRUE(code.has_value()) << service_->Log();
    return code.value_or(-1);
  }

  /// The latest calibration ProcessStatus once its health_tests counter reached `tests`.
  const ldst_ProcessStatus* StatusAfterTests(std::uint64_t tests) {
    const ldst_ProcessStatus* found = nullptr;
    status_log_->WaitFor([&](const auto& samples) {
      found = nullptr;
      for (auto it = samples.rbegin(); it != samples.rend(); ++it) {
        if (bus::ViewFixed(it->process_kind) != "calibration") continue;
        const std::optional<std::uint64_t> done =
            CounterValue(status_log_->samples(), "calibration", "health_tests");
        if (done && *done >= tests) found = &*it;
        break;
      }
      return found != nullptr;
    });
    return found;
  }
  std::uint64_t CounterNow(const std::string& name) {
    return CounterValue(status_log_->samples(), "calibration", name).value_or(0);
  }

  TempDir dir_;
  int domain_ = 0;
  std::string tracker_;
  sim::KnockRun run_;
  std::vector<ldst_Observation> session_, live_;
  std::optional<bus::Participant> participant_;
  std::optional<Endpoint<ldst_Observation>> observations_;
  std::optional<Endpoint<ldst_ReferencePoint>> catalog_;
  std::optional<Endpoint<ldst_CalibrationRequest>> requests_;
  std::optional<Collector<ldst_CalibrationReply>> reply_log_;
  std::optional<Collector<ldst_ProcessStatus>> status_log_;
  std::optional<ChildProcess> service_;
};

TEST_F(CalibrationHealthTest, KnockedMountDegradesTheStatusWithinFiveSightings) {
  // The session, then its calibration: until it is current nothing is tested.
  Publish(session_, 0, session_.size());
  ASSERT_EQ(Calibrate("session", session_.front().stamp_ns, session_.back().stamp_ns + 1), 0);

  // Undisturbed live sightings: tested, no alarm, RUNNING with no tracker listed.
  const std::size_t knock = run_.knock_index;
  Publish(live_, 0, knock);
  const ldst_ProcessStatus* status = StatusAfterTests(knock);
  ASSERT_NE(status, nullptr) << service_->Log();
  EXPECT_EQ(CounterNow("health_alarms"), 0u) << service_->Log();
  EXPECT_EQ(status->state, static_cast<std::int32_t>(service::ProcessState::kRunning));
  EXPECT_EQ(status->trackers._length, 0u);

  // The knocked sightings one by one, until the alarm.
  std::size_t delay = 0;
  for (std::size_t k = 0; k < 10 && delay == 0; ++k) {
    Publish(live_, knock + k, 1);
    ASSERT_NE(StatusAfterTests(knock + k + 1), nullptr) << service_->Log();
    if (CounterNow("health_alarms") > 0) delay = k + 1;
  }
  ASSERT_GE(delay, 1u) << "no alarm in 10 knocked sightings\n" << service_->Log();
  EXPECT_LE(delay, 5u);
  EXPECT_EQ(CounterNow(tracker_ + "/health_alarms"), 1u);
  ASSERT_TRUE(status_log_->WaitFor([&](const auto& samples) {
    const auto& last = samples.back();
    return bus::ViewFixed(last.process_kind) == "calibration" &&
           last.state == static_cast<std::int32_t>(service::ProcessState::kDegraded);
  })) << service_->Log();
  status = &status_log_->samples().back();
  const std::string message = bus::FromDds(status->message);
  EXPECT_NE(message.find(tracker_ + ": calibration health"), std::string::npos) << message;
  ASSERT_EQ(status->trackers._length, 1u);
  const ldst_TrackerHealth& listed = status->trackers._buffer[0];
  EXPECT_EQ(bus::ViewFixed(listed.tracker_id), tracker_);
  EXPECT_EQ(listed.state, static_cast<std::int32_t>(service::ProcessState::kDegraded));
  EXPECT_NE(bus::ViewFixed(listed.reason).find("recalibrate"), std::string::npos);
  EXPECT_TRUE(service_->WaitForLog("calibration_health_alarm"));

  // A new calibration from the knocked mount's sightings clears it.
  const std::size_t sent = knock + delay;
  Publish(live_, sent, live_.size() - sent);
  ASSERT_EQ(Calibrate("after-knock", live_[knock].stamp_ns, live_.back().stamp_ns + 1), 0);
  ASSERT_TRUE(status_log_->WaitFor([&](const auto& samples) {
    const auto& last = samples.back();
    return bus::ViewFixed(last.process_kind) == "calibration" &&
           last.state == static_cast<std::int32_t>(service::ProcessState::kRunning) &&
           last.trackers._length == 0;
  })) << service_->Log();
  EXPECT_TRUE(service_->WaitForLog("calibration_health_cleared"));
}

}  // namespace
}  // namespace ldst::testing
