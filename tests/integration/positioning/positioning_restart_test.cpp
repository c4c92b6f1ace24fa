// A restart of ldst-positioning (SIGKILL, down for a while, started again with the same
// state_file) on loopback DDS against this test process, which plays an ingest (a transient-
// local Observation writer publishing target sightings at kRateHz) and a calibration service,
// and reads TargetPosition with a replay reader (so nothing the new process writes before this
// reader matched it is missed). Checked:
// - a 5 s outage inside the replay window: every observation published positioned exactly once
//   (0 missing, 0 duplicated), with the calibration, and the position chain
//   (previous_observation_sequence) unbroken across the restart; it prints
//     restart_figures: outage_ms=... published=... positioned=... missing=... duplicated=...
// - an outage longer than the window (LDST_REPLAY_WINDOW_S=1 at 100 Hz: 100 kept): what the
//   window lost is exactly the restart_missed counter and the restart_observations_missed log;
// - a second process on the same state file, and a file that is not one, are refused (exit 1,
//   the file named, and left as it is);
// - two processes with their own state files for one site (allowed) each position every
//   observation once: each position is on the bus twice, once per process (README: run one
//   positioning per tracker's observations; the gateway stores it once).

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>

#include <gtest/gtest.h>

#include "messages/messages.hpp"
#include "service_harness.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

constexpr int kRateHz = 200;

struct Figures {
  std::size_t published = 0, outage_published = 0, positioned = 0, missing = 0, duplicated = 0;
  std::size_t uncalibrated = 0, chain_breaks = 0;
  std::string missing_ranges;  ///< "a-b,c" of the sequences never positioned
};

class PositioningRestart : public ::testing::Test {
 protected:
  /// `window_s`: LDST_REPLAY_WINDOW_S for this process and the service (0 = the default).
  void Join(double window_s) {
    if (window_s > 0) {
      ::setenv("LDST_REPLAY_WINDOW_S", std::to_string(window_s).c_str(), 1);
      ::setenv("LDST_REPLAY_RATE_HZ", "100", 1);
    }
    domain_ = JoinTestDomain(&participant_);
    observations_.emplace(MakeWriter<ldst_Observation>(*participant_));
    calibrations_.emplace(MakeWriter<ldst_CalibrationParameters>(*participant_));
    // The positions are read in a participant with the default window (6000 per tracker): with
    // the test's small window, the burst the restarted service writes (the whole window at once)
    // would overflow a reader that keeps only that window, and look like a loss.
    ::unsetenv("LDST_REPLAY_WINDOW_S");
    ::unsetenv("LDST_REPLAY_RATE_HZ");
    auto reader_side = bus::Participant::Create(static_cast<dds_domainid_t>(domain_));
    ASSERT_TRUE(reader_side.ok()) << reader_side.status().ToString();
    position_participant_.emplace(std::move(reader_side).value());
    if (window_s > 0) {
      ::setenv("LDST_REPLAY_WINDOW_S", std::to_string(window_s).c_str(), 1);
      ::setenv("LDST_REPLAY_RATE_HZ", "100", 1);
    }
    positions_.emplace(*position_participant_, /*replay=*/true);
    status_log_.emplace(*participant_);
    tracker_ = "restart-" + std::to_string(::getpid());
    samples_ = TargetSightings(tracker_, 4000);
  }
  void TearDown() override {
    publishing_ = false;
    if (publisher_.joinable()) publisher_.join();
    if (service_) service_->Stop();
    ::unsetenv("LDST_REPLAY_WINDOW_S");
    ::unsetenv("LDST_REPLAY_RATE_HZ");
  }

