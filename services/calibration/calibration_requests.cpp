// CalibrationService, part 2: calibration requests (runs and activations) from the gateway, their
// collection, the estimator worker and the replies. Part 1, calibration_service.cpp, holds
// construction, the DDS loop, sightings, the catalog and the continuous estimator.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>
#include <utility>

#include <fmt/format.h>

#include "base/status_macros.hpp"
#include "bus/bus.hpp"
#include "calibration_service.hpp"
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

constexpr std::size_t kRecentRequests = 1024;

}  // namespace

using detail::Code;
using detail::NewCalibration;

Status CalibrationService::DrainRequests() {
  for (;;) {
    Result<std::vector<bus::Owned<ldst_CalibrationRequest>>> taken = bus_->requests.Take(16);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    // Sightings (and reference points) delivered before these requests were taken are stored
    // first: a window run requested after its sightings were acknowledged includes them.
    if (Status s = DrainObservations(); !s.ok()) return s;
    for (const auto& request : *taken) HandleRequest(request);
  }
}

void CalibrationService::HandleRequest(const ldst_CalibrationRequest& request) {
  counters_.Increment("requests");
  const std::string request_id = bus::FromFixed(request.request_id);
  if (request_id.empty()) {
    counters_.Increment("runs_failed");
    logger_->Warn(
        "request_rejected",
        {{"field", "request_id"}, {"reason", "request_id: must not be empty (no reply possible)"}});
    return;
  }
  if (auto seen = recent_requests_.find(request_id); seen != recent_requests_.end()) {
    AnswerRepeated(request_id, seen->second);
    return;
  }
  recent_requests_.emplace(request_id, std::nullopt);
  recent_order_.push_back(request_id);
  if (recent_order_.size() > kRecentRequests) {
    recent_requests_.erase(recent_order_.front());
    recent_order_.pop_front();
  }

  Result<RunSpec> spec = ParseRequest(request, config_.default_timeout_ms);
  if (!spec.ok()) {
    counters_.Increment("runs_failed");
    ReplyError(request_id, spec.status());
    return;
  }
  if (!spec->network_trackers.empty()) {
    StartNetworkRun(std::move(spec).value());
    return;
  }
  if (const std::string holder = RunHolding(spec->tracker_id);
      !holder.empty() && runs_.find(spec->tracker_id) == runs_.end() && !spec->activate) {
    counters_.Increment("runs_failed");
    ReplyError(request_id, Status(StatusCode::kAborted,
                                  "a network calibration run for tracker \"" + spec->tracker_id +
                                      "\" is in progress (request " + holder + ")"));
    return;
  }
  if (auto it = runs_.find(spec->tracker_id); it != runs_.end()) {
    counters_.Increment("runs_failed");
    const ActiveRun& run = *it->second;
    ReplyError(request_id,
               Status(StatusCode::kAborted,
                      "a calibration run for tracker \"" + spec->tracker_id +
                          "\" is in progress (request " + run.spec.request_id + ", " +
                          (run.computing ? std::string("estimating")
                                         : "collecting " + std::to_string(run.collected.size()) +
                                               "/" + std::to_string(run.spec.collect_count)) +
                          ")"));
    return;
  }
  logger_->Info("request", {{"request_id", request_id},
                            {"tracker_id", spec->tracker_id},
                            {"model", std::string(AttitudeModelName(spec->model))},
                            {"estimator", std::string(EstimatorName(spec->estimator))},
                            {"window", spec->window},
                            {"collect_count", spec->collect_count}});
  if (spec->activate) {
    Activate(*spec);
    return;
  }
  auto run = std::make_unique<ActiveRun>();
  run->spec = std::move(spec).value();
  run->started = Clock::now();
  run->last_progress = run->started;
  ActiveRun& active = *runs_.emplace(run->spec.tracker_id, std::move(run)).first->second;
  if (active.spec.window) {
    Result<std::vector<StoredSighting>> stored =
        store_.Sightings(active.spec.tracker_id, active.spec.window_start_ns,
                         active.spec.window_end_ns, config_.max_window_sightings);
    if (!stored.ok()) {
      NoteStoreError(stored.status());
      counters_.Increment("runs_failed");
      const std::string tracker = active.spec.tracker_id;
      ReplyError(active.spec.request_id, stored.status());
      runs_.erase(tracker);
      return;
    }
    std::vector<Observation> sightings;
    sightings.reserve(stored->size());
    for (StoredSighting& s : *stored) sightings.push_back(std::move(s.observation));
    StartWorker(active, std::move(sightings));
    return;
  }
  active.deadline = active.started + std::chrono::milliseconds(active.spec.timeout_ms);
  ReplyProgress(active);
}

