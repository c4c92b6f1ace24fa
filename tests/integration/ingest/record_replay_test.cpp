// Record and replay, for real: a live ldst-ingest session (NMEA over UDP, LDS over TCP, both on
// 127.0.0.1) recorded with --record, then
//   1. played back by another ldst-ingest process (--source recorded --speed max): the
//      Observations are byte-identical to the live run's;
//   2. turned into an observations CSV offline by `ldst observations`: the same sightings.
// A loopback-only DDS domain per test process; every child is killed and reaped on the way out.

#include <bit>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "geodesy/geodesy.hpp"
#include "ingest_test_support.hpp"
#include "io/sightings_csv.hpp"
#include "live_track.hpp"
#include "messages/messages.hpp"
#include "recording.hpp"
#include "test_paths.hpp"

namespace ldst::ingest::testing {
namespace {

constexpr auto kWait = 20s;

// The live session, made once per test process: its Observations and its recording.
struct LiveSession {
  TempDir dir;
  std::string recording;
  std::vector<ldst_Observation> observations;
  std::string failure;  // empty when the session went as planned
};

void Record(LiveSession* s) {
  TcpServer server;
  s->recording = s->dir.File("recording");
  const std::string config = s->dir.Write("live.json", R"({"trackers": [
      {"tracker_id": "rec", "target_id": "T4",
       "pose": {"transport": {"type": "udp", "port": 0}, "attitude": "pashr", "geoid": "none"},
       "range": {"transport": {"type": "tcp", "host": "127.0.0.1", "port": )" +
                                                           std::to_string(server.port()) +
                                                           R"(}, "latency_offset_s": 0.003}}]})");
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_Observation> observations(*participant);
  Collector<ldst_PoseSample> poses(*participant);
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--config", config, "--record", s->recording, "--process-id",
                                  ProcessId("record")}),
                      s->dir, "ingest");
  const auto listening = ingest.WaitForLog("\"udp_listening\"", kWait);
  ASSERT_TRUE(listening.has_value()) << ingest.Stderr();
  ASSERT_TRUE(server.Accept(kWait)) << ingest.Stderr();
  ASSERT_TRUE(WaitForIngestReaders(ingest, {"pose_readers", "observation_readers"}, kWait))
      << ingest.Stderr();
  const LiveTrack track = MakeLiveTrack(msg::NowNs());
  UdpSender sender(static_cast<int>(*JsonInt(*listening, "port")));
  for (const std::string& datagram : track.datagrams) ASSERT_TRUE(sender.Send(datagram));
  PollUntil(
      kWait, [&] { return poses.samples().size() >= 60; }, poses);
  ASSERT_GE(poses.samples().size(), 60u) << ingest.Stderr();
  // Ranges over the next second, one split across two TCP sends, one malformed.
  const std::vector<std::string> sends = {
      "150.0,90\r\n",        "150.5",     ",91\r\n",     "oops\r\n",
      "151.0,88,ref=R1\r\n", "151.5\r\n", "152.0,80\r\n"};
  for (const std::string& bytes : sends) {
    ASSERT_TRUE(server.Send(bytes));
    std::this_thread::sleep_for(120ms);
  }
  PollUntil(
      kWait, [&] { return observations.samples().size() >= 5; }, observations);
  ASSERT_EQ(observations.samples().size(), 5u) << ingest.Stderr();
  ASSERT_TRUE(ingest.Signal(SIGTERM));
  ASSERT_EQ(ingest.WaitExit(kWait), 0) << ingest.Stderr();
  for (const auto& o : observations.samples()) s->observations.push_back(o);
}

const LiveSession& Session() {
  static LiveSession session;
  static const bool recorded = [] {
    Record(&session);
    if (session.observations.size() != 5) {
      session.failure = "the live session did not give 5 Observations";
    }
    return true;
  }();
  (void)recorded;
  return session;
}

// Every field, doubles compared bit for bit.
void ExpectIdentical(const ldst_Observation& a, const ldst_Observation& b) {
  EXPECT_EQ(bus::FromFixed(a.tracker_id), bus::FromFixed(b.tracker_id));
  EXPECT_EQ(bus::FromFixed(a.reference_id), bus::FromFixed(b.reference_id));
  EXPECT_EQ(bus::FromFixed(a.target_id), bus::FromFixed(b.target_id));
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.flags, b.flags);
  for (auto [x, y] : {std::pair{a.lat_deg, b.lat_deg},
                      {a.lon_deg, b.lon_deg},
                      {a.height_m, b.height_m},
                      {a.heading_rad, b.heading_rad},
                      {a.pitch_rad, b.pitch_rad},
                      {a.roll_rad, b.roll_rad},
                      {a.range_m, b.range_m},
                      {a.sigma_position_m, b.sigma_position_m},
                      {a.sigma_heading_rad, b.sigma_heading_rad},
                      {a.sigma_pitch_rad, b.sigma_pitch_rad},
                      {a.sigma_roll_rad, b.sigma_roll_rad},
                      {a.sigma_range_m, b.sigma_range_m}}) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x), std::bit_cast<std::uint64_t>(y)) << x << " vs " << y;
  }
}

