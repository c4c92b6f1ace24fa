// Store: the calibration runs, single and network, in one table (store_schema.cpp).
#include <fmt/format.h>

#include "base/status_macros.hpp"
#include "gateway/store.hpp"
#include "gateway/store_db.hpp"
#include "gateway/store_schema.hpp"
#include "io/json.hpp"

namespace ldst::gateway {
namespace {

constexpr const char* kRunColumns =
    "seq, run_id, kind, tracker_id, tracker_ids, model, params_json, window_start_ns, "
    "window_end_ns, collect_count, timeout_ms, state, sightings_collected, sightings_needed, "
    "calibration_id, error_code, error_message, result_json, create_ns, update_ns, result_pb";

// calibration_runs.kind of a RunKind.
std::string_view KindColumn(RunKind kind) {
  return kind == RunKind::kNetwork ? kNetworkRunKind : kSingleRunKind;
}

std::string JsonList(const std::vector<std::string>& items) {
  io::JsonValue array = io::JsonValue::Array{};
  for (const std::string& item : items) array.Push(item);
  return io::WriteJson(array, 0);
}

std::vector<std::string> StringList(const std::string& json) {
  std::vector<std::string> out;
  if (Result<io::JsonValue> list = io::ParseJson(json); list.ok() && list->is_array()) {
    for (const io::JsonValue& p : list->AsArray())
      if (p.is_string()) out.push_back(p.AsString());
  }
  return out;
}

RunRow RunFrom(const sqlite::Statement& s) {
  RunRow row;
  row.seq = s.ColumnInt(0);
  row.run_id = s.ColumnText(1);
  row.kind = s.ColumnText(2) == kNetworkRunKind ? RunKind::kNetwork : RunKind::kTracker;
  if (row.kind == RunKind::kNetwork)
    row.trackers = StringList(s.ColumnText(4));
  else
    row.tracker_id = s.ColumnText(3);
  // The store writes AttitudeModelName; another text is a file edited by hand.
  row.model = AttitudeModelFromName(s.ColumnText(5)).value_or(AttitudeModel::kTilt);
  row.params = StringList(s.ColumnText(6));
  row.window_start_ns = s.ColumnInt(7);
  row.window_end_ns = s.ColumnInt(8);
  row.collect_count = static_cast<std::uint32_t>(s.ColumnInt(9));
  row.timeout_ms = static_cast<std::uint32_t>(s.ColumnInt(10));
  row.state = RunStateFromName(s.ColumnText(11)).value_or(RunState::kFailed);
  row.sightings_collected = static_cast<std::uint32_t>(s.ColumnInt(12));
  row.sightings_needed = static_cast<std::uint32_t>(s.ColumnInt(13));
  row.calibration_id = s.ColumnText(14);
  row.error_code = static_cast<std::int32_t>(s.ColumnInt(15));
  row.error_message = s.ColumnText(16);
  row.result_json = s.ColumnText(17);
  row.create_ns = s.ColumnInt(18);
  row.update_ns = s.ColumnInt(19);
  row.network_result_pb = s.ColumnBlob(20);
  return row;
}

// A SELECT of whole run rows: "SELECT <columns> FROM calibration_runs <where_order>".
Result<sqlite::Statement> SelectRuns(sqlite::Database& db, std::string_view where_order) {
  return db.Prepare(fmt::format("SELECT {} FROM calibration_runs {}", kRunColumns, where_order));
}

}  // namespace

Status Store::InsertRun(RunRow* row) {
  return db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare(
            "INSERT INTO calibration_runs (run_id, kind, tracker_id, tracker_ids, model, "
            "params_json, window_start_ns, window_end_ns, collect_count, timeout_ms, state, "
            "sightings_collected, sightings_needed, calibration_id, error_code, "
            "error_message, result_json, create_ns, update_ns, result_pb) VALUES (?1, ?2, ?3, ?4, "
            "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20)"));
    s.Bind(1, row->run_id).Bind(2, KindColumn(row->kind)).Bind(3, row->tracker_id);
    s.Bind(4, JsonList(row->trackers)).Bind(5, AttitudeModelName(row->model));
    s.Bind(6, JsonList(row->params));
    s.Bind(7, row->window_start_ns).Bind(8, row->window_end_ns);
    s.Bind(9, static_cast<std::int64_t>(row->collect_count))
        .Bind(10, static_cast<std::int64_t>(row->timeout_ms));
    s.Bind(11, std::string_view(RunStateName(row->state)));
    s.Bind(12, static_cast<std::int64_t>(row->sightings_collected));
    s.Bind(13, static_cast<std::int64_t>(row->sightings_needed)).Bind(14, row->calibration_id);
    s.Bind(15, static_cast<std::int64_t>(row->error_code)).Bind(16, row->error_message);
    s.Bind(17, row->result_json).Bind(18, row->create_ns).Bind(19, row->update_ns);
    s.BindBlob(20, row->network_result_pb.data(), row->network_result_pb.size());
    LDST_RETURN_IF_ERROR(s.Run());
    row->seq = w.LastInsertRowId();
    return Status::Ok();
  });
}

