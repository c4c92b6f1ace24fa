#include "gateway/service.hpp"

#include <cmath>
#include <cstdlib>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "gateway/grpc_access.hpp"
#include "gateway/run_request.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

ServerUnaryReactor* Done(CallbackServerContext* context, const grpc::Status& status) {
  ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}
ServerUnaryReactor* Done(CallbackServerContext* context, const Status& status) {
  return Done(context, ToGrpc(status));
}
grpc::Status Invalid(const std::string& message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, message};
}
grpc::Status Missing(const std::string& message) { return {grpc::StatusCode::NOT_FOUND, message}; }
/// A state-changing call whose deadline passed (or that was cancelled) before its handler ran
/// changes nothing: its client has already given up. gRPC keeps server deadlines to 1 ms, so a
/// call with a shorter deadline may still run, and one that runs out of time after this check
/// may have changed the store: for the client DEADLINE_EXCEEDED means "outcome unknown", and a
/// retry tells (creates answer ALREADY_EXISTS, deletes NOT_FOUND).
bool TooLate(const CallbackServerContext* context) {
  return context->IsCancelled() || context->deadline() <= std::chrono::system_clock::now();
}
grpc::Status TooLateStatus() {
  return {grpc::StatusCode::DEADLINE_EXCEEDED,
          "the deadline passed before the request was handled: nothing was changed"};
}

/// A server stream that only reports an error.
template <typename T>
class FailedStream : public grpc::ServerWriteReactor<T> {
 public:
  explicit FailedStream(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

v1::Tracker TrackerProto(const std::string& id, const TrackerInfo& info, const Store& store) {
  v1::Tracker t;
  t.set_name(TrackerName(id));
  t.set_tracker_id(id);
  if (info.last_seen_ns > 0) *t.mutable_last_seen_time() = TimestampOf(info.last_seen_ns);
  if (!info.current_calibration_id.empty()) {
    t.set_current_calibration(CalibrationName(id, info.current_calibration_id));
    t.set_current_calibration_version(info.current_version);
  }
  for (const auto& [name, value] : info.counters) (*t.mutable_counters())[name] = value;
  t.set_target_positions_stored(store.StoredPositions(id));
  t.set_position_gaps(store.Gaps(id));
  for (const auto& [process, clock] : info.clocks) {  // the largest in magnitude
    const std::optional<std::int64_t> offset_ns = clock.OffsetNs();
    if (offset_ns && std::llabs(*offset_ns) >= std::llabs(t.clock_offset_ns())) {
      t.set_clock_offset_ns(*offset_ns);
    }
  }
  t.set_clock_offset_warning(std::llabs(t.clock_offset_ns()) > kClockOffsetWarnNs);
  const std::int64_t fresh_after_ns = msg::NowNs() - kDegradedStaleNs;
  for (const auto& [process, d] : info.degraded) {
    if (d.received_ns >= fresh_after_ns) t.add_degraded_reasons(d.reason);
  }
  t.set_degraded(t.degraded_reasons_size() > 0);
  return t;
}

Status CheckFinite(const std::string& field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    return InvalidArgument(
        fmt::format("{}: must be a finite number in [{}, {}], got {}", field, lo, hi, value));
  }
  return Status::Ok();
}

}  // namespace

// ---- Trackers --------------------------------------------------------------------------------

