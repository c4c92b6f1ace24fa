// ldst-ingest run for real: a separate process on a per-test DDS domain (loopback-only Cyclone
// configuration), fed by this test over files, UDP, TCP and a pty, and observed on the bus.
//   1. sim at max speed: the whole paper:12 session, in sequence, equal to `ldst simulate`.
//   2. NMEA logs (file, UDP): PoseSamples equal gpsd's positions; no-fix counted, no pose.
//   3. LDS lines over TCP (with a reconnect) and a pty serial port; malformed lines counted.
//   4. NMEA + LDS live: Observations with the pose interpolated to each range.
//   5. bad config -> exit 2 naming the member; SIGTERM -> exit 0 within 2 s.
// Every wait is bounded (<= 20 s); every child process is killed and reaped on the way out.

#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "geodesy/geodesy.hpp"
#include "ingest_test_support.hpp"
#include "ingest_test_util.hpp"
#include "io/sightings_csv.hpp"
#include "live_track.hpp"
#include "messages/messages.hpp"
#include "nmea/geoid.hpp"
#include "sanitizer_slowdown.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::ingest::testing {
namespace {

/// ldst-ingest exits within 2 s of SIGTERM or SIGINT (scaled in the sanitized builds).
constexpr double kStopBoundMs = 2000.0 * ldst::testing::kSanitizerSlowdown;

constexpr auto kWait = 20s;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// ---------------------------------------------------------------------------------------------
// 1. The simulator at max speed publishes the whole session.

TEST(IngestIntegration, SimAtMaxSpeedPublishesTheWholePaperSessionInOrder) {
  TempDir dir;
  const int seed = 5;
  const std::int64_t start_ns = 1'765'000'000'000'000'000;
  {
    ChildProcess simulate(test_paths::kLdst,
                          {"simulate", "--scenario", "paper:12", "--seed", std::to_string(seed),
                           "--out", dir.File("sim")},
                          dir, "simulate");
    ASSERT_EQ(simulate.WaitExit(20s), 0) << simulate.Stderr();
  }
  io::ReadReport report;
  const auto csv =
      io::ReadObservationsCsv(dir.File("sim/observations.csv"), SightingSigmas{}, &report);
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  ASSERT_EQ(csv->size(), 1200u);
  const auto scenario = sim::PaperScenario(12);
  ASSERT_TRUE(scenario.ok());
  const auto truth = sim::Simulate(*scenario, seed);
  ASSERT_TRUE(truth.ok());

  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok()) << participant.status().message();
  Collector<ldst_Observation> observations(*participant);
  Collector<ldst_PoseSample> poses(*participant);
  Collector<ldst_RangeSample> ranges(*participant);
  Collector<ldst_ReferencePoint> references(*participant);
  StatusWatch status(*participant, ProcessId("sim"));

