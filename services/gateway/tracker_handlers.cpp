// TrackerApiService: trackers, target positions and position gaps.
#include <cstdlib>
#include <optional>

#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/convert.hpp"
#include "gateway/service.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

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

grpc::Status NotSeen(const std::string& tracker) {
  return Missing("tracker " + tracker + " has not been seen on the bus");
}

}  // namespace

ServerUnaryReactor* TrackerApiService::ListTrackers(CallbackServerContext* context,
                                                    const v1::ListTrackersRequest* request,
                                                    v1::ListTrackersResponse* response) {
  return parts_.gate->Unary(context, "ListTrackers", "", [&](UnaryCall&) -> Reply {
    const std::map<std::string, TrackerInfo> trackers = parts_.trackers->Trackers();
    using Entry = std::pair<std::string, TrackerInfo>;
    Result<Page<Entry>> page = Paginate<Entry>(
        {request->page_size(), request->page_token(), "trackers", "", 1},
        [&](const std::vector<std::string>& keys, int limit) -> Result<std::vector<Entry>> {
          std::vector<Entry> rows;
          auto it = keys.empty() ? trackers.begin() : trackers.upper_bound(keys[0]);
          for (; it != trackers.end() && static_cast<int>(rows.size()) < limit; ++it)
            rows.emplace_back(it->first, it->second);
          return rows;
        },
        [](const Entry& e) { return std::vector<std::string>{e.first}; });
    if (!page.ok()) return page.status();
    for (const auto& [id, info] : page->rows)
      *response->add_trackers() = TrackerProto(id, info, *parts_.store);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

ServerUnaryReactor* TrackerApiService::GetTracker(CallbackServerContext* context,
                                                  const v1::GetTrackerRequest* request,
                                                  v1::Tracker* response) {
  return parts_.gate->Unary(context, "GetTracker", request->name(), [&](UnaryCall&) -> Reply {
    Result<std::string> tracker = ParseTrackerName("name", request->name());
    if (!tracker.ok()) return tracker.status();
    std::optional<TrackerInfo> info = parts_.trackers->Tracker(*tracker);
    if (!info) return NotSeen(*tracker);
    *response = TrackerProto(*tracker, *info, *parts_.store);
    return grpc::Status::OK;
  });
}

ServerUnaryReactor* TrackerApiService::ListPositionGaps(CallbackServerContext* context,
                                                        const v1::ListPositionGapsRequest* request,
                                                        v1::ListPositionGapsResponse* response) {
  return parts_.gate->Unary(
      context, "ListPositionGaps", request->parent(), [&](UnaryCall&) -> Reply {
        Result<std::string> tracker =
            ParseTrackerName("parent", request->parent(), /*allow_all=*/true);
        if (!tracker.ok()) return tracker.status();
        Result<Page<PositionGapRow>> page = Paginate<PositionGapRow>(
            {request->page_size(), request->page_token(), "positionGaps", *tracker, 1},
            [&](const std::vector<std::string>& keys,
                int limit) -> Result<std::vector<PositionGapRow>> {
              Result<std::int64_t> after = KeyInt(keys, 0);
              if (!after.ok()) return after.status();
              return parts_.store->ListGaps(*tracker, *after, limit);
            },
            [](const PositionGapRow& g) { return std::vector<std::string>{std::to_string(g.id)}; });
        if (!page.ok()) return page.status();
        for (const PositionGapRow& row : page->rows) *response->add_position_gaps() = ToProto(row);
        response->set_next_page_token(page->next_page_token);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::QueryTargetPositions(
    CallbackServerContext* context, const v1::QueryTargetPositionsRequest* request,
    v1::QueryTargetPositionsResponse* response) {
  return parts_.gate->Unary(
      context, "QueryTargetPositions", request->tracker(), [&](UnaryCall&) -> Reply {
        if (request->tracker().empty()) return Invalid("tracker: required (trackers/{tracker})");
        Result<std::string> tracker = ParseTrackerName("tracker", request->tracker());
        if (!tracker.ok()) return tracker.status();
        if (!request->target_id().empty()) {
          if (Status s = CheckId("target_id", request->target_id()); !s.ok()) return s;
        }
        if (request->has_start_time() && !ValidTimestamp(request->start_time()))
          return Invalid("start_time: out of range");
        if (request->has_end_time() && !ValidTimestamp(request->end_time()))
          return Invalid("end_time: out of range");

        PositionQuery q;
        q.tracker_id = *tracker;
        q.target_id = request->target_id();
        q.start_ns = request->has_start_time() ? NsOf(request->start_time()) : INT64_MIN;
        const bool has_end = request->has_end_time();
        const std::string filter = *tracker + "\x1f" + q.target_id + "\x1f" +
                                   (request->has_start_time() ? std::to_string(q.start_ns) : "-") +
                                   "\x1f" +
                                   (has_end ? std::to_string(NsOf(request->end_time())) : "-");
        // keys: resolved end (an unset end_time means "now" as of the first page), keyset.
        Result<Page<PositionRow>> page = Paginate<PositionRow>(
            {request->page_size(), request->page_token(), "targetPositions", filter, 3},
            [&](const std::vector<std::string>& keys,
                int limit) -> Result<std::vector<PositionRow>> {
              if (keys.empty()) {
                q.end_ns = has_end ? NsOf(request->end_time()) : msg::NowNs();
              } else {
                Result<std::int64_t> end = TokenInt(keys[0]);
                Result<std::int64_t> stamp = TokenInt(keys[1]);
                Result<std::int64_t> id = TokenInt(keys[2]);
                for (const auto* r : {&end, &stamp, &id})
                  if (!r->ok()) return r->status();
                q.end_ns = *end;
                q.has_after = true;
                q.after_stamp_ns = *stamp;
                q.after_id = *id;
              }
              if (q.end_ns <= q.start_ns)
                return InvalidArgument("end_time: must be after start_time");
              if (!parts_.trackers->Tracker(*tracker))
                return NotFound("tracker " + *tracker + " has not been seen on the bus");
              q.limit = limit;
              return parts_.store->QueryPositions(q);
            },
            [&](const PositionRow& last) {
              return std::vector<std::string>{std::to_string(q.end_ns),
                                              std::to_string(last.position.stamp_ns),
                                              std::to_string(last.id)};
            });
        if (!page.ok()) return page.status();
        response->mutable_target_positions()->Reserve(static_cast<int>(page->rows.size()));
        for (const PositionRow& row : page->rows)
          *response->add_target_positions() = ToProto(row.position);
        response->set_next_page_token(page->next_page_token);
        parts_.counters->Increment("positions_queried", page->rows.size());
        return grpc::Status::OK;
      });
}

grpc::ServerWriteReactor<v1::TargetPosition>* TrackerApiService::StreamTargetPositions(
    CallbackServerContext* context, const v1::StreamTargetPositionsRequest* request) {
  const AccessDecision decision = parts_.gate->Authorize(context, "StreamTargetPositions");
  if (!decision.status.ok()) return new FailedStream<v1::TargetPosition>(ToGrpc(decision.status));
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
  return new PositionStream(context, parts_.hub, tracker, request->target_id(),
                            parts_.stream_queue_depth, parts_.counters);
}

}  // namespace ldst::gateway