ServerUnaryReactor* TrackerApiService::ListTrackers(CallbackServerContext* context,
                                                    const v1::ListTrackersRequest* request,
                                                    v1::ListTrackersResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListTrackers"))
    return Done(context, *denied);
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Done(context, size.status());
  Result<std::vector<std::string>> keys = DecodePageToken(request->page_token(), "trackers", "", 1);
  if (!keys.ok()) return Done(context, keys.status());
  const std::map<std::string, TrackerInfo> trackers = core_->Trackers();
  auto it = keys->empty() ? trackers.begin() : trackers.upper_bound((*keys)[0]);
  for (; it != trackers.end() && response->trackers_size() < *size; ++it)
    *response->add_trackers() = TrackerProto(it->first, it->second, core_->store());
  if (it != trackers.end() && response->trackers_size() > 0)
    response->set_next_page_token(
        EncodePageToken("trackers", "", {response->trackers().rbegin()->tracker_id()}));
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::GetTracker(CallbackServerContext* context,
                                                  const v1::GetTrackerRequest* request,
                                                  v1::Tracker* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "GetTracker"))
    return Done(context, *denied);
  Result<std::string> tracker = ParseTrackerName("name", request->name());
  if (!tracker.ok()) return Done(context, tracker.status());
  std::optional<TrackerInfo> info = core_->Tracker(*tracker);
  if (!info) return Done(context, Missing("tracker " + *tracker + " has not been seen on the bus"));
  *response = TrackerProto(*tracker, *info, core_->store());
  return Done(context, grpc::Status::OK);
}

// ---- Reference points ------------------------------------------------------------------------

ServerUnaryReactor* TrackerApiService::CreateReferencePoint(
    CallbackServerContext* context, const v1::CreateReferencePointRequest* request,
    v1::ReferencePoint* response) {
  AuditedCall call(core_, context, "CreateReferencePoint",
                   ReferencePointName(request->reference_point_id()));
  if (!call.allowed()) return call.Done(call.decision().status);
  if (TooLate(context)) return call.Done(TooLateStatus());
  if (Status s = CheckReferencePointId("reference_point_id", request->reference_point_id());
      !s.ok())
    return call.Done(s);
  if (!request->has_reference_point()) return call.Done(Invalid("reference_point: required"));
  const v1::ReferencePoint& p = request->reference_point();
  for (const Status& s : {CheckFinite("reference_point.lat_deg", p.lat_deg(), -90, 90),
                          CheckFinite("reference_point.lon_deg", p.lon_deg(), -180, 180),
                          CheckFinite("reference_point.height_m", p.height_m(), -1.0e5, 1.0e6),
                          CheckFinite("reference_point.sigma_m", p.sigma_m(), 0, 1.0e4)}) {
    if (!s.ok()) return call.Done(s);
  }
  ReferencePointRow row{request->reference_point_id(),
                        p.lat_deg(),
                        p.lon_deg(),
                        p.height_m(),
                        p.sigma_m(),
                        msg::NowNs()};
  Result<bool> inserted = core_->store().InsertReferencePoint(row);
  if (!inserted.ok())
    return call.Done(core_->StoreWriteFailed("CreateReferencePoint", inserted.status()));
  if (!*inserted)
    return Done(context,
                grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                             "reference_point_id: " + ReferencePointName(row.reference_id) +
                                 " already exists (delete it first to change it)"));
  // Committed: from here on the point is acknowledged. A failed publication is logged and
  // counted; every stored point is republished at the next start-up.
  if (Status s = core_->PublishReferencePoint(row, false); !s.ok()) {
    core_->counters().Increment("reference_points_publish_failed");
    core_->logger().Error("reference_point_publish_failed",
                          {{"reference_id", row.reference_id}, {"reason", s.ToString()}});
  }
  core_->logger().Info("reference_point_created", {{"reference_id", row.reference_id}});
  *response = ToProto(row);
  return call.Done(grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::GetReferencePoint(
    CallbackServerContext* context, const v1::GetReferencePointRequest* request,
    v1::ReferencePoint* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "GetReferencePoint"))
    return Done(context, *denied);
  Result<std::string> id = ParseReferencePointName("name", request->name());
  if (!id.ok()) return Done(context, id.status());
  Result<std::optional<ReferencePointRow>> row = core_->store().GetReferencePoint(*id);
  if (!row.ok()) return Done(context, row.status());
  if (!row->has_value()) return Done(context, Missing(ReferencePointName(*id) + " does not exist"));
  *response = ToProto(**row);
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::ListReferencePoints(
    CallbackServerContext* context, const v1::ListReferencePointsRequest* request,
    v1::ListReferencePointsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListReferencePoints"))
    return Done(context, *denied);
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Done(context, size.status());
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "referencePoints", "", 1);
  if (!keys.ok()) return Done(context, keys.status());
  Result<std::vector<ReferencePointRow>> rows =
      core_->store().ListReferencePoints(keys->empty() ? std::string() : (*keys)[0], *size + 1);
  if (!rows.ok()) return Done(context, rows.status());
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  for (const ReferencePointRow& row : *rows) *response->add_reference_points() = ToProto(row);
  if (more)
    response->set_next_page_token(
        EncodePageToken("referencePoints", "", {rows->back().reference_id}));
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::DeleteReferencePoint(
    CallbackServerContext* context, const v1::DeleteReferencePointRequest* request,
    v1::DeleteReferencePointResponse*) {
  AuditedCall call(core_, context, "DeleteReferencePoint", request->name());
  if (!call.allowed()) return call.Done(call.decision().status);
  if (TooLate(context)) return call.Done(TooLateStatus());
  Result<std::string> id = ParseReferencePointName("name", request->name());
  if (!id.ok()) return call.Done(id.status());
  Result<std::optional<ReferencePointRow>> row = core_->store().GetReferencePoint(*id);
  if (!row.ok()) return call.Done(row.status());
  Result<bool> deleted = core_->store().DeleteReferencePoint(*id);
  if (!deleted.ok())
    return call.Done(core_->StoreWriteFailed("DeleteReferencePoint", deleted.status()));
  if (!*deleted || !row->has_value())
    return call.Done(Missing(ReferencePointName(*id) + " does not exist"));
  if (Status s = core_->PublishReferencePoint(**row, /*deleted=*/true); !s.ok()) {
    core_->counters().Increment("reference_points_publish_failed");
    core_->logger().Error("reference_point_publish_failed",
                          {{"reference_id", *id}, {"reason", s.ToString()}});
  }
  core_->logger().Info("reference_point_deleted", {{"reference_id", *id}});
  return call.Done(grpc::Status::OK);
}

