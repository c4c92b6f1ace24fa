// ldst-ingest flags and config file: defaults, precedence, and errors that name the member/flag.
#include "ingest_config.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_paths.hpp"

namespace ldst::ingest {
namespace {

Result<IngestConfig> FromText(const std::string& text) {
  Result<io::JsonValue> json = io::ParseJson(text);
  EXPECT_TRUE(json.ok()) << json.status().message();
  if (!json.ok()) return json.status();
  return ConfigFromJson(*json);
}

std::string ErrorOf(const std::string& text) {
  Result<IngestConfig> config = FromText(text);
  EXPECT_FALSE(config.ok()) << text;
  if (config.ok()) return "";
  EXPECT_EQ(config.status().code(), StatusCode::kInvalidArgument);
  return config.status().message();
}

std::string FlagError(const std::vector<std::string>& args) {
  Result<CommandLine> line = ParseCommandLine(args);
  EXPECT_FALSE(line.ok());
  return line.ok() ? "" : line.status().message();
}

// Config files in a temporary folder, removed when the test program ends.
struct ConfigDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("ldst-ingest-config-" + std::to_string(::getpid()));
  ~ConfigDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

std::string WriteConfig(const std::string& name, const std::string& text) {
  static ConfigDir dir;
  std::filesystem::create_directories(dir.path);
  const std::string path = (dir.path / name).string();
  std::ofstream(path) << text;
  return path;
}

constexpr const char* kSensors = R"({"trackers": [{"tracker_id": "m1",
  "pose": {"transport": {"type": "udp", "port": 0}},
  "range": {"transport": {"type": "tcp", "port": 4001}}}]})";

TEST(IngestConfig, MinimalFlagsDefaults) {
  Result<CommandLine> line = ParseCommandLine({});
  ASSERT_TRUE(line.ok()) << line.status().message();
  const IngestConfig& c = line->config;
  EXPECT_EQ(c.domain, 0);
  EXPECT_FALSE(c.exit_when_done);
  ASSERT_EQ(c.trackers.size(), 1u);
  const TrackerConfig& t = c.trackers[0];
  EXPECT_EQ(t.tracker_id, "tracker-1");
  EXPECT_EQ(t.source, SourceKind::kSim);
  EXPECT_EQ(t.sim.scenario_spec, "paper:12");
  EXPECT_TRUE(t.sim.scenario_loaded);
  EXPECT_EQ(t.sim.seed, 1u);
  EXPECT_FALSE(t.sim.speed.max);
  EXPECT_EQ(t.sim.speed.factor, 1.0);
  EXPECT_FALSE(t.sim.publish_references);
}

TEST(IngestConfig, MinimalFlagsAsOtherEngineersScriptThem) {
  Result<CommandLine> line =
      ParseCommandLine({"--tracker", "t7", "--source", "sim", "--scenario", "paper:3", "--seed",
                        "42", "--speed", "max", "--publish-references", "--exit-when-done",
                        "--domain", "17", "--log-level", "debug"});
  ASSERT_TRUE(line.ok()) << line.status().message();
  const IngestConfig& c = line->config;
  EXPECT_EQ(c.domain, 17);
  EXPECT_TRUE(c.exit_when_done);
  EXPECT_EQ(c.log_level, service::LogLevel::kDebug);
  const TrackerConfig& t = c.trackers.at(0);
  EXPECT_EQ(t.tracker_id, "t7");
  EXPECT_EQ(t.sim.scenario_spec, "paper:3");
  EXPECT_EQ(t.sim.seed, 42u);
  EXPECT_TRUE(t.sim.speed.max);
  EXPECT_TRUE(t.sim.publish_references);
  // --name=value forms and a speed factor.
  line = ParseCommandLine({"--speed=2.5", "--exit-when-done=false", "--domain=3"});
  ASSERT_TRUE(line.ok()) << line.status().message();
  EXPECT_EQ(line->config.trackers[0].sim.speed.factor, 2.5);
  EXPECT_FALSE(line->config.exit_when_done);
  EXPECT_TRUE(ParseCommandLine({"--help"})->help);
}

