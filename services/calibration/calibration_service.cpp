// CalibrationService, part 1: construction, the DDS loop, reference sightings, the catalog and the
// continuous estimator. Part 2, calibration_requests.cpp, answers calibration requests.
#include "calibration_service.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>
#include <utility>

#include <fmt/format.h>

#include "base/status_macros.hpp"
#include "bus/bus.hpp"
#include "calibration_service_parts.hpp"
#include "estimation/estimator_choice.hpp"
#include "estimation/recursive_estimator.hpp"
#include "estimation/sighting.hpp"
#include "messages/messages.hpp"
#include "model/param_set.hpp"
#include "report/calibration_json.hpp"
#include "service/config.hpp"
#include "service/status.hpp"

namespace ldst::calibration {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr dds_attach_t kStopToken = 0;
constexpr dds_attach_t kObservationToken = 1;
constexpr dds_attach_t kCatalogToken = 2;
constexpr dds_attach_t kRequestToken = 3;
constexpr dds_attach_t kWorkerToken = 4;
constexpr dds_attach_t kWritersMatchedToken = 5;

Status ValidateReferencePoint(const ReferencePoint& p) {
  if (p.reference_id.empty()) return InvalidArgument("reference_id: must not be empty");
  if (!std::isfinite(p.position.lat_deg) || std::abs(p.position.lat_deg) > 90.0) {
    return InvalidArgument(fmt::format("lat_deg = {}: must be in [-90, 90]", p.position.lat_deg));
  }
  if (!std::isfinite(p.position.lon_deg)) return InvalidArgument("lon_deg: must be finite");
  if (!std::isfinite(p.position.height_m)) return InvalidArgument("height_m: must be finite");
  if (!(p.sigma_m >= 0.0) || !std::isfinite(p.sigma_m))
    return InvalidArgument("sigma_m: must be finite and >= 0");
  return Status::Ok();
}

}  // namespace

StoredCalibration detail::NewCalibration(const Calibration& calibration,
                                         const EstimationSummary& summary,
                                         const io::JsonValue& report, int sightings_used,
                                         const char* source, std::string request_id) {
  StoredCalibration stored;
  stored.published.calibration = calibration;
  stored.published.rank = summary.observability.rank;
  stored.published.condition_number = summary.observability.condition_number;
  stored.published.sightings_used = static_cast<std::uint32_t>(std::max(0, sightings_used));
  const io::JsonValue* observability = report.Find("report");
  stored.published.report_json = observability != nullptr ? io::WriteJson(*observability, 0) : "{}";
  stored.source = source;
  stored.request_id = std::move(request_id);
  return stored;
}

CalibrationService::CalibrationService(const CalibrationConfig& config, service::Logger* logger,
                                       CalibrationStore store)
    : config_(config),
      logger_(logger),
      store_(std::move(store)),
      screen_(config.observations),
      health_(config.health, &counters_, logger) {
  for (const char* name :
       {"observations_seen", "sightings_received", "sightings_stored", "rejected_invalid",
        "sequence_gaps", "catalog_updates", "requests", "requests_repeated", "runs_ok",
        "runs_failed", "calibrations_published", "calibrations_republished", "continuous_updates",
        "continuous_rejected", "store_errors", "common_target_sightings_received",
        "common_target_sightings_stored", "network_sightings_associated",
        "network_sightings_clutter"}) {
    counters_.Get(name);
  }
}

CalibrationService::~CalibrationService() {
  for (auto& [tracker, run] : runs_) {
    if (run->worker.joinable()) run->worker.join();
  }
}

