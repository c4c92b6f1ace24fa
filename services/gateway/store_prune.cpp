// PositionWriter: pruning the target positions to the retention limits (store.hpp, Retention).
#include <algorithm>
#include <functional>

#include "base/status_macros.hpp"
#include "gateway/store_positions.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

constexpr std::int64_t kPruneChunk = 20000;  // rows per DELETE

/// Deletes the target_positions rows whose ids `select_ids` (a SELECT, its parameters bound by
/// `bind`) names, in one transaction; the rows removed per tracker go to `removed`.
Result<std::int64_t> DeleteChunk(sqlite::Database& w, const std::string& select_ids,
                                 const std::function<void(sqlite::Statement&)>& bind,
                                 std::map<std::string, std::uint64_t>* removed) {
  LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(w));
  LDST_ASSIGN_OR_RETURN(
      sqlite::Statement counts,
      w.Prepare("SELECT tracker_id, count(*) FROM target_positions WHERE id IN (" + select_ids +
                ") GROUP BY tracker_id"));
  bind(counts);
  std::map<std::string, std::uint64_t> chunk;
  LDST_RETURN_IF_ERROR(counts.ForEachRow([&](const sqlite::Statement& r) {
    chunk[r.ColumnText(0)] = static_cast<std::uint64_t>(r.ColumnInt(1));
  }));
  if (chunk.empty()) return std::int64_t{0};
  LDST_ASSIGN_OR_RETURN(sqlite::Statement del,
                        w.Prepare("DELETE FROM target_positions WHERE id IN (" + select_ids + ")"));
  bind(del);
  LDST_RETURN_IF_ERROR(del.Run());
  const std::int64_t n = w.Changes();
  LDST_RETURN_IF_ERROR(tx.Commit());
  for (const auto& [tracker, k] : chunk) (*removed)[tracker] += k;
  return n;
}

}  // namespace

Result<std::int64_t> PositionWriter::Prune() {
  const Retention& retention = options_.retention;
  std::map<std::string, std::uint64_t> removed;
  std::int64_t deleted = 0;
  // The counts follow each committed chunk, also when a later one fails.
  const auto commit_counts = [&] {
    counts_->Remove(removed);
    removed.clear();
  };
  Status status = db_->Write([&](sqlite::Database& w) -> Status {
    if (retention.max_age_s > 0) {
      const std::int64_t cutoff = msg::NowNs() - retention.max_age_s * 1000000000LL;
      for (const std::string& tracker : counts_->Trackers()) {
        for (;;) {
          LDST_ASSIGN_OR_RETURN(
              const std::int64_t n,
              DeleteChunk(
                  w,
                  "SELECT id FROM target_positions WHERE tracker_id = ?1 AND stamp_ns < ?2 "
                  "LIMIT ?3",
                  [&](sqlite::Statement& s) {
                    s.Bind(1, tracker).Bind(2, cutoff).Bind(3, kPruneChunk);
                  },
                  &removed));
          deleted += n;
          commit_counts();
          if (n < kPruneChunk || deleted >= kPrunePassMax) break;
        }
        if (deleted >= kPrunePassMax) break;
      }
    }
    if (retention.max_rows > 0) {
      while (deleted < kPrunePassMax) {
        const std::int64_t excess =
            static_cast<std::int64_t>(counts_->total()) - retention.max_rows;
        if (excess <= 0) break;
        const std::int64_t chunk = std::min(excess, kPruneChunk);
        LDST_ASSIGN_OR_RETURN(const std::int64_t n,
                              DeleteChunk(
                                  w, "SELECT id FROM target_positions ORDER BY id LIMIT ?1",
                                  [&](sqlite::Statement& s) { s.Bind(1, chunk); }, &removed));
        deleted += n;
        commit_counts();
        if (n == 0) break;
      }
    }
    return Status::Ok();
  });
  if (deleted > 0 && counters_ != nullptr)
    counters_->Increment("positions_pruned", static_cast<std::uint64_t>(deleted));
  if (!status.ok()) return status;
  return deleted;
}

}  // namespace ldst::gateway
