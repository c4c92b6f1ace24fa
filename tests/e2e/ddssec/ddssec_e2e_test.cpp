// DDS Security end to end on loopback (LABEL e2e): the PKI made at test time by
// deploy/security/make-pki.sh in a temp folder, every process on
// CYCLONEDDS_URI = loopback.xml + secure.xml with its own identity (LDST_DDS_IDENTITY); this
// test's participant is the "gateway" identity (it requests calibrations and reads everything).
//
// (a) A secured network works: the real ldst-ingest (simulated tracker), ldst-positioning and
//     ldst-calibration; a calibration run over the bus; its parameters reach positioning, and
//     every position of the next session carries them.
// (b) Intruders change nothing: a participant without a certificate, one with a valid
//     certificate whose permissions allow neither topic ("probe"), and one with that certificate
//     and forged permissions that allow everything (signed by a CA of its own, which its local
//     checks trust and no one else does) try to publish a calibration and an observation
//     (ddssec_intruder). Positioning keeps its calibration and positions nothing of theirs.
//     Positive controls with the same tool: as "calibration" its calibration is applied, as the
//     tracker's ingest its observation is positioned (so the test can fail).
// (c) An ingest identity publishes only for its tracker: the holder of ingest-T1's identity
//     sending Observations with tracker_id T2 in T1's partition gets them rejected (the
//     tracker_id binding, logged naming tracker_id), and cannot create a writer in T2's
//     partition ("Not Allowed By Security"); positioning positions none of them, while T2's own
//     identity gets its observation positioned.

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "messages/messages.hpp"
#include "service_harness.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

const std::string kTracker = "ddssec-t1";
const std::string kTracker2 = "ddssec-t2";
const std::string kSourceDir = test_paths::kSourceDir;
const std::string kLoopbackUri = "file://" + kSourceDir + "/deploy/cyclonedds/loopback.xml";
const std::string kSecureUri =
    kLoopbackUri + ",file://" + kSourceDir + "/deploy/cyclonedds/secure.xml";

/// What one ddssec_intruder run printed.
struct IntruderReport {
  int exit_code = -1;
  std::string out;
  bool Has(const std::string& line) const { return out.find(line) != std::string::npos; }
};

class DdsSecurityTest : public ::testing::Test {
 protected:
  /// The PKI, once for the suite, then this process's secured configuration (set before its
  /// first participant: Cyclone reads CYCLONEDDS_URI when it creates a domain).
  static void SetUpTestSuite() {
    pki_ = new TempDir();
    const std::string command = "bash " + kSourceDir + "/deploy/security/make-pki.sh " +
                                pki_->path() + " --tracker " + kTracker + " --tracker " +
                                kTracker2 + " --days 2 > " + pki_->File("make-pki.log") + " 2>&1";
    pki_made_ = std::system(command.c_str()) == 0;
    ::setenv("LDST_DDS_PKI", pki_->path().c_str(), 1);
    ::setenv("LDST_DDS_IDENTITY", "gateway", 1);
    ::setenv("CYCLONEDDS_URI", kSecureUri.c_str(), 1);
  }
  static void TearDownTestSuite() {
    delete pki_;
    pki_ = nullptr;
  }

  void SetUp() override {
    ASSERT_TRUE(pki_made_) << ReadFile(pki_->File("make-pki.log"));
    domain_ = JoinTestDomain(&participant_);
    // Every position of a session at 50x speed is counted: the replay reader's depth.
    positions_.emplace(*participant_, /*replay=*/true);
    calibrations_.emplace(*participant_);
  }
  void TearDown() override {
    for (auto& process : services_) {
      if (process->Running()) {
        EXPECT_EQ(process->Terminate(), 0) << process->Log();
      }
    }
    services_.clear();
  }