  const auto t0 = Clock::now();
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--source", "sim", "--speed", "max", "--exit-when-done", "--seed",
                                  std::to_string(seed), "--tracker", "it-sim",
                                  "--publish-references", "--session-start-ns",
                                  std::to_string(start_ns), "--process-id", ProcessId("sim")}),
                      dir, "ingest");
  const bool all = PollUntil(
      kWait,
      [&] {
        return observations.samples().size() >= 1200 && poses.samples().size() >= 1200 &&
               ranges.samples().size() >= 1200;
      },
      observations, poses, ranges, references, status);
  const double receive_ms = Ms(Clock::now() - t0);
  const std::optional<int> code = ingest.WaitExit(kWait);
  observations.Poll();
  status.Poll();
  std::printf(
      "sim max: 1200 observations received in %.0f ms (incl. discovery); exit after %.0f ms\n",
      receive_ms, Ms(Clock::now() - t0));
  ASSERT_TRUE(all) << "received " << observations.samples().size() << " observations, "
                   << poses.samples().size() << " poses, " << ranges.samples().size() << " ranges\n"
                   << ingest.Stderr();
  EXPECT_EQ(code, 0) << ingest.Stderr();
  ASSERT_EQ(observations.samples().size(), 1200u) << "duplicates?";

  // In sequence order, no gap, all for our tracker.
  for (std::size_t i = 0; i < 1200; ++i) {
    const ldst_Observation& o = observations.samples()[i];
    ASSERT_EQ(o.sequence, i + 1) << "gap or reordering at " << i;
    ASSERT_EQ(bus::FromFixed(o.tracker_id), "it-sim");
    ASSERT_EQ(o.flags, ldst_OBS_SIMULATED) << "simulated data says so";
  }

  // Equal to observations.csv at the precision the CSV is written (format ours the same way),
  // and to the in-process simulation at full precision.
  std::vector<Observation> ours;
  for (const ldst_Observation& o : observations.samples()) {
    Observation obs = msg::ObservationFromIdl(o);
    obs.stamp_s = static_cast<double>(o.stamp_ns - start_ns) * 1e-9;
    obs.tracker_id = (*csv)[0].tracker_id;
    ours.push_back(obs);
  }
  const auto ours_rounded =
      io::ParseObservationsCsv(io::FormatObservationsCsv(ours), SightingSigmas{}, nullptr);
  ASSERT_TRUE(ours_rounded.ok());
  ASSERT_EQ(ours_rounded->size(), 1200u);
  for (std::size_t i = 0; i < 1200; ++i) {
    const Observation& a = (*ours_rounded)[i];
    const Observation& b = (*csv)[i];
    SCOPED_TRACE(i);
    EXPECT_NEAR(a.stamp_s, b.stamp_s, 1e-9);
    EXPECT_NEAR(a.observer.lat_deg, b.observer.lat_deg, 1e-9);
    EXPECT_NEAR(a.observer.lon_deg, b.observer.lon_deg, 1e-9);
    EXPECT_NEAR(a.observer.height_m, b.observer.height_m, 1e-9);
    EXPECT_NEAR(a.attitude.heading_rad, b.attitude.heading_rad, 1e-9);
    EXPECT_NEAR(a.attitude.pitch_rad, b.attitude.pitch_rad, 1e-9);
    EXPECT_NEAR(a.attitude.roll_rad, b.attitude.roll_rad, 1e-9);
    EXPECT_NEAR(a.range_m, b.range_m, 1e-9);
    EXPECT_EQ(a.reference_id, b.reference_id);
    EXPECT_EQ(a.target_id, b.target_id);
    EXPECT_NEAR(a.sigma.range_m, b.sigma.range_m, 1e-9);
    EXPECT_NEAR(a.sigma.position_m, b.sigma.position_m, 1e-9);

    const ldst_Observation& o = observations.samples()[i];
    const Observation& t = truth->observations[i];
    EXPECT_EQ(o.stamp_ns, start_ns + std::llround(t.stamp_s * 1e9));
    EXPECT_NEAR(o.lat_deg, t.observer.lat_deg, 1e-9);
    EXPECT_NEAR(o.lon_deg, t.observer.lon_deg, 1e-9);
    EXPECT_NEAR(o.height_m, t.observer.height_m, 1e-9);
    EXPECT_NEAR(o.heading_rad, t.attitude.heading_rad, 1e-9);
    EXPECT_NEAR(o.range_m, t.range_m, 1e-9);
    // The raw samples carry the same readings at the same stamps.
    EXPECT_EQ(poses.samples()[i].stamp_ns, o.stamp_ns);
    EXPECT_EQ(poses.samples()[i].lat_deg, o.lat_deg);
    EXPECT_EQ(ranges.samples()[i].range_m, o.range_m);
    EXPECT_EQ(bus::FromFixed(poses.samples()[i].source), "sim");
  }
  const auto references_with_id = std::count_if(
      ours.begin(), ours.end(), [](const Observation& o) { return o.reference_id.has_value(); });
  EXPECT_EQ(references_with_id, 200);

  // --publish-references: the scenario's catalog.
  ASSERT_EQ(references.samples().size(), truth->references.size());
  for (const ldst_ReferencePoint& r : references.samples()) {
    const auto it = std::find_if(
        truth->references.begin(), truth->references.end(),
        [&](const ReferencePoint& p) { return p.reference_id == bus::FromFixed(r.reference_id); });
    ASSERT_NE(it, truth->references.end());
    EXPECT_NEAR(r.lat_deg, it->position.lat_deg, 1e-12);
    EXPECT_NEAR(r.height_m, it->position.height_m, 1e-9);
    EXPECT_FALSE(r.deleted);
  }
  // The heartbeat's counters.
  EXPECT_EQ(status.Counter("observations_out"), 1200u);
  EXPECT_EQ(status.Counter("sim_observations"), 1200u);
  EXPECT_EQ(status.Counter("poses_in"), 1200u);
  EXPECT_EQ(status.Counter("references_published"), 2u);
  EXPECT_EQ(status.tracker_id(), "it-sim");
}

