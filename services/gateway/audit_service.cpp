// TrackerApiService::ListAuditRecords: the audit log (store_audit.cpp) through the API.
#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/convert.hpp"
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

}  // namespace

grpc::ServerUnaryReactor* TrackerApiService::ListAuditRecords(
    grpc::CallbackServerContext* context, const v1::ListAuditRecordsRequest* request,
    v1::ListAuditRecordsResponse* response) {
  return parts_.gate->Unary(context, "ListAuditRecords", "", [&](UnaryCall&) -> Reply {
    Result<Page<AuditRecordRow>> page = Paginate<AuditRecordRow>(
        {request->page_size(), request->page_token(), "auditRecords", "", 1},
        [&](const std::vector<std::string>& keys,
            int limit) -> Result<std::vector<AuditRecordRow>> {
          Result<std::int64_t> before_id = KeyInt(keys, 0);
          if (!before_id.ok()) return before_id.status();
          return parts_.store->ListAuditRecords(*before_id, limit);
        },
        [](const AuditRecordRow& r) { return std::vector<std::string>{std::to_string(r.id)}; });
    if (!page.ok()) return page.status();
    for (const AuditRecordRow& row : page->rows) *response->add_audit_records() = AuditProto(row);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

}  // namespace ldst::gateway