// ---- Calibration runs ------------------------------------------------------------------------

ServerUnaryReactor* TrackerApiService::CreateCalibrationRun(
    CallbackServerContext* context, const v1::CreateCalibrationRunRequest* request,
    v1::CalibrationRun* response) {
  AuditedCall call(core_, context, "CreateCalibrationRun", request->parent());
  if (!call.allowed()) return call.Done(call.decision().status);
  if (TooLate(context)) return call.Done(TooLateStatus());
  Result<std::string> tracker = ParseTrackerName("parent", request->parent());
  if (!tracker.ok()) return call.Done(tracker.status());
  if (!request->has_calibration_run()) return call.Done(Invalid("calibration_run: required"));
  const v1::CalibrationRun& run = request->calibration_run();
  const std::int64_t now = msg::NowNs();
  RunRow row;
  row.run_id = RandomId("run-");
  row.tracker_id = *tracker;
  row.state = RunState::kPending;
  row.create_ns = row.update_ns = now;
  if (grpc::Status s = ReadRunModel("calibration_run", run.model(), run.params(), &row); !s.ok())
    return call.Done(s);
  if (grpc::Status s = ReadRunSightings(
          "calibration_run", run.has_window() ? &run.window() : nullptr,
          run.has_collect() ? &run.collect() : nullptr, /*min_count=*/2, now, &row);
      !s.ok())
    return call.Done(s);
  call.set_resource(RunName(row.tracker_id, row.run_id));
  if (grpc::Status s = core_->StartRun(&row); !s.ok()) return call.Done(s);
  *response = ToProto(row);
  return call.Done(grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::ListPositionGaps(CallbackServerContext* context,
                                                        const v1::ListPositionGapsRequest* request,
                                                        v1::ListPositionGapsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListPositionGaps"))
    return Done(context, *denied);
  Result<std::string> tracker = ParseTrackerName("parent", request->parent(), /*allow_all=*/true);
  if (!tracker.ok()) return Done(context, tracker.status());
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Done(context, size.status());
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "positionGaps", *tracker, 1);
  if (!keys.ok()) return Done(context, keys.status());
  std::int64_t after = 0;
  if (!keys->empty()) {
    Result<std::int64_t> id = TokenInt((*keys)[0]);
    if (!id.ok()) return Done(context, id.status());
    after = *id;
  }
  Result<std::vector<PositionGapRow>> rows = core_->store().ListGaps(*tracker, after, *size + 1);
  if (!rows.ok()) return Done(context, rows.status());
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  for (const PositionGapRow& row : *rows) *response->add_position_gaps() = ToProto(row);
  if (more)
    response->set_next_page_token(
        EncodePageToken("positionGaps", *tracker, {std::to_string(rows->back().id)}));
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::GetCalibrationRun(
    CallbackServerContext* context, const v1::GetCalibrationRunRequest* request,
    v1::CalibrationRun* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "GetCalibrationRun"))
    return Done(context, *denied);
  Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrationRuns");
  if (!name.ok()) return Done(context, name.status());
  std::optional<RunRow> row = core_->runs().Get(name->child);
  if (!row) {
    Result<std::optional<RunRow>> stored = core_->store().GetRun(name->child);
    if (!stored.ok()) return Done(context, stored.status());
    row = *stored;
  }
  if (!row || row->tracker_id != name->tracker)
    return Done(context, Missing(request->name() + " does not exist"));
  *response = ToProto(*row);
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::ListCalibrationRuns(
    CallbackServerContext* context, const v1::ListCalibrationRunsRequest* request,
    v1::ListCalibrationRunsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListCalibrationRuns"))
    return Done(context, *denied);
  Result<std::string> tracker = ParseTrackerName("parent", request->parent(), /*allow_all=*/true);
  if (!tracker.ok()) return Done(context, tracker.status());
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Done(context, size.status());
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "calibrationRuns", *tracker, 1);
  if (!keys.ok()) return Done(context, keys.status());
  std::int64_t before = 0;
  if (!keys->empty()) {
    Result<std::int64_t> seq = TokenInt((*keys)[0]);
    if (!seq.ok()) return Done(context, seq.status());
    before = *seq;
  }
  Result<std::vector<RunRow>> rows = core_->store().ListRuns(*tracker, before, *size + 1);
  if (!rows.ok()) return Done(context, rows.status());
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  for (const RunRow& stored : *rows) {
    std::optional<RunRow> live = core_->runs().Get(stored.run_id);  // newer progress than the store
    *response->add_calibration_runs() = ToProto(live ? *live : stored);
  }
  if (more)
    response->set_next_page_token(
        EncodePageToken("calibrationRuns", *tracker, {std::to_string(rows->back().seq)}));
  return Done(context, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::CalibrationRun>* TrackerApiService::WatchCalibrationRun(
    CallbackServerContext* context, const v1::WatchCalibrationRunRequest* request) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "WatchCalibrationRun"))
    return new FailedStream<v1::CalibrationRun>(*denied);
  Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrationRuns");
  if (!name.ok()) return new FailedStream<v1::CalibrationRun>(ToGrpc(name.status()));
  if (std::optional<RunRow> active = core_->runs().Get(name->child);
      active && active->tracker_id != name->tracker)
    return new FailedStream<v1::CalibrationRun>(Missing(request->name() + " does not exist"));
  auto* watch = new RunWatch(&core_->runs(), name->child);
  if (core_->runs().Watch(watch)) return watch;
  // Not in progress: the stored state is final; write it and end.
  Result<std::optional<RunRow>> stored = core_->store().GetRun(name->child);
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

