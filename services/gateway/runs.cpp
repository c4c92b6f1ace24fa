// RunCoordinator (run_coordinator.hpp): calibration runs on the DDS request/reply topics.
#include <algorithm>

#include <fmt/format.h>

#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/run_coordinator.hpp"
#include "gateway/run_reply.hpp"
#include "io/json.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr milliseconds kResendInterval{1000};
constexpr milliseconds kResendAfterMatch{3000};

std::string RequestParamsJson(const RunRow& row) {
  io::JsonValue json = io::JsonValue::Object{};
  if (!row.params.empty()) {
    io::JsonValue list = io::JsonValue::Array{};
    for (const std::string& p : row.params) list.Push(p);
    json.Set("params", std::move(list));
  }
  return io::WriteJson(json, 0);
}

/// How long a run may stay PENDING (untaken): its collect timeout, or the window-run timeout.
std::int64_t TakeBudgetMs(const RunRow& row, const GatewayOptions& options) {
  return row.window_end_ns > 0 ? options.window_run_timeout_ms
                               : static_cast<std::int64_t>(row.timeout_ms);
}

}  // namespace

Status RunCoordinator::Resume() {
  Result<std::vector<RunRow>> active = store_->ActiveRuns();
  if (!active.ok()) return active.status();
  for (const RunRow& row : *active) {
    registry_.Activate(row, DeadlineOf(row));
    logger_->Info("calibration_run_resumed",
                  {{"run", NameOf(row)}, {"state", RunStateName(row.state)}});
  }
  return Status::Ok();
}

Result<std::optional<RunRow>> RunCoordinator::Find(const std::string& run_id, RunKind kind) const {
  std::optional<RunRow> row = registry_.Get(run_id);
  if (!row) {
    Result<std::optional<RunRow>> stored = store_->GetRun(run_id, kind);
    if (!stored.ok()) return stored.status();
    row = *stored;
  }
  if (row && KindOf(*row) != kind) return std::optional<RunRow>();
  return row;
}

void RunCoordinator::Refresh(std::vector<RunRow>* rows) const {
  for (RunRow& row : *rows) {
    if (std::optional<RunRow> live = registry_.Get(row.run_id)) row = std::move(*live);
  }
}

