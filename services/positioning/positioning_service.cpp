#include "positioning_service.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <thread>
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
  /// The trackers the Observation replay reader keeps a window of (state_file set only).
  std::optional<service::ReplayTrackers> observation_trackers;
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
  counters_.Get("restart_missed");
  take_batches_ = &counters_.Get("take_batches");
  replay_skipped_ = &counters_.Get("replay_skipped");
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
  // With a state file the Observation reader is a replay reader: after a restart it receives
  // the window of every ingest writer, and the marks (restart_marks.hpp) skip what was handled
  // before. Without one it is live: a restart would position the window again.
  const bool replay = !config.state_file.empty();
  // One record per tracker the screen can accept (the allow-list, else max_trackers).
  const std::size_t mark_capacity = config.observations.trackers.empty()
                                        ? config.observations.max_trackers
                                        : config.observations.trackers.size();
  LDST_ASSIGN_OR_RETURN(
      auto marks, RestartMarks::Open(config.state_file, std::max<std::size_t>(1, mark_capacity)));
  self->marks_ = std::move(marks);
  LDST_ASSIGN_OR_RETURN(
      auto observations,
      replay ? bus::Reader<ldst_Observation>::CreateReplay(participant, observation_topic)
             : bus::Reader<ldst_Observation>::Create(participant, observation_topic));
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
                           std::move(position_trackers),
                           std::nullopt});
  if (replay) {
    self->bus_->observation_trackers.emplace(self->bus_->participant.replay_window(),
                                             "ldst/Observation", &self->counters_, logger);
  }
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
  if (!config_.state_file.empty()) {
    logger_->Info("restart_marks",
                  {{"state_file", config_.state_file},
                   {"trackers_restored", static_cast<double>(marks_->restored())}});
    if (Status s = HoldForCalibrations(); !s.ok()) return s;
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
  marks_->Sync();
  return Status::Ok();
}

Status PositioningService::HoldForCalibrations() {
  // The replay window arrives as soon as the ingest writers match; the current calibrations
  // (transient-local) when the calibration service's writer does. Observations wait in the
  // replay reader (it keeps the window) until a calibration writer matched and had
  // kCalibrationSettle to deliver, or calibration_wait_ms passed (no calibration service:
  // positions are made uncalibrated, as they would be live).
  constexpr auto kCalibrationSettle = std::chrono::milliseconds(100);
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::milliseconds(config_.calibration_wait_ms);
  std::optional<std::chrono::steady_clock::time_point> matched;
  std::uint32_t writers = 0;
  while (!bus_->stop->requested() && std::chrono::steady_clock::now() < deadline) {
    if (Status s = DrainCalibrations(); !s.ok()) return s;
    const auto now = std::chrono::steady_clock::now();
    Result<std::uint32_t> count = bus_->calibrations.MatchedWriters();
    writers = count.ok() ? *count : 0;
    if (writers > 0 && !matched) matched = now;
    if (matched && now - *matched >= kCalibrationSettle) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (Status s = DrainCalibrations(); !s.ok()) return s;
  logger_->Info(
      "calibration_wait",
      {{"waited_ms", static_cast<double>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                             std::chrono::steady_clock::now() - start)
                                             .count())},
       {"calibration_writers", static_cast<double>(writers)},
       {"calibrations_applied", counters_.Value("calibrations_applied")}});
  return Status::Ok();
}

const WriterGuid& PositioningService::WriterOf(dds_instance_handle_t publication) {
  if (publication == last_publication_) return last_guid_;
  auto hit = writer_guids_.find(publication);
  if (hit == writer_guids_.end()) {
    if (writer_guids_.size() >= bus::WriterTrackers::kMaxCached) writer_guids_.clear();
    WriterGuid guid{};
    if (dds_builtintopic_endpoint_t* endpoint =
            dds_get_matched_publication_data(bus_->observations.handle(), publication)) {
      static_assert(sizeof endpoint->key.v == sizeof guid);
      std::memcpy(guid.data(), endpoint->key.v, guid.size());
      dds_builtintopic_free_endpoint(endpoint);
    }
    hit = writer_guids_.emplace(publication, guid).first;
  }
  last_publication_ = publication;
  last_guid_ = hit->second;
  return last_guid_;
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
    Result<std::vector<bus::Received<ldst_Observation>>> taken =
        bus_->observations.TakeWithInfo(batch);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    take_batches_->fetch_add(1, std::memory_order_relaxed);
    for (const auto& [observation, info] : *taken) {
      if (!info.valid_data) continue;
      const Result<std::string>& writer_tracker =
          bus_->writers.Of(bus_->observations.handle(), info.publication_handle);
      // Handled before (the replay window after a restart, or a writer that matched again)?
      const std::string_view tracker = bus::ViewFixed(observation.tracker_id);
      const WriterGuid& writer = WriterOf(info.publication_handle);
      RestartMarks::Mark* mark = marks_->Find(tracker);
      if (mark != nullptr) {
        std::uint64_t missed = 0;
        if (RestartMarks::Check(*mark, writer, info.publication_handle, observation.sequence,
                                &missed) == RestartMarks::Verdict::kAlreadyHandled) {
          replay_skipped_->fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        if (missed > 0) NoteMissed(*mark, observation.sequence, missed);
      }
      ldst_TargetPosition position;
      Status why;
      switch (engine_.Process(observation, &position, &why, writer_tracker)) {
        case Outcome::kPositioned: {
          // The chain a receiver checks for gaps: each position names its tracker's previous one
          // (across a restart too, with a state file).
          if (mark == nullptr) mark = &NewMark(tracker);
          position.previous_observation_sequence = RestartMarks::LastPublished(*mark);
          const Status s = bus_->positions.Write(position);
          marks_->Handled(*mark, writer, info.publication_handle, observation.sequence, s.ok());
          if (!s.ok()) {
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
          if (mark == nullptr) mark = &NewMark(tracker);
          marks_->Handled(*mark, writer, info.publication_handle, observation.sequence, false);
          break;
      }
    }
    if (config_.write_batch) dds_write_flush(bus_->positions.handle());
    marks_->Commit();  // after the positions were sent: a kill before it re-sends, never loses
    if (taken->size() < batch) return Status::Ok();
    // A full batch: more may be waiting. Let a new calibration in before the next batch.
    if (Status s = DrainCalibrations(); !s.ok()) return s;
  }
}

RestartMarks::Mark& PositioningService::NewMark(std::string_view tracker) {
  bus_->position_trackers.Note(tracker);
  if (bus_->observation_trackers) bus_->observation_trackers->Note(tracker);
  return marks_->Get(tracker);
}

void PositioningService::NoteMissed(const RestartMarks::Mark& mark, std::uint64_t sequence,
                                    std::uint64_t missed) {
  counters_.Increment("restart_missed", missed);
  logger_->Warn("restart_observations_missed",
                {{"tracker_id", mark.tracker},
                 {"last_handled_sequence", static_cast<double>(mark.handled)},
                 {"first_sequence", static_cast<double>(sequence)},
                 {"missed", static_cast<double>(missed)},
                 {"reason",
                  "not in the replay window after the restart (outage longer than "
                  "LDST_REPLAY_WINDOW_S), or rejected or lost upstream before it"}});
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
