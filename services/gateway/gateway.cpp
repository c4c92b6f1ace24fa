#include "gateway/gateway.hpp"

#include <algorithm>
#include <optional>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "base/config_limits.hpp"
#include "base/status_macros.hpp"
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "gateway/core.hpp"
#include "gateway/grpc_access.hpp"
#include "gateway/service.hpp"
#include "gateway/web/server.hpp"
#include "io/json.hpp"
#include "messages/messages.hpp"
#include "service/screen_config.hpp"

namespace ldst::gateway {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr dds_attach_t kStopToken = 0;
constexpr dds_attach_t kExternalStopToken = 99;
constexpr std::uint32_t kTakeMax = 512;
constexpr int kMaxTakesPerWake = 64;  // bounds one pass so deadlines and status still run
constexpr const char* kServiceName = "ldst.v1.TrackerApi";

/// The one rule for both listeners (gRPC `listen`, the web view's `http.listen`): plaintext only
/// on loopback, unless --insecure.
Status CheckPlaintextListen(const GatewayOptions& o, const std::string& member,
                            const std::string& listen, const char* protocol) {
  if (o.tls.enabled() || o.insecure || IsLoopbackListen(listen)) return Status::Ok();
  return FailedPrecondition(member + ": " + listen +
                            " is not a loopback address and tls.cert_file is not set: refusing "
                            "to serve plaintext " +
                            protocol +
                            " on the network (configure tls, or give --insecure to accept that "
                            "risk)");
}

}  // namespace

Status ValidateOptions(const GatewayOptions& o) {
  if (o.listen.empty() || o.listen.find(':') == std::string::npos)
    return InvalidArgument("listen: expected host:port, got \"" + o.listen + "\"");
  if (o.domain < 0 || o.domain > 230)
    return InvalidArgument("domain: must be in [0, 230], got " + std::to_string(o.domain));
  if (o.store.path.empty()) return InvalidArgument("db: must not be empty");
  if (o.stream_queue_depth < 1 || o.stream_queue_depth > 1000000)
    return InvalidArgument("streams.queue_depth: must be in [1, 1000000]");
  // Durations at most a day (base/config_limits.hpp): `now + milliseconds(x)` fits int64 ns.
  const auto duration_ms = [](std::int64_t ms, std::int64_t min) {
    return ms >= min && ms <= kMaxConfigDurationMs;
  };
  if (!duration_ms(o.activate_timeout_ms, 1))
    return InvalidArgument("calibration.activate_timeout_ms: must be in [1, 86400000]");
  if (!duration_ms(o.window_run_timeout_ms, 1))
    return InvalidArgument("calibration.window_run_timeout_ms: must be in [1, 86400000]");
  if (!duration_ms(o.run_reply_grace_ms, 0))
    return InvalidArgument("calibration.run_reply_grace_ms: must be in [0, 86400000]");
  if (!duration_ms(o.run_persist_interval_ms, 0))
    return InvalidArgument("calibration.run_persist_interval_ms: must be in [0, 86400000]");
  if (!duration_ms(o.shutdown_grace_ms, 0))
    return InvalidArgument("shutdown_grace_ms: must be in [0, 86400000]");
  if (Status s = ValidateTls(o.tls); !s.ok()) return s;
  if (Status s = CheckPlaintextListen(o, "listen", o.listen, "gRPC"); !s.ok()) return s;
  if (o.max_receive_message_bytes < 1024 || o.max_receive_message_bytes > 64 * 1024 * 1024)
    return InvalidArgument("max_receive_message_bytes: must be in [1024, 67108864]");
  if (Status s = service::ValidateScreenConfig(o.observations, "gateway"); !s.ok()) return s;
  if (Status s = ValidateStoreOptions(o.store); !s.ok()) return s;
  if (Status s = ValidateWebOptions(o.http); !s.ok()) return s;
  if (o.http.listen.empty()) return Status::Ok();
  return CheckPlaintextListen(o, "http.listen", o.http.listen, "HTTP");
}

// ---- Core: lifecycle -------------------------------------------------------------------------

Core::Core(GatewayOptions options, service::Logger* logger)
    : options_(std::move(options)), logger_(logger), observation_screen_(options_.observations) {}

Core::~Core() { Shutdown(); }

