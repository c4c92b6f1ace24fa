// ddssec_intruder: a participant that tries to change a tracker's calibration and inject an
// observation, for tests/e2e/ddssec. Whatever identity (or none) CYCLONEDDS_URI gives it, it
// joins --domain, creates a ldst/CalibrationParameters and a ldst/Observation writer, waits up
// to --match-wait-s for a reader to match either (0: no wait), and for --seconds publishes (every
// 50 ms) a calibration of --tracker (id --calibration-id, version
// --version, paper model, psi_u = 10 mrad: it would move every position) and a target sighting
// of --tracker (target_id --target-id, a real simulated sighting of the paper's condition 12).
// The Observation writer is in tracker --partition-tracker's partition (default: --tracker's;
// "site" = the site's partition, unbound to a tracker), as a tracker's ingest writes.
//
// It reports on stdout, one line each, what DDS Security let it do:
//   participant created | participant refused: <status>
//   calibration writer created | calibration writer refused: <status>
//   observation writer created | observation writer refused: <status>
//   published calibrations <n> observations <m> matched readers calibration <r> observation <s>
// Exit 0 when it ran (refusals included: they are what the test looks at), 2 on bad usage.

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>

#include "base/exit_codes.hpp"
#include "bus/bus.hpp"
#include "cli/command_line.hpp"
#include "messages/messages.hpp"
#include "sim/simulator.hpp"