TEST(IngestConfig, BadFlagsNameTheFlag) {
  EXPECT_NE(FlagError({"--speed", "fast"}).find("--speed"), std::string::npos);
  EXPECT_NE(FlagError({"--domain", "500"}).find("--domain"), std::string::npos);
  EXPECT_NE(FlagError({"--domain", "x"}).find("--domain"), std::string::npos);
  EXPECT_NE(FlagError({"--seed", "-1"}).find("--seed"), std::string::npos);
  EXPECT_NE(FlagError({"--scenario", "paper:99"}).find("--scenario"), std::string::npos);
  EXPECT_NE(FlagError({"--source", "gps"}).find("--source"), std::string::npos);
  EXPECT_NE(FlagError({"--source", "sensors"}).find("--source sensors"), std::string::npos);
  EXPECT_NE(FlagError({"--source", "replay"}).find("--replay"), std::string::npos);
  EXPECT_NE(FlagError({"--source", "replay", "--replay", "x.csv", "--scenario", "paper:1"})
                .find("--scenario"),
            std::string::npos);
  EXPECT_NE(FlagError({"--log-level", "loud"}).find("--log-level"), std::string::npos);
  EXPECT_NE(FlagError({"--exit-when-done=maybe"}).find("--exit-when-done"), std::string::npos);
  EXPECT_NE(FlagError({"--bogus", "1"}).find("--bogus"), std::string::npos);
  EXPECT_NE(FlagError({"--tracker", std::string(64, 't')}).find("--tracker"), std::string::npos);
  EXPECT_NE(FlagError({"--config", "/nonexistent/ingest.json"}).find("--config"),
            std::string::npos);
  EXPECT_NE(FlagError({"--session-start-ns", "12x"}).find("--session-start-ns"), std::string::npos);
}

TEST(IngestConfig, UnknownMembersAreNamedWithTheirPath) {
  EXPECT_EQ(ErrorOf(R"({"domian": 1})"), "config.domian: unknown member");
  EXPECT_EQ(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}, "colour": "red"}]})"),
            "config.trackers[0].colour: unknown member");
  EXPECT_EQ(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {"sead": 3}}]})"),
            "config.trackers[0].sim.sead: unknown member");
  EXPECT_EQ(ErrorOf(R"({"trackers": [{"tracker_id": "a", "range": {"transport":
              {"type": "udp", "port": 1, "baud": 9600}}}]})"),
            "config.trackers[0].range.transport.baud: unknown member");
  EXPECT_EQ(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}}, {"tracker_id": "b",
              "pose": {"transport": {"type": "file", "path": "x"}, "atitude": "hdt"}}]})"),
            "config.trackers[1].pose.atitude: unknown member");
  EXPECT_EQ(
      ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}, "alignment": {"max_gap": 1}}]})"),
      "config.trackers[0].alignment.max_gap: unknown member");
}