TEST(IngestRecording, ALiveSessionReplayedFromItsRecordingGivesByteIdenticalObservations) {
  const LiveSession& live = Session();
  ASSERT_TRUE(live.failure.empty()) << live.failure;
  Result<RecordingManifest> manifest = ReadRecordingManifest(live.recording);
  ASSERT_TRUE(manifest.ok()) << manifest.status().message();
  EXPECT_TRUE(manifest->end_ns.has_value());
  EXPECT_GE(manifest->lines, 61u * 2 + 6);  // GGA + PASHR per epoch, RMC, 6 LDS lines
  ASSERT_NE(manifest->config.Find("trackers"), nullptr);

  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_Observation> replayed(*participant);
  StatusWatch status(*participant, ProcessId("replay"));
  ChildProcess replay(test_paths::kIngest,
                      IngestArgs({"--source", "recorded", "--recording", live.recording, "--speed",
                                  "max", "--exit-when-done", "--process-id", ProcessId("replay")}),
                      live.dir, "replay");
  PollUntil(
      kWait, [&] { return replayed.samples().size() >= live.observations.size(); }, replayed);
  EXPECT_EQ(replay.WaitExit(kWait), 0) << replay.Stderr();
  replayed.Poll();
  ASSERT_EQ(replayed.samples().size(), live.observations.size()) << replay.Stderr();
  for (std::size_t i = 0; i < live.observations.size(); ++i) {
    SCOPED_TRACE(i);
    ExpectIdentical(live.observations[i], replayed.samples()[i]);
  }
  // The malformed line was replayed too, through the same LDS parser.
  EXPECT_NE(replay.Stderr().find("lds_malformed"), std::string::npos) << replay.Stderr();
}

TEST(IngestRecording, LdstObservationsTurnsTheRecordingIntoTheLiveSightings) {
  const LiveSession& live = Session();
  ASSERT_TRUE(live.failure.empty()) << live.failure;
  const std::string csv = live.dir.File("observations.csv");
  ChildProcess ldst(test_paths::kLdst,
                    {"observations", "--recording", live.recording, "--out", csv}, live.dir,
                    "ldst");
  ASSERT_EQ(ldst.WaitExit(kWait), 0) << ldst.Stderr();
  Result<std::vector<Observation>> rows = io::ReadObservationsCsv(csv, {}, nullptr);
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  ASSERT_EQ(rows->size(), live.observations.size());
  for (std::size_t i = 0; i < rows->size(); ++i) {
    SCOPED_TRACE(i);
    const Observation& row = (*rows)[i];
    const ldst_Observation& o = live.observations[i];
    EXPECT_EQ(row.tracker_id, "rec");
    EXPECT_EQ(row.reference_id.value_or(""), bus::FromFixed(o.reference_id));
    EXPECT_EQ(row.target_id.value_or(""), bus::FromFixed(o.target_id));
    EXPECT_NEAR(row.stamp_s, static_cast<double>(o.stamp_ns) * 1e-9, 1e-6);  // UTC seconds
    // The CSV's decimals: 9 for degrees, 4 for metres (common/io/sightings_csv.cpp).
    EXPECT_NEAR(row.observer.lat_deg, o.lat_deg, 0.6e-9);
    EXPECT_NEAR(row.observer.lon_deg, o.lon_deg, 0.6e-9);
    EXPECT_NEAR(row.observer.height_m, o.height_m, 0.6e-4);
    EXPECT_NEAR(geo::RadToDeg(row.attitude.heading_rad), geo::RadToDeg(o.heading_rad), 0.6e-9);
    EXPECT_NEAR(row.range_m, o.range_m, 0.6e-4);
    EXPECT_DOUBLE_EQ(row.sigma.position_m, o.sigma_position_m);
  }
  // Bad usage names the flag; a directory without a recording is named.
  ChildProcess usage(test_paths::kLdst, {"observations", "--out", csv}, live.dir, "usage");
  EXPECT_EQ(usage.WaitExit(kWait), 2);
  EXPECT_NE(usage.Stderr().find("--recording"), std::string::npos) << usage.Stderr();
  ChildProcess missing(test_paths::kLdst,
                       {"observations", "--recording", live.dir.File("nothing"), "--out", csv},
                       live.dir, "missing");
  EXPECT_EQ(missing.WaitExit(kWait), 1);
  EXPECT_NE(missing.Stderr().find("manifest.json"), std::string::npos) << missing.Stderr();
}

}  // namespace
}  // namespace ldst::ingest::testing