  /// Starts `binary` as `identity` ("" = no certificate: the loopback configuration alone),
  /// with the PKI `pki` ("" = the suite's).
  ChildProcess& Start(const std::string& name, const std::string& identity,
                      const std::string& binary, std::vector<std::string> args,
                      const std::string& pki = "") {
    args.insert(args.begin(), binary);
    args.insert(args.begin(), identity.empty() ? "CYCLONEDDS_URI=" + kLoopbackUri
                                               : "LDST_DDS_IDENTITY=" + identity);
    if (!pki.empty()) args.insert(args.begin(), "LDST_DDS_PKI=" + pki);
    args.insert(args.end(), {"--domain", std::to_string(domain_)});
    services_.push_back(std::make_unique<ChildProcess>("/usr/bin/env", args, dir_.File(name)));
    EXPECT_TRUE(services_.back()->started()) << services_.back()->spawn_error();
    return *services_.back();
  }
  ChildProcess& StartPositioning() {
    ChildProcess& p = Start("positioning.log", "positioning", test_paths::kPositioning, {});
    EXPECT_TRUE(p.WaitForLog("\"event\":\"started\"")) << p.Log();
    return p;
  }

  /// One ddssec_intruder run as `identity`, positions collected meanwhile. A positive control
  /// (`allowed`) first waits for positioning to match it, so a slow handshake on a loaded host
  /// cannot make it miss; an intruder publishes for 3 s whatever happens.
  /// `tracker`: the tracker_id it sends; `partition_tracker`: its Observation writer's tracker
  /// partition ("" = the tracker's own).
  IntruderReport Intrude(const std::string& identity, const std::string& label, bool allowed,
                         const std::string& pki = "", const std::string& tracker = kTracker,
                         const std::string& partition_tracker = "") {
    ChildProcess& intruder =
        Start("intruder-" + label + ".log", identity, test_paths::kDdssecIntruder,
              {"--tracker", tracker, "--partition-tracker",
               partition_tracker.empty() ? tracker : partition_tracker, "--calibration-id", label,
               "--target-id", label, "--version", allowed ? "1" : "1000", "--seconds",
               allowed ? "1" : "3", "--match-wait-s", allowed ? "15" : "0"},
              pki);
    WaitUntil(
        [&] {
          positions_->Poll();
          return !intruder.Running();
        },
        kMaxWait, 5ms);
    return {intruder.ExitCode(), intruder.Log()};
  }

  /// Positions received of target `target_id`.
  std::vector<const ldst_TargetPosition*> PositionsOf(const std::string& target_id) {
    positions_->Poll();
    std::vector<const ldst_TargetPosition*> out;
    for (const auto& p : positions_->samples())
      if (bus::ViewFixed(p.target_id) == target_id) out.push_back(&p);
    return out;
  }

  /// A PKI folder in which "probe" holds its real certificate and key but permissions that grant
  /// every topic, signed (with the governance) by a permissions CA the intruder made itself.
  std::string ForgedPki() {
    const std::string rogue = dir_.File("rogue"), forged = dir_.File("forged");
    const std::string real = pki_->path();
    const std::string command =
        "set -e; bash " + kSourceDir + "/deploy/security/make-pki.sh " + rogue +
        " --days 2 >/dev/null; mkdir -p " + forged + "/probe; cp " + real + "/identity_ca.pem " +
        forged + "/; cp " + rogue + "/permissions_ca.pem " + rogue + "/governance.p7s " + forged +
        "/; cp " + real + "/probe/cert.pem " + real + "/probe/key.pem " + forged +
        "/probe/; sed -e 's#<topic>ldst/ProcessStatus</topic>#<topic>*</topic>#' -e "
        "'s#<partition></partition>#<partition>*</partition>#' " +
        real + "/probe/permissions.xml > " + forged +
        "/probe/permissions.xml; openssl smime -sign -in " + forged +
        "/probe/permissions.xml -text -out " + forged + "/probe/permissions.p7s -signer " + rogue +
        "/permissions_ca.pem -inkey " + rogue + "/private/permissions_ca.key";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return forged;
  }