TEST(IngestIntegration, ReplayOfARecordedSessionCsvPublishesItsRows) {
  TempDir dir;
  {
    ChildProcess simulate(
        test_paths::kLdst,
        {"simulate", "--scenario", "paper:1", "--seed", "2", "--out", dir.File("rec")}, dir,
        "simulate");
    ASSERT_EQ(simulate.WaitExit(20s), 0) << simulate.Stderr();
  }
  const auto csv =
      io::ReadObservationsCsv(dir.File("rec/observations.csv"), SightingSigmas{}, nullptr);
  ASSERT_TRUE(csv.ok());
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_Observation> observations(*participant);
  const std::int64_t start_ns = 1'700'000'000'000'000'000;
  ChildProcess ingest(
      test_paths::kIngest,
      IngestArgs({"--source", "replay", "--replay", dir.File("rec/observations.csv"), "--speed",
                  "max", "--exit-when-done", "--tracker", "replayed", "--session-start-ns",
                  std::to_string(start_ns)}),
      dir, "ingest");
  std::optional<int> code;
  PollUntil(
      kWait, [&] { return (code = ingest.WaitExit(0ms)).has_value(); }, observations);
  observations.Poll();
  EXPECT_EQ(code, 0) << ingest.Stderr();
  ASSERT_EQ(observations.samples().size(), csv->size()) << ingest.Stderr();
  for (std::size_t i = 0; i < csv->size(); ++i) {
    const ldst_Observation& o = observations.samples()[i];
    const Observation& row = (*csv)[i];
    ASSERT_EQ(o.sequence, i + 1);
    EXPECT_EQ(o.stamp_ns, start_ns + std::llround(row.stamp_s * 1e9));
    EXPECT_EQ(o.lat_deg, row.observer.lat_deg);
    EXPECT_EQ(o.height_m, row.observer.height_m);
    EXPECT_EQ(o.heading_rad, row.attitude.heading_rad);
    EXPECT_EQ(o.range_m, row.range_m);
    EXPECT_EQ(bus::FromFixed(o.reference_id), row.reference_id.value_or(""));
    EXPECT_EQ(bus::FromFixed(o.tracker_id), "replayed");
    EXPECT_EQ(o.flags, 0u) << "a replayed recording is sensor data";
  }
}

// ---------------------------------------------------------------------------------------------
// 2. NMEA logs -> PoseSamples equal to gpsd's decoding.

struct PoseCheck {
  int compared = 0;
  int hae_compared = 0;
};

// Compares one tracker's PoseSamples with gpsd's TPVs of `log`.
PoseCheck CompareWithGpsd(const std::vector<ldst_PoseSample>& poses, const std::string& log,
                          const nmea::GeoidModel* geoid, bool separation_in_gga) {
  PoseCheck check;
  const auto gpsd = GpsdGgaFixes(log);
  EXPECT_FALSE(gpsd.empty()) << log;
  for (const ldst_PoseSample& p : poses) {
    EXPECT_NE(p.lat_deg, 0.0);
    EXPECT_NE(p.lon_deg, 0.0);
    EXPECT_EQ(bus::FromFixed(p.source), "nmea");
    const auto tpv = gpsd.find(DayMsOfStamp(p.stamp_ns));
    if (tpv == gpsd.end()) continue;
    EXPECT_NEAR(p.lat_deg, *tpv->second.lat, 1e-9) << log;
    EXPECT_NEAR(p.lon_deg, *tpv->second.lon, 1e-9) << log;
    ++check.compared;
    if (!tpv->second.alt_hae) continue;
    if (separation_in_gga) {
      EXPECT_NEAR(p.height_m, *tpv->second.alt_hae, 1e-3) << log;  // altMSL + GGA separation
    } else if (geoid != nullptr) {
      // No separation in the GGA: ours is EGM96's N, gpsd's its own table (< 1 m apart);
      // the GGA altitude itself must come back exactly.
      const double n = *geoid->GeoidSeparationM(p.lat_deg, p.lon_deg);
      EXPECT_NEAR(p.height_m - n, *tpv->second.alt_msl, 1e-3) << log;
      EXPECT_NEAR(p.height_m, *tpv->second.alt_hae, 1.0) << log;
    }
    ++check.hae_compared;
  }
  return check;
}

