// Store: the audit records of state-changing API calls (store.hpp, AuditRecordRow).
#include "gateway/store.hpp"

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
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    Result<sqlite::Statement> s = writer_.Prepare(
        "INSERT INTO audit_records (time_ns, identity, identity_source, role, method, resource, "
        "status_code, status_message) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
    if (!s.ok()) return s.status();
    s->Bind(1, row->time_ns).Bind(2, row->identity).Bind(3, row->identity_source);
    s->Bind(4, row->role).Bind(5, row->method).Bind(6, row->resource);
    s->Bind(7, static_cast<std::int64_t>(row->status_code)).Bind(8, row->status_message);
    if (Status st = s->Run(); !st.ok()) return st;
    row->id = writer_.LastInsertRowId();
  }
  if (counters_ != nullptr) counters_->Increment("audit_records");
  return Status::Ok();
}

Result<std::vector<AuditRecordRow>> Store::ListAuditRecords(std::int64_t before_id, int limit) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT id, time_ns, identity, identity_source, role, method, resource, status_code, "
      "status_message FROM audit_records WHERE (?1 <= 0 OR id < ?1) ORDER BY id DESC LIMIT ?2");
  if (!s.ok()) return s.status();
  s->Bind(1, before_id).Bind(2, static_cast<std::int64_t>(limit));
  return s->Rows(AuditFrom);
}

}  // namespace ldst::gateway