TEST(IngestConfig, BadValuesAreNamed) {
  EXPECT_NE(ErrorOf(R"({"domain": "7"})").find("config.domain: expected a finite number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"domain": 300})").find("config.domain: must be in [0, 230]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": {}})").find("config.trackers: expected an array"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"trackers": [{"sim": {}}]})").find("config.trackers[0].tracker_id: required"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"trackers": [{"tracker_id": "a"}]})").find("config.trackers[0]: needs a source"),
      std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}, "replay": {"path": "x"}}]})")
                .find("more than one source"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}}, {"tracker_id": "a", "sim": {}}]})")
          .find("config.trackers[1].tracker_id: 'a' is used by another tracker"),
      std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {"speed": "warp"}}]})")
                .find("config.trackers[0].sim.speed"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {"scenario": "paper:0"}}]})")
                .find("config.trackers[0].sim.scenario"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"trackers": [{"tracker_id": "a", "range": {"transport": {"type": "tcp"}}}]})")
          .find("config.trackers[0].range.transport.port: required member is missing"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf(
          R"({"trackers": [{"tracker_id": "a", "range": {"transport": {"type": "tcp", "port": 70000}}}]})")
          .find("config.trackers[0].range.transport.port: must be in [1, 65535]"),
      std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "range": {"transport": {"type": "serial",
              "device": "/dev/ttyS0", "baud": 12345}}}]})")
                .find("config.trackers[0].range.transport.baud: 12345 is not supported"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "range": {"transport": {"type": "serial",
              "device": "/dev/ttyS0", "parity": "mark"}}}]})")
                .find("transport.parity"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"trackers": [{"tracker_id": "a", "range": {"transport": {"type": "pigeon"}}}]})")
          .find("config.trackers[0].range.transport.type: 'pigeon'"),
      std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "pose": {"transport": {"type": "udp"},
              "attitude": "pashr", "heading_deg": 3}}]})")
                .find("config.trackers[0].pose.heading_deg: only used with"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "pose": {"transport": {"type": "udp"},
              "pitch_deg": 3}}]})")
                .find("config.trackers[0].pose.pitch_deg"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(
          R"({"trackers": [{"tracker_id": "a", "pose": {"format": "sirf", "transport": {"type": "udp"}}}]})")
          .find("config.trackers[0].pose.format"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}, "alignment": {"max_gap_s": 0}}]})")
          .find("config.trackers[0].alignment.max_gap_s: must be > 0"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf(
          R"({"trackers": [{"tracker_id": "a", "sim": {}, "default_sigmas": {"range_m": -1}}]})")
          .find("config.trackers[0].default_sigmas.range_m"),
      std::string::npos);
}

// Found by ingest_config_fuzz (tests/fuzz/corpus/ingest_config/regress-*): durations without an
// upper bound overflowed int64 ns when the service added them to a clock reading.
TEST(IngestConfig, DurationsLongerThanADayAreRejectedNamingTheMember) {
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "range": {"transport": {"type": "tcp",
              "host": "127.0.0.1", "port": 4001, "reconnect_max_s": 1e300}}}]})")
                .find("config.trackers[0].range.transport.reconnect_max_s: must be at most 86400"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {},
              "alignment": {"attitude": {"max_gap_s": 1e12}, "pose_history_s": 1e13}}]})")
                .find("config.trackers[0].alignment.attitude.max_gap_s: must be at most 86400"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {},
              "alignment": {"pose_history_s": 86401}}]})")
                .find("config.trackers[0].alignment.pose_history_s: must be at most 86400"),
            std::string::npos);
  AlignerOptions options;
  options.pose_history_s = 1e13;
  EXPECT_NE(PoseRangeAligner::Validate(options), "");
  options.pose_history_s = 86400;
  EXPECT_EQ(PoseRangeAligner::Validate(options), "");
}

TEST(IngestConfig, WaitForReadersIsACountFromOneTo64) {
  Result<IngestConfig> config = FromText(R"({"wait_for_readers": 2, "trackers": [{"tracker_id":
    "a", "sim": {}}]})");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  EXPECT_EQ(config->wait_for_readers, 2);
  EXPECT_EQ(FromText(R"({"trackers": [{"tracker_id": "a", "sim": {}}]})")->wait_for_readers, 1);
  for (const char* bad : {"0", "65", "1.5"}) {
    EXPECT_NE(ErrorOf(std::string(R"({"wait_for_readers": )") + bad +
                      R"(, "trackers": [{"tracker_id": "a", "sim": {}}]})")
                  .find("config.wait_for_readers"),
              std::string::npos)
        << bad;
  }
}