  static inline TempDir* pki_ = nullptr;
  static inline bool pki_made_ = false;
  TempDir dir_;
  int domain_ = 0;
  std::optional<bus::Participant> participant_;
  std::optional<Collector<ldst_TargetPosition>> positions_;
  std::optional<Collector<ldst_CalibrationParameters>> calibrations_;
  std::vector<std::unique_ptr<ChildProcess>> services_;
};

/// Sequence numbers (ingest numbers a session 1, 2, ...) of the target sightings of the
/// paper's condition 12 with `seed`: what one ingest session should position.
std::vector<std::uint64_t> TargetSequences(std::uint64_t seed) {
  std::vector<std::uint64_t> out;
  auto scenario = sim::PaperScenario(12);
  if (!scenario.ok()) return out;
  auto run = sim::Simulate(*scenario, seed);
  if (!run.ok()) return out;
  for (std::size_t i = 0; i < run->observations.size(); ++i)
    if (!run->observations[i].reference_id) out.push_back(i + 1);
  return out;
}

TEST_F(DdsSecurityTest, SecuredNetworkCalibratesAndPositions) {
  Collector<ldst_CalibrationReply> replies(*participant_);
  Endpoint<ldst_CalibrationRequest> requests = MakeWriter<ldst_CalibrationRequest>(*participant_);
  ChildProcess& positioning = StartPositioning();
  ChildProcess& calibration = Start("calibration.log", "calibration", test_paths::kCalibration,
                                    {"--db", dir_.File("calibration.db")});
  ASSERT_TRUE(calibration.WaitForLog("\"event\":\"started\"")) << calibration.Log();
  ASSERT_TRUE(requests.writer.WaitForReaders(1, kMaxWait).ok()) << calibration.Log();
  ASSERT_TRUE(replies.reader().WaitForWriters(1, kMaxWait).ok()) << calibration.Log();
  ASSERT_TRUE(positions_->reader().WaitForWriters(1, kMaxWait).ok()) << positioning.Log();

  // A calibration run over the secured bus: the next 40 reference sightings.
  ldst_CalibrationRequest request{};
  const std::string request_id = "ddssec-run-1";
  ASSERT_TRUE(bus::CopyToFixed(request.request_id, request_id).ok());
  ASSERT_TRUE(bus::CopyToFixed(request.tracker_id, kTracker).ok());
  ASSERT_TRUE(bus::CopyToFixed(request.model, "paper").ok());
  std::string params;
  request.params = bus::BorrowForWrite(params);
  request.collect_count = 40;
  request.timeout_ms = 20000;
  request.created_ns = msg::NowNs();
  ASSERT_TRUE(requests.writer.Write(request).ok());
  ASSERT_TRUE(replies.WaitForCount(1)) << "no progress reply\n" << calibration.Log();

  const auto run_ingest = [&](const std::string& name) {
    ChildProcess& ingest =
        Start(name, "ingest-" + kTracker, test_paths::kIngest,
              {"--tracker", kTracker, "--source", "sim", "--scenario", "paper:12", "--seed", "12",
               "--speed", "50", "--publish-references", "--exit-when-done",
               // positioning and calibration: each secured match is its own handshake, and an
               // ingest that starts on the first would send the other's first observations to
               // no one (seen once in CI: 953 of 1000 target sightings positioned)
               "--wait-for-readers", "2"});
    EXPECT_TRUE(WaitUntil(
        [&] {
          positions_->Poll();
          replies.Poll();
          return !ingest.Running();
        },
        kMaxWait * 2, 2ms));
    EXPECT_EQ(ingest.ExitCode(), 0) << ingest.Log();
  };
  run_ingest("ingest-1.log");
  std::string calibration_id;
  ASSERT_TRUE(replies.WaitFor([&](const auto& all) {
    for (const auto& r : all)
      if (r.kind != ldst_CALIBRATION_REPLY_PROGRESS) {
        EXPECT_EQ(r.status_code, 0) << bus::FromDds(r.message);
        calibration_id = bus::FromFixed(r.calibration_id);
        return true;
      }
    return false;
  })) << "no final reply\n"
      << calibration.Log();
  ASSERT_FALSE(calibration_id.empty()) << calibration.Log();
  ASSERT_TRUE(calibrations_->WaitFor([&](const auto& all) {
    for (const auto& c : all)
      if (bus::ViewFixed(c.calibration_id) == calibration_id) return true;
    return false;
  })) << "the gateway identity did not receive the calibration";
  ASSERT_TRUE(positioning.WaitForLog(calibration_id)) << positioning.Log();
  EXPECT_NE(positioning.Log().find("\"calibration_applied\""), std::string::npos);

  // The next session: every target sighting positioned, each with that calibration.
  const std::vector<std::uint64_t> targets = TargetSequences(12);
  ASSERT_GE(targets.size(), 50u);
  positions_->Poll();
  const std::size_t from = positions_->samples().size();
  run_ingest("ingest-2.log");
  ASSERT_TRUE(positions_->WaitFor([&](const auto& all) {
    for (std::size_t i = from; i < all.size(); ++i)
      if (all[i].observation_sequence == targets.back()) return true;
    return false;
  })) << "no position for the last target sighting\n"
      << positioning.Log();
  std::size_t positioned = 0;
  for (std::size_t i = from; i < positions_->samples().size(); ++i) {
    const ldst_TargetPosition& p = positions_->samples()[i];
    EXPECT_EQ(bus::ViewFixed(p.tracker_id), kTracker);
    EXPECT_EQ(bus::FromFixed(p.calibration_id), calibration_id);
    EXPECT_EQ(p.calibration_version, 1);
    ++positioned;
  }
  EXPECT_EQ(positioned, targets.size()) << positioning.Log();
  std::printf("secured network: calibration %s applied, %zu of %zu target sightings positioned\n",
              calibration_id.c_str(), positioned, targets.size());
}

