// TrackerApiService: single-tracker calibration runs (trackers/{t}/calibrationRuns/{run}).
#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/convert.hpp"
#include "gateway/run_request.hpp"
#include "gateway/service.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

ServerUnaryReactor* TrackerApiService::CreateCalibrationRun(
    CallbackServerContext* context, const v1::CreateCalibrationRunRequest* request,
    v1::CalibrationRun* response) {
  return parts_.gate->Unary(
      context, "CreateCalibrationRun", request->parent(), [&](UnaryCall& call) -> Reply {
        Result<std::string> tracker = ParseTrackerName("parent", request->parent());
        if (!tracker.ok()) return tracker.status();
        if (!request->has_calibration_run()) return Invalid("calibration_run: required");
        const v1::CalibrationRun& run = request->calibration_run();
        const std::int64_t now = msg::NowNs();
        RunRow row;
        row.run_id = RandomId("run-");
        row.kind = RunKind::kTracker;
        row.tracker_id = *tracker;
        row.state = RunState::kPending;
        row.create_ns = row.update_ns = now;
        if (grpc::Status s = ReadRunModel("calibration_run", run.model(), run.params(), &row);
            !s.ok())
          return s;
        if (grpc::Status s = ReadRunSightings(
                "calibration_run", run.has_window() ? &run.window() : nullptr,
                run.has_collect() ? &run.collect() : nullptr, /*min_count=*/2, now, &row);
            !s.ok())
          return s;
        call.set_resource(RunName(row.tracker_id, row.run_id));
        if (grpc::Status s = parts_.runs->Start(&row); !s.ok()) return s;
        *response = ToProto(row);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::GetCalibrationRun(
    CallbackServerContext* context, const v1::GetCalibrationRunRequest* request,
    v1::CalibrationRun* response) {
  return parts_.gate->Unary(
      context, "GetCalibrationRun", request->name(), [&](UnaryCall&) -> Reply {
        Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrationRuns");
        if (!name.ok()) return name.status();
        Result<std::optional<RunRow>> row = parts_.runs->Find(name->child, RunKind::kTracker);
        if (!row.ok()) return row.status();
        if (!*row || (*row)->tracker_id != name->tracker)
          return Missing(request->name() + " does not exist");
        *response = ToProto(**row);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::ListCalibrationRuns(
    CallbackServerContext* context, const v1::ListCalibrationRunsRequest* request,
    v1::ListCalibrationRunsResponse* response) {
  return parts_.gate->Unary(
      context, "ListCalibrationRuns", request->parent(), [&](UnaryCall&) -> Reply {
        Result<std::string> tracker =
            ParseTrackerName("parent", request->parent(), /*allow_all=*/true);
        if (!tracker.ok()) return tracker.status();
        Result<Page<RunRow>> page = Paginate<RunRow>(
            {request->page_size(), request->page_token(), "calibrationRuns", *tracker, 1},
            [&](const std::vector<std::string>& keys, int limit) -> Result<std::vector<RunRow>> {
              Result<std::int64_t> before = KeyInt(keys, 0);
              if (!before.ok()) return before.status();
              return parts_.store->ListRuns(*tracker, *before, limit);
            },
            [](const RunRow& r) { return std::vector<std::string>{std::to_string(r.seq)}; });
        if (!page.ok()) return page.status();
        parts_.runs->Refresh(&page->rows);
        for (const RunRow& row : page->rows) *response->add_calibration_runs() = ToProto(row);
        response->set_next_page_token(page->next_page_token);
        return grpc::Status::OK;
      });
}

grpc::ServerWriteReactor<v1::CalibrationRun>* TrackerApiService::WatchCalibrationRun(
    CallbackServerContext* context, const v1::WatchCalibrationRunRequest* request) {
  const AccessDecision decision = parts_.gate->Authorize(context, "WatchCalibrationRun");
  if (!decision.status.ok()) return new FailedStream<v1::CalibrationRun>(ToGrpc(decision.status));
  Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrationRuns");
  if (!name.ok()) return new FailedStream<v1::CalibrationRun>(ToGrpc(name.status()));
  RunRegistry& registry = parts_.runs->registry();
  if (std::optional<RunRow> active = registry.Get(name->child);
      active && active->tracker_id != name->tracker)
    return new FailedStream<v1::CalibrationRun>(Missing(request->name() + " does not exist"));
  auto* watch = new RunWatch(&registry, name->child);
  if (registry.Watch(watch)) return watch;
  // Not in progress: the stored state is final; write it and end.
  Result<std::optional<RunRow>> stored = parts_.store->GetRun(name->child);
  if (!stored.ok()) {
    watch->Close(ToGrpc(stored.status()));
  } else if (!stored->has_value() || (*stored)->tracker_id != name->tracker) {
    watch->Close(Missing(request->name() + " does not exist"));
  } else if (!IsTerminal((*stored)->state)) {
    watch->Close({grpc::StatusCode::UNAVAILABLE, "the gateway is shutting down"});
  } else {
    watch->Push(ToProto(**stored));
  }
  return watch;
}

}  // namespace ldst::gateway
