// Core: calibration runs and activations on the DDS request/reply topics.
//
// A run is either taken by a calibration service or ends. Its CalibrationRequest is sent when
// the run is created, to every calibration service that matches later (kResendAfterMatch: the
// request goes out again each second for that long after a new match, since a reader that has
// not discovered the writer yet drops a volatile sample), and each second while the run is
// PENDING. The service's first reply takes it (COLLECTING / RUNNING); a run still PENDING
// when its timeout has passed ends FAILED with UNAVAILABLE.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "gateway/core.hpp"
#include "io/json.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr milliseconds kResendInterval{1000};
constexpr milliseconds kResendAfterMatch{3000};
constexpr int kMaxReplyTakes = 64;  // bounds one pass so deadlines and status still run

std::string RequestParamsJson(const RunRow& row) {
  io::JsonValue json = io::JsonValue::Object{};
  if (!row.params.empty()) {
    io::JsonValue list = io::JsonValue::Array{};
    for (const std::string& p : row.params) list.Push(p);
    json.Set("params", std::move(list));
  }
  return io::WriteJson(json, 0);
}

/// The run's resource name: networkCalibrationRuns/{run} or trackers/{t}/calibrationRuns/{run}.
std::string NameOf(const RunRow& row) {
  return row.trackers.empty() ? RunName(row.tracker_id, row.run_id) : NetworkRunName(row.run_id);
}

v1::NetworkTarget TargetProto(const ldst_NetworkTargetResult& t) {
  v1::NetworkTarget p;
  p.set_target_id(bus::FromFixed(t.target_id));
  p.set_lat_deg(t.lat_deg);
  p.set_lon_deg(t.lon_deg);
  p.set_height_m(t.height_m);
  p.set_ecef_x_m(t.ecef_x_m);
  p.set_ecef_y_m(t.ecef_y_m);
  p.set_ecef_z_m(t.ecef_z_m);
  p.set_sigma_east_m(std::sqrt(std::max(0.0, t.cov_enu_m2[0])));
  p.set_sigma_north_m(std::sqrt(std::max(0.0, t.cov_enu_m2[4])));
  p.set_sigma_up_m(std::sqrt(std::max(0.0, t.cov_enu_m2[8])));
  for (double c : t.cov_enu_m2) p.add_covariance_enu_m2(c);
  p.set_sightings(t.sightings);
  p.set_trackers(t.trackers);
  p.set_constrains_trackers(t.constrains_trackers);
  return p;
}

// A NETWORK reply's result as RunRow::result_json keeps it: the JSON of a NetworkCalibrationRun
// with only results, targets, report and undetermined.
std::string NetworkResultJson(const ldst_CalibrationReply& reply) {
  v1::NetworkCalibrationRun result;
  Result<io::JsonValue> json = io::ParseJson(bus::ViewDds(reply.result));
  const io::JsonValue* trackers = json.ok() ? json->Find("trackers") : nullptr;
  if (json.ok()) {
    if (const io::JsonValue* r = json->Find("report"); r != nullptr && r->is_string())
      result.set_report(r->AsString());
    if (const io::JsonValue* u = json->Find("undetermined"); u != nullptr && u->is_array())
      for (const io::JsonValue& d : u->AsArray())
        if (d.is_string()) result.add_undetermined(d.AsString());
  }
  for (const ldst_NetworkCalibrationResult& c : bus::ViewSequence(reply.calibrations)) {
    const std::string tracker = bus::FromFixed(c.tracker_id);
    v1::NetworkTrackerResult* r = result.add_results();
    r->set_tracker(TrackerName(tracker));
    r->set_calibration(CalibrationName(tracker, bus::FromFixed(c.calibration_id)));
    r->set_calibration_version(c.version);
    if (const io::JsonValue* report = trackers != nullptr ? trackers->Find(tracker) : nullptr)
      *r->mutable_observability() = ObservabilityFromJson(*report);
  }
  for (const ldst_NetworkTargetResult& t : bus::ViewSequence(reply.targets))
    *result.add_targets() = TargetProto(t);
  std::string text;
  if (!google::protobuf::util::MessageToJsonString(result, &text).ok()) return "";
  return text;
}

/// How long a run may stay PENDING (untaken): its collect timeout, or the window-run timeout.
std::int64_t TakeBudgetMs(const RunRow& row, const GatewayOptions& options) {
  return row.window_end_ns > 0 ? options.window_run_timeout_ms
                               : static_cast<std::int64_t>(row.timeout_ms);
}

}  // namespace