Status Core::Start() {
  if (Status s = ValidateOptions(options_); !s.ok()) return s;
  Result<AccessPolicy> access =
      AccessPolicy::Create(options_.access, !options_.tls.client_ca_file.empty());
  // Any access error (tokens file unreadable, loose permissions, bad lines) is configuration:
  // kInvalidArgument, so the process exits 2.
  if (!access.ok()) return InvalidArgument(access.status().message());
  access_.emplace(std::move(access).value());
  Result<std::unique_ptr<Store>> store = Store::Open(options_.store, &counters_, logger_);
  if (!store.ok())
    return Status(store.status().code(), options_.store.path + ": " + store.status().message());
  store_ = std::move(store).value();
  if (Status s = gaps_.Load(*store_, Clock::now()); !s.ok())
    return Status(s.code(), options_.store.path + ": pending gaps: " + s.message());
  if (Status s = CreateBus(); !s.ok()) return s;
  Result<std::vector<TrackerRow>> trackers = store_->LoadTrackers();
  if (!trackers.ok()) return trackers.status();
  {
    std::lock_guard<std::mutex> lock(trackers_mutex_);
    for (const TrackerRow& t : *trackers) {
      TrackerInfo& info = trackers_[t.tracker_id];
      info.last_seen_ns = t.last_seen_ns;
      info.current_calibration_id = t.current_calibration_id;
      info.current_version = t.current_version;
    }
  }
  if (Status s = RepublishCatalog(); !s.ok()) return s;
  if (Status s = ResumeRuns(); !s.ok()) return s;
  if (Status s = StartServer(); !s.ok()) return s;
  return StartWeb();
}

Status Core::StartWeb() {
  if (options_.http.listen.empty()) return Status::Ok();
  Result<std::unique_ptr<WebServer>> web =
      WebServer::Start(options_.http, this, server_->InProcessChannel(grpc::ChannelArguments()));
  if (!web.ok()) return web.status();
  web_ = std::move(web).value();
  return Status::Ok();
}

int Core::http_port() const { return web_ ? web_->port() : 0; }

Status Core::CreateBus() {
  Result<bus::Participant> participant =
      bus::Participant::Create(static_cast<dds_domainid_t>(options_.domain));
  if (!participant.ok()) return participant.status();
  participant_.emplace(std::move(participant).value());
  const bus::Participant& p = *participant_;

  LDST_EMPLACE_OR_RETURN(position_topic_, bus::Topic<ldst_TargetPosition>::Create(p));
  LDST_EMPLACE_OR_RETURN(observation_topic_, bus::Topic<ldst_Observation>::Create(p));
  LDST_EMPLACE_OR_RETURN(calibration_topic_, bus::Topic<ldst_CalibrationParameters>::Create(p));
  LDST_EMPLACE_OR_RETURN(request_topic_, bus::Topic<ldst_CalibrationRequest>::Create(p));
  LDST_EMPLACE_OR_RETURN(reply_topic_, bus::Topic<ldst_CalibrationReply>::Create(p));
  LDST_EMPLACE_OR_RETURN(reference_topic_, bus::Topic<ldst_ReferencePoint>::Create(p));
  LDST_EMPLACE_OR_RETURN(status_topic_, bus::Topic<ldst_ProcessStatus>::Create(p));
  LDST_EMPLACE_OR_RETURN(position_reader_,
                         bus::Reader<ldst_TargetPosition>::CreateReplay(p, *position_topic_));
  position_trackers_.emplace(p.replay_window(), "ldst/TargetPosition", &counters_, logger_);
  LDST_EMPLACE_OR_RETURN(observation_reader_,
                         bus::Reader<ldst_Observation>::Create(p, *observation_topic_));
  observation_writers_.emplace(p.site());
  LDST_EMPLACE_OR_RETURN(calibration_reader_,
                         bus::Reader<ldst_CalibrationParameters>::Create(p, *calibration_topic_));
  LDST_EMPLACE_OR_RETURN(reply_reader_,
                         bus::Reader<ldst_CalibrationReply>::Create(p, *reply_topic_));
  LDST_EMPLACE_OR_RETURN(status_reader_,
                         bus::Reader<ldst_ProcessStatus>::Create(p, *status_topic_));
  LDST_EMPLACE_OR_RETURN(request_writer_,
                         bus::Writer<ldst_CalibrationRequest>::Create(p, *request_topic_));
  LDST_EMPLACE_OR_RETURN(reference_writer_,
                         bus::Writer<ldst_ReferencePoint>::Create(p, *reference_topic_));
  LDST_EMPLACE_OR_RETURN(stop_guard_, bus::GuardCondition::Create(p));
  LDST_EMPLACE_OR_RETURN(waitset_, bus::WaitSet::Create(p));

  const dds_entity_t readers[] = {position_reader_->handle(), observation_reader_->handle(),
                                  calibration_reader_->handle(), reply_reader_->handle(),
                                  status_reader_->handle()};
  dds_attach_t token = 1;
  for (dds_entity_t reader : readers) {
    Result<bus::ReadCondition> condition = bus::ReadCondition::Create(reader);
    if (!condition.ok()) return condition.status();
    if (Status s = waitset_->Attach(*condition, token++); !s.ok()) return s;
    conditions_.push_back(std::move(condition).value());
  }
  if (Status s = waitset_->Attach(*stop_guard_, kStopToken); !s.ok()) return s;

  const std::string process_id = options_.process_id.empty()
                                     ? service::StatusPublisher::DefaultProcessId("gateway")
                                     : options_.process_id;
  Result<std::unique_ptr<service::StatusPublisher>> status =
      service::StatusPublisher::Create(p, "gateway", process_id, "", &counters_);
  if (!status.ok()) return status.status();
  status_publisher_ = std::move(status).value();
  return Status::Ok();
}

