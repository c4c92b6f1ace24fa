// TrackerApiService: network calibration runs (networkCalibrationRuns/{run}, issue 13). The run
// travels as CalibrationRequest kind NETWORK and is tracked, resent and timed out with the
// single-tracker runs (RunCoordinator, runs.cpp); it holds every listed tracker while in progress.
#include <set>

#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/convert.hpp"
#include "gateway/run_request.hpp"
#include "gateway/service.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

constexpr std::size_t kMaxNetworkTrackers = 64;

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
  return parts_.gate->Unary(
      context, "CreateNetworkCalibrationRun", "networkCalibrationRuns",
      [&](UnaryCall& call) -> Reply {
        if (!request->has_network_calibration_run())
          return Invalid("network_calibration_run: required");
        const v1::NetworkCalibrationRun& run = request->network_calibration_run();
        const std::int64_t now = msg::NowNs();
        RunRow row;
        row.run_id = RandomId("netrun-");
        row.kind = RunKind::kNetwork;
        row.state = RunState::kPending;
        row.create_ns = row.update_ns = now;
        if (grpc::Status s = ReadTrackers(run, &row); !s.ok()) return s;
        if (grpc::Status s =
                ReadRunModel("network_calibration_run", run.model(), run.params(), &row);
            !s.ok())
          return s;
        if (grpc::Status s = ReadRunSightings(
                "network_calibration_run", run.has_window() ? &run.window() : nullptr,
                run.has_collect() ? &run.collect() : nullptr, /*min_count=*/1, now, &row);
            !s.ok())
          return s;
        call.set_resource(NetworkRunName(row.run_id));
        if (grpc::Status s = parts_.runs->Start(&row); !s.ok()) return s;
        *response = ToNetworkProto(row);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::GetNetworkCalibrationRun(
    CallbackServerContext* context, const v1::GetNetworkCalibrationRunRequest* request,
    v1::NetworkCalibrationRun* response) {
  return parts_.gate->Unary(
      context, "GetNetworkCalibrationRun", request->name(), [&](UnaryCall&) -> Reply {
        Result<std::string> id = ParseNetworkRunName("name", request->name());
        if (!id.ok()) return id.status();
        Result<std::optional<RunRow>> row = parts_.runs->Find(*id, RunKind::kNetwork);
        if (!row.ok()) return row.status();
        if (!*row) return Missing(request->name() + " does not exist");
        *response = ToNetworkProto(**row);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::ListNetworkCalibrationRuns(
    CallbackServerContext* context, const v1::ListNetworkCalibrationRunsRequest* request,
    v1::ListNetworkCalibrationRunsResponse* response) {
  return parts_.gate->Unary(context, "ListNetworkCalibrationRuns", "", [&](UnaryCall&) -> Reply {
    Result<Page<RunRow>> page = Paginate<RunRow>(
        {request->page_size(), request->page_token(), "networkCalibrationRuns", "", 1},
        [&](const std::vector<std::string>& keys, int limit) -> Result<std::vector<RunRow>> {
          Result<std::int64_t> before = KeyInt(keys, 0);
          if (!before.ok()) return before.status();
          return parts_.store->ListNetworkRuns(*before, limit);
        },
        [](const RunRow& r) { return std::vector<std::string>{std::to_string(r.seq)}; });
    if (!page.ok()) return page.status();
    parts_.runs->Refresh(&page->rows);
    for (const RunRow& row : page->rows)
      *response->add_network_calibration_runs() = ToNetworkProto(row);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

}  // namespace ldst::gateway
