// Store: the position gap records and the look-ups gap detection needs (gaps.hpp).
#include <optional>

#include "base/status_macros.hpp"
#include "gateway/store.hpp"
#include "gateway/store_db.hpp"

namespace ldst::gateway {
namespace {

PositionGapRow GapFrom(const sqlite::Statement& s) {
  PositionGapRow row;
  row.id = s.ColumnInt(0);
  row.tracker_id = s.ColumnText(1);
  row.start_ns = s.ColumnInt(2);
  row.end_ns = s.ColumnInt(3);
  row.last_stored_sequence = static_cast<std::uint64_t>(s.ColumnInt(4));
  row.next_sequence = static_cast<std::uint64_t>(s.ColumnInt(5));
  row.lost_sequence = static_cast<std::uint64_t>(s.ColumnInt(6));
  row.detect_ns = s.ColumnInt(7);
  return row;
}

constexpr const char* kDropPending =
    "DELETE FROM pending_gaps WHERE tracker_id = ?1 AND lost_sequence = ?2";

}  // namespace

Result<bool> Store::HasPosition(const std::string& tracker_id, std::uint64_t sequence) {
  return db_->Read([&](sqlite::Database& r) -> Result<bool> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          r.Prepare("SELECT 1 FROM target_positions WHERE tracker_id = ?1 AND "
                                    "observation_sequence = ?2 LIMIT 1"));
    s.Bind(1, tracker_id).Bind(2, static_cast<std::int64_t>(sequence));
    return s.Step();
  });
}

Result<std::optional<PositionRecord>> Store::LastPositionBefore(const std::string& tracker_id,
                                                                std::int64_t before_ns) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::optional<PositionRecord>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare("SELECT stamp_ns, observation_sequence FROM target_positions WHERE tracker_id "
                  "= ?1 AND stamp_ns < ?2 ORDER BY stamp_ns DESC LIMIT 1"));
    s.Bind(1, tracker_id).Bind(2, before_ns);
    LDST_ASSIGN_OR_RETURN(const bool found, s.Step());
    if (!found) return std::optional<PositionRecord>();
    PositionRecord p;
    p.tracker_id = tracker_id;
    p.stamp_ns = s.ColumnInt(0);
    p.observation_sequence = static_cast<std::uint64_t>(s.ColumnInt(1));
    return std::optional<PositionRecord>(std::move(p));
  });
}

Status Store::RecordGap(PositionGapRow* row) {
  LDST_RETURN_IF_ERROR(db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(w));
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare("INSERT INTO position_gaps (tracker_id, start_ns, end_ns, last_stored_sequence, "
                  "next_sequence, lost_sequence, detect_ns) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"));
    s.Bind(1, row->tracker_id).Bind(2, row->start_ns).Bind(3, row->end_ns);
    s.Bind(4, static_cast<std::int64_t>(row->last_stored_sequence));
    s.Bind(5, static_cast<std::int64_t>(row->next_sequence));
    s.Bind(6, static_cast<std::int64_t>(row->lost_sequence)).Bind(7, row->detect_ns);
    LDST_RETURN_IF_ERROR(s.Run());
    row->id = w.LastInsertRowId();
    LDST_ASSIGN_OR_RETURN(sqlite::Statement drop, w.Prepare(kDropPending));
    drop.Bind(1, row->tracker_id).Bind(2, static_cast<std::int64_t>(row->lost_sequence));
    LDST_RETURN_IF_ERROR(drop.Run());
    return tx.Commit();
  }));
  gap_counts_.Add({{row->tracker_id, 1}});
  if (counters_ != nullptr) counters_->Increment("position_gaps");
  return Status::Ok();
}

Status Store::SavePendingGaps(const std::vector<PendingGapRow>& rows) {
  if (rows.empty()) return Status::Ok();
  return db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(w));
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare("INSERT OR REPLACE INTO pending_gaps (tracker_id, lost_sequence, next_sequence, "
                  "next_stamp_ns) VALUES (?1, ?2, ?3, ?4)"));
    for (const PendingGapRow& row : rows) {
      s.Bind(1, row.tracker_id).Bind(2, static_cast<std::int64_t>(row.lost_sequence));
      s.Bind(3, static_cast<std::int64_t>(row.next_sequence)).Bind(4, row.next_stamp_ns);
      LDST_RETURN_IF_ERROR(s.Run());
    }
    return tx.Commit();
  });
}

Status Store::DropPendingGaps(const std::vector<std::pair<std::string, std::uint64_t>>& keys) {
  if (keys.empty()) return Status::Ok();
  return db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(w));
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s, w.Prepare(kDropPending));
    for (const auto& [tracker_id, lost_sequence] : keys) {
      s.Bind(1, tracker_id).Bind(2, static_cast<std::int64_t>(lost_sequence));
      LDST_RETURN_IF_ERROR(s.Run());
    }
    return tx.Commit();
  });
}

Result<std::vector<PendingGapRow>> Store::LoadPendingGaps() {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<PendingGapRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare("SELECT tracker_id, lost_sequence, next_sequence, next_stamp_ns FROM "
                  "pending_gaps ORDER BY tracker_id, lost_sequence"));
    return s.Rows([](const sqlite::Statement& p) {
      PendingGapRow row;
      row.tracker_id = p.ColumnText(0);
      row.lost_sequence = static_cast<std::uint64_t>(p.ColumnInt(1));
      row.next_sequence = static_cast<std::uint64_t>(p.ColumnInt(2));
      row.next_stamp_ns = p.ColumnInt(3);
      return row;
    });
  });
}

Result<std::vector<PositionGapRow>> Store::ListGaps(const std::string& tracker_id,
                                                    std::int64_t after_id, int limit) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<PositionGapRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare("SELECT id, tracker_id, start_ns, end_ns, last_stored_sequence, next_sequence, "
                  "lost_sequence, detect_ns FROM position_gaps WHERE (?1 = '' OR tracker_id = "
                  "?1) AND id > ?2 ORDER BY id LIMIT ?3"));
    s.Bind(1, tracker_id).Bind(2, after_id).Bind(3, static_cast<std::int64_t>(limit));
    return s.Rows(GapFrom);
  });
}

std::uint64_t Store::Gaps(const std::string& tracker_id) const {
  return gap_counts_.Of(tracker_id);
}

}  // namespace ldst::gateway