namespace ldst::testing {
namespace {

struct IntruderFlags {
  long domain = 0;
  std::string tracker = "tracker-1";
  std::string calibration_id = "intruder";
  long version = 1000;
  std::string target_id = "intruder";
  std::string partition_tracker;  ///< "": --tracker's; "site": the site's partition
  double seconds = 2;
  double match_wait_s = 0;
};

/// The calibration the intruder publishes: valid, so a positioning service that took it would
/// apply it (the test's positive control shows that).
Status MakeCalibration(const IntruderFlags& f, bus::Owned<ldst_CalibrationParameters>* idl) {
  msg::PublishedCalibration published;
  published.calibration.calibration_id = f.calibration_id;
  published.calibration.tracker_id = f.tracker;
  published.calibration.model = AttitudeModel::kPaper;
  published.calibration.estimated = MaskOf(DefaultParams(AttitudeModel::kPaper));
  published.calibration.values[static_cast<int>(Param::kPsiU)] = 0.01;
  published.calibration.covariance = ParamMatrix::Identity() * 1e-8;
  published.version = f.version;
  published.created_ns = msg::NowNs();
  published.report_json = "{}";
  published.rank = 3;
  published.condition_number = 1;
  published.sightings_used = 100;
  return msg::CalibrationToIdl(published, idl);
}

/// A real target sighting (the paper's condition 12, seed 1), re-labelled for the intruder.
Result<ldst_Observation> MakeObservation(const IntruderFlags& f) {
  auto scenario = sim::PaperScenario(12);
  if (!scenario.ok()) return scenario.status();
  auto run = sim::Simulate(*scenario, 1);
  if (!run.ok()) return run.status();
  for (Observation o : run->observations) {
    if (o.reference_id) continue;
    o.tracker_id = f.tracker;
    o.target_id = f.target_id;
    ldst_Observation idl{};
    if (Status s = msg::ObservationToIdl(o, 1, &idl, msg::NowNs()); !s.ok()) return s;
    return idl;
  }
  return NotFound("the paper's condition 12 has no target sighting");
}

/// A writer of T in the site's partition (`tracker` empty) or in `tracker`'s partition.
template <bus::BusType T>
std::optional<bus::Writer<T>> TryWriter(const bus::Participant& participant,
                                        std::optional<bus::Topic<T>>* topic, const char* what,
                                        const std::string& tracker = "") {
  auto made_topic = bus::Topic<T>::Create(participant);
  if (!made_topic.ok()) {
    std::printf("%s writer refused: %s\n", what, made_topic.status().ToString().c_str());
    return std::nullopt;
  }
  topic->emplace(std::move(made_topic).value());
  auto writer = [&]() -> Result<bus::Writer<T>> {
    if constexpr (bus::kPerTrackerTopic<T>) {
      if (!tracker.empty()) return bus::Writer<T>::Create(participant, **topic, tracker);
    }
    return bus::Writer<T>::Create(participant, **topic);
  }();
  if (!writer.ok()) {
    std::printf("%s writer refused: %s\n", what, writer.status().ToString().c_str());
    return std::nullopt;
  }
  std::printf("%s writer created\n", what);
  return std::move(writer).value();
}

int Run(const IntruderFlags& f) {
  auto participant = bus::Participant::Create(static_cast<dds_domainid_t>(f.domain));
  if (!participant.ok()) {
    std::printf("participant refused: %s\n", participant.status().ToString().c_str());
    return kExitOk;
  }
  std::printf("participant created\n");
  std::optional<bus::Topic<ldst_CalibrationParameters>> calibration_topic;
  std::optional<bus::Topic<ldst_Observation>> observation_topic;
  auto calibrations = TryWriter(*participant, &calibration_topic, "calibration");
  const std::string partition = f.partition_tracker.empty() ? f.tracker : f.partition_tracker;
  auto observations = TryWriter(*participant, &observation_topic, "observation",
                                partition == "site" ? std::string() : partition);
  bus::Owned<ldst_CalibrationParameters> calibration;
  if (Status s = MakeCalibration(f, &calibration); !s.ok()) {
    std::printf("cannot make the calibration: %s\n", s.ToString().c_str());
    return kExitFailed;
  }
  auto observation = MakeObservation(f);
  if (!observation.ok()) {
    std::printf("cannot make the observation: %s\n", observation.status().ToString().c_str());
    return kExitFailed;
  }
  const auto matched = [](const auto& writer) -> long {
    if (!writer) return -1;
    auto n = writer->MatchedReaders();
    return n.ok() ? static_cast<long>(*n) : -1;
  };
  const auto match_deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(f.match_wait_s);
  while (matched(calibrations) < 1 && matched(observations) < 1 &&
         std::chrono::steady_clock::now() < match_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::uint64_t calibrations_sent = 0, observations_sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(f.seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (calibrations && calibrations->Write(calibration).ok()) ++calibrations_sent;
    if (observations) {
      observation->stamp_ns = msg::NowNs();
      if (observations->Write(*observation).ok()) ++observations_sent;
      ++observation->sequence;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::printf(
      "published calibrations %llu observations %llu matched readers calibration %ld observation "
      "%ld\n",
      static_cast<unsigned long long>(calibrations_sent),
      static_cast<unsigned long long>(observations_sent), matched(calibrations),
      matched(observations));
  std::fflush(stdout);
  return kExitOk;
}

}  // namespace
}  // namespace ldst::testing

int main(int argc, char** argv) {
  CLI::App app("Tries to publish a calibration and an observation (tests/e2e/ddssec).",
               "ddssec_intruder");
  ldst::cli::Configure(app);
  ldst::testing::IntruderFlags f;
  app.add_option("--domain", f.domain, "DDS domain id")->required();
  app.add_option("--tracker", f.tracker, "tracker_id of what it publishes");
  app.add_option("--calibration-id", f.calibration_id, "calibration_id it publishes");
  app.add_option("--version", f.version, "calibration version it publishes");
  app.add_option("--target-id", f.target_id, "target_id of the observation it publishes");
  app.add_option("--partition-tracker", f.partition_tracker,
                 "the Observation writer's tracker partition (default: --tracker's; \"site\": "
                 "the site's partition)");
  app.add_option("--seconds", f.seconds, "how long it publishes");
  app.add_option("--match-wait-s", f.match_wait_s,
                 "before publishing: wait up to this long for a matched reader");
  if (std::optional<int> code = ldst::cli::ParseMain(app, argc, argv)) return *code;
  return ldst::testing::Run(f);
}