Status Store::UpdateRun(const RunRow& row) {
  return db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare("UPDATE calibration_runs SET state = ?3, sightings_collected = ?4, "
                  "sightings_needed = ?5, calibration_id = ?6, error_code = ?7, error_message = "
                  "?8, result_json = ?9, update_ns = ?10, result_pb = ?11 WHERE run_id = ?1 AND "
                  "kind = ?2"));
    s.Bind(1, row.run_id)
        .Bind(2, KindColumn(row.kind))
        .Bind(3, std::string_view(RunStateName(row.state)));
    s.Bind(4, static_cast<std::int64_t>(row.sightings_collected));
    s.Bind(5, static_cast<std::int64_t>(row.sightings_needed)).Bind(6, row.calibration_id);
    s.Bind(7, static_cast<std::int64_t>(row.error_code)).Bind(8, row.error_message);
    s.Bind(9, row.result_json).Bind(10, row.update_ns);
    s.BindBlob(11, row.network_result_pb.data(), row.network_result_pb.size());
    LDST_RETURN_IF_ERROR(s.Run());
    if (w.Changes() != 1) return NotFound("calibration run " + row.run_id + " is not stored");
    return Status::Ok();
  });
}

Result<std::optional<RunRow>> Store::GetRun(const std::string& run_id, RunKind kind) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::optional<RunRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s, SelectRuns(r, "WHERE run_id = ?1 AND kind = ?2"));
    s.Bind(1, run_id).Bind(2, KindColumn(kind));
    LDST_ASSIGN_OR_RETURN(const bool found, s.Step());
    if (!found) return std::optional<RunRow>();
    return std::optional<RunRow>(RunFrom(s));
  });
}

Result<std::vector<RunRow>> Store::ListRuns(const std::string& tracker_id, std::int64_t before_seq,
                                            int limit) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<RunRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          SelectRuns(r,
                                     "WHERE kind = ?4 AND (?1 = '' OR tracker_id = ?1) AND "
                                     "(?2 <= 0 OR seq < ?2) ORDER BY seq DESC LIMIT ?3"));
    s.Bind(1, tracker_id).Bind(2, before_seq).Bind(3, static_cast<std::int64_t>(limit));
    s.Bind(4, kSingleRunKind);
    return s.Rows(RunFrom);
  });
}

Result<std::vector<RunRow>> Store::ListNetworkRuns(std::int64_t before_seq, int limit) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<RunRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        SelectRuns(r, "WHERE kind = ?3 AND (?1 <= 0 OR seq < ?1) ORDER BY seq DESC LIMIT ?2"));
    s.Bind(1, before_seq).Bind(2, static_cast<std::int64_t>(limit)).Bind(3, kNetworkRunKind);
    return s.Rows(RunFrom);
  });
}

Result<std::vector<RunRow>> Store::ActiveRuns() {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<RunRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          SelectRuns(r, "WHERE state NOT IN (?1, ?2) ORDER BY seq"));
    s.Bind(1, std::string_view(RunStateName(RunState::kSucceeded)));
    s.Bind(2, std::string_view(RunStateName(RunState::kFailed)));
    return s.Rows(RunFrom);
  });
}

}  // namespace ldst::gateway