TEST(IngestIntegration, NmeaLogFilesGivePosesEqualToGpsdAndCountNoFix) {
  TempDir dir;
  const std::string logs = LogDir();
  const auto geoid_model = nmea::OpenDefaultGeoidModel();
  const nmea::GeoidModel* geoid = geoid_model.ok() ? geoid_model->get() : nullptr;
  const std::string config = dir.Write("nmea.json", R"({
    "exit_when_done": true,
    "trackers": [
      {"tracker_id": "rst39", "pose": {"transport": {"type": "file", "path": ")" +
                                                        logs + R"(/rst39.log"},
                                       "attitude": "pashr", "geoid": "auto"}},
      {"tracker_id": "ublox", "pose": {"transport": {"type": "file", "path": ")" +
                                                        logs + R"(/ublox-zed-f9p-nmea.log"},
                                       "attitude": "fixed", "heading_deg": 45}},
      {"tracker_id": "hemi", "pose": {"transport": {"type": "file", "path": ")" +
                                                        logs + R"(/hemi.log"},
                                      "attitude": "hdt"}}
    ]})");
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_PoseSample> poses(*participant);
  StatusWatch status(*participant, ProcessId("nmea"));
  const auto t0 = Clock::now();
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--config", config, "--process-id", ProcessId("nmea")}), dir,
                      "ingest");
  const std::optional<int> code = [&] {
    std::optional<int> c;
    PollUntil(
        kWait, [&] { return (c = ingest.WaitExit(0ms)).has_value(); }, poses, status);
    return c;
  }();
  poses.Poll();
  status.Poll();
  std::printf("nmea files: %zu poses, exit after %.0f ms\n", poses.samples().size(),
              Ms(Clock::now() - t0));
  ASSERT_EQ(code, 0) << ingest.Stderr();

  const auto rst39 = OfTracker(poses.samples(), "rst39");
  const auto ublox = OfTracker(poses.samples(), "ublox");
  const auto hemi = OfTracker(poses.samples(), "hemi");
  if (geoid != nullptr) {
    EXPECT_EQ(rst39.size(), 39u);  // 40 GGA, the last has no PASHR after it
    const PoseCheck c = CompareWithGpsd(rst39, "rst39.log", geoid, false);
    EXPECT_EQ(c.compared, 38);
    EXPECT_EQ(c.hae_compared, 38);
  } else {
    EXPECT_TRUE(rst39.empty());
    EXPECT_EQ(status.Counter("rst39/nmea_no_geoid_rejected"), 40u);
  }
  EXPECT_EQ(ublox.size(), 29u);
  const PoseCheck u = CompareWithGpsd(ublox, "ublox-zed-f9p-nmea.log", geoid, true);
  EXPECT_EQ(u.compared, 29);
  EXPECT_EQ(u.hae_compared, 29);
  for (const ldst_PoseSample& p : ublox) EXPECT_NEAR(p.heading_rad, geo::DegToRad(45.0), 1e-12);

  // hemi.log: 194 no-fix GGA counted on the status topic, none became a pose; only the 4 fixes
  // with an HDT heading in their epoch did.
  EXPECT_EQ(status.Counter("hemi/nmea_no_fix_skipped"), 194u);
  EXPECT_EQ(status.Counter("hemi/nmea_empty_field_skipped"), 211u);
  EXPECT_EQ(status.Counter("hemi/poses_in"), 4u);
  EXPECT_EQ(status.Counter("hemi/nmea_no_attitude_rejected"), 17u);
  ASSERT_EQ(hemi.size(), 4u);
  for (const ldst_PoseSample& p : hemi) {
    EXPECT_NEAR(p.lat_deg, 42.3637, 1e-3);
    EXPECT_NEAR(p.lon_deg, -71.0324, 1e-3);
    EXPECT_GT(geo::RadToDeg(p.heading_rad), 270.0);
  }
  EXPECT_EQ(status.Counter("nmea_no_fix_skipped"), 194u);
  EXPECT_EQ(status.Counter("nmea_checksum_errors"), 0u);
  EXPECT_EQ(status.Counter("poses_in"), poses.samples().size());
}

