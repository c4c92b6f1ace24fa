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
// (d) A network that grows, renews and withdraws (deploy/security/issue-identity.sh,
//     install-pki.sh, withdraw-identity.sh on a copy of the suite's PKI): tracker 3's ingest and
//     positioning identities issued with the existing CAs and installed on its host only; no
//     installed file of another host changes, and both match: an older host's positioning
//     positions tracker 3's observation, tracker 3's positioning reaches this test's gateway.
//     Tracker 3's ingest renewed (same key and subject, later expiry) still matches. Withdrawn,
//     with the new CRL on tracker 3's host and its positioning restarted, the old files of the
//     identity (a stolen copy) match nothing there ("certificate revoked"), while another
//     identity is still positioned by it.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "messages/messages.hpp"
#include "service_harness.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::testing {
namespace {

const std::string kTracker = "ddssec-t1";
const std::string kTracker2 = "ddssec-t2";
const std::string kTracker3 = "ddssec-t3";  // added by the growth test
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
                                pki_->path().string() + " --tracker " + kTracker + " --tracker " +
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
      if (process->running()) {
        EXPECT_EQ(process->Stop(), 0) << process->Stderr();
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
    EXPECT_TRUE(p.WaitForLog("\"event\":\"started\"")) << p.Stderr();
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
          return !intruder.running();
        },
        kMaxWait, 5ms);
    return {intruder.Wait(), intruder.Stderr()};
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
    const std::string real = pki_->path().string();
    const std::string command =
        "set -e; bash " + kSourceDir + "/deploy/security/make-pki.sh " + rogue +
        " --days 2 >/dev/null; mkdir -p " + forged + "/probe; cp " + real + "/identity_ca.pem " +
        real + "/identity_ca.crl " + forged + "/; cp " + rogue + "/permissions_ca.pem " + rogue +
        "/governance.p7s " + forged + "/; cp " + real + "/probe/cert.pem " + real +
        "/probe/key.pem " + forged +
        "/probe/; sed -e 's#<topic>ldst/ProcessStatus</topic>#<topic>*</topic>#' -e "
        "'s#<partition></partition>#<partition>*</partition>#' " +
        real + "/probe/permissions.xml > " + forged +
        "/probe/permissions.xml; openssl smime -sign -in " + forged +
        "/probe/permissions.xml -text -out " + forged + "/probe/permissions.p7s -signer " + rogue +
        "/permissions_ca.pem -inkey " + rogue + "/private/permissions_ca.key";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return forged;
  }

  /// `bash deploy/security/<script> <args>`, its output appended to script.log; true on exit 0.
  bool Script(const std::string& script, const std::string& args) {
    const std::string command = "bash " + kSourceDir + "/deploy/security/" + script + " " + args +
                                " >> " + dir_.File("script.log") + " 2>&1";
    return std::system(command.c_str()) == 0;
  }

  /// Every file under `root` (path relative to it -> its bytes).
  static std::map<std::string, std::string> Files(const std::string& root) {
    std::map<std::string, std::string> out;
    for (const auto& e : std::filesystem::recursive_directory_iterator(root))
      if (e.is_regular_file())
        out[std::filesystem::relative(e.path(), root).string()] = ReadFile(e.path().string());
    return out;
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
  ASSERT_TRUE(calibration.WaitForLog("\"event\":\"started\"")) << calibration.Stderr();
  ASSERT_TRUE(requests.writer.WaitForReaders(1, kMaxWait).ok()) << calibration.Stderr();
  ASSERT_TRUE(replies.reader().WaitForWriters(1, kMaxWait).ok()) << calibration.Stderr();
  ASSERT_TRUE(positions_->reader().WaitForWriters(1, kMaxWait).ok()) << positioning.Stderr();

  // A calibration run over the secured bus: the next 40 reference sightings.
  ldst_CalibrationRequest request{};
  const std::string request_id = "ddssec-run-1";
  ASSERT_TRUE(bus::CopyToFixed(request.request_id, request_id).ok());
  ASSERT_TRUE(bus::CopyToFixed(request.tracker_id, kTracker).ok());
  request.model = msg::ModelToIdl(AttitudeModel::kPaper);
  std::string params;
  request.params = bus::BorrowForWrite(params);
  request.collect_count = 40;
  request.timeout_ms = 20000;
  request.created_ns = msg::NowNs();
  ASSERT_TRUE(requests.writer.Write(request).ok());
  ASSERT_TRUE(replies.WaitForCount(1)) << "no progress reply\n" << calibration.Stderr();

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
          return !ingest.running();
        },
        kMaxWait * 2, 2ms));
    EXPECT_EQ(ingest.Wait(), 0) << ingest.Stderr();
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
      << calibration.Stderr();
  ASSERT_FALSE(calibration_id.empty()) << calibration.Stderr();
  ASSERT_TRUE(calibrations_->WaitFor([&](const auto& all) {
    for (const auto& c : all)
      if (bus::ViewFixed(c.calibration_id) == calibration_id) return true;
    return false;
  })) << "the gateway identity did not receive the calibration";
  ASSERT_TRUE(positioning.WaitForLog(calibration_id)) << positioning.Stderr();
  EXPECT_NE(positioning.Stderr().find("\"calibration_applied\""), std::string::npos);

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
      << positioning.Stderr();
  std::size_t positioned = 0;
  for (std::size_t i = from; i < positions_->samples().size(); ++i) {
    const ldst_TargetPosition& p = positions_->samples()[i];
    EXPECT_EQ(bus::ViewFixed(p.tracker_id), kTracker);
    EXPECT_EQ(bus::FromFixed(p.calibration_id), calibration_id);
    EXPECT_EQ(p.calibration_version, 1);
    ++positioned;
  }
  EXPECT_EQ(positioned, targets.size()) << positioning.Stderr();
  std::printf("secured network: calibration %s applied, %zu of %zu target sightings positioned\n",
              calibration_id.c_str(), positioned, targets.size());
}

