// Store: the audit records of state-changing API calls (store.hpp, AuditRecordRow).
#include "base/status_macros.hpp"
#include "gateway/store.hpp"
#include "gateway/store_db.hpp"

namespace ldst::gateway {
namespace {

AuditRecordRow AuditFrom(const sqlite::Statement& s) {
  AuditRecordRow row;
  row.id = s.ColumnInt(0);
  row.time_ns = s.ColumnInt(1);
  row.identity = s.ColumnText(2);
  row.identity_source = s.ColumnText(3);
  row.role = s.ColumnText(4);
  row.method = s.ColumnText(5);
  row.resource = s.ColumnText(6);
  row.status_code = static_cast<std::int32_t>(s.ColumnInt(7));
  row.status_message = s.ColumnText(8);
  return row;
}

}  // namespace

Status Store::AppendAuditRecord(AuditRecordRow* row) {
  if (row->time_ns == 0) row->time_ns = msg::NowNs();
  LDST_RETURN_IF_ERROR(db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare(
            "INSERT INTO audit_records (time_ns, identity, identity_source, role, method, "
            "resource, status_code, status_message) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"));
    s.Bind(1, row->time_ns).Bind(2, row->identity).Bind(3, row->identity_source);
    s.Bind(4, row->role).Bind(5, row->method).Bind(6, row->resource);
    s.Bind(7, static_cast<std::int64_t>(row->status_code)).Bind(8, row->status_message);
    LDST_RETURN_IF_ERROR(s.Run());
    row->id = w.LastInsertRowId();
    return Status::Ok();
  }));
  if (counters_ != nullptr) counters_->Increment("audit_records");
  return Status::Ok();
}

Result<std::vector<AuditRecordRow>> Store::ListAuditRecords(std::int64_t before_id, int limit) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<AuditRecordRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare("SELECT id, time_ns, identity, identity_source, role, method, resource, "
                  "status_code, status_message FROM audit_records WHERE (?1 <= 0 OR id < ?1) "
                  "ORDER BY id DESC LIMIT ?2"));
    s.Bind(1, before_id).Bind(2, static_cast<std::int64_t>(limit));
    return s.Rows(AuditFrom);
  });
}

}  // namespace ldst::gateway