TEST(IngestConfig, SensorsTrackerIsRead) {
  Result<IngestConfig> config = FromText(R"({"domain": 9, "trackers": [{"tracker_id": "m1",
    "target_id": "T1",
    "pose": {"transport": {"type": "serial", "device": "/dev/ttyUSB0", "baud": 115200,
             "parity": "even", "data_bits": 7, "stop_bits": 2}, "attitude": "hdt",
             "pitch_deg": 1.5, "latency_offset_s": 0.02},
    "range": {"transport": {"type": "file", "path": "r.txt", "follow": true},
              "latency_offset_s": 0.005, "sigma_range_m": 0.003},
    "alignment": {"max_gap_s": 0.3, "extrapolate": true, "position_interpolation": "geodetic"}}]})");
  ASSERT_TRUE(config.ok()) << config.status().message();
  const TrackerConfig& t = config->trackers.at(0);
  EXPECT_EQ(t.source, SourceKind::kSensors);
  EXPECT_EQ(t.target_id, "T1");
  EXPECT_EQ(t.pose.transport.type, TransportConfig::Type::kSerial);
  EXPECT_EQ(t.pose.transport.baud, 115200);
  EXPECT_EQ(t.pose.transport.parity, 'E');
  EXPECT_EQ(t.pose.transport.data_bits, 7);
  EXPECT_EQ(t.pose.transport.stop_bits, 2);
  EXPECT_EQ(t.pose.nmea.attitude, AttitudeSource::kHdt);
  EXPECT_EQ(t.pose.nmea.pitch_deg, 1.5);
  EXPECT_EQ(t.range.transport.type, TransportConfig::Type::kFile);
  EXPECT_TRUE(t.range.transport.follow);
  EXPECT_EQ(t.range.sigma_range_m, 0.003);
  // The single max_gap_s sets both streams' gaps.
  EXPECT_EQ(t.alignment.attitude_max_gap_s, 0.3);
  EXPECT_EQ(t.alignment.position_max_gap_s, 0.3);
  EXPECT_TRUE(t.alignment.extrapolate);
  EXPECT_EQ(t.alignment.position, PositionInterpolation::kGeodetic);
  EXPECT_EQ(t.alignment.pose_latency_offset_s, 0.02);
  EXPECT_EQ(t.alignment.range_latency_offset_s, 0.005);
}

TEST(IngestConfig, PerStreamGapsSecondReceiverPoseRateAndRecord) {
  Result<IngestConfig> config = FromText(R"({"record": {"dir": "/tmp/rec", "max_file_bytes": 8192},
    "trackers": [{"tracker_id": "m1", "pose_sample_rate": "attitude",
    "pose": {"transport": {"type": "udp", "port": 0}, "latency_offset_s": 0.01},
    "position": {"transport": {"type": "tcp", "port": 4002}, "latency_offset_s": 0.25,
                 "geoid": "none"},
    "range": {"transport": {"type": "udp", "port": 0}},
    "alignment": {"attitude": {"max_gap_s": 0.1, "sigma_accel_rad_s2": 1},
                  "position": {"max_gap_s": 2.5, "interpolation": "hermite",
                               "sigma_velocity_mps": 0.2}}}]})");
  ASSERT_TRUE(config.ok()) << config.status().message();
  EXPECT_EQ(config->record.dir, "/tmp/rec");
  EXPECT_EQ(config->record.max_file_bytes, 8192u);
  const TrackerConfig& t = config->trackers.at(0);
  EXPECT_TRUE(t.has_pose() && t.has_position() && t.has_range());
  EXPECT_EQ(t.pose_sample_rate, PoseSampleRate::kAttitude);
  EXPECT_EQ(t.alignment.attitude_max_gap_s, 0.1);
  EXPECT_EQ(t.alignment.position_max_gap_s, 2.5);
  EXPECT_EQ(t.alignment.attitude_sigma_accel_rad_s2, 1.0);
  EXPECT_EQ(t.alignment.sigma_velocity_mps, 0.2);
  EXPECT_EQ(t.alignment.position, PositionInterpolation::kHermite);
  EXPECT_EQ(t.alignment.pose_latency_offset_s, 0.01);
  EXPECT_EQ(t.alignment.position_latency_offset_s, 0.25);
  EXPECT_EQ(t.position.geoid, "none");
  // Defaults fit 1 Hz GNSS and 10+ Hz attitude; a range may wait out a 1 s fix gap.
  Result<IngestConfig> plain = FromText(kSensors);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->trackers[0].alignment.attitude_max_gap_s, 0.2);
  EXPECT_EQ(plain->trackers[0].alignment.position_max_gap_s, 1.5);
  EXPECT_GT(plain->trackers[0].max_wait_s, 1.5);
  EXPECT_FALSE(plain->trackers[0].has_position());
  // Errors name the member.
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "position": {"transport":
              {"type": "udp", "port": 0}, "attitude": "pashr"}}]})")
                .find("config.trackers[0].position.attitude"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {},
              "alignment": {"position": {"max_gap_s": 0}}}]})")
                .find("config.trackers[0].alignment.position.max_gap_s"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {}, "pose_sample_rate": "gga"}]})")
                .find("config.trackers[0].pose_sample_rate"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"record": {}})").find("config.record.dir"), std::string::npos);
}