Status Core::RepublishCatalog() {
  std::string after;
  std::size_t published = 0;
  for (;;) {
    Result<std::vector<ReferencePointRow>> page = store_->ListReferencePoints(after, kMaxPageSize);
    if (!page.ok()) return page.status();
    for (const ReferencePointRow& row : *page) {
      if (Status s = PublishReferencePoint(row, false); !s.ok()) return s;
      ++published;
    }
    if (page->size() < static_cast<std::size_t>(kMaxPageSize)) break;
    after = page->back().reference_id;
  }
  logger_->Info("catalog_republished", {{"reference_points", static_cast<double>(published)}});
  return Status::Ok();
}

Status Core::StartServer() {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  service_ = std::make_unique<TrackerApiService>(this);
  grpc::ServerBuilder builder;
  Result<std::shared_ptr<grpc::ServerCredentials>> credentials =
      MakeServerCredentials(options_.tls);
  if (!credentials.ok()) return credentials.status();
  builder.AddListeningPort(options_.listen, *credentials, &port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(options_.max_receive_message_bytes));
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (server_ == nullptr || port_ == 0) {
    server_.reset();
    return {StatusCode::kUnavailable, "listen: cannot listen on " + options_.listen +
                                          " (address in use or not a local address?)"};
  }
  if (grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService()) {
    health->SetServingStatus(true);
    health->SetServingStatus(kServiceName, true);
  }
  logger_->Info("listening", {{"listen", options_.listen},
                              {"port", port_},
                              {"tls", options_.tls.enabled()},
                              {"client_ca", !options_.tls.client_ca_file.empty()},
                              {"anonymous_role", RoleName(access_->anonymous_role())}});
  if (!access_->authentication_configured())
    logger_->Warn("access_open",
                  {{"reason", "no tokens file and no client CA: every caller is " +
                                  std::string(RoleName(access_->anonymous_role()))}});
  return Status::Ok();
}

void Core::RequestStop() {
  if (stop_guard_) (void)stop_guard_->Trigger();
}

Status Core::Run(const bus::GuardCondition* stop) {
  if (stop != nullptr) {
    if (Status s = waitset_->Attach(*stop, kExternalStopToken); !s.ok()) return s;
  }
  (void)status_publisher_->Publish(service::ProcessState::kRunning,
                                   "serving on port " + std::to_string(port_));
  Status result = Status::Ok();
  for (;;) {
    Result<std::vector<dds_attach_t>> woke = waitset_->Wait(milliseconds(100));
    if (!woke.ok()) {
      result = woke.status();
      logger_->Error("waitset_failed", {{"reason", result.ToString()}});
      break;
    }
    auto triggered = [](const bus::GuardCondition& g) {
      Result<bool> t = g.IsTriggered();
      return t.ok() && *t;
    };
    const bool stopping = (stop != nullptr && triggered(*stop)) || triggered(*stop_guard_);
    if (stopping) break;
    DrainPositions();
    DrainObservations();
    DrainCalibrations();
    DrainReplies();
    DrainStatus();
    ResendRuns();
    CheckDeadlines();
    CheckGaps();
    (void)status_publisher_->MaybePublish(service::ProcessState::kRunning, "");
  }
  if (stop != nullptr) (void)waitset_->Detach(stop->handle());
  (void)status_publisher_->Publish(service::ProcessState::kStopping, "shutting down");
  return result;
}

