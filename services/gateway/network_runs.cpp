// TrackerApiService: network calibration runs (networkCalibrationRuns/{run}, issue 13). The run
// travels as CalibrationRequest kind NETWORK and is tracked, resent and timed out with the
// single-tracker runs (runs.cpp); it holds every listed tracker while in progress.
#include <set>

#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "gateway/core.hpp"
#include "gateway/grpc_access.hpp"
#include "gateway/run_request.hpp"
#include "gateway/service.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

constexpr std::size_t kMaxNetworkTrackers = 64;

grpc::Status Invalid(const std::string& message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, message};
}

// trackers/{tracker} names into ids: at least one, distinct, at most kMaxNetworkTrackers.
grpc::Status ReadTrackers(const v1::NetworkCalibrationRun& run, RunRow* row) {
  if (run.trackers_size() == 0)
    return Invalid("network_calibration_run.trackers: at least one tracker is needed");
  if (static_cast<std::size_t>(run.trackers_size()) > kMaxNetworkTrackers)
    return Invalid("network_calibration_run.trackers: at most " +
                   std::to_string(kMaxNetworkTrackers));
  std::set<std::string> seen;
  for (const std::string& name : run.trackers()) {
    Result<std::string> tracker = ParseTrackerName("network_calibration_run.trackers", name);
    if (!tracker.ok()) return ToGrpc(tracker.status());
    if (!seen.insert(*tracker).second)
      return Invalid("network_calibration_run.trackers: " + name + " is listed twice");
    row->trackers.push_back(*tracker);
  }
  return grpc::Status::OK;
}

}  // namespace

ServerUnaryReactor* TrackerApiService::CreateNetworkCalibrationRun(
    CallbackServerContext* context, const v1::CreateNetworkCalibrationRunRequest* request,
    v1::NetworkCalibrationRun* response) {
  AuditedCall call(core_, context, "CreateNetworkCalibrationRun", "networkCalibrationRuns");
  if (!call.allowed()) return call.Done(call.decision().status);
  if (context->IsCancelled() || context->deadline() <= std::chrono::system_clock::now())
    return call.Done(
        grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                     "the deadline passed before the request was handled: nothing was changed"));
  if (!request->has_network_calibration_run())
    return call.Done(Invalid("network_calibration_run: required"));
  const v1::NetworkCalibrationRun& run = request->network_calibration_run();
  const std::int64_t now = msg::NowNs();
  RunRow row;
  row.run_id = RandomId("netrun-");
  row.state = RunState::kPending;
  row.create_ns = row.update_ns = now;
  if (grpc::Status s = ReadTrackers(run, &row); !s.ok()) return call.Done(s);
  if (grpc::Status s = ReadRunModel("network_calibration_run", run.model(), run.params(), &row);
      !s.ok())
    return call.Done(s);
  if (grpc::Status s = ReadRunSightings(
          "network_calibration_run", run.has_window() ? &run.window() : nullptr,
          run.has_collect() ? &run.collect() : nullptr, /*min_count=*/1, now, &row);
      !s.ok())
    return call.Done(s);
  call.set_resource(NetworkRunName(row.run_id));
  if (grpc::Status s = core_->StartRun(&row); !s.ok()) return call.Done(s);
  *response = ToNetworkProto(row);
  return call.Done(grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::GetNetworkCalibrationRun(
    CallbackServerContext* context, const v1::GetNetworkCalibrationRunRequest* request,
    v1::NetworkCalibrationRun* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "GetNetworkCalibrationRun"))
    return FinishUnary(context, *denied);
  Result<std::string> id = ParseNetworkRunName("name", request->name());
  if (!id.ok()) return FinishUnary(context, ToGrpc(id.status()));
  std::optional<RunRow> row = core_->runs().Get(*id);
  if (!row) {
    Result<std::optional<RunRow>> stored = core_->store().GetRun(*id, /*network=*/true);
    if (!stored.ok()) return FinishUnary(context, ToGrpc(stored.status()));
    row = *stored;
  }
  if (!row || row->trackers.empty())
    return FinishUnary(context, {grpc::StatusCode::NOT_FOUND, request->name() + " does not exist"});
  *response = ToNetworkProto(*row);
  return FinishUnary(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::ListNetworkCalibrationRuns(
    CallbackServerContext* context, const v1::ListNetworkCalibrationRunsRequest* request,
    v1::ListNetworkCalibrationRunsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListNetworkCalibrationRuns"))
    return FinishUnary(context, *denied);
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return FinishUnary(context, ToGrpc(size.status()));
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "networkCalibrationRuns", "", 1);
  if (!keys.ok()) return FinishUnary(context, ToGrpc(keys.status()));
  std::int64_t before = 0;
  if (!keys->empty()) {
    Result<std::int64_t> seq = TokenInt((*keys)[0]);
    if (!seq.ok()) return FinishUnary(context, ToGrpc(seq.status()));
    before = *seq;
  }
  Result<std::vector<RunRow>> rows = core_->store().ListNetworkRuns(before, *size + 1);
  if (!rows.ok()) return FinishUnary(context, ToGrpc(rows.status()));
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  for (const RunRow& stored : *rows) {
    std::optional<RunRow> live = core_->runs().Get(stored.run_id);  // newer progress
    *response->add_network_calibration_runs() = ToNetworkProto(live ? *live : stored);
  }
  if (more)
    response->set_next_page_token(
        EncodePageToken("networkCalibrationRuns", "", {std::to_string(rows->back().seq)}));
  return FinishUnary(context, grpc::Status::OK);
}

}  // namespace ldst::gateway
