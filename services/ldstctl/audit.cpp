// ldstctl audit list: the gateway's audit log of state-changing calls (ListAuditRecords).
#include "command.hpp"

namespace ldst::ctl {

void AddAuditCommands(Commands& commands) {
  CLI::App* group = commands.Group("audit", "the audit log of state-changing calls: list");
  auto paging = std::make_shared<Paging>();
  CLI::App* list = commands.Verb(
      group, "list", "list audit records, newest first (role admin by default)",
      "Lists the audit records (who, what, when, result) of state-changing calls, newest first.",
      [paging](Session& s) {
        return ListAndPrint<v1::ListAuditRecordsResponse>(
            s, v1::ListAuditRecordsRequest{}, *paging, &Stub::ListAuditRecords,
            [](const auto& r) -> const auto& { return r.audit_records(); }, AuditRecordCells);
      });
  AddPagingFlags(*list, paging.get());
}

}  // namespace ldst::ctl