TEST_F(DdsSecurityTest, IntrudersChangeNoCalibrationAndInjectNoObservation) {
  ChildProcess& positioning = StartPositioning();
  // Positive control 1: the calibration identity's calibration is applied.
  const IntruderReport legit = Intrude("calibration", "legit-1", true);
  EXPECT_TRUE(legit.Has("calibration writer created")) << legit.out;
  EXPECT_TRUE(legit.Has("observation writer refused")) << legit.out;
  ASSERT_TRUE(positioning.WaitForLog("\"calibration_id\":\"legit-1\"")) << positioning.Stderr();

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
      << positioning.Stderr();
  for (const ldst_TargetPosition* p : PositionsOf("legit-obs")) {
    EXPECT_EQ(bus::FromFixed(p->calibration_id), "legit-1");
    EXPECT_EQ(p->calibration_version, 1);
  }

  // Nothing of the intruders reached positioning or came out of it.
  EXPECT_TRUE(PositionsOf("rogue-nocert").empty());
  EXPECT_TRUE(PositionsOf("rogue-probe").empty());
  EXPECT_TRUE(PositionsOf("rogue-forged").empty());
  const std::string log = positioning.Stderr();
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
      << positioning.Stderr();

  EXPECT_TRUE(PositionsOf("rogue-t2-own").empty());
  EXPECT_TRUE(PositionsOf("rogue-t2-theirs").empty());
  const std::string log = positioning.Stderr();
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

TEST_F(DdsSecurityTest, ATrackerJoinsWithOneNewIdentityRenewsAndIsWithdrawn) {
  const std::string admin = dir_.File("admin");  // the machine that holds the CA keys
  ASSERT_EQ(std::system(("cp -a " + pki_->path().string() + " " + admin).c_str()), 0);
  const std::string group = " --group $(id -gn)";
  const std::string host_a = dir_.File("host-a"), host_c = dir_.File("host-c");
  ASSERT_TRUE(
      Script("install-pki.sh", admin + " " + host_a + " positioning ingest-" + kTracker + group))
      << ReadFile(dir_.File("script.log"));
  const auto host_a_before = Files(host_a);
  auto admin_before = Files(admin);

  // Tracker 3 added: two identities issued with the existing CAs, installed on its host only.
  const std::string ingest3 = "ingest-" + kTracker3, positioning3 = "positioning-" + kTracker3;
  ASSERT_TRUE(Script("issue-identity.sh", admin + " ingest " + kTracker3 + " --days 1"))
      << ReadFile(dir_.File("script.log"));
  ASSERT_TRUE(Script("issue-identity.sh", admin + " positioning " + kTracker3 + " --days 1"));
  ASSERT_TRUE(
      Script("install-pki.sh", admin + " " + host_c + " " + ingest3 + " " + positioning3 + group))
      << ReadFile(dir_.File("script.log"));
  EXPECT_EQ(Files(host_a), host_a_before) << "a file of another host changed";
  const auto admin_after = Files(admin);
  std::size_t changed_public = 0;
  for (const auto& [path, bytes] : admin_before) {
    if (path.rfind("private/", 0) == 0) continue;  // the CA's serial: never on a host
    const auto it = admin_after.find(path);
    if (it == admin_after.end() || it->second != bytes) {
      ADD_FAILURE() << "the PKI's " << path << " changed when tracker 3 was added";
      ++changed_public;
    }
  }
  // The key is readable by the services' group only; the folders by nobody else.
  struct stat key {};
  ASSERT_EQ(::stat((host_c + "/" + ingest3 + "/key.pem").c_str(), &key), 0);
  EXPECT_EQ(key.st_mode & 0777, 0640u);
  EXPECT_EQ(key.st_gid, ::getgid());
  struct stat folder {};
  ASSERT_EQ(::stat((host_c + "/" + ingest3).c_str(), &folder), 0);
  EXPECT_EQ(folder.st_mode & 0777, 0750u);

  // An older host's positioning (its files from before) positions tracker 3's observation.
  ChildProcess& positioning_a =
      Start("positioning-a.log", "positioning", test_paths::kPositioning, {}, host_a);
  ASSERT_TRUE(positioning_a.WaitForLog("\"event\":\"started\"")) << positioning_a.Stderr();
  const IntruderReport grow1 = Intrude(ingest3, "grow-1", true, host_c, kTracker3);
  EXPECT_TRUE(grow1.Has("observation writer created")) << grow1.out;
  ASSERT_TRUE(WaitUntil([&] { return !PositionsOf("grow-1").empty(); }))
      << "host-a's positioning did not position tracker 3\n"
      << grow1.out << positioning_a.Stderr();
  EXPECT_EQ(positioning_a.Stop(), 0) << positioning_a.Stderr();

  // Tracker 3's own positioning reaches this test's gateway identity (the suite's files).
  ChildProcess* positioning_c =
      &Start("positioning-c.log", positioning3, test_paths::kPositioning, {}, host_c);
  ASSERT_TRUE(positioning_c->WaitForLog("\"event\":\"started\"")) << positioning_c->Stderr();
  const IntruderReport grow2 = Intrude(ingest3, "grow-2", true, host_c, kTracker3);
  ASSERT_TRUE(WaitUntil([&] { return !PositionsOf("grow-2").empty(); }))
      << "tracker 3's positioning did not reach the gateway\n"
      << grow2.out << positioning_c->Stderr();

  // Renewal: the same key and subject, a later expiry, and it still matches.
  const std::string cert3 = host_c + "/" + ingest3 + "/cert.pem";
  ASSERT_EQ(std::system(("cp " + cert3 + " " + dir_.File("cert-before-renewal.pem")).c_str()), 0);
  ASSERT_TRUE(Script("issue-identity.sh", admin + " --renew " + ingest3 + " --days 30"))
      << ReadFile(dir_.File("script.log"));
  ASSERT_TRUE(
      Script("install-pki.sh", admin + " " + host_c + " " + ingest3 + " " + positioning3 + group));
  const std::string before = dir_.File("cert-before-renewal.pem");
  const std::string same_key = "bash -c 'cmp -s <(openssl x509 -in " + before +
                               " -noout -pubkey -subject) <(openssl x509 -in " + cert3 +
                               " -noout -pubkey -subject)'";
  EXPECT_EQ(std::system(same_key.c_str()), 0) << "the renewed certificate has another key";
  const std::string later = "bash -c 'openssl x509 -in " + before +
                            " -noout -checkend 172800 && exit 1; openssl x509 -in " + cert3 +
                            " -noout -checkend 2419200'";
  EXPECT_EQ(std::system(later.c_str()), 0) << "expiry not moved from ~1 day to ~30 days";
  const IntruderReport renewed = Intrude(ingest3, "renewed", true, host_c, kTracker3);
  ASSERT_TRUE(WaitUntil([&] { return !PositionsOf("renewed").empty(); }))
      << "the renewed identity's observation was not positioned\n"
      << renewed.out << positioning_c->Stderr();

  // Withdrawal: a stolen copy of tracker 3's ingest files; the CRL on tracker 3's host, its
  // positioning restarted (Cyclone reads the CRL when the participant is created).
  const std::string stolen = dir_.File("stolen");
  ASSERT_EQ(std::system(("cp -a " + host_c + " " + stolen).c_str()), 0);
  ASSERT_TRUE(Script("withdraw-identity.sh", admin + " " + ingest3))
      << ReadFile(dir_.File("script.log"));
  ASSERT_TRUE(Script("install-pki.sh", admin + " " + host_c + " --crl-only" + group));
  EXPECT_EQ(positioning_c->Stop(), 0) << positioning_c->Stderr();
  positioning_c = &Start("positioning-c2.log", positioning3, test_paths::kPositioning, {}, host_c);
  ASSERT_TRUE(positioning_c->WaitForLog("\"event\":\"started\"")) << positioning_c->Stderr();
  const IntruderReport withdrawn = Intrude(ingest3, "withdrawn", false, stolen, kTracker3);
  EXPECT_TRUE(withdrawn.Has("observation writer created")) << withdrawn.out;
  EXPECT_TRUE(withdrawn.Has("observation 0\n")) << "a reader matched it\n" << withdrawn.out;
  EXPECT_TRUE(PositionsOf("withdrawn").empty());
  EXPECT_NE(positioning_c->Stderr().find("certificate revoked"), std::string::npos)
      << positioning_c->Stderr();
  // Positive control: an identity not withdrawn (host-a's tracker 1 files) is still positioned.
  const IntruderReport kept = Intrude("ingest-" + kTracker, "kept", true, host_a);
  ASSERT_TRUE(WaitUntil([&] { return !PositionsOf("kept").empty(); }))
      << "after the withdrawal, tracker 1 was not positioned\n"
      << kept.out << positioning_c->Stderr();
  EXPECT_TRUE(PositionsOf("withdrawn").empty());
  std::printf(
      "grown: tracker 3 added (%zu files of other hosts / the PKI changed): host-a -> %zu "
      "positions, its own positioning -> %zu; renewed -> %zu; withdrawn (stolen files) -> %zu, "
      "tracker 1 after it -> %zu\n",
      changed_public + (Files(host_a) == host_a_before ? 0 : 1), PositionsOf("grow-1").size(),
      PositionsOf("grow-2").size(), PositionsOf("renewed").size(), PositionsOf("withdrawn").size(),
      PositionsOf("kept").size());
}

}  // namespace
}  // namespace ldst::testing