TEST(IngestIntegration, NmeaOverUdpGivesTheSamePosesAndSigtermExitsZero) {
  TempDir dir;
  const auto geoid_model = nmea::OpenDefaultGeoidModel();
  if (!geoid_model.ok())
    GTEST_SKIP() << "no EGM96 model (install proj-data): " << geoid_model.status().message();
  const std::string config = dir.Write("udp.json", R"({"trackers": [
      {"tracker_id": "rst39-udp", "pose": {"transport": {"type": "udp", "bind_address": "127.0.0.1", "port": 0},
                                           "attitude": "pashr"}}]})");
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_PoseSample> poses(*participant);
  StatusWatch status(*participant, ProcessId("udp"));
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--config", config, "--process-id", ProcessId("udp")}), dir,
                      "ingest");
  const auto listening = ingest.WaitForLog("\"udp_listening\"", kWait);
  ASSERT_TRUE(listening.has_value()) << ingest.Stderr();
  const std::optional<long> port = JsonInt(*listening, "port");
  ASSERT_TRUE(port && *port > 0) << *listening;
  ASSERT_TRUE(WaitForIngestReaders(ingest, {"pose_readers"}, kWait)) << ingest.Stderr();

  const auto text = ReadFile(LogDir() + "/rst39.log");
  ASSERT_TRUE(text.has_value());
  UdpSender sender(static_cast<int>(*port));
  int sent = 0;
  for (const std::string& line : Lines(*text)) {
    if (line.empty()) continue;
    ASSERT_TRUE(sender.Send(line + "\r\n"));
    if (++sent % 20 == 0) std::this_thread::sleep_for(1ms);
  }
  const auto t0 = Clock::now();
  PollUntil(
      kWait, [&] { return poses.samples().size() >= 39; }, poses);
  std::printf("nmea udp: %d datagrams -> %zu poses in %.0f ms\n", sent, poses.samples().size(),
              Ms(Clock::now() - t0));
  ASSERT_EQ(poses.samples().size(), 39u) << ingest.Stderr();
  const PoseCheck c = CompareWithGpsd(poses.samples(), "rst39.log", geoid_model->get(), false);
  EXPECT_EQ(c.compared, 38);
  EXPECT_TRUE(status.WaitFor("udp_datagrams_in", static_cast<std::uint64_t>(sent), 5s))
      << status.Counter("udp_datagrams_in") << " of " << sent;

  const auto stop = Clock::now();
  ASSERT_TRUE(ingest.Signal(SIGTERM));
  const std::optional<int> code = ingest.WaitExit(kWait);
  const double stop_ms = Ms(Clock::now() - stop);
  std::printf("SIGTERM -> exit in %.0f ms\n", stop_ms);
  EXPECT_EQ(code, 0) << ingest.Stderr();
  EXPECT_LT(stop_ms, kStopBoundMs);
}

// ---------------------------------------------------------------------------------------------
// 3. LDS range lines over TCP and over a serial port (pty).