TEST(IngestConfig, FlagsOverrideTheFileAndMustMatchIt) {
  const std::string sensors = WriteConfig("sensors.json", kSensors);
  Result<CommandLine> line =
      ParseCommandLine({"--config", sensors, "--tracker", "renamed", "--domain", "4"});
  ASSERT_TRUE(line.ok()) << line.status().message();
  EXPECT_EQ(line->config.trackers.at(0).tracker_id, "renamed");
  EXPECT_EQ(line->config.domain, 4);
  EXPECT_NE(FlagError({"--config", sensors, "--source", "sim"})
                .find("--source sim: config.trackers[0] ('m1') is a sensors tracker"),
            std::string::npos);
  EXPECT_NE(FlagError({"--config", sensors, "--scenario", "paper:2"}).find("--scenario"),
            std::string::npos);
  EXPECT_NE(FlagError({"--config", sensors, "--speed", "max"}).find("--speed"), std::string::npos);

  const std::string two =
      WriteConfig("two.json", R"({"domain": 5, "exit_when_done": true, "trackers": [
    {"tracker_id": "a", "sim": {"seed": 5}}, {"tracker_id": "b", "sim": {"scenario": "paper:2"}}]})");
  EXPECT_NE(FlagError({"--config", two, "--tracker", "x"})
                .find("--tracker: the config file has 2 trackers"),
            std::string::npos);
  line = ParseCommandLine({"--config", two, "--speed", "max", "--seed", "9"});
  ASSERT_TRUE(line.ok()) << line.status().message();
  EXPECT_EQ(line->config.domain, 5);
  EXPECT_TRUE(line->config.exit_when_done);
  for (const TrackerConfig& t : line->config.trackers) {
    EXPECT_TRUE(t.sim.speed.max);
    EXPECT_EQ(t.sim.seed, 9u);
  }
  EXPECT_EQ(line->config.trackers[1].sim.scenario_spec, "paper:2");

  const std::string bad =
      WriteConfig("bad.json", R"({"trackers": [{"tracker_id": "a", "sim": {"bogus_member": 1}}]})");
  const std::string message = FlagError({"--config", bad});
  EXPECT_NE(message.find("config.trackers[0].sim.bogus_member: unknown member"), std::string::npos)
      << message;
  const std::string not_json = WriteConfig("not.json", "{\"domain\": 1,");
  EXPECT_NE(FlagError({"--config", not_json}).find("--config"), std::string::npos);
}

TEST(IngestConfig, SessionStartAcceptsLargeStampsAsStrings) {
  Result<IngestConfig> config = FromText(
      R"({"trackers": [{"tracker_id": "a", "sim": {"session_start_ns": "1765000000123456789"}}]})");
  ASSERT_TRUE(config.ok()) << config.status().message();
  EXPECT_EQ(config->trackers[0].sim.session_start_ns, 1765000000123456789);
  EXPECT_NE(ErrorOf(R"({"trackers": [{"tracker_id": "a", "sim": {"session_start_ns": 1.5}}]})")
                .find("session_start_ns"),
            std::string::npos);
}

TEST(IngestConfig, PaceParsing) {
  EXPECT_TRUE(ParsePace("max")->max);
  EXPECT_EQ(ParsePace("realtime")->factor, 1.0);
  EXPECT_EQ(ParsePace("10x")->factor, 10.0);
  EXPECT_EQ(ParsePace("0.5")->factor, 0.5);
  EXPECT_FALSE(ParsePace("0").ok());
  EXPECT_FALSE(ParsePace("-2").ok());
  EXPECT_FALSE(ParsePace("nan").ok());
  EXPECT_EQ(PaceText(*ParsePace("2")), "2x");
}

