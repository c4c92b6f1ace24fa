#include "service/status.hpp"

#include <unistd.h>

#include <vector>

#include "bus/strings.hpp"
#include "messages/messages.hpp"
#include "service/sd_notify.hpp"

namespace ldst::service {

// ProcessState is ProcessStatus.state (idl/ldst.idl ProcessState) by value.
static_assert(static_cast<int>(ProcessState::kRunning) == ldst_PROCESS_RUNNING);
static_assert(static_cast<int>(ProcessState::kDegraded) == ldst_PROCESS_DEGRADED);
static_assert(static_cast<int>(ProcessState::kStopping) == ldst_PROCESS_STOPPING);

StatusPublisher::StatusPublisher(bus::Topic<ldst_ProcessStatus> topic,
                                 bus::Writer<ldst_ProcessStatus> writer)
    : topic_(std::move(topic)), writer_(std::move(writer)) {}

Result<std::unique_ptr<StatusPublisher>> StatusPublisher::Create(
    const bus::Participant& participant, std::string process_kind, std::string process_id,
    std::string tracker_id, Counters* counters, std::chrono::milliseconds period) {
  auto topic = bus::Topic<ldst_ProcessStatus>::Create(participant);
  if (!topic.ok()) return topic.status();
  auto writer = bus::Writer<ldst_ProcessStatus>::Create(participant, *topic);
  if (!writer.ok()) return writer.status();
  std::unique_ptr<StatusPublisher> publisher(
      new StatusPublisher(std::move(topic).value(), std::move(writer).value()));
  publisher->kind_ = std::move(process_kind);
  publisher->process_id_ = std::move(process_id);
  publisher->tracker_id_ = std::move(tracker_id);
  publisher->counters_ = counters;
  publisher->period_ = period;
  return publisher;
}

std::string StatusPublisher::DefaultProcessId(const std::string& kind) {
  char host[64] = "host";
  gethostname(host, sizeof host - 1);
  return kind + "@" + host + "/" + std::to_string(getpid());
}

Status StatusPublisher::Publish(ProcessState state, const std::string& message) {
  last_ = std::chrono::steady_clock::now();
  bus::Owned<ldst_ProcessStatus> sample;
  if (Status s = bus::CopyToFixed(sample.process_id, process_id_, "process_id"); !s.ok()) return s;
  if (Status s = bus::CopyToFixed(sample.process_kind, kind_, "process_kind"); !s.ok()) return s;
  if (Status s = bus::CopyToFixed(sample.tracker_id, tracker_id_, "tracker_id"); !s.ok()) return s;
  sample.stamp_ns = msg::NowNs();
  sample.state = static_cast<ldst_ProcessState>(state);
  if (Status s = bus::AssignDds(sample.message, message); !s.ok()) return s;
  std::vector<ldst_Counter> counters;
  if (counters_ != nullptr) {
    for (const auto& [name, value] : counters_->Snapshot()) {
      ldst_Counter c{};
      if (bus::CopyToFixed(c.name, name, "counter").ok()) {
        c.value = value;
        counters.push_back(c);
      }
    }
  }
  if (Status s = bus::AssignSequence(sample.counters, std::span<const ldst_Counter>(counters));
      !s.ok())
    return s;
  std::vector<ldst_TrackerHealth> trackers;
  for (const auto& [tracker, reason] : degraded_trackers_) {
    ldst_TrackerHealth h{};
    if (!bus::CopyToFixed(h.tracker_id, tracker, "tracker_id").ok()) continue;
    h.state = ldst_PROCESS_DEGRADED;
    const std::string_view cut = std::string_view(reason).substr(0, sizeof h.reason - 1);
    (void)bus::CopyToFixed(h.reason, cut, "reason");
    trackers.push_back(h);
  }
  if (Status s =
          bus::AssignSequence(sample.trackers, std::span<const ldst_TrackerHealth>(trackers));
      !s.ok())
    return s;
  Status written = writer_.Write(sample);
  // systemd (Type=notify, WatchdogSec=): ready once the first heartbeat is out; every heartbeat
  // feeds the watchdog. A failed notification is not the bus's failure: it is not returned.
  if (state == ProcessState::kStopping) {
    (void)NotifyServiceManager("STOPPING=1");
  } else if (written.ok()) {
    (void)NotifyServiceManager(notified_ready_ ? "WATCHDOG=1" : "READY=1\nWATCHDOG=1");
    notified_ready_ = true;
  }
  return written;
}

Status StatusPublisher::MaybePublish(ProcessState state, const std::string& message) {
  if (std::chrono::steady_clock::now() - last_ < period_) return Status::Ok();
  return Publish(state, message);
}

}  // namespace ldst::service
