// Store: the position gap records and the look-ups gap detection needs (gaps.hpp).
#include <optional>

#include "gateway/store.hpp"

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

}  // namespace

Result<bool> Store::HasPosition(const std::string& tracker_id, std::uint64_t sequence) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT 1 FROM target_positions WHERE tracker_id = ?1 AND observation_sequence = ?2 LIMIT 1");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id).Bind(2, static_cast<std::int64_t>(sequence));
  return s->Step();
}

Result<std::optional<PositionRecord>> Store::LastPositionBefore(const std::string& tracker_id,
                                                                std::int64_t before_ns) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT stamp_ns, observation_sequence FROM target_positions WHERE tracker_id = ?1 AND "
      "stamp_ns < ?2 ORDER BY stamp_ns DESC LIMIT 1");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id).Bind(2, before_ns);
  Result<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<PositionRecord>();
  PositionRecord p;
  p.tracker_id = tracker_id;
  p.stamp_ns = s->ColumnInt(0);
  p.observation_sequence = static_cast<std::uint64_t>(s->ColumnInt(1));
  return std::optional<PositionRecord>(std::move(p));
}

Status Store::RecordGap(PositionGapRow* row) {
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(writer_);
    if (!tx.ok()) return tx.status();
    Result<sqlite::Statement> s = writer_.Prepare(
        "INSERT INTO position_gaps (tracker_id, start_ns, end_ns, last_stored_sequence, "
        "next_sequence, lost_sequence, detect_ns) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    if (!s.ok()) return s.status();
    s->Bind(1, row->tracker_id).Bind(2, row->start_ns).Bind(3, row->end_ns);
    s->Bind(4, static_cast<std::int64_t>(row->last_stored_sequence));
    s->Bind(5, static_cast<std::int64_t>(row->next_sequence));
    s->Bind(6, static_cast<std::int64_t>(row->lost_sequence)).Bind(7, row->detect_ns);
    if (Status st = s->Run(); !st.ok()) return st;
    row->id = writer_.LastInsertRowId();
    Result<sqlite::Statement> drop =
        writer_.Prepare("DELETE FROM pending_gaps WHERE tracker_id = ?1 AND lost_sequence = ?2");
    if (!drop.ok()) return drop.status();
    drop->Bind(1, row->tracker_id).Bind(2, static_cast<std::int64_t>(row->lost_sequence));
    if (Status st = drop->Run(); !st.ok()) return st;
    if (Status st = tx->Commit(); !st.ok()) return st;
  }
  std::lock_guard<std::mutex> lock(counts_mutex_);
  ++gaps_[row->tracker_id];
  if (counters_ != nullptr) counters_->Increment("position_gaps");
  return Status::Ok();
}

Status Store::SavePendingGaps(const std::vector<PendingGapRow>& rows) {
  if (rows.empty()) return Status::Ok();
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(writer_);
  if (!tx.ok()) return tx.status();
  for (const PendingGapRow& row : rows) {
    Result<sqlite::Statement> s = writer_.Prepare(
        "INSERT OR REPLACE INTO pending_gaps (tracker_id, lost_sequence, next_sequence, "
        "next_stamp_ns) VALUES (?1, ?2, ?3, ?4)");
    if (!s.ok()) return s.status();
    s->Bind(1, row.tracker_id).Bind(2, static_cast<std::int64_t>(row.lost_sequence));
    s->Bind(3, static_cast<std::int64_t>(row.next_sequence)).Bind(4, row.next_stamp_ns);
    if (Status st = s->Run(); !st.ok()) return st;
  }
  return tx->Commit();
}

Status Store::DropPendingGaps(const std::vector<std::pair<std::string, std::uint64_t>>& keys) {
  if (keys.empty()) return Status::Ok();
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(writer_);
  if (!tx.ok()) return tx.status();
  for (const auto& [tracker_id, lost_sequence] : keys) {
    Result<sqlite::Statement> s =
        writer_.Prepare("DELETE FROM pending_gaps WHERE tracker_id = ?1 AND lost_sequence = ?2");
    if (!s.ok()) return s.status();
    s->Bind(1, tracker_id).Bind(2, static_cast<std::int64_t>(lost_sequence));
    if (Status st = s->Run(); !st.ok()) return st;
  }
  return tx->Commit();
}

Result<std::vector<PendingGapRow>> Store::LoadPendingGaps() {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT tracker_id, lost_sequence, next_sequence, next_stamp_ns FROM pending_gaps "
      "ORDER BY tracker_id, lost_sequence");
  if (!s.ok()) return s.status();
  return s->Rows([](const sqlite::Statement& r) {
    PendingGapRow row;
    row.tracker_id = r.ColumnText(0);
    row.lost_sequence = static_cast<std::uint64_t>(r.ColumnInt(1));
    row.next_sequence = static_cast<std::uint64_t>(r.ColumnInt(2));
    row.next_stamp_ns = r.ColumnInt(3);
    return row;
  });
}

Result<std::vector<PositionGapRow>> Store::ListGaps(const std::string& tracker_id,
                                                    std::int64_t after_id, int limit) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT id, tracker_id, start_ns, end_ns, last_stored_sequence, next_sequence, "
      "lost_sequence, detect_ns FROM position_gaps WHERE (?1 = '' OR tracker_id = ?1) AND id > ?2 "
      "ORDER BY id LIMIT ?3");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id).Bind(2, after_id).Bind(3, static_cast<std::int64_t>(limit));
  return s->Rows(GapFrom);
}

std::uint64_t Store::Gaps(const std::string& tracker_id) const {
  std::lock_guard<std::mutex> lock(counts_mutex_);
  auto it = gaps_.find(tracker_id);
  return it == gaps_.end() ? 0 : it->second;
}

}  // namespace ldst::gateway