void Core::Shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  if (web_) web_->Stop();  // first: its feed holds a stream on the server
  const grpc::Status closing(grpc::StatusCode::UNAVAILABLE, "the gateway is shutting down");
  if (server_ != nullptr) {
    if (grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService())
      health->SetServingStatus(false);
  }
  auto finish_activations = [&] {
    std::lock_guard<std::mutex> lock(activations_mutex_);
    for (Activation& a : activations_) FinishActivation(&a, closing);
    activations_.clear();
  };
  hub_.CloseAll(closing);
  runs_.CloseAll(closing);
  finish_activations();
  if (server_ != nullptr) {
    server_->Shutdown(std::chrono::system_clock::now() + milliseconds(options_.shutdown_grace_ms));
    server_->Wait();
  }
  finish_activations();
  if (store_ != nullptr) store_->Close();
  logger_->Info("stopped", {});
}

// ---- Core: publishing ------------------------------------------------------------------------

grpc::Status Core::StoreWriteFailed(std::string_view what, const Status& status) {
  const grpc::Status answer = store_->disk_full()
                                  ? grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                                 "store disk full: " + status.message())
                                  : ToGrpc(status);
  counters_.Increment("store_write_failed");
  logger_->Error("store_write_failed", {{"call", std::string(what)},
                                        {"grpc_code", static_cast<double>(answer.error_code())},
                                        {"disk_full", store_->disk_full()},
                                        {"reason", status.ToString()}});
  return answer;
}

Status Core::PublishReferencePoint(const ReferencePointRow& row, bool deleted) {
  ReferencePoint point{row.reference_id, {row.lat_deg, row.lon_deg, row.height_m}, row.sigma_m};
  ldst_ReferencePoint sample{};
  if (Status s = msg::ReferencePointToIdl(point, deleted, &sample); !s.ok()) return s;
  if (Status s = reference_writer_->Write(sample); !s.ok()) return s;
  if (deleted) return reference_writer_->Dispose(sample);
  return Status::Ok();
}

std::map<std::string, TrackerInfo> Core::Trackers() const {
  std::lock_guard<std::mutex> lock(trackers_mutex_);
  return trackers_;
}

std::optional<TrackerInfo> Core::Tracker(const std::string& tracker_id) const {
  std::lock_guard<std::mutex> lock(trackers_mutex_);
  auto it = trackers_.find(tracker_id);
  if (it == trackers_.end()) return std::nullopt;
  return it->second;
}

// ---- Core: the DDS side ----------------------------------------------------------------------

void Core::SeeTracker(const std::string& tracker_id, std::int64_t seen_ns) {
  if (tracker_id.empty()) return;
  {
    std::lock_guard<std::mutex> lock(trackers_mutex_);
    TrackerInfo& info = trackers_[tracker_id];
    info.last_seen_ns = std::max(info.last_seen_ns, seen_ns);
  }
  store_->NoteTrackerSeen(tracker_id, seen_ns);
}