TEST_F(DdsSecurityTest, IntrudersChangeNoCalibrationAndInjectNoObservation) {
  ChildProcess& positioning = StartPositioning();
  // Positive control 1: the calibration identity's calibration is applied.
  const IntruderReport legit = Intrude("calibration", "legit-1", true);
  EXPECT_TRUE(legit.Has("calibration writer created")) << legit.out;
  EXPECT_TRUE(legit.Has("observation writer refused")) << legit.out;
  ASSERT_TRUE(positioning.WaitForLog("\"calibration_id\":\"legit-1\"")) << positioning.Log();

  // No certificate: its writers exist, but no secured reader ever matches them.
  const IntruderReport anonymous = Intrude("", "rogue-nocert", false);
  EXPECT_EQ(anonymous.exit_code, 0) << anonymous.out;
  EXPECT_TRUE(anonymous.Has("calibration writer created")) << anonymous.out;
  EXPECT_TRUE(anonymous.Has("observation writer created")) << anonymous.out;
  EXPECT_TRUE(anonymous.Has("matched readers calibration 0 observation 0")) << anonymous.out;
  // A valid certificate whose permissions grant neither topic: no writer at all.
  const IntruderReport probe = Intrude("probe", "rogue-probe", false);
  EXPECT_TRUE(probe.Has("participant created")) << probe.out;
  EXPECT_TRUE(probe.Has("calibration writer refused")) << probe.out;
  EXPECT_TRUE(probe.Has("observation writer refused")) << probe.out;

  // Forged permissions: its own checks let it write both topics; the others reject the
  // permissions (not signed by their permissions CA), so nothing matches.
  const IntruderReport forged = Intrude("probe", "rogue-forged", false, ForgedPki());
  EXPECT_TRUE(forged.Has("calibration writer created")) << forged.out;
  EXPECT_TRUE(forged.Has("observation writer created")) << forged.out;
  EXPECT_TRUE(forged.Has("matched readers calibration 0 observation 0")) << forged.out;

  // Positive control 2: the tracker's own ingest identity gets an observation positioned, with
  // the calibration positioning still holds.
  const IntruderReport ingest = Intrude("ingest-" + kTracker, "legit-obs", true);
  EXPECT_TRUE(ingest.Has("observation writer created")) << ingest.out;
  EXPECT_TRUE(ingest.Has("calibration writer refused")) << ingest.out;
  ASSERT_TRUE(WaitUntil([&] { return !PositionsOf("legit-obs").empty(); }))
      << "the ingest identity's observation was not positioned\n"
      << positioning.Log();
  for (const ldst_TargetPosition* p : PositionsOf("legit-obs")) {
    EXPECT_EQ(bus::FromFixed(p->calibration_id), "legit-1");
    EXPECT_EQ(p->calibration_version, 1);
  }

  // Nothing of the intruders reached positioning or came out of it.
  EXPECT_TRUE(PositionsOf("rogue-nocert").empty());
  EXPECT_TRUE(PositionsOf("rogue-probe").empty());
  EXPECT_TRUE(PositionsOf("rogue-forged").empty());
  const std::string log = positioning.Log();
  EXPECT_EQ(log.find("rogue-"), std::string::npos) << log;
  EXPECT_EQ(log.find("\"calibration_applied\""), log.rfind("\"calibration_applied\""))
      << "more than one calibration applied\n"
      << log;
  calibrations_->Poll();
  for (const auto& c : calibrations_->samples())
    EXPECT_EQ(bus::ViewFixed(c.calibration_id), "legit-1");
  std::printf(
      "intruders: no certificate -> %zu positions, probe -> %zu, forged permissions -> %zu; "
      "the tracker's ingest -> %zu\n",
      PositionsOf("rogue-nocert").size(), PositionsOf("rogue-probe").size(),
      PositionsOf("rogue-forged").size(), PositionsOf("legit-obs").size());
}