Result<std::unique_ptr<CalibrationService>> CalibrationService::Create(
    const CalibrationConfig& config, service::Logger* logger) {
  if (Status valid = ValidateCalibrationConfig(config); !valid.ok()) return valid;
  Result<CalibrationStore> store = CalibrationStore::Open(config.database);
  if (!store.ok())
    return Status(store.status().code(), config.database + ": " + store.status().message());
  std::unique_ptr<CalibrationService> self(
      new CalibrationService(config, logger, std::move(store).value()));

  LDST_ASSIGN_OR_RETURN(auto participant,
                        bus::Participant::Create(static_cast<dds_domainid_t>(config.domain)));
  LDST_ASSIGN_OR_RETURN(auto observation_topic, bus::Topic<ldst_Observation>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto catalog_topic, bus::Topic<ldst_ReferencePoint>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto request_topic,
                        bus::Topic<ldst_CalibrationRequest>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto reply_topic, bus::Topic<ldst_CalibrationReply>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto calibration_topic,
                        bus::Topic<ldst_CalibrationParameters>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto observations, bus::Reader<ldst_Observation>::CreateReplay(
                                               participant, observation_topic));
  LDST_ASSIGN_OR_RETURN(auto catalog,
                        bus::Reader<ldst_ReferencePoint>::Create(participant, catalog_topic));
  LDST_ASSIGN_OR_RETURN(auto requests,
                        bus::Reader<ldst_CalibrationRequest>::Create(participant, request_topic));
  LDST_ASSIGN_OR_RETURN(auto replies,
                        bus::Writer<ldst_CalibrationReply>::Create(participant, reply_topic));
  LDST_ASSIGN_OR_RETURN(auto calibrations, bus::Writer<ldst_CalibrationParameters>::Create(
                                               participant, calibration_topic));
  LDST_ASSIGN_OR_RETURN(auto observation_ready, bus::ReadCondition::Create(observations));
  LDST_ASSIGN_OR_RETURN(auto catalog_ready, bus::ReadCondition::Create(catalog));
  LDST_ASSIGN_OR_RETURN(auto request_ready, bus::ReadCondition::Create(requests));
  LDST_ASSIGN_OR_RETURN(auto worker_done, bus::GuardCondition::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto stop, bus::ShutdownSignal::Install(participant));
  LDST_ASSIGN_OR_RETURN(auto waitset, bus::WaitSet::Create(participant));
  const std::string process_id = config.process_id.empty()
                                     ? service::StatusPublisher::DefaultProcessId("calibration")
                                     : config.process_id;
  LDST_ASSIGN_OR_RETURN(
      auto status,
      service::StatusPublisher::Create(participant, "calibration", process_id, "", &self->counters_,
                                       std::chrono::milliseconds(config.status_period_ms)));
  if (Status s = waitset.Attach(stop->guard(), kStopToken); !s.ok()) return s;
  if (Status s = waitset.Attach(observation_ready, kObservationToken); !s.ok()) return s;
  if (Status s = waitset.Attach(catalog_ready, kCatalogToken); !s.ok()) return s;
  if (Status s = waitset.Attach(request_ready, kRequestToken); !s.ok()) return s;
  if (Status s = waitset.Attach(worker_done, kWorkerToken); !s.ok()) return s;
  self->matched_writers_.Watch("observation_writers", observations.handle());
  self->matched_writers_.Watch("request_writers", requests.handle());
  self->matched_writers_.Watch("catalog_writers", catalog.handle());
  if (Status s = self->matched_writers_.WakeOn(&waitset, kWritersMatchedToken); !s.ok()) return s;
  bus::WriterTrackers writers(participant.site());
  service::ReplayTrackers observation_trackers(participant.replay_window(), "ldst/Observation",
                                               &self->counters_, self->logger_);
  self->bus_.reset(new Bus{std::move(participant),
                           std::move(observation_topic),
                           std::move(catalog_topic),
                           std::move(request_topic),
                           std::move(reply_topic),
                           std::move(calibration_topic),
                           std::move(observations),
                           std::move(writers),
                           std::move(observation_trackers),
                           std::move(catalog),
                           std::move(requests),
                           std::move(replies),
                           std::move(calibrations),
                           std::move(observation_ready),
                           std::move(catalog_ready),
                           std::move(request_ready),
                           std::move(worker_done),
                           std::move(stop),
                           std::move(waitset),
                           std::move(status)});

  Result<std::vector<ReferencePoint>> stored = self->store_.References();
  if (!stored.ok()) return stored.status();
  for (ReferencePoint& point : *stored) self->catalog_[point.reference_id] = std::move(point);
  if (Status s = self->RepublishCurrent(); !s.ok()) return s;
  return self;
}