// ---- Calibrations ----------------------------------------------------------------------------

ServerUnaryReactor* TrackerApiService::GetCalibration(CallbackServerContext* context,
                                                      const v1::GetCalibrationRequest* request,
                                                      v1::Calibration* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "GetCalibration"))
    return Done(context, *denied);
  Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrations");
  if (!name.ok()) return Done(context, name.status());
  const std::optional<TrackerInfo> info = core_->Tracker(name->tracker);
  const std::string current_id = info ? info->current_calibration_id : "";
  const std::int64_t current_version = info ? info->current_version : 0;
  Result<std::optional<CalibrationRow>> row = std::optional<CalibrationRow>();
  if (name->child == "current") {
    if (current_id.empty())
      return Done(context, Missing("tracker " + name->tracker +
                                   " has no current calibration (none seen on the bus)"));
    row = core_->store().GetCalibrationVersion(name->tracker, current_id, current_version);
  } else {
    row = core_->store().GetCalibration(name->tracker, name->child);
  }
  if (!row.ok()) return Done(context, row.status());
  if (!row->has_value()) return Done(context, Missing(request->name() + " does not exist"));
  const CalibrationRow& r = **row;
  const bool active = r.published.calibration.calibration_id == current_id;
  *response = ToProto(r, active);
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::ListCalibrations(CallbackServerContext* context,
                                                        const v1::ListCalibrationsRequest* request,
                                                        v1::ListCalibrationsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListCalibrations"))
    return Done(context, *denied);
  Result<std::string> tracker = ParseTrackerName("parent", request->parent());
  if (!tracker.ok()) return Done(context, tracker.status());
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Done(context, size.status());
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "calibrations", *tracker, 2);
  if (!keys.ok()) return Done(context, keys.status());
  std::int64_t after_version = 0, after_seq = 0;
  if (!keys->empty()) {
    Result<std::int64_t> v = TokenInt((*keys)[0]);
    Result<std::int64_t> s = TokenInt((*keys)[1]);
    if (!v.ok()) return Done(context, v.status());
    if (!s.ok()) return Done(context, s.status());
    after_version = *v;
    after_seq = *s;
  }
  const std::optional<TrackerInfo> info = core_->Tracker(*tracker);
  Result<std::vector<CalibrationRow>> rows = core_->store().ListCalibrations(
      *tracker, !keys->empty(), after_version, after_seq, *size + 1);
  if (!rows.ok()) return Done(context, rows.status());
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  for (const CalibrationRow& r : *rows) {
    const bool active = info &&
                        r.published.calibration.calibration_id == info->current_calibration_id &&
                        r.published.version == info->current_version;
    *response->add_calibrations() = ToProto(r, active);
  }
  if (more)
    response->set_next_page_token(EncodePageToken(
        "calibrations", *tracker,
        {std::to_string(rows->back().published.version), std::to_string(rows->back().seq)}));
  return Done(context, grpc::Status::OK);
}

