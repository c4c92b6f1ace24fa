#include "gateway/bus_bridge.hpp"

#include <map>
#include <set>
#include <vector>

#include "gateway/api_util.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

constexpr dds_attach_t kExternalStopToken = 99;
constexpr std::uint32_t kTakeMax = 512;
constexpr int kMaxTakesPerWake = 64;  // bounds one pass so deadlines and status still run

}  // namespace

BusBridge::BusBridge(GatewayBus* bus, const msg::ScreenOptions& observations, BridgeSinks sinks,
                     service::Counters* counters, service::Logger* logger)
    : bus_(bus),
      sinks_(sinks),
      counters_(counters),
      logger_(logger),
      observation_screen_(observations) {}

Status BusBridge::Start(const std::string& process_id) {
  const bus::Participant& p = *bus_->participant;
  position_trackers_.emplace(p.replay_window(), "ldst/TargetPosition", counters_, logger_);
  observation_writers_.emplace(p.site());
  Result<std::unique_ptr<service::StatusPublisher>> status = service::StatusPublisher::Create(
      p, "gateway",
      process_id.empty() ? service::StatusPublisher::DefaultProcessId("gateway") : process_id, "",
      counters_);
  if (!status.ok()) return status.status();
  status_publisher_ = std::move(status).value();
  return Status::Ok();
}

void BusBridge::RequestStop() {
  if (bus_->stop_guard) (void)bus_->stop_guard->Trigger();
}

Status BusBridge::Run(const bus::GuardCondition* stop, const std::string& serving) {
  if (stop != nullptr) {
    if (Status s = bus_->waitset->Attach(*stop, kExternalStopToken); !s.ok()) return s;
  }
  (void)status_publisher_->Publish(service::ProcessState::kRunning, serving);
  Status result = Status::Ok();
  for (;;) {
    Result<std::vector<dds_attach_t>> woke = bus_->waitset->Wait(std::chrono::milliseconds(100));
    if (!woke.ok()) {
      result = woke.status();
      logger_->Error("waitset_failed", {{"reason", result.ToString()}});
      break;
    }
    auto triggered = [](const bus::GuardCondition& g) {
      Result<bool> t = g.IsTriggered();
      return t.ok() && *t;
    };
    if ((stop != nullptr && triggered(*stop)) || triggered(*bus_->stop_guard)) break;
    DrainPositions();
    DrainObservations();
    DrainCalibrations();
    DrainReplies();
    DrainStatus();
    sinks_.runs->Resend();
    sinks_.runs->CheckDeadlines();
    sinks_.activations->CheckDeadlines();
    sinks_.positions->CheckGaps();
    (void)status_publisher_->MaybePublish(service::ProcessState::kRunning, "");
  }
  if (stop != nullptr) (void)bus_->waitset->Detach(stop->handle());
  (void)status_publisher_->Publish(service::ProcessState::kStopping, "shutting down");
  return result;
}

void BusBridge::DrainPositions() {
  std::vector<PositionRecord> batch;
  std::size_t rejected = 0;
  for (int i = 0; i < kMaxTakesPerWake; ++i) {
    Result<std::vector<ldst_TargetPosition>> samples = bus_->positions.reader->Take(kTakeMax);
    if (!samples.ok()) {
      logger_->Error("take_failed",
                     {{"topic", "ldst/TargetPosition"}, {"reason", samples.status().ToString()}});
      break;
    }
    batch.reserve(batch.size() + samples->size());
    for (const ldst_TargetPosition& sample : *samples) {
      if (bus::ViewFixed(sample.tracker_id).empty()) {
        ++rejected;
        continue;
      }
      batch.push_back(PositionFromIdl(sample));
    }
    if (samples->size() < kTakeMax) break;
  }
  if (rejected > 0) {
    counters_->Increment("positions_received", rejected);
    counters_->Increment("positions_rejected", rejected);
    logger_->Warn("position_rejected", {{"field", "tracker_id"}, {"reason", "empty tracker_id"}});
  }
  std::set<std::string> trackers;
  for (const PositionRecord& p : batch) trackers.insert(p.tracker_id);
  for (const std::string& tracker : trackers) position_trackers_->Note(tracker);
  sinks_.positions->Accept(std::move(batch));
}