void CalibrationService::Stop() {
  if (bus_ != nullptr && bus_->stop != nullptr) bus_->stop->Request();
}

Status CalibrationService::RepublishCurrent() {
  Result<std::vector<StoredCalibration>> current = store_.CurrentCalibrations();
  if (!current.ok()) return current.status();
  for (const StoredCalibration& c : *current) {
    bus::Owned<ldst_CalibrationParameters> sample;
    if (Status s = msg::CalibrationToIdl(c.published, &sample); !s.ok()) return s;
    if (Status s = bus_->calibrations.Write(sample); !s.ok()) return s;
    counters_.Increment("calibrations_republished");
    health_.SetCalibration(c.published);
    logger_->Info("calibration_republished",
                  {{"tracker_id", c.published.calibration.tracker_id},
                   {"calibration_id", c.published.calibration.calibration_id},
                   {"version", c.published.version}});
  }
  return Status::Ok();
}

// ---- loop ------------------------------------------------------------------------------------

Status CalibrationService::Run() {
  Result<std::int64_t> stored = store_.CountSightings("");
  logger_->Info("started", {{"domain", config_.domain},
                            {"database", config_.database},
                            {"stored_sightings", stored.ok() ? static_cast<double>(*stored) : -1.0},
                            {"catalog_points", static_cast<double>(catalog_.size())},
                            {"continuous", config_.continuous.enabled}});
  (void)bus_->status->Publish(service::ProcessState::kRunning, "started");
  const auto period = std::chrono::milliseconds(config_.status_period_ms);
  while (!bus_->stop->requested()) {
    const bool collecting =
        !network_runs_.empty() ||
        std::any_of(runs_.begin(), runs_.end(), [](const auto& r) { return !r.second->computing; });
    Result<std::vector<dds_attach_t>> woke =
        bus_->waitset.Wait(collecting ? std::chrono::nanoseconds(20ms) : period);
    if (!woke.ok()) return woke.status();
    if (bus_->stop->requested()) break;
    matched_writers_.Note(*woke, logger_);
    if (Status s = DrainCatalog(); !s.ok()) return s;
    if (Status s = DrainObservations(); !s.ok()) return s;
    if (Status s = DrainRequests(); !s.ok()) return s;
    CheckCollecting(false);
    CheckNetworkRuns(false);
    FinishRuns();
    PublishStatus();
  }
  CheckCollecting(true);
  CheckNetworkRuns(true);
  for (auto& [tracker, run] : runs_) {
    if (run->worker.joinable()) run->worker.join();
  }
  FinishRuns();
  logger_->Info("stopping", {{"signal", bus_->stop->signal_number()},
                             {"sightings_stored", counters_.Value("sightings_stored")},
                             {"runs_ok", counters_.Value("runs_ok")},
                             {"runs_failed", counters_.Value("runs_failed")}});
  (void)bus_->status->Publish(service::ProcessState::kStopping, "stopping");
  return Status::Ok();
}

void CalibrationService::PublishStatus() {
  const std::vector<std::pair<std::string, std::string>> flagged = health_.Flagged();
  std::string message = last_error_;
  if (!flagged.empty()) {
    // The first flagged tracker in the message; every one in ProcessStatus.trackers.
    if (!message.empty()) message += "; ";
    message += flagged.front().first + ": " + flagged.front().second;
    if (flagged.size() > 1) message += fmt::format(" (and {} more trackers)", flagged.size() - 1);
  }
  bus_->status->SetDegradedTrackers(flagged);
  const service::ProcessState state =
      message.empty() ? service::ProcessState::kRunning : service::ProcessState::kDegraded;
  (void)bus_->status->MaybePublish(state, message);
}