Status Core::ResumeRuns() {
  Result<std::vector<RunRow>> active = store_->ActiveRuns();
  if (!active.ok()) return active.status();
  for (const RunRow& row : *active) {
    runs_.Activate(row, DeadlineOf(row));
    logger_->Info("calibration_run_resumed",
                  {{"run", NameOf(row)}, {"state", RunStateName(row.state)}});
  }
  return Status::Ok();
}

Status Core::CheckCalibrationService() const {
  Result<std::uint32_t> matched = request_writer_->MatchedReaders();
  if (!matched.ok()) return matched.status();
  if (*matched == 0)
    return {StatusCode::kUnavailable,
            fmt::format("no calibration service is reading ldst/CalibrationRequest on DDS domain "
                        "{} (is ldst-calibration running?)",
                        options_.domain)};
  return Status::Ok();
}

Status Core::PublishRequest(const RunRow& row) {
  bus::Owned<ldst_CalibrationRequest> sample;
  if (Status s = bus::CopyToFixed(sample.request_id, row.run_id, "request_id"); !s.ok()) return s;
  if (Status s = bus::CopyToFixed(sample.tracker_id, row.tracker_id, "tracker_id"); !s.ok())
    return s;
  if (!row.trackers.empty()) {  // released by the Owned sample (dds_sample_free)
    const auto n = static_cast<std::uint32_t>(row.trackers.size());
    sample.tracker_ids._buffer = dds_sequence_ldst_Id_allocbuf(n);
    if (sample.tracker_ids._buffer == nullptr)
      return {StatusCode::kUnavailable, "dds_alloc failed"};
    sample.tracker_ids._maximum = sample.tracker_ids._length = n;
    sample.tracker_ids._release = true;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (Status s =
              bus::CopyToFixed(sample.tracker_ids._buffer[i], row.trackers[i], "tracker_ids");
          !s.ok())
        return s;
    }
  }
  if (Status s = bus::CopyToFixed(sample.model, row.model, "model"); !s.ok()) return s;
  if (Status s = bus::AssignDds(sample.params, RequestParamsJson(row)); !s.ok()) return s;
  sample.kind =
      row.trackers.empty() ? ldst_CALIBRATION_REQUEST_RUN : ldst_CALIBRATION_REQUEST_NETWORK;
  sample.window_start_ns = row.window_start_ns;
  sample.window_end_ns = row.window_end_ns;
  sample.collect_count = row.collect_count;
  sample.timeout_ms = row.timeout_ms;
  sample.created_ns = row.create_ns;
  std::lock_guard<std::mutex> lock(request_mutex_);
  last_sent_[row.run_id] = Clock::now();
  return request_writer_->Write(sample);
}

std::chrono::steady_clock::time_point Core::DeadlineOf(const RunRow& row) const {
  const std::int64_t elapsed_ms =
      std::max<std::int64_t>(0, (msg::NowNs() - row.create_ns) / 1000000);
  const std::int64_t budget_ms = row.window_end_ns > 0 ? options_.window_run_timeout_ms
                                                       : static_cast<std::int64_t>(row.timeout_ms) +
                                                             options_.run_reply_grace_ms;
  return Clock::now() + milliseconds(std::max<std::int64_t>(0, budget_ms - elapsed_ms));
}

grpc::Status Core::StartRun(RunRow* row) {
  if (Status s = runs_.Reserve(RunTrackers(*row), row->run_id); !s.ok()) return ToGrpc(s);
  if (Status s = store_->InsertRun(row); !s.ok()) {
    runs_.Release(RunTrackers(*row), row->run_id);
    return StoreWriteFailed(
        row->trackers.empty() ? "CreateCalibrationRun" : "CreateNetworkCalibrationRun", s);
  }
  runs_.Activate(*row, DeadlineOf(*row));
  counters_.Increment("calibration_runs_created");
  const bool matched = CheckCalibrationService().ok();
  logger_->Info("calibration_run_created", {{"run", NameOf(*row)},
                                            {"model", row->model},
                                            {"mode", row->window_end_ns > 0 ? "window" : "collect"},
                                            {"calibration_service_matched", matched}});
  // Without a matched service the request waits for one (ResendRuns); a failed write is
  // retried there too, until the run's timeout.
  if (matched) {
    if (Status s = PublishRequest(*row); !s.ok()) {
      logger_->Warn("calibration_request_failed",
                    {{"run", NameOf(*row)}, {"reason", s.ToString()}});
    }
  }
  return grpc::Status::OK;
}