ServerUnaryReactor* TrackerApiService::ActivateCalibration(
    CallbackServerContext* context, const v1::ActivateCalibrationRequest* request,
    v1::Calibration* response) {
  AuditedCall call(core_, context, "ActivateCalibration", request->name());
  if (!call.allowed()) return call.Done(call.decision().status);
  if (TooLate(context)) return call.Done(TooLateStatus());
  Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrations");
  if (!name.ok()) return call.Done(name.status());
  if (name->child == "current")
    return call.Done(Invalid("name: name a calibration by its id, not \"current\""));
  Result<std::optional<CalibrationRow>> row =
      core_->store().GetCalibration(name->tracker, name->child);
  if (!row.ok()) return call.Done(row.status());
  if (!row->has_value()) return call.Done(Missing(request->name() + " does not exist"));
  ServerUnaryReactor* reactor = context->DefaultReactor();
  core_->StartActivation(name->tracker, name->child, reactor, response, call.record());
  return reactor;
}

// ---- Target positions ------------------------------------------------------------------------

ServerUnaryReactor* TrackerApiService::QueryTargetPositions(
    CallbackServerContext* context, const v1::QueryTargetPositionsRequest* request,
    v1::QueryTargetPositionsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "QueryTargetPositions"))
    return Done(context, *denied);
  if (request->tracker().empty())
    return Done(context, Invalid("tracker: required (trackers/{tracker})"));
  Result<std::string> tracker = ParseTrackerName("tracker", request->tracker());
  if (!tracker.ok()) return Done(context, tracker.status());
  if (!request->target_id().empty()) {
    if (Status s = CheckId("target_id", request->target_id()); !s.ok()) return Done(context, s);
  }
  if (request->has_start_time() && !ValidTimestamp(request->start_time()))
    return Done(context, Invalid("start_time: out of range"));
  if (request->has_end_time() && !ValidTimestamp(request->end_time()))
    return Done(context, Invalid("end_time: out of range"));
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Done(context, size.status());

  PositionQuery q;
  q.tracker_id = *tracker;
  q.target_id = request->target_id();
  q.start_ns = request->has_start_time() ? NsOf(request->start_time()) : INT64_MIN;
  const bool has_end = request->has_end_time();
  const std::string filter = *tracker + "\x1f" + q.target_id + "\x1f" +
                             (request->has_start_time() ? std::to_string(q.start_ns) : "-") +
                             "\x1f" + (has_end ? std::to_string(NsOf(request->end_time())) : "-");
  // keys: resolved end (an unset end_time means "now" as of the first page), keyset.
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "targetPositions", filter, 3);
  if (!keys.ok()) return Done(context, keys.status());
  if (keys->empty()) {
    q.end_ns = has_end ? NsOf(request->end_time()) : msg::NowNs();
  } else {
    Result<std::int64_t> end = TokenInt((*keys)[0]);
    Result<std::int64_t> stamp = TokenInt((*keys)[1]);
    Result<std::int64_t> id = TokenInt((*keys)[2]);
    for (const auto* r : {&end, &stamp, &id})
      if (!r->ok()) return Done(context, r->status());
    q.end_ns = *end;
    q.has_after = true;
    q.after_stamp_ns = *stamp;
    q.after_id = *id;
  }
  if (q.end_ns <= q.start_ns) return Done(context, Invalid("end_time: must be after start_time"));
  if (!core_->Tracker(*tracker))
    return Done(context, Missing("tracker " + *tracker + " has not been seen on the bus"));
  q.limit = *size + 1;
  Result<std::vector<PositionRow>> rows = core_->store().QueryPositions(q);
  if (!rows.ok()) return Done(context, rows.status());
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  response->mutable_target_positions()->Reserve(static_cast<int>(rows->size()));
  for (const PositionRow& row : *rows) *response->add_target_positions() = ToProto(row.position);
  if (more) {
    const PositionRow& last = rows->back();
    response->set_next_page_token(
        EncodePageToken("targetPositions", filter,
                        {std::to_string(q.end_ns), std::to_string(last.position.stamp_ns),
                         std::to_string(last.id)}));
  }
  core_->counters().Increment("positions_queried", rows->size());
  return Done(context, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::TargetPosition>* TrackerApiService::StreamTargetPositions(
    CallbackServerContext* context, const v1::StreamTargetPositionsRequest* request) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "StreamTargetPositions"))
    return new FailedStream<v1::TargetPosition>(*denied);
  std::string tracker;
  if (!request->tracker().empty()) {
    Result<std::string> parsed = ParseTrackerName("tracker", request->tracker());
    if (!parsed.ok()) return new FailedStream<v1::TargetPosition>(ToGrpc(parsed.status()));
    tracker = *parsed;
  }
  if (!request->target_id().empty()) {
    if (Status s = CheckId("target_id", request->target_id()); !s.ok())
      return new FailedStream<v1::TargetPosition>(ToGrpc(s));
  }
  return new PositionStream(context, &core_->hub(), tracker, request->target_id(),
                            static_cast<std::size_t>(core_->options().stream_queue_depth),
                            &core_->counters());
}

}  // namespace ldst::gateway