void CalibrationService::AnswerRepeated(const std::string& request_id,
                                        const std::optional<FinalReply>& final_reply) {
  counters_.Increment("requests_repeated");
  if (final_reply) {
    logger_->Info("request_repeated", {{"request_id", request_id}, {"answer", "final reply"}});
    SendReply(request_id, *final_reply, nullptr);
    return;
  }
  for (const auto& [tracker, run] : runs_) {
    if (run->spec.request_id != request_id) continue;
    logger_->Info("request_repeated", {{"request_id", request_id}, {"answer", "progress"}});
    ReplyProgress(*run);
    return;
  }
  if (auto it = network_runs_.find(request_id); it != network_runs_.end()) {
    logger_->Info("request_repeated", {{"request_id", request_id}, {"answer", "progress"}});
    ReplyNetworkProgress(*it->second);
    return;
  }
  logger_->Warn("request_repeated", {{"request_id", request_id}, {"answer", "none"}});
}

void CalibrationService::ReplyProgress(const ActiveRun& run) {
  ldst_CalibrationProgress progress{};
  progress.phase =
      run.computing ? ldst_CALIBRATION_PHASE_ESTIMATING : ldst_CALIBRATION_PHASE_COLLECTING;
  progress.sightings_collected =
      static_cast<std::uint32_t>(run.computing ? run.estimating_sightings : run.collected.size());
  progress.sightings_needed = run.spec.window ? 0 : run.spec.collect_count;
  const std::string message =
      run.computing ? fmt::format("estimating over {} sightings", progress.sightings_collected)
                    : fmt::format("collecting {}/{}", progress.sightings_collected,
                                  progress.sightings_needed);
  SendReply(run.spec.request_id, FinalReply{0, message, "", "", {}, {}}, &progress);
}

void CalibrationService::StartWorker(ActiveRun& run, std::vector<Observation> sightings) {
  run.computing = true;
  run.estimating_sightings = sightings.size();
  ReplyProgress(run);
  const int min_sightings = static_cast<int>(config_.min_sightings);
  run.worker = std::thread([this, spec = run.spec, sightings = std::move(sightings),
                            references = Catalog(), min_sightings]() {
    auto finished = std::make_unique<Finished>();
    finished->tracker_id = spec.tracker_id;
    finished->outcome = Estimate(spec, sightings, references, min_sightings);
    {
      std::lock_guard<std::mutex> lock(finished_mutex_);
      finished_.push_back(std::move(finished));
    }
    (void)bus_->worker_done.Trigger();
  });
}

void CalibrationService::CheckCollecting(bool stopping) {
  const auto now = Clock::now();
  for (auto it = runs_.begin(); it != runs_.end();) {
    ActiveRun& run = *it->second;
    if (run.computing || run.spec.window) {
      ++it;
      continue;
    }
    const std::size_t k = run.collected.size();
    const std::uint32_t needed = run.spec.collect_count;
    if (k >= needed && !stopping) {
      StartWorker(run, std::move(run.collected));
      ++it;
      continue;
    }
    if (stopping || now >= run.deadline) {
      counters_.Increment("runs_failed");
      const Status why =
          stopping ? Status(StatusCode::kUnavailable,
                            "the calibration service is stopping (" + std::to_string(k) + " of " +
                                std::to_string(needed) + " sightings collected)")
                   : FailedPrecondition("timed out after " + std::to_string(run.spec.timeout_ms) +
                                        " ms with " + std::to_string(k) + " of " +
                                        std::to_string(needed) + " sightings");
      ReplyError(run.spec.request_id, why);
      it = runs_.erase(it);
      continue;
    }
    if (k != run.reported &&
        now - run.last_progress >= std::chrono::milliseconds(config_.progress_interval_ms)) {
      run.reported = k;
      run.last_progress = now;
      ReplyProgress(run);
    }
    ++it;
  }
}

void CalibrationService::FinishRuns() {
  (void)bus_->worker_done.Reset();
  std::vector<std::unique_ptr<Finished>> done;
  {
    std::lock_guard<std::mutex> lock(finished_mutex_);
    done.swap(finished_);
  }
  for (std::unique_ptr<Finished>& f : done) {
    auto it = runs_.find(f->tracker_id);
    if (it == runs_.end()) continue;
    std::unique_ptr<ActiveRun> run = std::move(it->second);
    runs_.erase(it);
    if (run->worker.joinable()) run->worker.join();
    const RunSpec& spec = run->spec;
    const double took_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - run->started).count();
    if (!f->outcome.ok()) {
      counters_.Increment("runs_failed");
      logger_->Warn("run_failed", {{"request_id", spec.request_id},
                                   {"tracker_id", spec.tracker_id},
                                   {"status", StatusCodeName(f->outcome.status().code())},
                                   {"reason", f->outcome.status().message()},
                                   {"took_ms", took_ms}});
      ReplyError(spec.request_id, f->outcome.status());
      continue;
    }
    RunOutcome& outcome = *f->outcome;
    Result<std::int64_t> version =
        MakeCurrent(NewCalibration(outcome.calibration, outcome.summary, outcome.report,
                                   outcome.summary.sightings_used, "request", spec.request_id),
                    outcome.report);
    if (!version.ok()) {
      counters_.Increment("runs_failed");
      ReplyError(spec.request_id, version.status());
      continue;
    }
    outcome.report.Set("version", *version);
    counters_.Increment("runs_ok");
    logger_->Info("run_done",
                  {{"request_id", spec.request_id},
                   {"tracker_id", spec.tracker_id},
                   {"calibration_id", outcome.calibration.calibration_id},
                   {"version", *version},
                   {"estimator", outcome.summary.estimator},
                   {"sightings_used", outcome.summary.sightings_used},
                   {"sightings_skipped", static_cast<double>(outcome.sightings_skipped)},
                   {"took_ms", took_ms}});
    ReplyFinal(spec.request_id, FinalReply{Code(StatusCode::kOk),
                                           "",
                                           outcome.calibration.calibration_id,
                                           io::WriteJson(outcome.report, 0),
                                           {},
                                           {}});
  }
}