TEST(IngestConfig, EveryExampleFileParses) {
  const std::filesystem::path dir =
      std::filesystem::path(test_paths::kSourceDir) / "services" / "ingest" / "examples";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    Result<io::JsonValue> json = io::ReadJsonFile(entry.path().string());
    ASSERT_TRUE(json.ok()) << json.status().message();
    Result<IngestConfig> config = ConfigFromJson(*json);
    EXPECT_TRUE(config.ok()) << config.status().message();
    if (config.ok()) {
      EXPECT_FALSE(config->trackers.empty());
    }
    ++files;
  }
  EXPECT_GE(files, 5);
}

TEST(IngestConfig, RangeFormatsAndThePointingCheck) {
  const std::string file = R"("transport": {"type": "file", "path": "r.txt"})";
  auto tracker = [&](const std::string& range) {
    return R"({"trackers": [{"tracker_id": "a", "range": {)" + file + range + "}}]}";
  };
  Result<IngestConfig> lds = FromText(tracker(""));
  ASSERT_TRUE(lds.ok()) << lds.status().message();
  EXPECT_EQ(lds->trackers.at(0).range.format, "lds");  // the default
  EXPECT_EQ(lds->trackers.at(0).range.pointing_check_deg, 5.0);
  EXPECT_EQ(lds->trackers.at(0).range.declination_deg, 0.0);
  for (const char* format : {"pltit", "ptnla"}) {
    Result<IngestConfig> c = FromText(tracker(std::string(R"(, "format": ")") + format +
                                              R"(", "pointing_check_deg": 3,
                                              "declination_deg": -11.5)"));
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->trackers.at(0).range.format, format);
    EXPECT_EQ(c->trackers.at(0).range.pointing_check_deg, 3.0);
    EXPECT_EQ(c->trackers.at(0).range.declination_deg, -11.5);
    EXPECT_TRUE(c->trackers.at(0).range.check_azimuth);
  }
  EXPECT_NE(ErrorOf(tracker(R"(, "format": "PLTIT")"))
                .find("config.trackers[0].range.format: 'PLTIT' is not one of lds, pltit, ptnla"),
            std::string::npos);
  EXPECT_NE(ErrorOf(tracker(R"(, "format": "auto")")).find("config.trackers[0].range.format"),
            std::string::npos);
  for (const char* bound : {"0", "-1", "181"}) {
    EXPECT_NE(ErrorOf(tracker(std::string(R"(, "pointing_check_deg": )") + bound))
                  .find("config.trackers[0].range.pointing_check_deg: must be > 0 and <= 180"),
              std::string::npos)
        << bound;
  }
  Result<IngestConfig> no_compass =
      FromText(tracker(R"(, "format": "pltit", "check_azimuth": false)"));
  ASSERT_TRUE(no_compass.ok()) << no_compass.status().message();
  EXPECT_FALSE(no_compass->trackers.at(0).range.check_azimuth);
  EXPECT_NE(ErrorOf(tracker(R"(, "check_azimuth": "no")")).find("range.check_azimuth"),
            std::string::npos);
  EXPECT_NE(ErrorOf(tracker(R"(, "declination_deg": 200)"))
                .find("config.trackers[0].range.declination_deg"),
            std::string::npos);
}

TEST(IngestConfig, HelpDocumentsFlagsConfigAndLdsFormat) {
  const std::string help = HelpText();
  for (const char* text : {"--tracker",
                           "--source",
                           "--scenario",
                           "--seed",
                           "--speed",
                           "--publish-references",
                           "--exit-when-done",
                           "--domain",
                           "--config",
                           "--log-level",
                           "\"trackers\"",
                           "ref=R1",
                           "latency_offset_s",
                           "max_gap_s",
                           "lds_malformed",
                           "nmea_no_fix_skipped",
                           "Example",
                           "$PLTIT,HV",
                           "$PTNLA,HV",
                           "pointing_check_deg",
                           "declination_deg",
                           "OBS_POINTING_MISMATCH",
                           "rangefinder_checksum_errors",
                           "no auto-detection"}) {
    EXPECT_NE(help.find(text), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace ldst::ingest
