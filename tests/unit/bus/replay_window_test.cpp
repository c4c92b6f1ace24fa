// The site's replay window (bus/replay_window.hpp) and what it does to the kObservations /
// kTargetPositions QoS: writers and replay readers keep Depth() per tracker (the key is
// tracker_id, so all targets of a tracker share one window), live readers are volatile and
// receive no history.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "bus_test_env.hpp"

namespace ldst::bus {
namespace {

using namespace std::chrono_literals;
using testing::UniqueTopic;

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { ::setenv(name, value, 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

TEST(ReplayWindow, DepthIsTimeTimesRateRoundedUp) {
  ReplayWindow w;
  EXPECT_EQ(w.Depth(), 6000);  // 60 s at 100 Hz
  w.window_s = 0.25;
  w.rate_hz = 10;
  EXPECT_EQ(w.Depth(), 3);
  w.window_s = 1e-6;
  EXPECT_EQ(w.Depth(), 1);
  EXPECT_EQ(w.MaxSamples(), 64);
  EXPECT_EQ(w.MaxBytes(), 64 * kReplaySampleBytes);
}

TEST(ReplayWindow, EnvironmentIsParsedAndBounded) {
  {
    ScopedEnv a(kReplayWindowVariable, "2.5");
    ScopedEnv b(kReplayRateVariable, "40");
    ScopedEnv c(kReplayMaxTrackersVariable, "3");
    Result<ReplayWindow> w = ReplayWindowFromEnvironment();
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    EXPECT_EQ(w->Depth(), 100);
    EXPECT_EQ(w->max_trackers, 3);
  }
  for (const char* bad : {"0", "-1", "abc", "1e9", "nan", "5s"}) {
    ScopedEnv a(kReplayWindowVariable, bad);
    Result<ReplayWindow> w = ReplayWindowFromEnvironment();
    ASSERT_FALSE(w.ok()) << bad;
    EXPECT_EQ(w.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(w.status().message().find(kReplayWindowVariable), std::string::npos)
        << w.status().message();
  }
  {
    ScopedEnv a(kReplayMaxTrackersVariable, "2.5");
    EXPECT_FALSE(ReplayWindowFromEnvironment().ok());
  }
  {
    // 300 s at 10 kHz for 64 trackers: 3,000,000 samples per tracker, beyond kMaxReplayDepth.
    ScopedEnv a(kReplayWindowVariable, "300");
    ScopedEnv b(kReplayRateVariable, "10000");
    Result<ReplayWindow> w = ReplayWindowFromEnvironment();
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.status().message().find(kReplayRateVariable), std::string::npos)
        << w.status().message();
    // ... and a participant is not created with it.
    EXPECT_FALSE(Participant::Create(DDS_DOMAIN_DEFAULT, "").ok());
  }
  {
    // 10 kHz for 1000 trackers in 16 MiB: 3 samples per tracker, less than 1 s.
    ScopedEnv a(kReplayRateVariable, "10000");
    ScopedEnv b(kReplayMaxTrackersVariable, "1000");
    ScopedEnv c(kReplayMaxMibVariable, "16");
    Result<ReplayWindow> w = ReplayWindowFromEnvironment();
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.status().message().find(kReplayMaxMibVariable), std::string::npos)
        << w.status().message();
    EXPECT_NE(w.status().message().find("at least 1 s"), std::string::npos) << w.status().message();
  }
  for (const char* bad : {"15", "2.5", "x", "2000000"}) {
    ScopedEnv a(kReplayMaxMibVariable, bad);
    Result<ReplayWindow> w = ReplayWindowFromEnvironment();
    ASSERT_FALSE(w.ok()) << bad;
    EXPECT_NE(w.status().message().find(kReplayMaxMibVariable), std::string::npos)
        << w.status().message();
  }
}

TEST(ReplayWindow, TheDepthShrinksSoThatTheWindowStaysWithinItsMemoryBound) {
  ReplayWindow w;  // 60 s at 100 Hz, 2048 MiB
  for (const auto& [trackers, depth] : std::vector<std::pair<int, int>>{
           {64, 6000}, {77, 6000}, {128, 3640}, {200, 2330}, {500, 932}}) {
    w.max_trackers = trackers;
    EXPECT_EQ(w.Depth(), depth) << trackers << " trackers";
    EXPECT_LE(w.MaxBytes(), w.max_mib << 20) << trackers << " trackers";
    EXPECT_TRUE(ValidateReplayWindow(w).ok()) << trackers;
  }
  EXPECT_DOUBLE_EQ(w.WindowS(), 9.32);
  w.max_trackers = 200;
  EXPECT_EQ(w.Describe(),
            "23.3 s at 100 Hz: 2330 samples per tracker for 200 trackers, 2047 MiB "
            "at most");
  // Less than 1 s of the window left: refused.
  w.max_trackers = 5000;  // 93 samples per tracker
  EXPECT_FALSE(ValidateReplayWindow(w).ok());
  {
    ScopedEnv a(kReplayMaxTrackersVariable, "200");
    ScopedEnv b(kReplayMaxMibVariable, "4096");
    Result<ReplayWindow> e = ReplayWindowFromEnvironment();
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    EXPECT_EQ(e->Depth(), 4660);
  }
}

TEST(ReplayWindow, QosOfWritersReplayReadersAndLiveReaders) {
  ReplayWindow w;
  w.window_s = 2;
  w.rate_hz = 50;
  w.max_trackers = 8;
  for (QosProfile p : {QosProfile::kObservations, QosProfile::kTargetPositions}) {
    for (QosTarget t :
         {QosTarget::kTopic, QosTarget::kWriter, QosTarget::kReplayReader, QosTarget::kReader}) {
      QosPtr q = MakeQos(p, t, w);
      const bool live = t == QosTarget::kReader;
      dds_durability_kind_t dur{};
      ASSERT_TRUE(dds_qget_durability(q.get(), &dur));
      EXPECT_EQ(dur, live ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_history_kind_t hist{};
      int32_t depth = 0;
      ASSERT_TRUE(dds_qget_history(q.get(), &hist, &depth));
      EXPECT_EQ(depth, live ? qos_params::kLiveDepth : 100);
      int32_t ms = 0, mi = 0, mspi = 0;
      ASSERT_TRUE(dds_qget_resource_limits(q.get(), &ms, &mi, &mspi));
      // Never a limit on instances or samples in all: a reader refusing a tracker's sample
      // stalls a reliable writer carrying every tracker's (bus/qos.cpp).
      EXPECT_EQ(ms, DDS_LENGTH_UNLIMITED);
      EXPECT_EQ(mi, DDS_LENGTH_UNLIMITED);
      EXPECT_EQ(mspi, live ? DDS_LENGTH_UNLIMITED : 100);
      dds_duration_t cleanup = 0;
      dds_history_kind_t ds_kind{};
      int32_t ds_depth = 0;
      const bool has_ds =
          dds_qget_durability_service(q.get(), &cleanup, &ds_kind, &ds_depth, &ms, &mi, &mspi);
      EXPECT_EQ(has_ds, t == QosTarget::kTopic || t == QosTarget::kWriter);
      if (has_ds) {
        EXPECT_EQ(ds_depth, 100);
      }
    }
  }
}

// A live reader's keep-last depth is the backlog it may have before it loses: at least
// kLiveDepth, and the site window's depth when that is larger (a positioning process
// descheduled for more than 100 ms at 10 kHz per tracker lost observations at 1000).
TEST(ReplayWindow, LiveReaderKeepsTheWindowDepthWhenLarger) {
  ReplayWindow w;  // the defaults: 60 s at 100 Hz, 6000 per tracker
  ASSERT_EQ(w.Depth(), 6000);
  EXPECT_EQ(qos_params::LiveDepth(w), 6000);
  for (QosProfile p : {QosProfile::kObservations, QosProfile::kTargetPositions}) {
    QosPtr q = MakeQos(p, QosTarget::kReader, w);
    dds_history_kind_t hist{};
    int32_t depth = 0;
    ASSERT_TRUE(dds_qget_history(q.get(), &hist, &depth));
    EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(depth, 6000);
  }
  w.window_s = 2;  // 200 per tracker: kLiveDepth
  EXPECT_EQ(qos_params::LiveDepth(w), qos_params::kLiveDepth);
}

ldst_TargetPosition Position(const std::string& tracker, const std::string& target,
                             std::uint64_t sequence) {
  ldst_TargetPosition p{};
  EXPECT_TRUE(CopyToFixed(p.tracker_id, tracker).ok());
  EXPECT_TRUE(CopyToFixed(p.target_id, target).ok());
  p.observation_sequence = sequence;
  p.stamp_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(sequence);
  return p;
}

std::vector<std::uint64_t> TakeSequences(Reader<ldst_TargetPosition>& reader,
                                         std::size_t expected) {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < 150 && out.size() < expected; ++i) {
    Result<std::vector<ldst_TargetPosition>> taken = reader.Take();
    EXPECT_TRUE(taken.ok());
    if (!taken.ok()) break;
    for (const auto& p : *taken) out.push_back(p.observation_sequence);
    if (out.size() < expected) std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(100ms);  // and nothing more
  Result<std::vector<ldst_TargetPosition>> more = reader.Take();
  if (more.ok())
    for (const auto& p : *more) out.push_back(p.observation_sequence);
  return out;
}

// A participant with the window `w`, a TargetPosition topic of its own and a writer of it.
struct WindowedBus {
  WindowedBus(const ReplayWindow& w, const std::string& topic_name)
      : participant(Participant::Create(DDS_DOMAIN_DEFAULT, "", w).value()),
        topic(Topic<ldst_TargetPosition>::Create(participant, UniqueTopic(topic_name)).value()),
        writer(Writer<ldst_TargetPosition>::Create(participant, topic).value()) {}
  Participant participant;
  Topic<ldst_TargetPosition> topic;
  Writer<ldst_TargetPosition> writer;
};

TEST(ReplayWindow, AJoiningReplayReaderGetsTheLastDepthPerTrackerALiveReaderNothing) {
  ReplayWindow w;
  w.window_s = 1;
  w.rate_hz = 5;  // 5 per tracker
  w.max_trackers = 4;
  WindowedBus bus(w, "ReplayPositions");
  Participant* p = &bus.participant;
  Topic<ldst_TargetPosition>* topic = &bus.topic;
  Writer<ldst_TargetPosition>* writer = &bus.writer;
  // 20 positions of one tracker over 4 targets: one window of 5, not 5 per target.
  for (std::uint64_t s = 1; s <= 20; ++s)
    ASSERT_TRUE(writer->Write(Position("trk-a", "T" + std::to_string(s % 4), s)).ok());

  auto replay = Reader<ldst_TargetPosition>::CreateReplay(*p, *topic);
  auto live = Reader<ldst_TargetPosition>::Create(*p, *topic);
  ASSERT_TRUE(replay.ok() && live.ok());
  ASSERT_TRUE(replay->WaitForWriters(1, 5s).ok());
  ASSERT_TRUE(live->WaitForWriters(1, 5s).ok());
  EXPECT_EQ(TakeSequences(*replay, 5), (std::vector<std::uint64_t>{16, 17, 18, 19, 20}));
  EXPECT_TRUE(TakeSequences(*live, 0).empty()) << "a live reader gets no history";

  // Both get what is written after they joined.
  ASSERT_TRUE(writer->Write(Position("trk-a", "T9", 21)).ok());
  EXPECT_EQ(TakeSequences(*replay, 1), (std::vector<std::uint64_t>{21}));
  EXPECT_EQ(TakeSequences(*live, 1), (std::vector<std::uint64_t>{21}));
}

TEST(ReplayWindow, TrackersBeyondMaxTrackersAreNeitherRefusedNorStallTheOthers) {
  ReplayWindow w;
  w.window_s = 1;
  w.rate_hz = 3;  // 3 per tracker
  w.max_trackers = 2;
  WindowedBus bus(w, "ReplayTrackers");
  Participant* p = &bus.participant;
  Topic<ldst_TargetPosition>* topic = &bus.topic;
  Writer<ldst_TargetPosition>* writer = &bus.writer;
  // 5 trackers, interleaved as one positioning writer carries them: all written (Cyclone does
  // not hold a writer to its resource limits) ...
  std::uint64_t s = 0;
  for (int round = 0; round < 3; ++round)
    for (int t = 0; t < 5; ++t)
      ASSERT_TRUE(writer->Write(Position("trk-" + std::to_string(t), "T", ++s)).ok());
  auto replay = Reader<ldst_TargetPosition>::CreateReplay(*p, *topic);
  ASSERT_TRUE(replay.ok());
  ASSERT_TRUE(replay->WaitForWriters(1, 5s).ok());
  // ... and all replayed: no sample of trackers 3..5 refused, none after them held back.
  std::vector<std::uint64_t> got = TakeSequences(*replay, 15);
  std::sort(got.begin(), got.end());
  std::vector<std::uint64_t> all(15);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i + 1;
  EXPECT_EQ(got, all);
  ASSERT_TRUE(writer->Write(Position("trk-9", "T", 16)).ok());
  EXPECT_EQ(TakeSequences(*replay, 1), (std::vector<std::uint64_t>{16}));
}

}  // namespace
}  // namespace ldst::bus