Status RunCoordinator::PublishRequest(const RunRow& row) {
  bus::Owned<ldst_CalibrationRequest> sample;
  if (Status s = bus::CopyToFixed(sample.request_id, row.run_id, "request_id"); !s.ok()) return s;
  if (Status s = bus::CopyToFixed(sample.tracker_id, row.tracker_id, "tracker_id"); !s.ok())
    return s;
  const bool network = KindOf(row) == RunKind::kNetwork;
  if (network) {  // released by the Owned sample (dds_sample_free)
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
  sample.model = msg::ModelToIdl(row.model);
  if (Status s = bus::AssignDds(sample.params, RequestParamsJson(row)); !s.ok()) return s;
  sample.kind = network ? ldst_CALIBRATION_REQUEST_NETWORK : ldst_CALIBRATION_REQUEST_RUN;
  sample.window_start_ns = row.window_start_ns;
  sample.window_end_ns = row.window_end_ns;
  sample.collect_count = row.collect_count;
  sample.timeout_ms = row.timeout_ms;
  sample.created_ns = row.create_ns;
  {
    std::lock_guard<std::mutex> lock(sent_mutex_);
    last_sent_[row.run_id] = Clock::now();
  }
  return requests_->Write(sample);
}

std::chrono::steady_clock::time_point RunCoordinator::DeadlineOf(const RunRow& row) const {
  const std::int64_t elapsed_ms =
      std::max<std::int64_t>(0, (msg::NowNs() - row.create_ns) / 1000000);
  const std::int64_t budget_ms = row.window_end_ns > 0 ? options_->window_run_timeout_ms
                                                       : static_cast<std::int64_t>(row.timeout_ms) +
                                                             options_->run_reply_grace_ms;
  return Clock::now() + milliseconds(std::max<std::int64_t>(0, budget_ms - elapsed_ms));
}

grpc::Status RunCoordinator::Start(RunRow* row) {
  if (Status s = registry_.Reserve(RunTrackers(*row), row->run_id); !s.ok()) return ToGrpc(s);
  if (Status s = store_->InsertRun(row); !s.ok()) {
    registry_.Release(RunTrackers(*row), row->run_id);
    return StoreWriteFailed(
        *store_, counters_, logger_,
        KindOf(*row) == RunKind::kTracker ? "CreateCalibrationRun" : "CreateNetworkCalibrationRun",
        s);
  }
  registry_.Activate(*row, DeadlineOf(*row));
  counters_->Increment("calibration_runs_created");
  const bool matched = requests_->CheckService().ok();
  logger_->Info("calibration_run_created", {{"run", NameOf(*row)},
                                            {"model", std::string(AttitudeModelName(row->model))},
                                            {"mode", row->window_end_ns > 0 ? "window" : "collect"},
                                            {"calibration_service_matched", matched}});
  // Without a matched service the request waits for one (Resend); a failed write is retried
  // there too, until the run's timeout.
  if (matched) {
    if (Status s = PublishRequest(*row); !s.ok()) {
      logger_->Warn("calibration_request_failed",
                    {{"run", NameOf(*row)}, {"reason", s.ToString()}});
    }
  }
  return grpc::Status::OK;
}

void RunCoordinator::Resend() {
  if (std::uint32_t readers = 0; requests_->NewMatch(&readers)) {
    resend_all_until_ = Clock::now() + kResendAfterMatch;
    logger_->Info("calibration_service_matched",
                  {{"readers", static_cast<double>(readers)},
                   {"runs_in_progress", static_cast<double>(registry_.ActiveRows().size())}});
  }
  Result<std::uint32_t> matched = requests_->MatchedReaders();
  if (!matched.ok() || *matched == 0) return;
  const auto now = Clock::now();
  const bool all = now < resend_all_until_;
  for (const RunRow& row : registry_.ActiveRows()) {
    if (!all && row.state != RunState::kPending) continue;
    {
      std::lock_guard<std::mutex> lock(sent_mutex_);
      auto it = last_sent_.find(row.run_id);
      if (it != last_sent_.end() && now - it->second < kResendInterval) continue;
    }
    if (Status s = PublishRequest(row); !s.ok()) {
      logger_->Warn("calibration_request_failed", {{"run", NameOf(row)}, {"reason", s.ToString()}});
      continue;
    }
    counters_->Increment("calibration_requests_resent");
    logger_->Debug("calibration_request_resent",
                   {{"run", NameOf(row)}, {"state", RunStateName(row.state)}});
  }
}

void RunCoordinator::OnReply(const ldst_CalibrationReply& reply) {
  Update(bus::FromFixed(reply.request_id), [&](RunRow* r) { return ApplyReply(reply, r); });
}

void RunCoordinator::Update(const std::string& run_id, const RunRegistry::Update& update) {
  std::optional<RunRow> next = registry_.Prepare(run_id, update);
  if (!next) return;
  const RunRow& row = *next;
  const bool terminal = IsTerminal(row.state);
  // Written before anyone sees it: a state a client was shown survives a restart (progress
  // counts in between may be up to run_persist_interval_ms old).
  if (registry_.ShouldPersist(run_id, row.state, milliseconds(options_->run_persist_interval_ms))) {
    if (Status s = store_->UpdateRun(row); !s.ok())
      logger_->Error("calibration_run_store_failed",
                     {{"run", NameOf(row)}, {"reason", s.ToString()}});
  }
  registry_.Commit(row);
  if (terminal) {
    registry_.Retire(row.run_id);
    {
      std::lock_guard<std::mutex> lock(sent_mutex_);
      last_sent_.erase(row.run_id);
    }
    counters_->Increment(row.state == RunState::kSucceeded ? "calibration_runs_succeeded"
                                                           : "calibration_runs_failed");
    logger_->Info("calibration_run_finished", {{"run", NameOf(row)},
                                               {"state", RunStateName(row.state)},
                                               {"calibration_id", row.calibration_id},
                                               {"error_code", row.error_code},
                                               {"error_message", row.error_message}});
  }
}

void RunCoordinator::FailUntaken() {
  const std::int64_t now_ns = msg::NowNs();
  for (const RunRow& row : registry_.ActiveRows()) {
    const std::int64_t budget_ms = TakeBudgetMs(row, *options_);
    if (row.state != RunState::kPending || now_ns < row.create_ns + budget_ms * 1000000) continue;
    Result<std::uint32_t> matched = requests_->MatchedReaders();
    const std::string why =
        matched.ok() && *matched > 0
            ? fmt::format("{} calibration service(s) matched but none took the run", *matched)
            : fmt::format(
                  "no calibration service was reading ldst/CalibrationRequest on DDS "
                  "domain {}",
                  requests_->domain());
    Update(row.run_id, [&](RunRow* r) {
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

void RunCoordinator::CheckDeadlines() {
  FailUntaken();
  for (const std::string& run_id : registry_.Expired(Clock::now())) {
    Update(run_id, [&](RunRow* r) {
      if (IsTerminal(r->state)) return false;
      r->error_message = "no final reply from the calibration service in time (state was " +
                         std::string(RunStateName(r->state)) + ")";
      r->state = RunState::kFailed;
      r->error_code = grpc::StatusCode::DEADLINE_EXCEEDED;
      r->update_ns = msg::NowNs();
      return true;
    });
  }
}

}  // namespace ldst::gateway