void Core::ResendRuns() {
  Result<std::uint32_t> matched = request_writer_->MatchedReaders();
  dds_publication_matched_status_t status{};
  if (dds_get_publication_matched_status(request_writer_->handle(), &status) == DDS_RETCODE_OK &&
      status.total_count > matched_total_) {
    matched_total_ = status.total_count;
    resend_all_until_ = Clock::now() + kResendAfterMatch;
    logger_->Info("calibration_service_matched",
                  {{"readers", static_cast<double>(status.current_count)},
                   {"runs_in_progress", static_cast<double>(runs_.ActiveRows().size())}});
  }
  if (!matched.ok() || *matched == 0) return;
  const auto now = Clock::now();
  const bool all = now < resend_all_until_;
  for (const RunRow& row : runs_.ActiveRows()) {
    if (!all && row.state != RunState::kPending) continue;
    {
      std::lock_guard<std::mutex> lock(request_mutex_);
      auto it = last_sent_.find(row.run_id);
      if (it != last_sent_.end() && now - it->second < kResendInterval) continue;
    }
    if (Status s = PublishRequest(row); !s.ok()) {
      logger_->Warn("calibration_request_failed", {{"run", NameOf(row)}, {"reason", s.ToString()}});
      continue;
    }
    counters_.Increment("calibration_requests_resent");
    logger_->Debug("calibration_request_resent",
                   {{"run", NameOf(row)}, {"state", RunStateName(row.state)}});
  }
}

void Core::StartActivation(const std::string& tracker_id, const std::string& calibration_id,
                           grpc::ServerUnaryReactor* reactor, v1::Calibration* response,
                           AuditRecordRow audit) {
  Activation a;
  a.audit = std::move(audit);
  a.reactor = reactor;
  if (Status s = CheckCalibrationService(); !s.ok()) {
    FinishActivation(&a, ToGrpc(s));
    return;
  }
  a.request_id = RandomId("activate-");
  a.tracker_id = tracker_id;
  a.calibration_id = calibration_id;
  a.deadline = Clock::now() + milliseconds(options_.activate_timeout_ms);
  a.response = response;
  {
    std::lock_guard<std::mutex> lock(trackers_mutex_);
    auto it = trackers_.find(tracker_id);
    a.version_before = it == trackers_.end() ? 0 : it->second.current_version;
  }
  bus::Owned<ldst_CalibrationRequest> sample;
  sample.kind = ldst_CALIBRATION_REQUEST_ACTIVATE;
  Status s = bus::CopyToFixed(sample.request_id, a.request_id, "request_id");
  if (s.ok()) s = bus::CopyToFixed(sample.tracker_id, tracker_id, "tracker_id");
  if (s.ok()) s = bus::CopyToFixed(sample.calibration_id, calibration_id, "calibration_id");
  if (s.ok()) s = bus::AssignDds(sample.params, "");
  sample.created_ns = msg::NowNs();
  if (s.ok()) {
    std::lock_guard<std::mutex> lock(activations_mutex_);
    activations_.push_back(a);
  }
  if (s.ok()) {
    std::lock_guard<std::mutex> lock(request_mutex_);
    s = request_writer_->Write(sample);
  }
  if (!s.ok()) {
    std::lock_guard<std::mutex> lock(activations_mutex_);
    auto it = std::find_if(activations_.begin(), activations_.end(),
                           [&](const Activation& x) { return x.request_id == a.request_id; });
    if (it != activations_.end()) {
      FinishActivation(&*it, {grpc::StatusCode::UNAVAILABLE,
                              "activate request could not be published: " + s.message()});
      activations_.erase(it);
    }
    return;
  }
  counters_.Increment("activations_requested");
  logger_->Info(
      "activation_requested",
      {{"calibration", CalibrationName(tracker_id, calibration_id)}, {"request_id", a.request_id}});
}

void Core::FinishActivation(Activation* a, const grpc::Status& status) {
  a->audit.status_code = static_cast<std::int32_t>(status.error_code());
  a->audit.status_message = status.error_message();
  WriteAudit(&a->audit);
  a->reactor->Finish(status);
}