TEST(IngestIntegration, LdsLinesOverTcpAndPtySerialAreReceivedAndMalformedCounted) {
  TempDir dir;
  TcpServer server;
  int master = -1, slave = -1;
  char pty_name[128] = {0};
  ASSERT_EQ(::openpty(&master, &slave, pty_name, nullptr, nullptr), 0) << std::strerror(errno);
  struct PtyCloser {
    int a, b;
    ~PtyCloser() {
      ::close(a);
      ::close(b);
    }
  } closer{master, slave};
  const std::string config =
      dir.Write("lds.json", R"({"trackers": [
      {"tracker_id": "lds-tcp", "range": {"transport": {"type": "tcp", "host": "127.0.0.1",
        "port": )" + std::to_string(server.port()) +
                                R"(, "reconnect_initial_s": 0.1, "reconnect_max_s": 0.5},
        "sigma_range_m": 0.003}},
      {"tracker_id": "lds-pty", "range": {"transport": {"type": "serial", "device": ")" +
                                std::string(pty_name) + R"(", "baud": 115200, "parity": "none",
        "data_bits": 8, "stop_bits": 1}}}]})");
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_RangeSample> ranges(*participant);
  StatusWatch status(*participant, ProcessId("lds"));
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--config", config, "--process-id", ProcessId("lds")}), dir,
                      "ingest");
  ASSERT_TRUE(server.Accept(kWait)) << "no TCP connection from the ingest\n" << ingest.Stderr();
  ASSERT_TRUE(ingest.WaitForLog("\"serial_opened\"", kWait).has_value()) << ingest.Stderr();
  ASSERT_TRUE(WaitForIngestReaders(ingest, {"range_readers"}, kWait)) << ingest.Stderr();

  // TCP: a line split across sends, a malformed line, a reference tag.
  ASSERT_TRUE(server.Send("101.5,8"));
  std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(server.Send("0\r\nbad-li"));
  std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(server.Send("ne\r\n102.25\r\n103.0,77,ref=R1\r\n"));
  // Serial: raw bytes through the pty.
  const std::string serial = "201.5,60\n0\n202.75\n";
  ASSERT_EQ(::write(master, serial.data(), serial.size()), static_cast<ssize_t>(serial.size()));

  PollUntil(
      kWait, [&] { return ranges.samples().size() >= 5; }, ranges);
  const auto tcp = OfTracker(ranges.samples(), "lds-tcp");
  const auto pty = OfTracker(ranges.samples(), "lds-pty");
  ASSERT_EQ(tcp.size(), 3u) << ingest.Stderr();
  ASSERT_EQ(pty.size(), 2u) << ingest.Stderr();
  EXPECT_DOUBLE_EQ(tcp[0].range_m, 101.5);
  EXPECT_DOUBLE_EQ(tcp[0].signal_strength, 80.0);
  EXPECT_DOUBLE_EQ(tcp[0].sigma_range_m, 0.003);
  EXPECT_DOUBLE_EQ(tcp[1].range_m, 102.25);
  EXPECT_LT(tcp[1].signal_strength, 0.0);  // not reported
  EXPECT_DOUBLE_EQ(tcp[2].range_m, 103.0);
  EXPECT_DOUBLE_EQ(tcp[2].signal_strength, 77.0);
  EXPECT_EQ(bus::FromFixed(tcp[2].reference_id), "R1");
  EXPECT_EQ(bus::FromFixed(tcp[0].reference_id), "");
  EXPECT_DOUBLE_EQ(pty[0].range_m, 201.5);
  EXPECT_DOUBLE_EQ(pty[0].signal_strength, 60.0);
  EXPECT_DOUBLE_EQ(pty[1].range_m, 202.75);
  for (const auto& r : ranges.samples()) {
    EXPECT_GT(r.range_m, 0.0);  // the "0" line is never a range
    EXPECT_LT(std::abs(r.stamp_ns - msg::NowNs()), 20'000'000'000);  // stamped on arrival (UTC)
  }
  EXPECT_TRUE(status.WaitFor("lds-tcp/lds_malformed", 1, 5s));
  EXPECT_TRUE(status.WaitFor("lds-pty/lds_malformed", 1, 5s));
  EXPECT_EQ(status.Counter("lds-tcp/lds_malformed"), 1u);
  EXPECT_EQ(status.Counter("lds-pty/lds_malformed"), 1u);
  EXPECT_EQ(status.Counter("lds_malformed"), 2u);
  EXPECT_EQ(status.Counter("lds-tcp/ranges_in"), 3u);
  const auto logged = ingest.WaitForLog("bad-line", 5s);
  ASSERT_TRUE(logged.has_value()) << "the malformed line's text is not in the log";
  EXPECT_NE(logged->find("\"lds_malformed\""), std::string::npos) << *logged;

  // The TCP server goes away and comes back: the ingest reconnects and carries on.
  server.CloseClient();
  ASSERT_TRUE(server.Accept(kWait)) << "no reconnect\n" << ingest.Stderr();
  ASSERT_TRUE(server.Send("104.5\n"));
  PollUntil(
      kWait, [&] { return OfTracker(ranges.samples(), "lds-tcp").size() >= 4; }, ranges);
  ASSERT_EQ(OfTracker(ranges.samples(), "lds-tcp").size(), 4u) << ingest.Stderr();
  EXPECT_TRUE(status.WaitFor("lds-tcp/tcp_connects", 2, 5s));

  const auto stop = Clock::now();
  ASSERT_TRUE(ingest.Signal(SIGINT));
  EXPECT_EQ(ingest.WaitExit(kWait), 0) << ingest.Stderr();
  EXPECT_LT(Ms(Clock::now() - stop), kStopBoundMs);
}

// ---------------------------------------------------------------------------------------------
// 4. NMEA (UDP) + LDS (TCP) live: Observations with the pose interpolated to each range.

