// ldstctl without a gateway: flag parsing, durations and times, exit codes, output formats, and
// the error path against a real closed loopback port. The whole client against the real
// gateway is exercised by tests/e2e/network (deploy/run-network.sh).
#include "ldstctl.hpp"

#include <unistd.h>

#include <sstream>

#include <arpa/inet.h>
#include <google/protobuf/util/time_util.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "connection.hpp"
#include "exit_codes.hpp"
#include "io/json.hpp"
#include "options.hpp"
#include "output.hpp"
#include "progress.hpp"

namespace ldst::ctl {
namespace {

using google::protobuf::util::TimeUtil;

TEST(LdstctlParseDuration, UnitsNoneAndErrors) {
  EXPECT_EQ(**ParseDuration("10s", "--deadline"), std::chrono::seconds(10));
  EXPECT_EQ(**ParseDuration("10", "--deadline"), std::chrono::seconds(10));
  EXPECT_EQ(**ParseDuration("250ms", "--deadline"), std::chrono::milliseconds(250));
  EXPECT_EQ(**ParseDuration("1.5m", "--deadline"), std::chrono::seconds(90));
  EXPECT_EQ(**ParseDuration("1d", "--deadline"), std::chrono::hours(24));
  EXPECT_FALSE(ParseDuration("none", "--deadline")->has_value());
  EXPECT_FALSE(ParseDuration("0", "--deadline")->has_value());
  for (const char* bad : {"", "s", "10parsecs", "-1s", "nan", "1e300h"}) {
    Result<std::optional<std::chrono::nanoseconds>> d = ParseDuration(bad, "--deadline");
    ASSERT_FALSE(d.ok()) << bad;
    EXPECT_NE(d.status().message().find("--deadline"), std::string::npos) << bad;
  }
}

TEST(LdstctlParseTime, Rfc3339AndRelative) {
  const auto now = std::chrono::system_clock::time_point(std::chrono::seconds(1'700'000'000));
  EXPECT_EQ(ParseTime("2023-11-14T22:13:20Z", "--start", now)->seconds(), 1'700'000'000);
  EXPECT_EQ(ParseTime("2023-11-14T22:13:20.5Z", "--start", now)->nanos(), 500'000'000);
  EXPECT_EQ(ParseTime("now", "--start", now)->seconds(), 1'700'000'000);
  EXPECT_EQ(ParseTime("now-30s", "--start", now)->seconds(), 1'700'000'000 - 30);
  EXPECT_EQ(ParseTime("now+2m", "--start", now)->seconds(), 1'700'000'000 + 120);
  for (const char* bad : {"yesterday", "now*3", "2023-13-01T00:00:00Z", "now-xs"}) {
    Result<google::protobuf::Timestamp> t = ParseTime(bad, "--start", now);
    ASSERT_FALSE(t.ok()) << bad;
    EXPECT_NE(t.status().message().find("--start"), std::string::npos) << bad;
  }
}

TEST(LdstctlExitCodes, GrpcCodesMapToDistinctExitCodes) {
  EXPECT_EQ(ExitCodeForGrpc(0), 0);
  EXPECT_EQ(ExitCodeForGrpc(3), 3);    // INVALID_ARGUMENT
  EXPECT_EQ(ExitCodeForGrpc(5), 5);    // NOT_FOUND
  EXPECT_EQ(ExitCodeForGrpc(9), 9);    // FAILED_PRECONDITION
  EXPECT_EQ(ExitCodeForGrpc(10), 10);  // ABORTED
  EXPECT_EQ(ExitCodeForGrpc(14), 14);  // UNAVAILABLE
  EXPECT_EQ(ExitCodeForGrpc(1), kExitCancelled);
  EXPECT_EQ(ExitCodeForGrpc(2), kExitUnknown);
  EXPECT_EQ(ExitCodeForGrpc(99), kExitUnknown);
  std::ostringstream err;
  EXPECT_EQ(ReportGrpcError(err, 3, "reference_point.lat_deg must be in [-90, 90]"), 3);
  EXPECT_EQ(err.str(), "ERROR INVALID_ARGUMENT: reference_point.lat_deg must be in [-90, 90]\n");
  EXPECT_EQ(GrpcCodeName(9), "FAILED_PRECONDITION");
}

TEST(LdstctlConnection, LoopbackIsPlaintextElsewhereTls) {
  EXPECT_EQ(HostOf("127.0.0.1:50051"), "127.0.0.1");
  EXPECT_EQ(HostOf("[::1]:50051"), "::1");
  EXPECT_EQ(HostOf("dns:///localhost:50051"), "localhost");
  EXPECT_EQ(HostOf("gateway.example:443"), "gateway.example");
  ConnectionOptions options;
  EXPECT_FALSE(UsesTls(options));
  options.server = "[::1]:1234";
  EXPECT_FALSE(UsesTls(options));
  options.server = "gateway.example:443";
  EXPECT_TRUE(UsesTls(options));
  options.security = ConnectionOptions::Security::kInsecure;
  EXPECT_FALSE(UsesTls(options));
  options = ConnectionOptions{};
  options.server_name = "gateway";
  EXPECT_TRUE(UsesTls(options));
  options = ConnectionOptions{};
  options.ca_cert_path = "/nonexistent/ca.pem";
  Result<std::shared_ptr<grpc::Channel>> channel = MakeChannel(options);
  ASSERT_FALSE(channel.ok());
  EXPECT_NE(channel.status().message().find("--ca-cert"), std::string::npos);
  options = ConnectionOptions{};
  options.security = ConnectionOptions::Security::kTls;
  options.client_key_path = "/nonexistent/key.pem";
  EXPECT_NE(MakeChannel(options).status().message().find("--client-key needs --client-cert"),
            std::string::npos);
}

v1::TargetPosition SomePosition() {
  v1::TargetPosition p;
  p.set_tracker("trackers/t1");
  p.set_target_id("T1");
  *p.mutable_time() = TimeUtil::NanosecondsToTimestamp(1'700'000'000'123'456'789LL);
  p.set_lat_deg(45.0123456789);
  p.set_lon_deg(120.5);
  p.set_height_m(61.25);
  p.set_sigma_east_m(0.5);
  p.set_calibration("trackers/t1/calibrations/c1");
  p.set_calibration_version(2);
  p.set_observation_sequence(17);
  return p;
}

TEST(LdstctlOutput, PositionCsvHasStableColumnsAndFullPrecision) {
  const Rows rows = MakeRows({TargetPositionCells(SomePosition())}, TargetPositionCells({}), false);
  const std::string csv = RenderCsv(rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "time,stamp_ns,tracker,target_id,lat_deg,lon_deg,height_m,ecef_x_m,ecef_y_m,ecef_z_m,"
            "sigma_east_m,sigma_north_m,sigma_up_m,calibration,calibration_version,flags,"
            "observation_sequence");
  EXPECT_NE(
      csv.find("2023-11-14T22:13:20.123456789Z,1700000000123456789,trackers/t1,T1,45.012345679,"
               "120.500000000,61.2500"),
      std::string::npos)
      << csv;
}

TEST(LdstctlOutput, GapCsvHasStableColumns) {
  v1::PositionGap gap;
  gap.set_tracker("trackers/t1");
  gap.mutable_start_time()->set_seconds(1700000000);
  gap.mutable_end_time()->set_seconds(1700000005);
  gap.set_last_stored_observation_sequence(40);
  gap.set_next_observation_sequence(61);
  gap.set_lost_observation_sequence(60);
  gap.mutable_detect_time()->set_seconds(1700000008);
  EXPECT_EQ(RenderCsv(MakeRows({PositionGapCells(gap)}, PositionGapCells({}), false)),
            "tracker,start_time,end_time,last_stored_observation_sequence,"
            "next_observation_sequence,lost_observation_sequence,detect_time\n"
            "trackers/t1,2023-11-14T22:13:20Z,2023-11-14T22:13:25Z,40,61,60,"
            "2023-11-14T22:13:28Z\n");
}

TEST(LdstctlOutput, GeoJsonPointIsLonLatHeight) {
  const v1::TargetPosition p = SomePosition();
  Result<io::JsonValue> json = io::ParseJson(PositionsGeoJson({&p}));
  ASSERT_TRUE(json.ok()) << json.status().message();
  EXPECT_EQ(json->Find("type")->AsString(), "FeatureCollection");
  const io::JsonValue& feature = (*json->Find("features"))[0];
  const io::JsonValue& coordinates = *feature.Find("geometry")->Find("coordinates");
  EXPECT_DOUBLE_EQ(coordinates[0].AsNumber(), 120.5);
  EXPECT_DOUBLE_EQ(coordinates[1].AsNumber(), 45.0123456789);
  EXPECT_DOUBLE_EQ(coordinates[2].AsNumber(), 61.25);
  EXPECT_EQ(feature.Find("properties")->Find("calibration")->AsString(),
            "trackers/t1/calibrations/c1");
}

TEST(LdstctlOutput, TableAlignsAndJsonKeepsProtoNames) {
  v1::ReferencePoint a, b;
  a.set_name("referencePoints/R1");
  b.set_name("referencePoints/LONGER_NAME");
  const std::string table = RenderTable(
      MakeRows({ReferencePointCells(a), ReferencePointCells(b)}, ReferencePointCells({}), true));
  std::istringstream lines(table);
  std::string header, first, second;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(header.rfind("REFERENCE_ID", 0), 0u);
  EXPECT_EQ(first.find("0.000000000"), second.find("0.000000000"));
  EXPECT_EQ(RenderTable(MakeRows({}, ReferencePointCells({}), true)), "(none)\n");
  EXPECT_NE(MessageJson(SomePosition(), false).find("\"observation_sequence\":\"17\""),
            std::string::npos);
}

TEST(LdstctlOutput, CalibrationDetailShowsDegreesAndSigma) {
  v1::Calibration c;
  c.set_name("trackers/t1/calibrations/c1");
  (*c.mutable_parameters())["psi_e_rad"] = 0.1 * 3.14159265358979323846 / 180.0;
  (*c.mutable_parameters())["range_bias_m"] = 0.0;
  c.add_estimated("psi_e_rad");
  c.add_covariance_order("psi_e_rad");
  c.add_covariance_order("range_bias_m");
  for (double v : {1e-8, 0.0, 0.0, 0.0}) c.add_covariance(v);
  const std::string text = RenderCalibrationDetail(c);
  EXPECT_NE(text.find("0.100000"), std::string::npos) << text;
  EXPECT_NE(text.find("0.000100000"), std::string::npos) << text;
  EXPECT_NE(text.find("held"), std::string::npos) << text;
}

TEST(LdstctlProgress, LineShowsCountsAndState) {
  v1::CalibrationRun run;
  run.set_name("trackers/t1/calibrationRuns/r1");
  run.set_state(v1::CalibrationRun::COLLECTING);
  run.set_sightings_collected(5);
  run.set_sightings_needed(20);
  EXPECT_EQ(
      ProgressBar::Line(run, 20),
      "[#####...............]     5/20 sightings  COLLECTING  trackers/t1/calibrationRuns/r1");
  std::ostringstream out;
  {
    ProgressBar bar(out, false);
    bar.Update(run);
    bar.Update(run);  // unchanged: not repeated
    run.set_sightings_collected(20);
    run.set_state(v1::CalibrationRun::SUCCEEDED);
    bar.Update(run);
  }
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
}

// A loopback port nothing listens on (bound, then closed).
int ClosedLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  socklen_t length = sizeof(address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

int RunCli(const std::vector<std::string>& args, std::string* out, std::string* err) {
  std::vector<std::string> argv = {"ldstctl"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::ostringstream o, e;
  const int code = RunLdstctl(argv, o, e);
  *out = o.str();
  *err = e.str();
  return code;
}

TEST(LdstctlCli, HelpForEveryCommand) {
  std::string out, err;
  EXPECT_EQ(RunCli({"--help"}, &out, &err), 0);
  for (const char* group :
       {"trackers", "reference-points", "runs", "calibrations", "positions", "health", "gaps"})
    EXPECT_NE(out.find(std::string("  ") + group + " "), std::string::npos) << group;
  for (const auto& [group, verb] :
       std::vector<std::pair<std::string, std::string>>{{"trackers", "list"},
                                                        {"trackers", "get"},
                                                        {"reference-points", "create"},
                                                        {"reference-points", "get"},
                                                        {"reference-points", "list"},
                                                        {"reference-points", "delete"},
                                                        {"runs", "create"},
                                                        {"runs", "get"},
                                                        {"runs", "list"},
                                                        {"runs", "watch"},
                                                        {"calibrations", "get"},
                                                        {"calibrations", "list"},
                                                        {"calibrations", "activate"},
                                                        {"positions", "query"},
                                                        {"positions", "stream"},
                                                        {"health", "check"},
                                                        {"gaps", "list"}}) {
    EXPECT_EQ(RunCli({group, verb, "--help"}, &out, &err), 0) << group << " " << verb;
    EXPECT_NE(out.find("usage: ldstctl " + group + " " + verb), std::string::npos) << out;
    EXPECT_NE(out.find("--server"), std::string::npos) << group << " " << verb;
  }
}

TEST(LdstctlCli, UsageErrorsExit2AndSendNothing) {
  std::string out, err;
  EXPECT_EQ(RunCli({}, &out, &err), kExitUsage);
  EXPECT_EQ(RunCli({"bogus"}, &out, &err), kExitUsage);
  EXPECT_EQ(RunCli({"runs", "bogus"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("create|get|list|watch"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"trackers", "list", "--format", "geojson"}, &out, &err), kExitUsage);
  EXPECT_EQ(RunCli({"trackers", "list", "--deadline", "soon"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("--deadline"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"runs", "create", "--tracker", "t1"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("--collect"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"runs", "create", "--tracker", "t1", "--collect", "5", "--model", "fancy"},
                   &out, &err),
            kExitUsage);
  EXPECT_NE(err.find("--model"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"reference-points", "create", "R1", "--lat-deg", "45"}, &out, &err),
            kExitUsage);
  EXPECT_NE(err.find("--lon-deg"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"reference-points", "create", "--from-csv", "/nonexistent/references.csv"},
                   &out, &err),
            kExitUsage);
  EXPECT_EQ(RunCli({"calibrations", "get", "current"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("--tracker"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"positions", "query", "--tracker", "t1", "--start", "yesterday"}, &out, &err),
            kExitUsage);
  EXPECT_EQ(RunCli({"trackers", "list", "--page-size", "-1"}, &out, &err), kExitUsage);
}

// The flag errors CLI11 reports name the flag (or argument) and exit 2 before anything is sent.
TEST(LdstctlCli, FlagErrorsNameTheFlag) {
  std::string out, err;
  EXPECT_EQ(RunCli({"trackers", "get", "t", "--bogus", "1"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("--bogus"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"trackers", "get", "t", "--server"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("--server"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"trackers", "get"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("TRACKER"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"trackers", "get", "t", "u"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("u"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"reference-points", "create", "R1", "--lat-deg", "nan", "--lon-deg", "1",
                    "--height-m", "1"},
                   &out, &err),
            kExitUsage);
  EXPECT_NE(err.find("--lat-deg"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"runs", "create", "--tracker", "t1", "--collect", "many"}, &out, &err),
            kExitUsage);
  EXPECT_NE(err.find("--collect"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"runs"}, &out, &err), kExitUsage);
  EXPECT_NE(err.find("create|get|list|watch"), std::string::npos) << err;
  EXPECT_EQ(RunCli({"trackers", "get", "--help"}, &out, &err), kExitOk);
  EXPECT_NE(out.find("usage: ldstctl trackers get [OPTIONS] TRACKER"), std::string::npos) << out;
  EXPECT_NE(out.find("127.0.0.1:50051"), std::string::npos) << out;  // defaults shown
}

TEST(LdstctlCli, NoServerIsUnavailableWithItsExitCode) {
  const std::string server = "127.0.0.1:" + std::to_string(ClosedLoopbackPort());
  std::string out, err;
  EXPECT_EQ(RunCli({"trackers", "list", "--server", server, "--deadline", "3s"}, &out, &err), 14);
  EXPECT_EQ(err.rfind("ERROR UNAVAILABLE: ", 0), 0u) << err;
  EXPECT_TRUE(out.empty()) << out;
  // A stream fails the same way (no deadline needed: the connection is refused).
  EXPECT_EQ(RunCli({"positions", "stream", "--server", server, "--deadline", "3s"}, &out, &err),
            14);
  EXPECT_EQ(err.rfind("ERROR UNAVAILABLE: ", 0), 0u) << err;
}

}  // namespace
}  // namespace ldst::ctl
