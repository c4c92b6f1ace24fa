// Recordings: the text escaping round trip, rotation by size, the manifest, the reader's errors,
// and a recording read offline giving the Observations of the live pipeline it was made from.
#include "recording.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "observation_collector.hpp"
#include "recording_observations.hpp"
#include "sensor_pipeline.hpp"
#include "temp_dir.hpp"

namespace ldst::ingest {
namespace {

namespace fs = std::filesystem;

using ldst::testing::TempDir;

TEST(Recording, EscapingRoundTripsEveryByte) {
  std::string all;
  for (int c = 0; c < 256; ++c) all += static_cast<char>(c);
  const std::string escaped = EscapeRecordedText(all);
  for (char c : escaped) {
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(c);
  }
  EXPECT_EQ(UnescapeRecordedText(escaped), all);
  EXPECT_EQ(EscapeRecordedText("$GPGGA,1*4B"), "$GPGGA,1*4B");  // NMEA stays readable
  EXPECT_FALSE(UnescapeRecordedText("bad \\q escape").has_value());
}

TEST(Recording, RotatesBySizeAndReadsBackInOrderWithTheManifest) {
  TempDir dir;
  io::JsonValue config = io::JsonValue::Object{};
  config.Set("domain", 3);
  auto writer = RecordingWriter::Open(dir.path().string(), 4096, config, 1000);
  ASSERT_TRUE(writer.ok()) << writer.status().message();
  for (int i = 0; i < 300; ++i) {
    ASSERT_TRUE((*writer)
                    ->Write(2000 + i, "t1", i % 2 ? Channel::kRange : Channel::kPose,
                            "line " + std::to_string(i) + " with a tab\t")
                    .ok());
  }
  ASSERT_TRUE((*writer)->WriteEndOfStream(9000, "t1", Channel::kRange).ok());
  ASSERT_TRUE((*writer)->Close({{"ranges_in", 150}}, 9999).ok());
  // A second recording into the same directory is refused (no overwrite).
  EXPECT_EQ(RecordingWriter::Open(dir.path().string(), 4096, config, 1).status().code(),
            StatusCode::kInvalidArgument);

  Result<RecordingReader> reader = RecordingReader::Open(dir.path().string());
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  const RecordingManifest& m = reader->manifest();
  EXPECT_GT(m.files.size(), 2u);  // ~9 kB in 4 kB files
  EXPECT_EQ(m.start_ns, 1000);
  EXPECT_EQ(m.end_ns, 9999);
  EXPECT_EQ(m.lines, 301u);  // 300 lines and the end-of-stream record
  EXPECT_EQ(m.config, config);
  for (int i = 0; i < 300; ++i) {
    Result<std::optional<RecordedLine>> line = reader->Next();
    ASSERT_TRUE(line.ok() && line->has_value()) << i;
    EXPECT_EQ((*line)->receive_ns, 2000 + i);
    EXPECT_EQ((*line)->tracker_id, "t1");
    EXPECT_EQ((*line)->channel, i % 2 ? Channel::kRange : Channel::kPose);
    EXPECT_EQ((*line)->text, "line " + std::to_string(i) + " with a tab\t");
  }
  Result<std::optional<RecordedLine>> eof = reader->Next();
  ASSERT_TRUE(eof.ok() && eof->has_value());
  EXPECT_TRUE((*eof)->end_of_stream);
  EXPECT_EQ((*eof)->channel, Channel::kRange);
  EXPECT_FALSE(reader->Next()->has_value());

  // A damaged record is an error naming file:line.
  std::ofstream(dir.path() / m.files.front(), std::ios::app) << "12x t1 pose text\n";
  Result<RecordingReader> again = RecordingReader::Open(dir.path().string());
  ASSERT_TRUE(again.ok());
  Status error = Status::Ok();
  for (int i = 0; i < 400 && error.ok(); ++i) {
    Result<std::optional<RecordedLine>> line = again->Next();
    if (!line.ok()) error = line.status();
  }
  EXPECT_NE(error.message().find(m.files.front() + ":"), std::string::npos) << error.message();
}

TEST(Recording, MissingOrForeignManifestIsNamed) {
  TempDir dir;
  fs::create_directories(dir.path());
  EXPECT_NE(ReadRecordingManifest(dir.path().string()).status().message().find("manifest.json"),
            std::string::npos);
  std::ofstream(dir.path() / "manifest.json") << R"({"format": "other"})";
  EXPECT_NE(ReadRecordingManifest(dir.path().string()).status().message().find("format"),
            std::string::npos);
}

// Lines recorded from a pipeline, read back offline, give the same Observations.
TEST(Recording, OfflineObservationsEqualThePipelineThatRecorded) {
  TempDir dir;
  const std::string config_text = R"({"trackers": [{"tracker_id": "t1", "target_id": "T9",
    "pose": {"transport": {"type": "udp", "port": 0}, "attitude": "fixed", "heading_deg": 30,
             "geoid": "none"},
    "range": {"transport": {"type": "udp", "port": 0}, "latency_offset_s": 0.01}}]})";
  Result<io::JsonValue> config = io::ParseJson(config_text);
  ASSERT_TRUE(config.ok());
  TrackerConfig tracker;
  ASSERT_TRUE(ReadTrackerJson((*config->Find("trackers"))[0], "t", &tracker).ok());
  auto writer = RecordingWriter::Open(dir.path().string(), 1 << 20, *config, 0);
  ASSERT_TRUE(writer.ok());

  // A recording sink: the collector plus the writer, as the service's TrackerOutput does.
  struct RecordingSink final : PipelineSink {
    ObservationCollector collected;
    RecordingWriter* writer = nullptr;
    void OnLine(Channel c, std::string_view line, std::int64_t ns) override {
      EXPECT_TRUE(writer->Write(ns, "t1", c, line).ok());
    }
    void OnEndOfStream(Channel c, std::int64_t ns) override {
      EXPECT_TRUE(writer->WriteEndOfStream(ns, "t1", c).ok());
    }
    void OnPose(const PoseReading& p) override { collected.OnPose(p); }
    void OnRange(const RangeReading& r) override { collected.OnRange(r); }
    void OnObservation(const Observation& o, std::int64_t ns, ObservationFlags f) override {
      collected.OnObservation(o, ns, f);
    }
    void OnCount(const char* c, std::uint64_t n) override { collected.OnCount(c, n); }
    void OnWarning(std::string_view e, const std::string& m, std::string_view l) override {
      collected.OnWarning(e, m, l);
    }
  } sink;
  sink.writer = writer->get();
  SensorPipeline pipeline(tracker, nullptr, nullptr, &sink);
  // u-blox style GGA with separation, 1 Hz, dated by ZDA; ranges in between (chunks split).
  const std::int64_t day = 1'550'534'400'000'000'000;  // 2019-02-19 UTC
  pipeline.Feed(Channel::kPose, "$GPZDA,000000.00,19,02,2019,,*66\r\n", false, day);
  const char* fixes[] = {"$GPGGA,000001.00,4500.0000,N,00700.0000,E,1,08,1.0,100.0,M,48.0,M,,*6F",
                         "$GPGGA,000002.00,4500.0010,N,00700.0010,E,1,08,1.0,100.0,M,48.0,M,,*6C",
                         "$GPGGA,000003.00,4500.0020,N,00700.0020,E,1,08,1.0,100.0,M,48.0,M,,*6D"};
  for (std::int64_t i = 0; i < 3; ++i) {
    const std::int64_t at = day + (i + 1) * 1'000'000'000 + 20'000'000;
    pipeline.Feed(Channel::kPose, std::string(fixes[i]) + "\r\n", false, at);
    // One range split over two chunks ("123.45,ref=R1"), then a malformed line.
    pipeline.Feed(Channel::kRange, "123.4", false, at + 300'000'000);
    pipeline.Feed(Channel::kRange, "5,ref=R1\n12x\n", false, at + 400'000'000);
  }
  pipeline.EndOfStream(Channel::kPose);
  pipeline.EndOfStream(Channel::kRange);
  pipeline.Flush();
  ASSERT_TRUE((*writer)->Close({}, day + 5'000'000'000).ok());

  Result<RecordingObservations> offline = ObservationsFromRecording(dir.path().string());
  ASSERT_TRUE(offline.ok()) << offline.status().message();
  const auto& live = sink.collected.observations;
  ASSERT_EQ(offline->observations.size(), live.size());
  ASSERT_EQ(live.size(), 2u);  // the ranges between the fixes; the last one has none after it
  EXPECT_EQ(live[0].observation.range_m, 123.45);
  EXPECT_EQ(live[0].observation.reference_id, "R1");
  for (std::size_t i = 0; i < live.size(); ++i) {
    const Observation& a = live[i].observation;
    const Observation& b = offline->observations[i].observation;
    EXPECT_EQ(live[i].stamp_ns, offline->observations[i].stamp_ns);
    EXPECT_EQ(a.observer.lat_deg, b.observer.lat_deg);
    EXPECT_EQ(a.observer.lon_deg, b.observer.lon_deg);
    EXPECT_EQ(a.observer.height_m, b.observer.height_m);
    EXPECT_EQ(a.attitude.heading_rad, b.attitude.heading_rad);
    EXPECT_EQ(a.range_m, b.range_m);
    EXPECT_EQ(a.reference_id, b.reference_id);
    EXPECT_EQ(a.target_id, b.target_id);
    EXPECT_EQ(a.sigma.position_m, b.sigma.position_m);
  }
  const ObservationCollector& t1 = offline->trackers.at("t1");
  EXPECT_EQ(t1.count("lds_malformed"), 3u);
  EXPECT_EQ(t1.count("lds_malformed"), sink.collected.count("lds_malformed"));
  EXPECT_EQ(t1.count("ranges_rejected_no_pose"), 1u);
  EXPECT_EQ(t1.count("ranges_rejected_no_pose"), sink.collected.count("ranges_rejected_no_pose"));
}

}  // namespace
}  // namespace ldst::ingest