void CalibrationService::Activate(const RunSpec& spec) {
  Result<std::optional<StoredCalibration>> found =
      store_.FindCalibration(spec.tracker_id, spec.calibration_id);
  if (!found.ok()) {
    NoteStoreError(found.status());
    counters_.Increment("runs_failed");
    ReplyError(spec.request_id, found.status());
    return;
  }
  if (!found->has_value()) {
    counters_.Increment("runs_failed");
    ReplyError(spec.request_id, NotFound("params.calibration_id: tracker \"" + spec.tracker_id +
                                         "\" has no calibration \"" + spec.calibration_id + "\""));
    return;
  }
  StoredCalibration stored = std::move(**found);
  stored.source = "activate";
  stored.request_id = spec.request_id;
  Result<io::JsonValue> report = io::ParseJson(stored.report_json);
  io::JsonValue result =
      report.ok() ? std::move(report).value() : io::JsonValue(io::JsonValue::Object{});
  const std::string id = stored.published.calibration.calibration_id;
  Result<std::int64_t> version = MakeCurrent(std::move(stored), result);
  if (!version.ok()) {
    counters_.Increment("runs_failed");
    ReplyError(spec.request_id, version.status());
    return;
  }
  result.Set("version", *version);
  counters_.Increment("runs_ok");
  logger_->Info("activated", {{"request_id", spec.request_id},
                              {"tracker_id", spec.tracker_id},
                              {"calibration_id", id},
                              {"version", *version}});
  ReplyFinal(spec.request_id,
             FinalReply{Code(StatusCode::kOk), "", id, io::WriteJson(result, 0), {}, {}});
}

Result<std::int64_t> CalibrationService::MakeCurrent(StoredCalibration calibration,
                                                     io::JsonValue report) {
  std::vector<StoredCalibration> one;
  one.push_back(std::move(calibration));
  Result<std::vector<std::int64_t>> versions = MakeCurrentTogether(std::move(one), {report});
  if (!versions.ok()) return versions.status();
  return versions->front();
}

void CalibrationService::ReplyFinal(const std::string& request_id, FinalReply reply) {
  if (auto it = recent_requests_.find(request_id); it != recent_requests_.end())
    it->second = reply;  // a repeated request gets it again
  SendReply(request_id, reply, nullptr);
}

void CalibrationService::SendReply(const std::string& request_id, const FinalReply& r,
                                   const ldst_CalibrationProgress* progress) {
  bus::Owned<ldst_CalibrationReply> reply;
  Status s = bus::CopyToFixed(reply.request_id, request_id, "request_id");
  if (s.ok()) s = bus::CopyToFixed(reply.calibration_id, r.calibration_id, "calibration_id");
  if (s.ok()) s = bus::AssignDds(reply.message, r.message);
  if (s.ok()) s = bus::AssignDds(reply.result, r.result);
  if (s.ok())
    s = bus::AssignSequence(reply.calibrations,
                            std::span<const ldst_NetworkCalibrationResult>(r.calibrations));
  if (s.ok())
    s = bus::AssignSequence(reply.targets, std::span<const ldst_NetworkTargetResult>(r.targets));
  reply.status_code = r.status_code;
  reply.kind = progress != nullptr ? ldst_CALIBRATION_REPLY_PROGRESS : ldst_CALIBRATION_REPLY_FINAL;
  if (progress != nullptr) reply.progress = *progress;
  reply.stamp_ns = msg::NowNs();
  if (s.ok()) s = bus_->replies.Write(reply);
  if (!s.ok())
    logger_->Error("reply_failed", {{"request_id", request_id}, {"reason", s.ToString()}});
}

void CalibrationService::ReplyError(const std::string& request_id, const Status& status) {
  logger_->Warn("request_failed", {{"request_id", request_id},
                                   {"status", StatusCodeName(status.code())},
                                   {"reason", status.message()}});
  ReplyFinal(request_id, FinalReply{Code(status.code()), status.message(), "", "", {}, {}});
}

}  // namespace ldst::calibration