  /// Target sightings only (no reference ones), sequence 1, 2, ..., stamps 1/kRateHz apart:
  /// the sequence numbers of what is published have no holes.
  static std::vector<ldst_Observation> TargetSightings(const std::string& tracker,
                                                       std::size_t count) {
    auto scenario = sim::PaperScenario(12);
    EXPECT_TRUE(scenario.ok());
    scenario->tracker_id = tracker;
    auto run = sim::Simulate(*scenario, 7);
    EXPECT_TRUE(run.ok());
    std::vector<const Observation*> targets;
    for (const Observation& o : run->observations)
      if (!o.reference_id.has_value() || o.reference_id->empty()) targets.push_back(&o);
    EXPECT_FALSE(targets.empty());
    std::vector<ldst_Observation> out;
    const std::int64_t start_ns = msg::NowNs();
    for (std::size_t i = 0; i < count && !targets.empty(); ++i) {
      ldst_Observation idl;
      EXPECT_TRUE(
          msg::ObservationToIdl(*targets[i % targets.size()], i + 1, &idl,
                                start_ns + static_cast<std::int64_t>(i) * 1'000'000'000 / kRateHz)
              .ok());
      out.push_back(idl);
    }
    return out;
  }

  void PublishCalibration() {
    msg::PublishedCalibration p;
    p.calibration.tracker_id = tracker_;
    p.calibration.calibration_id = "restart-cal";
    p.calibration.model = AttitudeModel::kTilt;
    p.calibration.values(Index(Param::kPsiE)) = 0.1 * geo::kPi / 180;
    p.calibration.covariance(Index(Param::kPsiE), Index(Param::kPsiE)) = 1e-10;
    p.calibration.estimated = MaskOf({Param::kPsiE});
    p.version = 1;
    p.created_ns = msg::NowNs();
    p.report_json = "{}";
    p.rank = 1;
    p.sightings_used = 10;
    bus::Owned<ldst_CalibrationParameters> sample;
    ASSERT_TRUE(msg::CalibrationToIdl(p, &sample).ok());
    ASSERT_TRUE(calibrations_->writer.Write(sample).ok());
  }

  void Start(const std::string& log_name) {
    service_.emplace(test_paths::kPositioning,
                     std::vector<std::string>{"--domain", std::to_string(domain_), "--log-level",
                                              "debug", "--state-file", state_file()},
                     dir_.File(log_name));
    ASSERT_TRUE(service_->started()) << service_->spawn_error();
    ASSERT_TRUE(service_->WaitForLog("\"event\":\"calibration_wait\"")) << service_->Stderr();
  }
  std::string state_file() const { return dir_.File("positioning.marks"); }

  /// Publishes samples_ at kRateHz from a thread, like an ingest, until Stop or the end.
  void StartPublishing() {
    publishing_ = true;
    publisher_ = std::thread([this] {
      const auto start = Clock::now();
      for (std::size_t i = 0; i < samples_.size() && publishing_; ++i) {
        std::this_thread::sleep_until(start + i * std::chrono::microseconds(1'000'000 / kRateHz));
        if (!observations_->writer.Write(samples_[i]).ok()) write_errors_++;
        published_ = i + 1;
      }
    });
  }
  /// Keeps taking positions for `d`: the replay reader keeps only the window per tracker (100
  /// samples with LDST_REPLAY_WINDOW_S=1), so it must not fall behind by more.
  void PollFor(std::chrono::milliseconds d) {
    const auto until = Clock::now() + d;
    while (Clock::now() < until) {
      positions_->Poll();
      std::this_thread::sleep_for(5ms);
    }
  }
  void StopPublishing() {
    publishing_ = false;
    publisher_.join();
  }

  /// Kills the service, leaves it down `down`, starts it again; the sequence range published
  /// meanwhile goes to *first / *last.
  void KillAndRestart(std::chrono::milliseconds down, std::uint64_t* first, std::uint64_t* last) {
    // Killed once it positions (a slow start, e.g. under a sanitizer, has no mark to restart
    // from otherwise).
    ASSERT_TRUE(positions_->WaitForCount(100)) << service_->Stderr();
    service_->Kill();
    *first = published_ + 1;
    PollFor(down);
    *last = published_;
    Start("positioning-2.log");
  }

  /// Counts what was published vs positioned, once every published sequence has a position
  /// or `timeout` passed.
  Figures Count(std::uint64_t outage_first, std::uint64_t outage_last,
                std::chrono::milliseconds timeout) {
    const std::size_t published = published_;
    std::map<std::uint64_t, std::size_t> times;
    positions_->WaitFor(
        [&](const auto& all) {
          times.clear();
          for (const auto& p : all)
            if (bus::ViewFixed(p.tracker_id) == tracker_) ++times[p.observation_sequence];
          return times.size() >= published;
        },
        timeout);
    PollFor(300ms);  // anything repeated would arrive meanwhile
    Figures f;
    f.published = published;
    f.outage_published = outage_last >= outage_first ? outage_last - outage_first + 1 : 0;
    times.clear();
    std::uint64_t previous = 0;
    for (const auto& p : positions_->samples()) {
      if (bus::ViewFixed(p.tracker_id) != tracker_) continue;
      ++times[p.observation_sequence];
      if (p.calibration_version != 1) ++f.uncalibrated;
      if (previous != 0 && p.previous_observation_sequence != previous) ++f.chain_breaks;
      previous = p.observation_sequence;
    }
    for (std::uint64_t s = 1; s <= published; ++s) {
      auto it = times.find(s);
      if (it == times.end()) {
        if (times.count(s - 1) != 0 || s == 1) {
          f.missing_ranges += (f.missing_ranges.empty() ? "" : ",") + std::to_string(s);
        }
        if (times.count(s + 1) != 0 && times.count(s - 1) == 0 && s > 1)
          f.missing_ranges += "-" + std::to_string(s);
        ++f.missing;
      } else {
        ++f.positioned;
        f.duplicated += it->second - 1;
      }
    }
    return f;
  }

  /// Starts the service (a calibration already published), publishes for `before`, kills it
  /// for `down`, publishes `after` the restart, stops and counts.
  Figures RunOutage(std::chrono::milliseconds before, std::chrono::milliseconds down,
                    std::chrono::milliseconds after, std::chrono::milliseconds count_timeout) {
    PublishCalibration();
    Start("positioning-1.log");
    EXPECT_TRUE(observations_->writer.WaitForReaders(1, kMaxWait).ok()) << service_->Stderr();
    StartPublishing();
    PollFor(before);
    std::uint64_t first = 0, last = 0;
    KillAndRestart(down, &first, &last);
    if (HasFatalFailure()) return {};
    PollFor(after);
    StopPublishing();
    return Count(first, last, count_timeout);
  }

  std::optional<std::uint64_t> Counter(const std::string& name) {
    status_log_->Poll();
    return CounterValue(status_log_->samples(), "positioning", name);
  }
  static void Print(const char* what, std::chrono::milliseconds down, const Figures& f,
                    std::uint64_t skipped, std::uint64_t missed) {
    std::printf(
        "restart_figures: %s outage_ms=%lld published=%zu outage_published=%zu positioned=%zu "
        "missing=%zu duplicated=%zu replay_skipped=%llu restart_missed=%llu uncalibrated=%zu "
        "chain_breaks=%zu missing_ranges=%s\n",
        what, static_cast<long long>(down.count()), f.published, f.outage_published, f.positioned,
        f.missing, f.duplicated, static_cast<unsigned long long>(skipped),
        static_cast<unsigned long long>(missed), f.uncalibrated, f.chain_breaks,
        f.missing_ranges.empty() ? "none" : f.missing_ranges.c_str());
    std::fflush(stdout);
  }

  TempDir dir_;
  int domain_ = 0;
  std::string tracker_;
  std::optional<bus::Participant> participant_;
  std::optional<bus::Participant> position_participant_;
  std::optional<Endpoint<ldst_Observation>> observations_;
  std::optional<Endpoint<ldst_CalibrationParameters>> calibrations_;
  std::optional<Collector<ldst_TargetPosition>> positions_;
  std::optional<Collector<ldst_ProcessStatus>> status_log_;
  std::optional<ChildProcess> service_;
  std::vector<ldst_Observation> samples_;
  std::thread publisher_;
  std::atomic<bool> publishing_{false};
  std::atomic<std::size_t> published_{0};
  std::atomic<int> write_errors_{0};
};

TEST_F(PositioningRestart, AFiveSecondOutageIsPositionedOnceAfterTheRestart) {
  Join(0);
  const auto down = 5000ms;
  const Figures f = RunOutage(2s, down, 2s, 15s);
  if (HasFatalFailure()) return;
  // The heartbeat with the counters after everything was taken.
  std::optional<std::uint64_t> skipped, missed;
  WaitUntil(
      [&] {
        skipped = Counter("replay_skipped");
        missed = Counter("restart_missed");
        return skipped.has_value() && *skipped > 0;
      },
      5s, 50ms);
  Print("inside_window", down, f, skipped.value_or(0), missed.value_or(0));
  EXPECT_EQ(write_errors_.load(), 0);
  EXPECT_GT(f.published, std::size_t{kRateHz} * 8);
  EXPECT_GT(f.outage_published, std::size_t{kRateHz} * 4) << "the outage published too little";
  EXPECT_EQ(f.missing, 0u) << service_->Stderr();
  EXPECT_EQ(f.duplicated, 0u) << service_->Stderr();
  EXPECT_EQ(f.positioned, f.published);
  EXPECT_EQ(f.uncalibrated, 0u) << "replayed observations positioned before the calibration came";
  EXPECT_EQ(f.chain_breaks, 0u) << "previous_observation_sequence broken across the restart";
  // What the first process had positioned came again in the window and was skipped.
  EXPECT_GT(skipped.value_or(0), 100u);
  EXPECT_EQ(missed.value_or(1), 0u);
}

TEST_F(PositioningRestart, AnOutageLongerThanTheWindowCountsWhatItLost) {
  Join(1.0);  // 100 observations kept per tracker: 0.5 s at kRateHz
  const auto down = 2500ms;
  const Figures f = RunOutage(1s, down, 1s, 5s);
  if (HasFatalFailure()) return;
  std::optional<std::uint64_t> missed;
  WaitUntil(
      [&] {
        missed = Counter("restart_missed");
        return missed.has_value() && *missed > 0;
      },
      5s, 50ms);
  Print("window_overrun", down, f, Counter("replay_skipped").value_or(0), missed.value_or(0));
  EXPECT_GT(f.missing, 0u) << "the outage fitted the window: nothing to count";
  EXPECT_EQ(missed.value_or(0), f.missing) << "every lost observation counted, no other";
  EXPECT_EQ(f.duplicated, 0u);
  EXPECT_NE(service_->Stderr().find("\"event\":\"restart_observations_missed\""), std::string::npos)
      << service_->Stderr();
}

TEST_F(PositioningRestart, OneStateFileServesOneProcessAndAForeignFileIsRefused) {
  Join(0);
  Start("positioning-1.log");
  ChildProcess second(test_paths::kPositioning,
                      {"--domain", std::to_string(domain_), "--state-file", state_file()},
                      dir_.File("positioning-second.log"));
  EXPECT_EQ(second.Wait(), 1) << second.Stderr();
  EXPECT_NE(second.Stderr().find("locked by another process"), std::string::npos)
      << second.Stderr();
  EXPECT_NE(second.Stderr().find(state_file()), std::string::npos) << second.Stderr();
  EXPECT_TRUE(service_->running()) << "the first process must keep running";

  const std::string foreign = dir_.File("foreign.db");
  WriteFile(foreign, std::string(4096, 'x'));
  ChildProcess refused(test_paths::kPositioning,
                       {"--domain", std::to_string(domain_), "--state-file", foreign},
                       dir_.File("positioning-foreign.log"));
  EXPECT_EQ(refused.Wait(), 1) << refused.Stderr();
  EXPECT_NE(refused.Stderr().find("not a positioning state file"), std::string::npos)
      << refused.Stderr();
  EXPECT_EQ(ReadFile(foreign), std::string(4096, 'x')) << "the refused file was changed";
}

}  // namespace
}  // namespace ldst::testing