TEST(IngestIntegration, LiveNmeaAndLdsGiveObservationsWithInterpolatedPoses) {
  TempDir dir;
  TcpServer server;
  const std::string config =
      dir.Write("live.json", R"({"trackers": [
      {"tracker_id": "live", "target_id": "T9",
       "pose": {"transport": {"type": "udp", "port": 0}, "attitude": "pashr", "geoid": "none"},
       "range": {"transport": {"type": "tcp", "host": "127.0.0.1", "port": )" +
                                 std::to_string(server.port()) + R"(}, "sigma_range_m": 0.004,
                 "weak_signal_below": 89},
       "alignment": {"max_gap_s": 0.2}}]})");
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_Observation> observations(*participant);
  Collector<ldst_PoseSample> poses(*participant);
  StatusWatch status(*participant, ProcessId("live"));
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--config", config, "--process-id", ProcessId("live")}), dir,
                      "ingest");
  const auto listening = ingest.WaitForLog("\"udp_listening\"", kWait);
  ASSERT_TRUE(listening.has_value()) << ingest.Stderr();
  ASSERT_TRUE(server.Accept(kWait)) << ingest.Stderr();
  ASSERT_TRUE(WaitForIngestReaders(ingest, {"pose_readers", "observation_readers"}, kWait))
      << ingest.Stderr();

  // Poses at 10 Hz from 1 s ago to 5 s ahead, stamped in UTC now: a slow straight track.
  const LiveTrack live = MakeLiveTrack(msg::NowNs());
  const std::vector<LiveTrack::Epoch>& track = live.epochs;
  UdpSender sender(static_cast<int>(*JsonInt(*listening, "port")));
  for (const std::string& datagram : live.datagrams) ASSERT_TRUE(sender.Send(datagram));
  PollUntil(
      kWait, [&] { return poses.samples().size() >= 60; }, poses);
  ASSERT_GE(poses.samples().size(), 60u)
      << "udp_datagrams_in " << status.Counter("udp_datagrams_in") << ", nmea_sentences_ok "
      << status.Counter("nmea_sentences_ok") << ", poses_in " << status.Counter("poses_in")
      << ", status reports " << status.reports() << "\n"
      << ingest.Stderr();

  // LDS ranges over the next second (stamped on arrival, inside the track).
  // The last line marks a common-target sighting (tgt=): target_id from the tag, not the config.
  const std::vector<std::string> lines = {"150.0,90", "150.5,91", "151.0,88,ref=R1",
                                          "151.5",    "152.0,80", "152.5,tgt=mast-3"};
  for (const std::string& line : lines) {
    ASSERT_TRUE(server.Send(line + "\r\n"));
    std::this_thread::sleep_for(150ms);
  }
  PollUntil(
      kWait, [&] { return observations.samples().size() >= lines.size(); }, observations);
  ASSERT_EQ(observations.samples().size(), lines.size()) << ingest.Stderr();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const ldst_Observation& o = observations.samples()[i];
    SCOPED_TRACE(lines[i]);
    EXPECT_EQ(o.sequence, i + 1);
    EXPECT_DOUBLE_EQ(o.range_m, 150.0 + 0.5 * static_cast<double>(i));
    EXPECT_EQ(bus::FromFixed(o.reference_id), i == 2 ? "R1" : "");
    EXPECT_EQ(bus::FromFixed(o.target_id), i == 2 ? "" : i == 5 ? "mast-3" : "T9");
    EXPECT_DOUBLE_EQ(o.sigma_range_m, 0.004);
    // Strength 88 and 80 are under 89; a line without a strength is never weak.
    EXPECT_EQ(o.flags, i == 2 || i == 4 ? ldst_OBS_WEAK_SIGNAL
                       : i == 5         ? ldst_OBS_COMMON_TARGET
                                        : 0u);
    // PASHR's 0.05 deg, grown over the 0.1 s span (attitude.sigma_accel_rad_s2 0.5: at most
    // 0.5 * 0.1^2 / 8 rad at the midpoint).
    EXPECT_GE(o.sigma_heading_rad, geo::DegToRad(0.05));
    EXPECT_LE(o.sigma_heading_rad, std::hypot(geo::DegToRad(0.05), 0.5 * 0.01 / 8) + 1e-12);
    // The pose interpolated to the range's stamp between the generated epochs around it.
    ASSERT_GT(o.stamp_ns, track.front().stamp_ns);
    ASSERT_LT(o.stamp_ns, track.back().stamp_ns);
    const auto after =
        std::lower_bound(track.begin(), track.end(), o.stamp_ns,
                         [](const LiveTrack::Epoch& g, std::int64_t t) { return g.stamp_ns < t; });
    const LiveTrack::Epoch& a = *(after - 1);
    const LiveTrack::Epoch& b = *after;
    const double f =
        static_cast<double>(o.stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
    EXPECT_NEAR(o.lat_deg, a.lat_deg + f * (b.lat_deg - a.lat_deg), 1e-9);
    EXPECT_NEAR(o.lon_deg, a.lon_deg + f * (b.lon_deg - a.lon_deg), 1e-9);
    EXPECT_NEAR(o.height_m, a.height_m + f * (b.height_m - a.height_m), 1e-4);
    EXPECT_NEAR(geo::RadToDeg(o.heading_rad), a.heading_deg + f * (b.heading_deg - a.heading_deg),
                1e-3);
    EXPECT_NEAR(geo::RadToDeg(o.roll_rad), 0.5, 1e-6);
    EXPECT_NEAR(geo::RadToDeg(o.pitch_rad), -0.3, 1e-6);
  }
  EXPECT_TRUE(status.WaitFor("observations_out", lines.size(), 5s));
  EXPECT_EQ(status.Counter("ranges_rejected_no_pose"), 0u);
  ASSERT_TRUE(ingest.Signal(SIGTERM));
  EXPECT_EQ(ingest.WaitExit(kWait), 0) << ingest.Stderr();
}

