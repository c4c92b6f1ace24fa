#pragma once
// Publishes a process's ProcessStatus (heartbeat, state, last message, counters) on the bus,
// QoS profile kStatus (liveliness automatic; readers see a dead process when its lease ends).
// Call MaybePublish from the process's waitset loop; it writes at most once per period.
// Under systemd each heartbeat also notifies the service manager: READY=1 with the first,
// WATCHDOG=1 with every one, STOPPING=1 with kStopping (service/sd_notify.hpp).

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "base/result.hpp"
#include "bus/endpoint.hpp"
#include "bus/entity.hpp"
#include "bus/topics.hpp"
#include "service/counters.hpp"

namespace ldst::service {

enum class ProcessState : std::int32_t { kRunning = 0, kDegraded = 1, kStopping = 2 };

class StatusPublisher {
 public:
  /// process_kind: "sensor-ingest" | "positioning" | "calibration" | "gateway".
  static Result<std::unique_ptr<StatusPublisher>> Create(
      const bus::Participant& participant, std::string process_kind, std::string process_id,
      std::string tracker_id, Counters* counters,
      std::chrono::milliseconds period = std::chrono::milliseconds(1000));

  /// Publishes now.
  Status Publish(ProcessState state, const std::string& message);
  /// Publishes if a period has passed since the last publication.
  Status MaybePublish(ProcessState state, const std::string& message);

  /// The trackers every publication from now on lists as degraded (ProcessStatus.trackers):
  /// (tracker_id, reason) pairs; a reason longer than 255 bytes is cut there. Empty = none.
  void SetDegradedTrackers(std::vector<std::pair<std::string, std::string>> trackers) {
    degraded_trackers_ = std::move(trackers);
  }

  /// "<kind>@<hostname>/<pid>".
  static std::string DefaultProcessId(const std::string& kind);

 private:
  StatusPublisher(bus::Topic<ldst_ProcessStatus> topic, bus::Writer<ldst_ProcessStatus> writer);
  bus::Topic<ldst_ProcessStatus> topic_;
  bus::Writer<ldst_ProcessStatus> writer_;
  std::string kind_, process_id_, tracker_id_;
  Counters* counters_ = nullptr;
  std::chrono::milliseconds period_{1000};
  std::chrono::steady_clock::time_point last_{};
  std::vector<std::pair<std::string, std::string>> degraded_trackers_;
  bool notified_ready_ = false;  // READY=1 sent to systemd (service/sd_notify.hpp)
};

}  // namespace ldst::service
