// TrackerApiService: the reference-point catalog (referencePoints/{id}).
#include <cmath>

#include <fmt/format.h>

#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/convert.hpp"
#include "gateway/service.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

Status CheckFinite(const std::string& field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    return InvalidArgument(
        fmt::format("{}: must be a finite number in [{}, {}], got {}", field, lo, hi, value));
  }
  return Status::Ok();
}

}  // namespace

ServerUnaryReactor* TrackerApiService::CreateReferencePoint(
    CallbackServerContext* context, const v1::CreateReferencePointRequest* request,
    v1::ReferencePoint* response) {
  const std::string resource = ReferencePointName(request->reference_point_id());
  return parts_.gate->Unary(context, "CreateReferencePoint", resource, [&](UnaryCall&) -> Reply {
    if (Status s = CheckReferencePointId("reference_point_id", request->reference_point_id());
        !s.ok())
      return s;
    if (!request->has_reference_point()) return Invalid("reference_point: required");
    const v1::ReferencePoint& p = request->reference_point();
    for (const Status& s : {CheckFinite("reference_point.lat_deg", p.lat_deg(), -90, 90),
                            CheckFinite("reference_point.lon_deg", p.lon_deg(), -180, 180),
                            CheckFinite("reference_point.height_m", p.height_m(), -1.0e5, 1.0e6),
                            CheckFinite("reference_point.sigma_m", p.sigma_m(), 0, 1.0e4)}) {
      if (!s.ok()) return s;
    }
    ReferencePointRow row{request->reference_point_id(),
                          p.lat_deg(),
                          p.lon_deg(),
                          p.height_m(),
                          p.sigma_m(),
                          msg::NowNs()};
    Result<bool> inserted = parts_.store->InsertReferencePoint(row);
    if (!inserted.ok())
      return StoreWriteFailed(*parts_.store, parts_.counters, parts_.logger, "CreateReferencePoint",
                              inserted.status());
    if (!*inserted)
      return grpc::Status(
          grpc::StatusCode::ALREADY_EXISTS,
          "reference_point_id: " + resource + " already exists (delete it first to change it)");
    // Committed: from here on the point is acknowledged.
    parts_.catalog->Announce(row, /*deleted=*/false);
    parts_.logger->Info("reference_point_created", {{"reference_id", row.reference_id}});
    *response = ToProto(row);
    return grpc::Status::OK;
  });
}

ServerUnaryReactor* TrackerApiService::GetReferencePoint(
    CallbackServerContext* context, const v1::GetReferencePointRequest* request,
    v1::ReferencePoint* response) {
  return parts_.gate->Unary(
      context, "GetReferencePoint", request->name(), [&](UnaryCall&) -> Reply {
        Result<std::string> id = ParseReferencePointName("name", request->name());
        if (!id.ok()) return id.status();
        Result<std::optional<ReferencePointRow>> row = parts_.store->GetReferencePoint(*id);
        if (!row.ok()) return row.status();
        if (!row->has_value()) return Missing(ReferencePointName(*id) + " does not exist");
        *response = ToProto(**row);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::ListReferencePoints(
    CallbackServerContext* context, const v1::ListReferencePointsRequest* request,
    v1::ListReferencePointsResponse* response) {
  return parts_.gate->Unary(context, "ListReferencePoints", "", [&](UnaryCall&) -> Reply {
    Result<Page<ReferencePointRow>> page = Paginate<ReferencePointRow>(
        {request->page_size(), request->page_token(), "referencePoints", "", 1},
        [&](const std::vector<std::string>& keys, int limit) {
          return parts_.store->ListReferencePoints(keys.empty() ? std::string() : keys[0], limit);
        },
        [](const ReferencePointRow& r) { return std::vector<std::string>{r.reference_id}; });
    if (!page.ok()) return page.status();
    for (const ReferencePointRow& row : page->rows)
      *response->add_reference_points() = ToProto(row);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

ServerUnaryReactor* TrackerApiService::DeleteReferencePoint(
    CallbackServerContext* context, const v1::DeleteReferencePointRequest* request,
    v1::DeleteReferencePointResponse*) {
  return parts_.gate->Unary(
      context, "DeleteReferencePoint", request->name(), [&](UnaryCall&) -> Reply {
        Result<std::string> id = ParseReferencePointName("name", request->name());
        if (!id.ok()) return id.status();
        Result<std::optional<ReferencePointRow>> row = parts_.store->GetReferencePoint(*id);
        if (!row.ok()) return row.status();
        Result<bool> deleted = parts_.store->DeleteReferencePoint(*id);
        if (!deleted.ok())
          return StoreWriteFailed(*parts_.store, parts_.counters, parts_.logger,
                                  "DeleteReferencePoint", deleted.status());
        if (!*deleted || !row->has_value())
          return Missing(ReferencePointName(*id) + " does not exist");
        parts_.catalog->Announce(**row, /*deleted=*/true);
        parts_.logger->Info("reference_point_deleted", {{"reference_id", *id}});
        return grpc::Status::OK;
      });
}

}  // namespace ldst::gateway