// ---------------------------------------------------------------------------------------------
// 5. Bad configuration and signals.

TEST(IngestIntegration, BadConfigExitsTwoNamingTheMember) {
  TempDir dir;
  const std::string config = dir.Write("bad.json", R"({"trackers": [{"tracker_id": "a",
      "range": {"transport": {"type": "udp", "port": 0, "baud": 9600}}}]})");
  ChildProcess bad_member(test_paths::kIngest, IngestArgs({"--config", config}), dir, "bad_member");
  EXPECT_EQ(bad_member.WaitExit(kWait), 2);
  EXPECT_NE(bad_member.Stderr().find("config.trackers[0].range.transport.baud: unknown member"),
            std::string::npos)
      << bad_member.Stderr();

  ChildProcess bad_flag(test_paths::kIngest, IngestArgs({"--speed", "fast"}), dir, "bad_flag");
  EXPECT_EQ(bad_flag.WaitExit(kWait), 2);
  EXPECT_NE(bad_flag.Stderr().find("--speed"), std::string::npos) << bad_flag.Stderr();

  ChildProcess unknown_flag(test_paths::kIngest, IngestArgs({"--trackr", "x"}), dir,
                            "unknown_flag");
  EXPECT_EQ(unknown_flag.WaitExit(kWait), 2);
  EXPECT_NE(unknown_flag.Stderr().find("--trackr"), std::string::npos) << unknown_flag.Stderr();

  ChildProcess help(test_paths::kIngest, {"--help"}, dir, "help");
  EXPECT_EQ(help.WaitExit(kWait), 0);
  EXPECT_NE(help.Stdout().find("--publish-references"), std::string::npos);
  EXPECT_NE(help.Stdout().find("\"trackers\""), std::string::npos);
}

TEST(IngestIntegration, SigtermDuringARealtimeSessionExitsZeroWithinTwoSeconds) {
  TempDir dir;
  auto participant = bus::Participant::Create(TestDomain());
  ASSERT_TRUE(participant.ok());
  Collector<ldst_Observation> observations(*participant);
  StatusWatch status(*participant, ProcessId("sigterm"));
  ChildProcess ingest(test_paths::kIngest,
                      IngestArgs({"--tracker", "rt", "--source", "sim", "--scenario", "paper:12",
                                  "--process-id", ProcessId("sigterm")}),
                      dir, "ingest");
  // Realtime: 12 sightings per second. Wait for a few, then stop it.
  ASSERT_TRUE(PollUntil(
      kWait, [&] { return observations.samples().size() >= 5; }, observations))
      << ingest.Stderr();
  const auto stop = Clock::now();
  ASSERT_TRUE(ingest.Signal(SIGTERM));
  const std::optional<int> code = ingest.WaitExit(kWait);
  const double stop_ms = Ms(Clock::now() - stop);
  std::printf("realtime sim: SIGTERM -> exit in %.0f ms\n", stop_ms);
  EXPECT_EQ(code, 0) << ingest.Stderr();
  EXPECT_LT(stop_ms, kStopBoundMs);
  observations.Poll();
  for (std::size_t i = 0; i < observations.samples().size(); ++i) {
    EXPECT_EQ(observations.samples()[i].sequence, i + 1);
  }
  EXPECT_LT(observations.samples().size(), 200u);  // it was really paced
  status.Poll();
  EXPECT_EQ(status.state(), 2) << "the last heartbeat says stopping";
  EXPECT_NE(ingest.Stderr().find("\"stopped\""), std::string::npos);
}

}  // namespace
}  // namespace ldst::ingest::testing
