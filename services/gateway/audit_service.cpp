// TrackerApiService::ListAuditRecords: the audit log (store_audit.cpp) through the API.
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "gateway/grpc_access.hpp"
#include "gateway/service.hpp"

namespace ldst::gateway {
namespace {

v1::AuditRecord AuditProto(const AuditRecordRow& row) {
  v1::AuditRecord r;
  r.set_name("auditRecords/" + std::to_string(row.id));
  *r.mutable_time() = TimestampOf(row.time_ns);
  r.set_identity(row.identity);
  r.set_identity_source(row.identity_source);
  r.set_role(row.role);
  r.set_method(row.method);
  r.set_resource(row.resource);
  r.set_status_code(row.status_code);
  r.set_status_message(row.status_message);
  return r;
}

grpc::ServerUnaryReactor* Finish(grpc::CallbackServerContext* context, const grpc::Status& status) {
  return FinishUnary(context, status);
}

}  // namespace

grpc::ServerUnaryReactor* TrackerApiService::ListAuditRecords(
    grpc::CallbackServerContext* context, const v1::ListAuditRecordsRequest* request,
    v1::ListAuditRecordsResponse* response) {
  if (std::optional<grpc::Status> denied = core_->Deny(context, "ListAuditRecords"))
    return Finish(context, *denied);
  Result<int> size = PageSize(request->page_size());
  if (!size.ok()) return Finish(context, ToGrpc(size.status()));
  Result<std::vector<std::string>> keys =
      DecodePageToken(request->page_token(), "auditRecords", "", 1);
  if (!keys.ok()) return Finish(context, ToGrpc(keys.status()));
  std::int64_t before_id = 0;
  if (!keys->empty()) {
    Result<std::int64_t> id = TokenInt((*keys)[0]);
    if (!id.ok()) return Finish(context, ToGrpc(id.status()));
    before_id = *id;
  }
  Result<std::vector<AuditRecordRow>> rows = core_->store().ListAuditRecords(before_id, *size + 1);
  if (!rows.ok()) return Finish(context, ToGrpc(rows.status()));
  const bool more = static_cast<int>(rows->size()) > *size;
  if (more) rows->resize(static_cast<std::size_t>(*size));
  for (const AuditRecordRow& row : *rows) *response->add_audit_records() = AuditProto(row);
  if (more)
    response->set_next_page_token(
        EncodePageToken("auditRecords", "", {std::to_string(rows->back().id)}));
  return Finish(context, grpc::Status::OK);
}

}  // namespace ldst::gateway