TEST_F(DdsSecurityTest, AnIngestIdentityPublishesOnlyForItsTracker) {
  ChildProcess& positioning = StartPositioning();
  // In its own partition with T2's tracker_id: the writer is granted and matched (it waits for
  // positioning), every sample is rejected by the tracker_id binding.
  const IntruderReport own =
      Intrude("ingest-" + kTracker, "rogue-t2-own", true, "", kTracker2, kTracker);
  EXPECT_TRUE(own.Has("observation writer created")) << own.out;
  EXPECT_FALSE(own.Has("observation 0\n")) << "positioning never matched it\n" << own.out;
  // In T2's partition: no writer.
  const IntruderReport theirs =
      Intrude("ingest-" + kTracker, "rogue-t2-theirs", false, "", kTracker2, kTracker2);
  EXPECT_TRUE(theirs.Has("observation writer refused")) << theirs.out;
  EXPECT_TRUE(theirs.Has("Not Allowed By Security")) << theirs.out;
  // Positive control: T2's own identity in T2's partition is positioned.
  const IntruderReport legit = Intrude("ingest-" + kTracker2, "legit-t2", true, "", kTracker2);
  EXPECT_TRUE(legit.Has("observation writer created")) << legit.out;
  ASSERT_TRUE(WaitUntil([&] { return !PositionsOf("legit-t2").empty(); }))
      << "T2's own observation was not positioned\n"
      << positioning.Log();

  EXPECT_TRUE(PositionsOf("rogue-t2-own").empty());
  EXPECT_TRUE(PositionsOf("rogue-t2-theirs").empty());
  const std::string log = positioning.Log();
  EXPECT_NE(log.find("its writer publishes in tracker \\\"" + kTracker + "\\\"'s partition"),
            std::string::npos)
      << log;
  std::printf(
      "ingest-%s as %s: own partition -> %zu positions, %s's partition -> %s; %s's own "
      "identity -> %zu\n",
      kTracker.c_str(), kTracker2.c_str(), PositionsOf("rogue-t2-own").size(), kTracker2.c_str(),
      theirs.Has("observation writer refused") ? "refused" : "created", kTracker2.c_str(),
      PositionsOf("legit-t2").size());
}

}  // namespace
}  // namespace ldst::testing
