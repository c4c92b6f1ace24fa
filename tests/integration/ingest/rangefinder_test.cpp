// Rangefinder sentences through the real processes: ldst-ingest reads one NMEA pose file (a
// tracker standing still, heading 40 deg, pitch -0.3 deg) for three trackers whose range files
// (followed, appended by the test) hold the same sightings as LDS lines, as TruPulse $PLTIT and
// as LaserAce $PTNLA sentences (tests/data/rangefinder: feet, yards, a bad checksum, missing
// fields, other message types); ldst-positioning turns the Observations into TargetPositions.
// The three trackers' positions must agree to float precision, the rejected sentences must be
// counted, and the sentence whose compass azimuth is 12 deg off must be flagged
// OBS_POINTING_MISMATCH (and still positioned, as measured).

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ingest_test_support.hpp"
#include "live_track.hpp"
#include "messages/messages.hpp"
#include "test_paths.hpp"

namespace ldst::ingest::testing {
namespace {

constexpr auto kWait = 20s;
const std::vector<std::string> kTrackers = {"rf-lds", "rf-tru", "rf-ace"};

std::string SampleFile(const std::string& name) {
  return ReadText(std::string(test_paths::kSourceDir) + "/tests/data/rangefinder/" + name);
}

void Append(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::app | std::ios::binary);
  out << text;
}

TEST(IngestRangefinder, TruPulseAndLaserAceStreamsGiveThePositionsOfTheSameLdsRanges) {
  TempDir dir;
  const std::string pose_file = dir.Write("pose.nmea", "");
  const std::map<std::string, std::string> range_file = {{"rf-lds", dir.Write("lds.txt", "")},
                                                         {"rf-tru", dir.Write("tru.nmea", "")},
                                                         {"rf-ace", dir.Write("ace.nmea", "")}};
  const std::map<std::string, std::string> format = {
      {"rf-lds", "lds"}, {"rf-tru", "pltit"}, {"rf-ace", "ptnla"}};
  std::string trackers;
  for (const std::string& id : kTrackers) {
    if (!trackers.empty()) trackers += ",\n";
    trackers += R"({"tracker_id": ")" + id + R"(", "target_id": "T1",
       "pose": {"transport": {"type": "file", "path": ")" +
                pose_file +
                R"(", "follow": true, "follow_poll_s": 0.05}, "attitude": "pashr", "geoid": "none"},
       "range": {"format": ")" +
                format.at(id) + R"(", "sigma_range_m": 0.004,
                 "transport": {"type": "file", "path": ")" +
                range_file.at(id) +
                R"(", "follow": true, "follow_poll_s": 0.05}},
       "alignment": {"max_gap_s": 0.2}})";
  }
  const std::string config = dir.Write("rf.json", "{\"trackers\": [" + trackers + "]}");
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_Observation> observations(*participant);
  Collector<ldst_TargetPosition> positions(*participant);
  StatusWatch status(*participant, ProcessId("rf"));
  ChildProcess positioning(test_paths::kPositioning, {"--domain", std::to_string(TestDomain())},
                           dir, "positioning");
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--config", config, "--process-id", ProcessId("rf")}), dir,
                      "ingest");
  ASSERT_TRUE(WaitForIngestReaders(ingest, {"observation_readers"}, kWait)) << ingest.Stderr();
  ASSERT_TRUE(positions.WaitForWriter(kWait)) << positioning.Stderr();

  // The pose track around now (1 s back, 5 s ahead), then the ranges: stamped on arrival.
  const LiveTrack track = MakeLiveTrack(msg::NowNs(), /*moving=*/false);
  std::string nmea;
  for (const std::string& datagram : track.datagrams) nmea += datagram;
  Append(pose_file, nmea);
  for (const std::string& id : kTrackers) {
    ASSERT_TRUE(status.WaitFor(id + "/attitude_samples_in", track.datagrams.size(), kWait))
        << id << "\n"
        << ingest.Stderr();
  }
  Append(range_file.at("rf-lds"), SampleFile("same_ranges.lds"));
  Append(range_file.at("rf-tru"), SampleFile("trupulse_hv.nmea"));
  Append(range_file.at("rf-ace"), SampleFile("laserace_hv.nmea"));

  constexpr std::size_t kRanges = 6;  // tests/data/rangefinder/README.md
  PollUntil(
      kWait, [&] { return positions.samples().size() >= kRanges * kTrackers.size(); }, observations,
      positions);
  ASSERT_EQ(observations.samples().size(), kRanges * kTrackers.size()) << ingest.Stderr();
  ASSERT_EQ(positions.samples().size(), kRanges * kTrackers.size()) << positioning.Stderr();

  const auto lds_obs = OfTracker(observations.samples(), "rf-lds");
  const auto lds_pos = OfTracker(positions.samples(), "rf-lds");
  ASSERT_EQ(lds_pos.size(), kRanges);
  for (const std::string& id : {std::string("rf-tru"), std::string("rf-ace")}) {
    SCOPED_TRACE(id);
    const auto obs = OfTracker(observations.samples(), id);
    const auto pos = OfTracker(positions.samples(), id);
    ASSERT_EQ(obs.size(), kRanges);
    ASSERT_EQ(pos.size(), kRanges);
    for (std::size_t i = 0; i < kRanges; ++i) {
      SCOPED_TRACE("range " + std::to_string(i + 1));
      EXPECT_NEAR(obs[i].range_m, lds_obs[i].range_m, 1e-9);
      EXPECT_DOUBLE_EQ(obs[i].sigma_range_m, 0.004);
      // The same pose (standing still) and range: the same position, to float precision.
      EXPECT_NEAR(pos[i].ecef_x_m, lds_pos[i].ecef_x_m, 1e-6);
      EXPECT_NEAR(pos[i].ecef_y_m, lds_pos[i].ecef_y_m, 1e-6);
      EXPECT_NEAR(pos[i].ecef_z_m, lds_pos[i].ecef_z_m, 1e-6);
      EXPECT_NEAR(pos[i].lat_deg, lds_pos[i].lat_deg, 1e-11);
      EXPECT_NEAR(pos[i].lon_deg, lds_pos[i].lon_deg, 1e-11);
      EXPECT_NEAR(pos[i].height_m, lds_pos[i].height_m, 1e-6);
      EXPECT_EQ(pos[i].observation_sequence, obs[i].sequence);
      // Only the last sighting (azimuth 52 deg against the beam's 40) is flagged; the others
      // are within the 5 deg default or (range 4) carry no azimuth to check.
      EXPECT_EQ(obs[i].flags, i == 5 ? ldst_OBS_POINTING_MISMATCH : 0u);
      EXPECT_EQ(lds_obs[i].flags, 0u);
    }
    const std::string p = id + "/";
    EXPECT_TRUE(status.WaitFor(p + "pointing_checked", 5, 5s));
    EXPECT_EQ(status.Counter(p + "rangefinder_sentences_ok"), kRanges);
    EXPECT_EQ(status.Counter(p + "ranges_in"), kRanges);
    EXPECT_EQ(status.Counter(p + "rangefinder_checksum_errors"), 1u);
    EXPECT_EQ(status.Counter(p + "rangefinder_no_range"), 1u);
    EXPECT_EQ(status.Counter(p + "rangefinder_other_messages"), 2u);
    EXPECT_EQ(status.Counter(p + "rangefinder_no_pointing"), 1u);
    EXPECT_EQ(status.Counter(p + "rangefinder_malformed"), 0u);
    EXPECT_EQ(status.Counter(p + "pointing_checked"), 5u);
    EXPECT_EQ(status.Counter(p + "pointing_mismatch"), 1u);
  }
  // The LDS ranges as given; the LDS channel has no pointing to check.
  const std::vector<double> ranges = {150.0, 152.4, 152.019, 153.5, 154.0, 155.0};
  for (std::size_t i = 0; i < kRanges; ++i) EXPECT_DOUBLE_EQ(lds_obs[i].range_m, ranges[i]);
  EXPECT_EQ(status.Counter("rf-lds/pointing_checked"), 0u);
  EXPECT_EQ(status.Counter("pointing_mismatch"), 2u);
  EXPECT_EQ(status.Counter("rangefinder_checksum_errors"), 2u);
  const auto logged = ingest.WaitForLog("\"pointing_mismatch\"", 5s);
  ASSERT_TRUE(logged.has_value()) << ingest.Stderr();
  EXPECT_NE(logged->find("azimuth 52.0 deg"), std::string::npos) << *logged;
  EXPECT_TRUE(ingest.WaitForLog("\"rangefinder_checksum_error\"", 5s).has_value());

  ASSERT_TRUE(ingest.Signal(SIGTERM));
  EXPECT_EQ(ingest.WaitExit(kWait), 0) << ingest.Stderr();
  ASSERT_TRUE(positioning.Signal(SIGTERM));
  EXPECT_EQ(positioning.WaitExit(kWait), 0) << positioning.Stderr();
}

TEST(IngestRangefinder, UnknownRangeFormatExitsTwoNamingTheField) {
  TempDir dir;
  const std::string config = dir.Write("bad.json", R"({"trackers": [{"tracker_id": "a",
      "range": {"format": "trupulse", "transport": {"type": "file", "path": "x"}}}]})");
  ChildProcess ingest(test_paths::kIngest, IngestArgs({"--config", config}), dir, "ingest");
  EXPECT_EQ(ingest.WaitExit(kWait), 2);
  const std::string err = ingest.Stderr();
  EXPECT_NE(err.find("trackers[0].range.format"), std::string::npos) << err;
  EXPECT_NE(err.find("'trupulse' is not one of lds, pltit, ptnla"), std::string::npos) << err;
}

}  // namespace
}  // namespace ldst::ingest::testing