void CalibrationService::NoteStoreError(const Status& status) {
  counters_.Increment("store_errors");
  last_error_ = status.ToString();
  logger_->Error("store_failed", {{"reason", last_error_}});
}

Status CalibrationService::DrainCatalog() {
  for (;;) {
    Result<std::vector<ldst_ReferencePoint>> taken = bus_->catalog.Take(64);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    for (const ldst_ReferencePoint& idl : *taken) {
      ReferencePoint point = msg::ReferencePointFromIdl(idl);
      if (Status valid = ValidateReferencePoint(point); !valid.ok()) {
        counters_.Increment("rejected_invalid");
        logger_->Warn("reference_point_rejected", {{"reference_id", point.reference_id},
                                                   {"field", msg::FieldOfMessage(valid.message())},
                                                   {"reason", valid.message()}});
        continue;
      }
      counters_.Increment("catalog_updates");
      if (idl.deleted)
        catalog_.erase(point.reference_id);
      else
        catalog_[point.reference_id] = point;
      if (Status s = store_.PutReference(point, idl.deleted, msg::NowNs()); !s.ok())
        NoteStoreError(s);
      logger_->Debug("reference_point", {{"reference_id", point.reference_id},
                                         {"deleted", static_cast<bool>(idl.deleted)}});
    }
  }
}

Status CalibrationService::DrainObservations() {
  for (;;) {
    Result<std::vector<bus::FromWriter<ldst_Observation>>> taken =
        bus_->observations.TakeFromWriters(&bus_->writers, 1024);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    // Reference points delivered before these sightings were taken are applied first: a
    // publisher that had its catalog update acknowledged before it sent the sightings never has
    // them screened against the old catalog (the two readers are drained one after the other).
    if (Status s = DrainCatalog(); !s.ok()) return s;
    counters_.Increment("observations_seen", taken->size());
    std::vector<StoredSighting> sightings, common;
    for (const auto& [idl, writer_tracker] : *taken) {
      if (const std::string_view tracker = bus::ViewFixed(idl.tracker_id); !tracker.empty())
        bus_->observation_trackers.Note(tracker);
      const bool reference = !bus::ViewFixed(idl.reference_id).empty();
      // An empty target_id: untagged (a target of opportunity), associated by a network run.
      const bool common_target = !reference && (idl.flags & ldst_OBS_COMMON_TARGET) != 0;
      if (reference) counters_.Increment("sightings_received");
      if (common_target) counters_.Increment("common_target_sightings_received");
      StoredSighting s;
      const msg::Screening screening =
          screen_.Check(idl, &s.observation, msg::NowNs(), writer_tracker);
      if (screening.skipped > 0) counters_.Increment("sequence_gaps", screening.skipped);
      if (!screening.ok()) {
        counters_.Increment("rejected_invalid");
        counters_.Increment("rejected." + screening.field);
        // Target sightings are positioning's to log; a rejected reference or common-target
        // sighting is this service's loss.
        if (reference || common_target) {
          logger_->Warn("sighting_rejected", {{"tracker_id", bus::FromFixed(idl.tracker_id)},
                                              {"sequence", static_cast<double>(idl.sequence)},
                                              {"field", screening.field},
                                              {"reason", screening.status.message()}});
        }
        continue;
      }
      if (!reference && !common_target) continue;
      s.stamp_ns = idl.stamp_ns;
      s.sequence = idl.sequence;
      (reference ? sightings : common).push_back(std::move(s));
    }
    StoreCommonTargetSightings(common);
    FeedNetwork(common, sightings);
    if (!sightings.empty()) {
      Result<std::int64_t> added = store_.AddSightings(sightings, msg::NowNs());
      if (added.ok())
        counters_.Increment("sightings_stored", static_cast<std::uint64_t>(*added));
      else
        NoteStoreError(added.status());
      const std::vector<ReferencePoint> catalog = Catalog();
      for (const StoredSighting& s : sightings) {
        health_.CheckReference(s.observation, s.stamp_ns, catalog);
        Feed(s);
      }
      CheckCollecting(false);
    }
  }
}