void Core::DrainPositions() {
  // One take hands samples out grouped by instance (tracker, target), so a later take of the same
  // wake may hold older samples than an earlier one: gather the whole wake, then put it in time
  // order once, so stream clients see positions in stamp order.
  std::vector<PositionRecord> batch;
  std::size_t rejected = 0;
  for (int i = 0; i < kMaxTakesPerWake; ++i) {
    Result<std::vector<ldst_TargetPosition>> samples = position_reader_->Take(kTakeMax);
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
    counters_.Increment("positions_received", rejected);
    counters_.Increment("positions_rejected", rejected);
    logger_->Warn("position_rejected", {{"field", "tracker_id"}, {"reason", "empty tracker_id"}});
  }
  if (batch.empty()) return;
  counters_.Increment("positions_received", batch.size());
  std::stable_sort(
      batch.begin(), batch.end(),
      [](const PositionRecord& a, const PositionRecord& b) { return a.stamp_ns < b.stamp_ns; });
  const std::int64_t now = msg::NowNs();
  std::map<std::string, std::int64_t> seen;
  for (const PositionRecord& p : batch) {
    hub_.Publish(p);
    if (seen.find(p.tracker_id) == seen.end()) seen.emplace(p.tracker_id, now);
  }
  for (const auto& [tracker, ns] : seen) position_trackers_->Note(tracker);
  // Gap detection: a position counts as received once queued; one the store dropped (queue
  // full) is forgotten again, so its successor marks a gap.
  const std::uint64_t before = store_->enqueued();
  const auto steady = Clock::now();
  for (std::size_t i = 0; i < batch.size(); ++i) gaps_.Note(batch[i], before + i + 1, steady);
  if (Status s = gaps_.Save(*store_); !s.ok()) {
    counters_.Increment("gap_save_failures");
    logger_->Error("gap_save_failed", {{"reason", s.ToString()}});
  }
  store_->EnqueuePositions(&batch);
  for (const PositionRecord& dropped : batch) gaps_.Forget(dropped);
  for (const auto& [tracker, ns] : seen) SeeTracker(tracker, ns);
}

void Core::CheckGaps() {
  const auto now = Clock::now();
  if (now < next_gap_check_) return;
  next_gap_check_ = now + milliseconds(500);
  Result<std::vector<PositionGapRow>> gaps = gaps_.Check(*store_, now);
  if (!gaps.ok()) {
    logger_->Error("gap_check_failed", {{"reason", gaps.status().ToString()}});
    return;
  }
  for (const PositionGapRow& g : *gaps) {
    logger_->Warn("position_gap",
                  {{"tracker_id", g.tracker_id},
                   {"start_ns", static_cast<double>(g.start_ns)},
                   {"end_ns", static_cast<double>(g.end_ns)},
                   {"last_stored_sequence", static_cast<double>(g.last_stored_sequence)},
                   {"next_sequence", static_cast<double>(g.next_sequence)}});
  }
}

void Core::DrainObservations() {
  std::map<std::string, std::int64_t> seen;
  std::map<std::string, ObserverPose> poses;  // the latest of each tracker in this wake
  for (int i = 0; i < kMaxTakesPerWake; ++i) {
    Result<std::vector<bus::FromWriter<ldst_Observation>>> samples =
        observation_reader_->TakeFromWriters(&*observation_writers_, kTakeMax);
    if (!samples.ok()) return;
    const std::int64_t now = msg::NowNs();
    for (const auto& [o, writer_tracker] : *samples) {
      Observation parsed;
      if (msg::Screening screening = observation_screen_.Check(o, &parsed, now, writer_tracker);
          !screening.ok()) {
        counters_.Increment("observations_rejected");
        counters_.Increment("observations_rejected." + screening.field);
        continue;
      }
      std::string tracker(bus::ViewFixed(o.tracker_id));
      ObserverPose& pose = poses[tracker];
      if (o.stamp_ns >= pose.stamp_ns)
        pose = {o.stamp_ns, o.lat_deg, o.lon_deg, o.height_m, o.heading_rad};
      seen[std::move(tracker)] = now;
    }
    counters_.Increment("observations_seen", samples->size());
    if (samples->size() < kTakeMax) break;
  }
  for (const auto& [tracker, ns] : seen) SeeTracker(tracker, ns);
  std::lock_guard<std::mutex> lock(trackers_mutex_);
  for (const auto& [tracker, pose] : poses) {
    std::optional<ObserverPose>& known = trackers_[tracker].pose;
    if (!known || pose.stamp_ns >= known->stamp_ns) known = pose;
  }
}

