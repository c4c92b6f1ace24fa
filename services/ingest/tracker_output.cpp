#include "tracker_output.hpp"

#include "ingest_counters.hpp"
#include "lds_line.hpp"
#include "messages/messages.hpp"

namespace ldst::ingest {

TrackerOutput::TrackerOutput(const Shared& shared, const TrackerConfig& tracker,
                             bool several_trackers)
    : shared_(shared),
      tracker_(tracker),
      counters_(shared.counters, several_trackers ? tracker.tracker_id + "/" : "") {
  for (const std::string& name : CounterNames()) counters_.Register(name.c_str());
}

void TrackerOutput::Warn(std::string_view event,
                         std::initializer_list<service::Logger::Field> fields,
                         const std::string& message) {
  shared_.log->Warn(event, fields);
  *shared_.last_event = tracker_.tracker_id + ": " + message;
}

void TrackerOutput::OnLine(Channel channel, std::string_view line, std::int64_t receive_ns) {
  if (shared_.recorder == nullptr) return;
  const Status s = shared_.recorder->Write(receive_ns, tracker_.tracker_id, channel, line);
  if (s.ok()) {
    counters_.Add(counter::kRecordedLines);
    return;
  }
  counters_.Add(counter::kRecordErrors);
  std::uint64_t suppressed = 0;
  if (record_log_.Allow(&suppressed)) {
    Warn("record_failed", {{"tracker_id", tracker_.tracker_id}, {"reason", s.message()}},
         "recording failed: " + s.message());
  }
}

void TrackerOutput::OnEndOfStream(Channel channel, std::int64_t receive_ns) {
  if (shared_.recorder == nullptr) return;
  const Status s = shared_.recorder->WriteEndOfStream(receive_ns, tracker_.tracker_id, channel);
  if (!s.ok()) counters_.Add(counter::kRecordErrors);
}

void TrackerOutput::OnWarning(std::string_view event, const std::string& message,
                              std::string_view line) {
  auto it = warning_logs_.find(event);
  if (it == warning_logs_.end()) it = warning_logs_.emplace(std::string(event), LogLimiter()).first;
  std::uint64_t suppressed = 0;
  if (!it->second.Allow(&suppressed)) return;
  Warn(event,
       {{"tracker_id", tracker_.tracker_id},
        {"reason", message},
        {"line", PrintableExcerpt(line)},
        {"suppressed_before", static_cast<double>(suppressed)}},
       message);
}

void TrackerOutput::CountPublish(const Status& s, const char* ok_counter) {
  counters_.Add(s.ok() ? ok_counter : counter::kPublishErrors);
  if (s.ok()) return;
  std::uint64_t suppressed = 0;
  if (publish_log_.Allow(&suppressed)) {
    Warn("publish_failed", {{"tracker_id", tracker_.tracker_id}, {"reason", s.message()}},
         "publish failed: " + s.message());
  }
}

void TrackerOutput::WritePose(const PoseReading& pose, const char* source) {
  CountPublish(shared_.bus->WritePose(tracker_.tracker_id, pose, source), counter::kPosesIn);
}

void TrackerOutput::OnRange(const RangeReading& range) {
  CountPublish(shared_.bus->WriteRange(tracker_.tracker_id, range), counter::kRangesIn);
}

bool TrackerOutput::PublishObservation(const Observation& observation, std::int64_t stamp_ns,
                                       ObservationFlags flags, bool simulated) {
  ldst_Observation idl{};
  Status s = msg::ObservationToIdl(observation, sequence_ + 1, &idl, stamp_ns);
  if (flags.pose_extrapolated) idl.flags |= ldst_OBS_POSE_EXTRAPOLATED;
  if (flags.weak_signal) idl.flags |= ldst_OBS_WEAK_SIGNAL;
  if (flags.pointing_mismatch) idl.flags |= ldst_OBS_POINTING_MISMATCH;
  if (simulated) idl.flags |= ldst_OBS_SIMULATED;
  if (s.ok()) {
    ++sequence_;
    s = shared_.bus->For(tracker_.tracker_id).observation->Write(idl);
  }
  CountPublish(s, counter::kObservationsOut);
  return s.ok();
}

void TrackerOutput::OnObservation(const Observation& observation, std::int64_t stamp_ns,
                                  ObservationFlags flags) {
  PublishObservation(observation, stamp_ns, flags);
}

}  // namespace ldst::ingest