void Core::FinishActivations(const std::string& tracker_id, const std::string& calibration_id,
                             std::int64_t version) {
  std::lock_guard<std::mutex> lock(activations_mutex_);
  for (auto it = activations_.begin(); it != activations_.end();) {
    if (it->tracker_id != tracker_id || it->calibration_id != calibration_id ||
        version <= it->version_before) {
      ++it;
      continue;
    }
    Result<std::optional<CalibrationRow>> row =
        store_->GetCalibrationVersion(tracker_id, calibration_id, version);
    if (!row.ok() || !row->has_value()) {
      FinishActivation(
          &*it, {grpc::StatusCode::INTERNAL, "activated calibration not readable from the store"});
    } else {
      *it->response = ToProto(**row, /*active=*/true);
      FinishActivation(&*it, grpc::Status::OK);
    }
    it = activations_.erase(it);
  }
}

void Core::ReplyToActivation(const ldst_CalibrationReply& reply, const std::string& request_id) {
  std::lock_guard<std::mutex> lock(activations_mutex_);
  auto it = std::find_if(activations_.begin(), activations_.end(),
                         [&](const Activation& a) { return a.request_id == request_id; });
  if (it == activations_.end() || reply.kind != ldst_CALIBRATION_REPLY_FINAL) return;
  if (reply.status_code == 0) {
    it->replied_ok = true;  // the republished set completes it (FinishActivations)
    return;
  }
  const std::string message = bus::FromDds(reply.message);
  FinishActivation(&*it, {static_cast<grpc::StatusCode>(GrpcCodeOf(reply.status_code)),
                          "calibration service: " +
                              (message.empty() ? std::string("activate failed") : message)});
  activations_.erase(it);
}

void Core::DrainReplies() {
  for (int i = 0; i < kMaxReplyTakes; ++i) {
    Result<std::vector<bus::Owned<ldst_CalibrationReply>>> samples = reply_reader_->Take(64);
    if (!samples.ok() || samples->empty()) return;
    // The calibration service publishes a run's CalibrationParameters before its final reply
    // (and Cyclone delivers one participant's samples in that order), but they are two readers:
    // parameters that arrived after this loop's DrainCalibrations and before these replies are
    // taken now, so a run is never SUCCEEDED while GetCalibration("current") still lacks its
    // result (seen once in CI: GatewayFlow.CollectRun... read "none seen on the bus" 1 ms
    // before the gateway received the set).
    DrainCalibrations();
    for (const auto& reply : *samples) {
      const std::string request_id = bus::FromFixed(reply.request_id);
      counters_.Increment("calibration_replies_received");
      if (request_id.rfind("activate-", 0) == 0) {
        ReplyToActivation(reply, request_id);
        continue;
      }
      UpdateRun(request_id, [&](RunRow* r) { return ApplyReply(reply, r); });
    }
    if (samples->size() < 64) return;
  }
}

bool Core::ApplyReply(const ldst_CalibrationReply& reply, RunRow* r) {
  if (IsTerminal(r->state)) return false;
  const RunRow before = *r;
  const std::int32_t code = reply.status_code;
  if (reply.kind == ldst_CALIBRATION_REPLY_PROGRESS) {
    const ldst_CalibrationProgress& p = reply.progress;
    r->sightings_collected = p.sightings_collected;
    if (p.sightings_needed > 0) r->sightings_needed = p.sightings_needed;
    const bool estimating =
        p.phase == ldst_CALIBRATION_PHASE_ESTIMATING ||
        (r->sightings_needed > 0 && r->sightings_collected >= r->sightings_needed);
    r->state = estimating ? RunState::kRunning : RunState::kCollecting;
  } else if (code == 0) {
    const std::string result = bus::FromDds(reply.result);
    r->state = RunState::kSucceeded;
    r->calibration_id = bus::FromFixed(reply.calibration_id);
    r->result_json = r->trackers.empty() ? result : NetworkResultJson(reply);
    r->error_code = 0;
    r->error_message.clear();
    if (Result<io::JsonValue> json = io::ParseJson(result); json.ok()) {
      const v1::ObservabilityReport report = ObservabilityFromJson(*json);
      if (report.sightings_used() > 0 && r->collect_count == 0)
        r->sightings_collected = report.sightings_used();
    }
    // A collect run succeeds only once it has all its sightings; the last progress reply may
    // have been superseded before it arrived.
    if (r->collect_count > 0)
      r->sightings_collected = std::max(r->sightings_collected, r->sightings_needed);
  } else {
    const std::string message = bus::FromDds(reply.message);
    r->state = RunState::kFailed;
    r->error_code = GrpcCodeOf(code);
    r->error_message =
        message.empty() ? fmt::format("calibration failed (status {})", code) : message;
    r->result_json = r->trackers.empty() ? bus::FromDds(reply.result) : "";
  }
  const bool change = r->state != before.state ||
                      r->sightings_collected != before.sightings_collected ||
                      r->sightings_needed != before.sightings_needed;
  if (change) r->update_ns = msg::NowNs();
  return change;
}

