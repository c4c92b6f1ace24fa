#include "positioning_service.hpp"

#include <chrono>
#include <utility>

#include <fmt/format.h>

#include "base/status_macros.hpp"
#include "bus/bus.hpp"
#include "service/config.hpp"
#include "service/replay_trackers.hpp"
#include "service/screen_config.hpp"
#include "service/status.hpp"

namespace ldst::positioning {
namespace {

using namespace std::chrono_literals;

constexpr dds_attach_t kStopToken = 0;
constexpr dds_attach_t kObservationToken = 1;
constexpr dds_attach_t kCalibrationToken = 2;
constexpr dds_attach_t kWritersMatchedToken = 3;

}  // namespace

struct PositioningService::Bus {
  bus::Participant participant;
  bus::Topic<ldst_Observation> observation_topic;
  bus::Topic<ldst_CalibrationParameters> calibration_topic;
  bus::Topic<ldst_TargetPosition> position_topic;
  bus::Reader<ldst_Observation> observations;
  bus::WriterTrackers writers;  ///< the tracker each Observation writer is bound to
  bus::Reader<ldst_CalibrationParameters> calibrations;
  bus::Writer<ldst_TargetPosition> positions;
  bus::ReadCondition observation_ready;
  bus::ReadCondition calibration_ready;
  std::unique_ptr<bus::ShutdownSignal> stop;
  bus::WaitSet waitset;
  std::unique_ptr<service::StatusPublisher> status;
  std::vector<ldst_TargetPosition> out;       // reused per batch
  service::ReplayTrackers position_trackers;  ///< the trackers the writer keeps a window of
};

PositioningService::PositioningService(const PositioningConfig& config, service::Logger* logger)
    : config_(config),
      logger_(logger),
      engine_(EngineOptions{config.include_references, config.per_tracker_counters,
                            UncalibratedCovariance(UncalibratedPrior{
                                geo::DegToRad(config.uncalibrated_attitude_sigma_deg),
                                geo::DegToRad(config.uncalibrated_installation_sigma_deg)}),
                            config.observations},
              &counters_) {
  counters_.Get("write_failed");
  take_batches_ = &counters_.Get("take_batches");
  observations_lost_in_dds_ = &counters_.Get("observations_lost_in_dds");
  observations_rejected_by_reader_ = &counters_.Get("observations_rejected_by_reader");
}

PositioningService::~PositioningService() = default;

Result<std::unique_ptr<PositioningService>> PositioningService::Create(
    const PositioningConfig& config, service::Logger* logger) {
  if (Status valid = ValidatePositioningConfig(config); !valid.ok()) return valid;
  std::unique_ptr<PositioningService> self(new PositioningService(config, logger));
  LDST_ASSIGN_OR_RETURN(auto participant,
                        bus::Participant::Create(static_cast<dds_domainid_t>(config.domain)));
  LDST_ASSIGN_OR_RETURN(auto observation_topic, bus::Topic<ldst_Observation>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto calibration_topic,
                        bus::Topic<ldst_CalibrationParameters>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto position_topic, bus::Topic<ldst_TargetPosition>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto observations,
                        bus::Reader<ldst_Observation>::Create(participant, observation_topic));
  LDST_ASSIGN_OR_RETURN(auto calibrations, bus::Reader<ldst_CalibrationParameters>::Create(
                                               participant, calibration_topic));
  // Cyclone captures its (process-wide) write-batch setting when a writer is created: enable it
  // for the TargetPosition writer alone, which DrainObservations flushes after every batch.
  if (config.write_batch) dds_write_set_batch(true);
  auto positions_result = bus::Writer<ldst_TargetPosition>::Create(participant, position_topic);
  if (config.write_batch) dds_write_set_batch(false);
  if (!positions_result.ok()) return positions_result.status();
  auto positions = std::move(positions_result).value();
  LDST_ASSIGN_OR_RETURN(auto observation_ready, bus::ReadCondition::Create(observations));
  LDST_ASSIGN_OR_RETURN(auto calibration_ready, bus::ReadCondition::Create(calibrations));
  LDST_ASSIGN_OR_RETURN(auto stop, bus::ShutdownSignal::Install(participant));
  LDST_ASSIGN_OR_RETURN(auto waitset, bus::WaitSet::Create(participant));
  const std::string process_id = config.process_id.empty()
                                     ? service::StatusPublisher::DefaultProcessId("positioning")
                                     : config.process_id;
  LDST_ASSIGN_OR_RETURN(
      auto status,
      service::StatusPublisher::Create(participant, "positioning", process_id, "", &self->counters_,
                                       std::chrono::milliseconds(config.status_period_ms)));
  if (Status s = waitset.Attach(stop->guard(), kStopToken); !s.ok()) return s;
  if (Status s = waitset.Attach(observation_ready, kObservationToken); !s.ok()) return s;
  self->matched_writers_.Watch("observation_writers", observations.handle());
  self->matched_writers_.Watch("calibration_writers", calibrations.handle());
  if (Status s = self->matched_writers_.WakeOn(&waitset, kWritersMatchedToken); !s.ok()) return s;
  if (Status s = waitset.Attach(calibration_ready, kCalibrationToken); !s.ok()) return s;
  bus::WriterTrackers writers(participant.site());
  service::ReplayTrackers position_trackers(participant.replay_window(), "ldst/TargetPosition",
                                            &self->counters_, logger);
  self->bus_.reset(new Bus{std::move(participant),
                           std::move(observation_topic),
                           std::move(calibration_topic),
                           std::move(position_topic),
                           std::move(observations),
                           std::move(writers),
                           std::move(calibrations),
                           std::move(positions),
                           std::move(observation_ready),
                           std::move(calibration_ready),
                           std::move(stop),
                           std::move(waitset),
                           std::move(status),
                           {},
                           std::move(position_trackers)});
  return self;
}

void PositioningService::Stop() {
  if (bus_ != nullptr && bus_->stop != nullptr) bus_->stop->Request();
}

Status PositioningService::Run() {
  logger_->Info("started", {{"domain", config_.domain},
                            {"include_references", config_.include_references},
                            {"take_batch", config_.take_batch}});
  if (Status s = bus_->status->Publish(service::ProcessState::kRunning, "started"); !s.ok()) {
    logger_->Warn("status_publish_failed", {{"reason", s.ToString()}});
  }
  const auto period = std::chrono::milliseconds(config_.status_period_ms);
  while (!bus_->stop->requested()) {
    Result<std::vector<dds_attach_t>> woke = bus_->waitset.Wait(period);
    if (!woke.ok()) return woke.status();
    if (bus_->stop->requested()) break;
    matched_writers_.Note(*woke, logger_);
    if (Status s = DrainCalibrations(); !s.ok()) return s;
    if (Status s = DrainObservations(); !s.ok()) return s;
    NoteReaderLosses();
    if (Status s = bus_->status->MaybePublish(service::ProcessState::kRunning, ""); !s.ok()) {
      logger_->Warn("status_publish_failed", {{"reason", s.ToString()}});
    }
  }
  logger_->Info("stopping", {{"signal", bus_->stop->signal_number()},
                             {"observations_in", counters_.Value("observations_in")},
                             {"positions_out", counters_.Value("positions_out")},
                             {"rejected_invalid", counters_.Value("rejected_invalid")}});
  (void)bus_->status->Publish(service::ProcessState::kStopping, "stopping");
  return Status::Ok();
}

Status PositioningService::DrainCalibrations() {
  for (;;) {
    Result<std::vector<bus::Owned<ldst_CalibrationParameters>>> taken = bus_->calibrations.Take(16);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    for (const auto& sample : *taken) {
      const msg::PublishedCalibration calibration = msg::CalibrationFromIdl(sample);
      Status why;
      const CalibrationOutcome outcome = engine_.ApplyCalibration(calibration, &why);
      const std::string& tracker = calibration.calibration.tracker_id;
      const std::string& id = calibration.calibration.calibration_id;
      switch (outcome) {
        case CalibrationOutcome::kApplied:
          logger_->Info("calibration_applied",
                        {{"tracker_id", tracker},
                         {"calibration_id", id},
                         {"version", calibration.version},
                         {"model", std::string(AttitudeModelName(calibration.calibration.model))}});
          break;
        case CalibrationOutcome::kAppliedAfterReset:
          logger_->Warn("calibration_applied_after_reset", {{"tracker_id", tracker},
                                                            {"calibration_id", id},
                                                            {"version", calibration.version},
                                                            {"reason", why.message()}});
          break;
        case CalibrationOutcome::kDuplicate:
          logger_->Debug(
              "calibration_republished",
              {{"tracker_id", tracker}, {"calibration_id", id}, {"version", calibration.version}});
          break;
        case CalibrationOutcome::kStale:
          logger_->Warn("calibration_ignored", {{"tracker_id", tracker},
                                                {"calibration_id", id},
                                                {"version", calibration.version},
                                                {"reason", why.message()}});
          break;
        case CalibrationOutcome::kInvalid:
          logger_->Warn("calibration_rejected", {{"tracker_id", tracker},
                                                 {"calibration_id", id},
                                                 {"version", calibration.version},
                                                 {"reason", why.message()}});
          break;
      }
    }
  }
}

Status PositioningService::DrainObservations() {
  const auto batch = static_cast<uint32_t>(config_.take_batch);
  for (;;) {
    Result<std::vector<bus::FromWriter<ldst_Observation>>> taken =
        bus_->observations.TakeFromWriters(&bus_->writers, batch);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    take_batches_->fetch_add(1, std::memory_order_relaxed);
    for (const auto& [observation, writer_tracker] : *taken) {
      ldst_TargetPosition position;
      Status why;
      switch (engine_.Process(observation, &position, &why, writer_tracker)) {
        case Outcome::kPositioned: {
          // The chain a receiver checks for gaps: each position names its tracker's previous one.
          const std::string_view tracker = bus::ViewFixed(position.tracker_id);
          auto last = last_published_.find(tracker);
          if (last == last_published_.end()) {
            last = last_published_.emplace(std::string(tracker), 0).first;
            bus_->position_trackers.Note(tracker);
          }
          position.previous_observation_sequence = last->second;
          if (Status s = bus_->positions.Write(position); s.ok()) {
            last->second = position.observation_sequence;
          } else {
            counters_.Increment("write_failed");
            logger_->Error("position_write_failed",
                           {{"tracker_id", bus::FromFixed(observation.tracker_id)},
                            {"sequence", static_cast<double>(observation.sequence)},
                            {"reason", s.ToString()}});
          }
          break;
        }
        case Outcome::kRejectedInvalid:
          LogRejection(observation, why);
          break;
        case Outcome::kSkippedReference:
          break;
      }
    }
    if (config_.write_batch) dds_write_flush(bus_->positions.handle());
    if (taken->size() < batch) return Status::Ok();
    // A full batch: more may be waiting. Let a new calibration in before the next batch.
    if (Status s = DrainCalibrations(); !s.ok()) return s;
  }
}

void PositioningService::NoteReaderLosses() {
  // Totals, so that a lost ProcessStatus loses nothing; where a loss happened (bus_bench):
  // here = in DDS, a sequence gap without these = the reader's keep-last history overwrote it.
  if (Result<bus::ReaderLosses> losses = bus_->observations.Losses(); losses.ok()) {
    observations_lost_in_dds_->store(losses->lost, std::memory_order_relaxed);
    observations_rejected_by_reader_->store(losses->rejected, std::memory_order_relaxed);
  }
}

void PositioningService::LogRejection(const ldst_Observation& observation, const Status& why) {
  const std::int64_t now = msg::NowNs();
  if (now - reject_window_start_ns_ >= 1'000'000'000) {
    if (reject_suppressed_ > 0) {
      logger_->Warn("observations_rejected_unlogged",
                    {{"count", static_cast<double>(reject_suppressed_)}});
    }
    reject_window_start_ns_ = now;
    reject_logged_in_window_ = 0;
    reject_suppressed_ = 0;
  }
  if (reject_logged_in_window_ >= config_.reject_log_per_s) {
    ++reject_suppressed_;
    return;
  }
  ++reject_logged_in_window_;
  // The core's messages start with the field name: "range_m = nan: must be finite ...".
  const std::string& message = why.message();
  const std::string field = msg::FieldOfMessage(message);
  logger_->Warn("observation_rejected", {{"tracker_id", bus::FromFixed(observation.tracker_id)},
                                         {"sequence", static_cast<double>(observation.sequence)},
                                         {"stamp_ns", static_cast<double>(observation.stamp_ns)},
                                         {"field", field},
                                         {"reason", message}});
}

}  // namespace ldst::positioning