void Core::DrainCalibrations() {
  Result<std::vector<bus::Owned<ldst_CalibrationParameters>>> samples =
      calibration_reader_->Take(64);
  if (!samples.ok()) return;
  for (const auto& sample : *samples) {
    const msg::PublishedCalibration p = msg::CalibrationFromIdl(sample);
    const std::string& tracker = p.calibration.tracker_id;
    if (tracker.empty() || p.calibration.calibration_id.empty()) {
      counters_.Increment("calibrations_rejected");
      logger_->Warn(
          "calibration_rejected",
          {{"field", tracker.empty() ? "tracker_id" : "calibration_id"}, {"reason", "empty"}});
      continue;
    }
    const std::int64_t now = msg::NowNs();
    Result<bool> inserted = store_->RecordCalibration(p, now);
    if (!inserted.ok()) {
      counters_.Increment("calibrations_store_failed");
      logger_->Error("calibration_store_failed",
                     {{"tracker_id", tracker}, {"reason", inserted.status().ToString()}});
      continue;
    }
    counters_.Increment("calibrations_received");
    {
      std::lock_guard<std::mutex> lock(trackers_mutex_);
      TrackerInfo& info = trackers_[tracker];
      info.current_calibration_id = p.calibration.calibration_id;
      info.current_version = p.version;
    }
    logger_->Info("calibration_received",
                  {{"calibration", CalibrationName(tracker, p.calibration.calibration_id)},
                   {"version", static_cast<double>(p.version)},
                   {"new", *inserted}});
    FinishActivations(tracker, p.calibration.calibration_id, p.version);
  }
}

void Core::DrainStatus() {
  Result<std::vector<bus::Owned<ldst_ProcessStatus>>> samples = status_reader_->Take(64);
  if (!samples.ok()) return;
  for (const auto& status : *samples) {
    const std::string tracker = bus::FromFixed(status.tracker_id);
    const std::string kind = bus::FromFixed(status.process_kind);
    const std::string process = bus::FromFixed(status.process_id);
    const std::int64_t now_ns = msg::NowNs();
    {
      std::lock_guard<std::mutex> lock(trackers_mutex_);
      ProcessReport& report = processes_[process];
      report = {process, kind, tracker, status.state, status.stamp_ns, now_ns, {}};
      for (const ldst_Counter& c : bus::ViewSequence(status.counters))
        report.counters.emplace_back(bus::FromFixed(c.name), c.value);
      // The trackers this process reports degraded: its latest list replaces its previous one.
      for (auto& [id, info] : trackers_) info.degraded.erase(process);
      if (status.state != static_cast<std::int32_t>(service::ProcessState::kStopping)) {
        for (const ldst_TrackerHealth& h : bus::ViewSequence(status.trackers)) {
          trackers_[bus::FromFixed(h.tracker_id)].degraded[process] = {
              kind + ": " + bus::FromFixed(h.reason), now_ns};
        }
      }
    }
    if (tracker.empty()) continue;
    std::optional<std::int64_t> offset_ns;
    {
      std::lock_guard<std::mutex> lock(trackers_mutex_);
      TrackerInfo& info = trackers_[tracker];
      for (const ldst_Counter& c : bus::ViewSequence(status.counters))
        info.counters[kind + "." + bus::FromFixed(c.name)] = c.value;
      if (status.state == static_cast<std::int32_t>(service::ProcessState::kStopping)) {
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
    SeeTracker(tracker, now_ns);
  }
}

std::vector<ProcessReport> Core::Processes() {
  const std::int64_t forget_before_ns = msg::NowNs() - kForgetProcessAfterNs;
  std::vector<ProcessReport> out;
  std::lock_guard<std::mutex> lock(trackers_mutex_);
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

// ---- Gateway ---------------------------------------------------------------------------------

Gateway::Gateway(std::unique_ptr<Core> core) : core_(std::move(core)) {}
Gateway::~Gateway() { Shutdown(); }

Result<std::unique_ptr<Gateway>> Gateway::Create(const GatewayOptions& options,
                                                 service::Logger* logger) {
  auto core = std::make_unique<Core>(options, logger);
  if (Status s = core->Start(); !s.ok()) return s;
  return std::unique_ptr<Gateway>(new Gateway(std::move(core)));
}

int Gateway::port() const { return core_->port(); }
int Gateway::http_port() const { return core_->http_port(); }
const bus::Participant& Gateway::participant() const { return core_->participant(); }
Status Gateway::Run(const bus::GuardCondition* stop) { return core_->Run(stop); }
void Gateway::RequestStop() { core_->RequestStop(); }
void Gateway::Shutdown() { core_->Shutdown(); }
Store& Gateway::store() { return core_->store(); }
service::Counters& Gateway::counters() { return core_->counters(); }

}  // namespace ldst::gateway
