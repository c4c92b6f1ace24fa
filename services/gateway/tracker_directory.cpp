#include "gateway/tracker_directory.hpp"

#include <algorithm>

#include "bus/bus.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {

void TrackerDirectory::Load(const std::vector<TrackerRow>& rows) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const TrackerRow& t : rows) {
    TrackerInfo& info = trackers_[t.tracker_id];
    info.last_seen_ns = t.last_seen_ns;
    info.current_calibration_id = t.current_calibration_id;
    info.current_version = t.current_version;
  }
}

void TrackerDirectory::See(const std::string& tracker_id, std::int64_t seen_ns) {
  if (tracker_id.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    TrackerInfo& info = trackers_[tracker_id];
    info.last_seen_ns = std::max(info.last_seen_ns, seen_ns);
  }
  store_->NoteTrackerSeen(tracker_id, seen_ns);
}

void TrackerDirectory::SetPoses(const std::map<std::string, ObserverPose>& poses) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [tracker, pose] : poses) {
    std::optional<ObserverPose>& known = trackers_[tracker].pose;
    if (!known || pose.stamp_ns >= known->stamp_ns) known = pose;
  }
}

void TrackerDirectory::SetCalibration(const std::string& tracker_id,
                                      const std::string& calibration_id, std::int64_t version) {
  std::lock_guard<std::mutex> lock(mutex_);
  TrackerInfo& info = trackers_[tracker_id];
  info.current_calibration_id = calibration_id;
  info.current_version = version;
}

void TrackerDirectory::NoteStatus(const ldst_ProcessStatus& status, std::int64_t now_ns) {
  const std::string tracker = bus::FromFixed(status.tracker_id);
  const std::string kind = bus::FromFixed(status.process_kind);
  const std::string process = bus::FromFixed(status.process_id);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ProcessReport& report = processes_[process];
    report = {process,         kind,   tracker, static_cast<std::int32_t>(status.state),
              status.stamp_ns, now_ns, {}};
    for (const ldst_Counter& c : bus::ViewSequence(status.counters))
      report.counters.emplace_back(bus::FromFixed(c.name), c.value);
    // The trackers this process reports degraded: its latest list replaces its previous one.
    for (auto& [id, info] : trackers_) info.degraded.erase(process);
    if (status.state != ldst_PROCESS_STOPPING) {
      for (const ldst_TrackerHealth& h : bus::ViewSequence(status.trackers)) {
        trackers_[bus::FromFixed(h.tracker_id)].degraded[process] = {
            kind + ": " + bus::FromFixed(h.reason), now_ns};
      }
    }
  }
  if (tracker.empty()) return;
  std::optional<std::int64_t> offset_ns;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    TrackerInfo& info = trackers_[tracker];
    for (const ldst_Counter& c : bus::ViewSequence(status.counters))
      info.counters[kind + "." + bus::FromFixed(c.name)] = c.value;
    if (status.state == ldst_PROCESS_STOPPING) {
      info.clocks.erase(process);
    } else {
      service::ClockOffsetEstimator& clock = info.clocks[process];
      const bool was_off = clock.Exceeds(kClockOffsetWarnNs);
      clock.Add(status.stamp_ns, now_ns);
      if (!was_off && clock.Exceeds(kClockOffsetWarnNs)) offset_ns = clock.OffsetNs();
    }
  }
  if (offset_ns) {  // newly past the threshold
    logger_->Warn("clock_offset",
                  {{"tracker", tracker},
                   {"process_id", process},
                   {"offset_ms", static_cast<double>(*offset_ns) / 1e6},
                   {"threshold_ms", static_cast<double>(kClockOffsetWarnNs) / 1e6}});
  }
  See(tracker, now_ns);
}

std::map<std::string, TrackerInfo> TrackerDirectory::Trackers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return trackers_;
}

std::optional<TrackerInfo> TrackerDirectory::Tracker(const std::string& tracker_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = trackers_.find(tracker_id);
  if (it == trackers_.end()) return std::nullopt;
  return it->second;
}

std::vector<ProcessReport> TrackerDirectory::Processes() {
  const std::int64_t forget_before_ns = msg::NowNs() - kForgetProcessAfterNs;
  std::vector<ProcessReport> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = processes_.begin(); it != processes_.end();) {
    if (it->second.received_ns < forget_before_ns) {
      it = processes_.erase(it);
      continue;
    }
    out.push_back(it->second);
    ++it;
  }
  return out;
}

}  // namespace ldst::gateway