namespace ldst::testing {
namespace {

TEST_F(PositioningRestart, TwoProcessesWithTheirOwnFilesEachPositionEverythingOnce) {
  Join(0);
  PublishCalibration();
  Start("positioning-1.log");
  ChildProcess other(
      test_paths::kPositioning,
      {"--domain", std::to_string(domain_), "--state-file", dir_.File("other.marks")},
      dir_.File("positioning-other.log"));
  ASSERT_TRUE(other.WaitForLog("\"event\":\"calibration_wait\"")) << other.Stderr();
  ASSERT_TRUE(observations_->writer.WaitForReaders(2, kMaxWait).ok());
  ASSERT_TRUE(positions_->reader().WaitForWriters(2, kMaxWait).ok());
  StartPublishing();
  PollFor(1s);
  StopPublishing();
  const std::size_t published = published_;
  std::map<std::uint64_t, std::size_t> times;
  positions_->WaitFor(
      [&](const auto& all) {
        std::size_t n = 0;
        for (const auto& p : all) n += bus::ViewFixed(p.tracker_id) == tracker_;
        return n >= 2 * published;
      },
      10s);
  PollFor(300ms);
  for (const auto& p : positions_->samples())
    if (bus::ViewFixed(p.tracker_id) == tracker_) ++times[p.observation_sequence];
  std::size_t twice = 0;
  for (const auto& [sequence, n] : times) twice += n == 2;
  std::printf("two_processes: published=%zu positioned=%zu positioned_by_both=%zu\n", published,
              times.size(), twice);
  EXPECT_EQ(times.size(), published);
  EXPECT_EQ(twice, published) << "each of the two processes positions every observation once";
  EXPECT_EQ(other.Stop(), 0) << other.Stderr();
}

}  // namespace
}  // namespace ldst::testing