void Core::UpdateRun(const std::string& run_id, const RunRegistry::Update& update) {
  std::optional<RunRow> next = runs_.Prepare(run_id, update);
  if (!next) return;
  const RunRow& row = *next;
  const bool terminal = IsTerminal(row.state);
  // Written before anyone sees it: a state a client was shown survives a restart (progress
  // counts in between may be up to run_persist_interval_ms old).
  if (runs_.ShouldPersist(run_id, row.state, milliseconds(options_.run_persist_interval_ms))) {
    if (Status s = store_->UpdateRun(row); !s.ok())
      logger_->Error("calibration_run_store_failed",
                     {{"run", NameOf(row)}, {"reason", s.ToString()}});
  }
  runs_.Commit(row);
  if (terminal) {
    runs_.Retire(row.run_id);
    {
      std::lock_guard<std::mutex> lock(request_mutex_);
      last_sent_.erase(row.run_id);
    }
    counters_.Increment(row.state == RunState::kSucceeded ? "calibration_runs_succeeded"
                                                          : "calibration_runs_failed");
    logger_->Info("calibration_run_finished", {{"run", NameOf(row)},
                                               {"state", RunStateName(row.state)},
                                               {"calibration_id", row.calibration_id},
                                               {"error_code", row.error_code},
                                               {"error_message", row.error_message}});
  }
}

void Core::FailUntakenRuns() {
  const std::int64_t now_ns = msg::NowNs();
  for (const RunRow& row : runs_.ActiveRows()) {
    const std::int64_t budget_ms = TakeBudgetMs(row, options_);
    if (row.state != RunState::kPending || now_ns < row.create_ns + budget_ms * 1000000) continue;
    Result<std::uint32_t> matched = request_writer_->MatchedReaders();
    const std::string why =
        matched.ok() && *matched > 0
            ? fmt::format("{} calibration service(s) matched but none took the run", *matched)
            : fmt::format(
                  "no calibration service was reading ldst/CalibrationRequest on DDS "
                  "domain {}",
                  options_.domain);
    UpdateRun(row.run_id, [&](RunRow* r) {
      if (r->state != RunState::kPending) return false;
      r->state = RunState::kFailed;
      r->error_code = grpc::StatusCode::UNAVAILABLE;
      r->error_message = fmt::format(
          "no calibration service took the run within its timeout of "
          "{} ms ({})",
          budget_ms, why);
      r->update_ns = msg::NowNs();
      return true;
    });
  }
}

void Core::CheckDeadlines() {
  FailUntakenRuns();
  const auto now = Clock::now();
  for (const std::string& run_id : runs_.Expired(now)) {
    UpdateRun(run_id, [&](RunRow* r) {
      if (IsTerminal(r->state)) return false;
      r->error_message = "no final reply from the calibration service in time (state was " +
                         std::string(RunStateName(r->state)) + ")";
      r->state = RunState::kFailed;
      r->error_code = grpc::StatusCode::DEADLINE_EXCEEDED;
      r->update_ns = msg::NowNs();
      return true;
    });
  }
  std::lock_guard<std::mutex> lock(activations_mutex_);
  for (auto it = activations_.begin(); it != activations_.end();) {
    if (now < it->deadline) {
      ++it;
      continue;
    }
    FinishActivation(&*it,
                     {grpc::StatusCode::DEADLINE_EXCEEDED,
                      fmt::format("the calibration service did not republish {} within {} ms{}",
                                  CalibrationName(it->tracker_id, it->calibration_id),
                                  options_.activate_timeout_ms,
                                  it->replied_ok ? " (it replied OK)" : " (no reply)")});
    it = activations_.erase(it);
  }
}

}  // namespace ldst::gateway