// Common-target sightings are stored for network calibration (issue 13); no single-tracker
// run uses them.
void CalibrationService::StoreCommonTargetSightings(const std::vector<StoredSighting>& common) {
  if (common.empty()) return;
  Result<std::int64_t> added =
      store_.AddSightings(common, msg::NowNs(), SightingKind::kCommonTarget);
  if (added.ok())
    counters_.Increment("common_target_sightings_stored", static_cast<std::uint64_t>(*added));
  else
    NoteStoreError(added.status());
}

void CalibrationService::Feed(const StoredSighting& s) {
  auto it = runs_.find(s.observation.tracker_id);
  if (it != runs_.end() && !it->second->computing && !it->second->spec.window) {
    ActiveRun& run = *it->second;
    if (run.collected.size() < run.spec.collect_count) run.collected.push_back(s.observation);
  }
  if (config_.continuous.enabled) FeedContinuous(s);
}

void CalibrationService::FeedContinuous(const StoredSighting& s) {
  const std::string& tracker = s.observation.tracker_id;
  auto it = continuous_.find(tracker);
  if (it == continuous_.end()) {
    EstimatorSpec spec;
    spec.kind = EstimatorKind::kRecursive;
    spec.model = *AttitudeModelFromName(config_.continuous.model);
    spec.params = DefaultParams(spec.model);
    if (!config_.continuous.params.empty()) {
      spec.params =
          ResolveParamSet(config_.continuous.params, spec.params, "continuous.params").value();
    }
    spec.random_walk_psd = config_.continuous.random_walk_psd;
    Result<RecursiveEstimator> filter = RecursiveEstimator::Create(RecursiveOptionsFor(spec));
    if (!filter.ok()) {
      logger_->Error("continuous_failed",
                     {{"tracker_id", tracker}, {"reason", filter.status().ToString()}});
      return;
    }
    it =
        continuous_.emplace(tracker, std::make_unique<Continuous>(std::move(filter).value())).first;
  }
  const std::vector<ReferencePoint> references = Catalog();
  Result<std::vector<ReferenceSighting>> prepared =
      PrepareReferenceSightings({s.observation}, references);
  if (!prepared.ok() || prepared->size() != 1) {
    counters_.Increment("continuous_rejected");
    logger_->Debug("continuous_skipped", {{"tracker_id", tracker},
                                          {"reason", prepared.ok() ? "not a reference sighting"
                                                                   : prepared.status().message()}});
    return;
  }
  Continuous& c = *it->second;
  Result<RecursiveEstimator::UpdateOutcome> update = c.filter.Update(prepared->front());
  if (!update.ok() || !update->applied) {
    counters_.Increment("continuous_rejected");
    return;
  }
  counters_.Increment("continuous_updates");
  if (++c.applied_since_publish < config_.continuous.publish_every) return;
  c.applied_since_publish = 0;
  EstimationSummary summary = c.filter.Summary();
  if (!summary.IsSolutionUsable()) return;
  Calibration calibration = summary.ToCalibration("", tracker);
  calibration.calibration_id = report::CalibrationIdFor(tracker, calibration.values);
  io::JsonValue report = report::CalibrationToJson(calibration, summary);
  // The stored calibration first: it reads `report`, which is moved into the reply after it.
  StoredCalibration stored =
      detail::NewCalibration(calibration, summary, report, c.filter.updates(), "continuous", "");
  Result<std::int64_t> version = MakeCurrent(std::move(stored), std::move(report));
  if (version.ok()) {
    logger_->Info("continuous_calibration", {{"tracker_id", tracker},
                                             {"calibration_id", calibration.calibration_id},
                                             {"version", *version},
                                             {"updates", c.filter.updates()}});
  }
}

std::vector<ReferencePoint> CalibrationService::Catalog() const {
  std::vector<ReferencePoint> out;
  out.reserve(catalog_.size());
  for (const auto& [id, point] : catalog_) out.push_back(point);
  return out;
}

}  // namespace ldst::calibration
