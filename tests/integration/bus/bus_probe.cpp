// bus_probe: a small publisher process for the bus integration tests.
//
//   bus_probe observations <topic> <count> <tracker>...   waits (<= 15 s) for a reader, writes
//       <count> Observations per tracker (interleaved, sequence 0..count-1), waits for acks,
//       prints "DONE <total>"
//   bus_probe calibration <topic> <tracker> <version>     writes one transient-local
//       CalibrationParameters, prints "READY"
//   bus_probe idle                                        prints "READY"
//
// Then every mode waits for SIGINT/SIGTERM (ShutdownSignal -> guard condition -> WaitSet) and
// exits 0, or exits 3 after 30 s without a signal so it can never linger. Other exit codes:
// 1 = DDS/setup error, 2 = usage or timeout waiting for a reader.
// Always runs on the loopback-only configuration (CYCLONEDDS_URI is overridden).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "bus/bus.hpp"
#include "test_paths.hpp"

namespace {

using namespace std::chrono_literals;
namespace bus = ldst::bus;

constexpr auto kLinger = 30s;

int Fail(const ldst::Status& status) {
  std::fprintf(stderr, "bus_probe: %s\n", status.ToString().c_str());
  return 1;
}

void Say(const std::string& line) {
  std::fprintf(stdout, "%s\n", line.c_str());
  std::fflush(stdout);
}

int PublishObservations(const bus::Participant& participant, const std::string& topic_name,
                        uint64_t count, const std::vector<std::string>& trackers) {
  auto topic = bus::Topic<ldst_Observation>::Create(participant, topic_name);
  if (!topic.ok()) return Fail(topic.status());
  auto writer = bus::Writer<ldst_Observation>::Create(participant, *topic);
  if (!writer.ok()) return Fail(writer.status());
  if (ldst::Status st = writer->WaitForReaders(1, 15s); !st.ok()) {
    std::fprintf(stderr, "bus_probe: %s\n", st.ToString().c_str());
    return 2;
  }
  uint64_t written = 0;
  for (uint64_t i = 0; i < count; ++i) {
    for (std::size_t t = 0; t < trackers.size(); ++t) {
      ldst_Observation o{};
      if (auto st = bus::CopyToFixed(o.tracker_id, trackers[t], "tracker_id"); !st.ok()) {
        return Fail(st);
      }
      if (auto st = bus::CopyToFixed(o.target_id, "target-of-" + trackers[t]); !st.ok()) {
        return Fail(st);
      }
      o.stamp_ns = 1'700'000'000'000'000'000 + static_cast<int64_t>(i) * 100'000;  // 10 kHz
      o.lat_deg = 52.0;
      o.lon_deg = 4.0 + static_cast<double>(t);
      o.height_m = 10.0;
      o.range_m = static_cast<double>(t) * 10000.0 + static_cast<double>(i);
      o.sigma_range_m = 0.005;
      o.sequence = i;
      if (auto st = writer->Write(o); !st.ok()) return Fail(st);
      ++written;
    }
  }
  if (auto st = writer->WaitForAcks(15s); !st.ok()) return Fail(st);
  Say("DONE " + std::to_string(written));
  return 0;
}

int PublishCalibration(const bus::Participant& participant, const std::string& topic_name,
                       const std::string& tracker, int64_t version,
                       std::optional<bus::Topic<ldst_CalibrationParameters>>& topic_out,
                       std::optional<bus::Writer<ldst_CalibrationParameters>>& writer_out) {
  auto topic = bus::Topic<ldst_CalibrationParameters>::Create(participant, topic_name);
  if (!topic.ok()) return Fail(topic.status());
  auto writer = bus::Writer<ldst_CalibrationParameters>::Create(participant, *topic);
  if (!writer.ok()) return Fail(writer.status());
  const std::string report = R"({"probe":true,"weak_directions":[]})";
  ldst_CalibrationParameters c{};
  if (auto st = bus::CopyToFixed(c.tracker_id, tracker, "tracker_id"); !st.ok()) return Fail(st);
  if (auto st = bus::CopyToFixed(c.calibration_id, "probe-cal-" + std::to_string(version));
      !st.ok()) {
    return Fail(st);
  }
  if (auto st = bus::CopyToFixed(c.model, "euler"); !st.ok()) return Fail(st);
  c.version = version;
  c.created_ns = 1'700'000'000'000'000'000;
  for (int i = 0; i < 14; ++i) c.values[i] = 0.5 * i;
  for (int i = 0; i < 14; ++i) c.covariance[i * 14 + i] = 1e-4 * (i + 1);
  c.estimated_mask = 0x1FFF;
  c.observability_report = bus::BorrowForWrite(report);
  c.rank = 13;
  c.condition_number = 42.0;
  c.sightings_used = 777;
  if (auto st = writer->Write(c); !st.ok()) return Fail(st);
  // Transient-local data lives in the writer: keep it alive until shutdown.
  topic_out.emplace(std::move(topic).value());
  writer_out.emplace(std::move(writer).value());
  Say("READY");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ::setenv("CYCLONEDDS_URI", ldst::test_paths::kBusLoopbackUri, 1);  // never anything but loopback
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fprintf(stderr, "usage: bus_probe observations|calibration|idle ...\n");
    return 2;
  }
  auto participant = bus::Participant::Create();
  if (!participant.ok()) return Fail(participant.status());
  auto shutdown = bus::ShutdownSignal::Install(*participant);
  if (!shutdown.ok()) return Fail(shutdown.status());
  auto waitset = bus::WaitSet::Create(*participant);
  if (!waitset.ok()) return Fail(waitset.status());
  if (auto st = waitset->Attach((*shutdown)->guard(), 1); !st.ok()) return Fail(st);

  std::optional<bus::Topic<ldst_CalibrationParameters>> cal_topic;
  std::optional<bus::Writer<ldst_CalibrationParameters>> cal_writer;
  int rc = 0;
  if (args[0] == "observations" && args.size() >= 4) {
    rc = PublishObservations(*participant, args[1], std::stoull(args[2]),
                             std::vector<std::string>(args.begin() + 3, args.end()));
  } else if (args[0] == "calibration" && args.size() == 4) {
    rc = PublishCalibration(*participant, args[1], args[2], std::stoll(args[3]), cal_topic,
                            cal_writer);
  } else if (args[0] == "idle" && args.size() == 1) {
    Say("READY");
  } else {
    std::fprintf(stderr, "bus_probe: bad arguments\n");
    return 2;
  }
  if (rc != 0) return rc;

  const auto deadline = std::chrono::steady_clock::now() + kLinger;
  while (!(*shutdown)->requested()) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= 0s) {
      std::fprintf(stderr, "bus_probe: no shutdown signal within %llds\n",
                   static_cast<long long>(kLinger.count()));
      return 3;
    }
    auto woke = waitset->Wait(left);
    if (!woke.ok()) return Fail(woke.status());
  }
  std::fprintf(stderr, "bus_probe: shutting down on signal %d\n", (*shutdown)->signal_number());
  return 0;
}