void BusBridge::DrainObservations() {
  std::map<std::string, std::int64_t> seen;
  std::map<std::string, ObserverPose> poses;  // the latest of each tracker in this wake
  for (int i = 0; i < kMaxTakesPerWake; ++i) {
    Result<std::vector<bus::FromWriter<ldst_Observation>>> samples =
        bus_->observations.reader->TakeFromWriters(&*observation_writers_, kTakeMax);
    if (!samples.ok()) return;
    const std::int64_t now = msg::NowNs();
    for (const auto& [o, writer_tracker] : *samples) {
      Observation parsed;
      if (msg::Screening screening = observation_screen_.Check(o, &parsed, now, writer_tracker);
          !screening.ok()) {
        counters_->Increment("observations_rejected");
        counters_->Increment("observations_rejected." + screening.field);
        continue;
      }
      std::string tracker(bus::ViewFixed(o.tracker_id));
      ObserverPose& pose = poses[tracker];
      if (o.stamp_ns >= pose.stamp_ns)
        pose = {o.stamp_ns, o.lat_deg, o.lon_deg, o.height_m, o.heading_rad};
      seen[std::move(tracker)] = now;
    }
    counters_->Increment("observations_seen", samples->size());
    if (samples->size() < kTakeMax) break;
  }
  for (const auto& [tracker, ns] : seen) sinks_.trackers->See(tracker, ns);
  sinks_.trackers->SetPoses(poses);
}

void BusBridge::DrainCalibrations() {
  Result<std::vector<bus::Owned<ldst_CalibrationParameters>>> samples =
      bus_->calibrations.reader->Take(64);
  if (!samples.ok()) return;
  for (const auto& sample : *samples) {
    const msg::PublishedCalibration p = msg::CalibrationFromIdl(sample);
    const std::string& tracker = p.calibration.tracker_id;
    if (tracker.empty() || p.calibration.calibration_id.empty()) {
      counters_->Increment("calibrations_rejected");
      logger_->Warn(
          "calibration_rejected",
          {{"field", tracker.empty() ? "tracker_id" : "calibration_id"}, {"reason", "empty"}});
      continue;
    }
    Result<bool> inserted = sinks_.store->RecordCalibration(p, msg::NowNs());
    if (!inserted.ok()) {
      counters_->Increment("calibrations_store_failed");
      logger_->Error("calibration_store_failed",
                     {{"tracker_id", tracker}, {"reason", inserted.status().ToString()}});
      continue;
    }
    counters_->Increment("calibrations_received");
    sinks_.trackers->SetCalibration(tracker, p.calibration.calibration_id, p.version);
    logger_->Info("calibration_received",
                  {{"calibration", CalibrationName(tracker, p.calibration.calibration_id)},
                   {"version", static_cast<double>(p.version)},
                   {"new", *inserted}});
    sinks_.activations->OnCalibration(tracker, p.calibration.calibration_id, p.version);
  }
}

void BusBridge::DrainReplies() {
  for (int i = 0; i < kMaxTakesPerWake; ++i) {
    Result<std::vector<bus::Owned<ldst_CalibrationReply>>> samples = bus_->replies.reader->Take(64);
    if (!samples.ok() || samples->empty()) return;
    // The calibration service publishes a run's CalibrationParameters before its final reply
    // (and Cyclone delivers one participant's samples in that order), but they are two readers:
    // parameters that arrived after this loop's DrainCalibrations and before these replies are
    // taken now, so a run is never SUCCEEDED while GetCalibration("current") still lacks its
    // result (seen once in CI: GatewayFlow.CollectRun... read "none seen on the bus" 1 ms
    // before the gateway received the set).
    DrainCalibrations();
    for (const auto& reply : *samples) {
      counters_->Increment("calibration_replies_received");
      // Routed by what was asked: an ACTIVATE request the activations sent, else a run's.
      if (!sinks_.activations->OnReply(reply)) sinks_.runs->OnReply(reply);
    }
    if (samples->size() < 64) return;
  }
}

void BusBridge::DrainStatus() {
  Result<std::vector<bus::Owned<ldst_ProcessStatus>>> samples = bus_->status.reader->Take(64);
  if (!samples.ok()) return;
  for (const auto& status : *samples) sinks_.trackers->NoteStatus(status, msg::NowNs());
}

}  // namespace ldst::gateway
