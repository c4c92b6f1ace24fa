// Store: its lifetime (open, close) and the target positions' API over PositionWriter. The
// rest of its SQL: store_schema.cpp (schema, migrations), store_catalog.cpp (reference points,
// calibrations, trackers), store_runs.cpp, store_gaps.cpp, store_audit.cpp; the writer thread:
// store_positions.cpp and store_prune.cpp.
#include "gateway/store.hpp"

#include <algorithm>

#include "base/config_limits.hpp"
#include "base/status_macros.hpp"
#include "gateway/store_db.hpp"
#include "gateway/store_positions.hpp"
#include "gateway/store_schema.hpp"

namespace ldst::gateway {
namespace {

constexpr const char* kPositionColumns =
    "id, tracker_id, target_id, stamp_ns, lat_deg, lon_deg, height_m, ecef_x_m, ecef_y_m, "
    "ecef_z_m, cov_enu_m2, calibration_id, calibration_version, flags, observation_sequence";

PositionRow PositionFrom(const sqlite::Statement& s) {
  PositionRow row;
  row.id = s.ColumnInt(0);
  PositionRecord& p = row.position;
  p.tracker_id = s.ColumnText(1);
  p.target_id = s.ColumnText(2);
  p.stamp_ns = s.ColumnInt(3);
  p.lat_deg = s.ColumnDouble(4);
  p.lon_deg = s.ColumnDouble(5);
  p.height_m = s.ColumnDouble(6);
  p.ecef_m = {s.ColumnDouble(7), s.ColumnDouble(8), s.ColumnDouble(9)};
  ColumnMatrix(s, 10, &p.cov_enu_m2);
  p.calibration_id = s.ColumnText(11);
  p.calibration_version = s.ColumnInt(12);
  p.flags = static_cast<std::uint32_t>(s.ColumnInt(13));
  p.observation_sequence = static_cast<std::uint64_t>(s.ColumnInt(14));
  return row;
}

using PerTracker = std::map<std::string, std::uint64_t>;

// Rows per tracker of a table, as a SELECT tracker_id, count(*) ... GROUP BY tracker_id gives.
Result<PerTracker> CountPerTracker(sqlite::Database& db, const std::string& table) {
  LDST_ASSIGN_OR_RETURN(sqlite::Statement s, db.Prepare("SELECT tracker_id, count(*) FROM " +
                                                        table + " GROUP BY tracker_id"));
  PerTracker counts;
  LDST_RETURN_IF_ERROR(s.ForEachRow([&](const sqlite::Statement& r) {
    counts[r.ColumnText(0)] = static_cast<std::uint64_t>(r.ColumnInt(1));
  }));
  return counts;
}

}  // namespace

const char* RunStateName(RunState s) {
  switch (s) {
    case RunState::kPending:
      return "PENDING";
    case RunState::kCollecting:
      return "COLLECTING";
    case RunState::kRunning:
      return "RUNNING";
    case RunState::kSucceeded:
      return "SUCCEEDED";
    case RunState::kFailed:
      return "FAILED";
  }
  return "FAILED";
}

std::optional<RunState> RunStateFromName(std::string_view name) {
  for (RunState s : {RunState::kPending, RunState::kCollecting, RunState::kRunning,
                     RunState::kSucceeded, RunState::kFailed}) {
    if (name == RunStateName(s)) return s;
  }
  return std::nullopt;
}

Status ValidateStoreOptions(const StoreOptions& o) {
  if (o.flush_interval_ms <= 0 || o.flush_interval_ms > kMaxConfigDurationMs)
    return InvalidArgument("store.flush_interval_ms: must be in [1, 86400000]");
  if (o.flush_rows <= 0) return InvalidArgument("store.flush_rows: must be > 0");
  if (o.queue_max_rows < o.flush_rows)
    return InvalidArgument("store.queue_max_rows: must be >= store.flush_rows");
  if (o.max_pages < 0) return InvalidArgument("store.max_pages: must be >= 0");
  if (o.retention.max_age_s < 0 || o.retention.max_age_s > kMaxConfigAgeS)
    return InvalidArgument("retention.max_age_s: must be in [0, 3153600000] (100 years)");
  if (o.retention.max_rows < 0) return InvalidArgument("retention.max_rows: must be >= 0");
  if (o.retention.prune_interval_ms <= 0 || o.retention.prune_interval_ms > kMaxConfigDurationMs)
    return InvalidArgument("retention.prune_interval_ms: must be in [1, 86400000]");
  return Status::Ok();
}

Store::Store(StoreOptions options, std::unique_ptr<StoreDb> db, service::Counters* counters)
    : options_(std::move(options)), counters_(counters), db_(std::move(db)) {}

Store::~Store() { Close(); }

Result<std::unique_ptr<Store>> Store::Open(const StoreOptions& options, service::Counters* counters,
                                           service::Logger* logger) {
  LDST_RETURN_IF_ERROR(ValidateStoreOptions(options));
  LDST_ASSIGN_OR_RETURN(sqlite::Database writer, OpenStoreFile(options.path, options.max_pages));
  LDST_ASSIGN_OR_RETURN(sqlite::Database reader,
                        sqlite::Database::Open(options.path, /*durable=*/true));
  std::unique_ptr<Store> store(new Store(
      options, std::make_unique<StoreDb>(std::move(writer), std::move(reader)), counters));
  LDST_RETURN_IF_ERROR(store->LoadCounts());
  LDST_ASSIGN_OR_RETURN(store->positions_,
                        PositionWriter::Start(store->options_, store->db_.get(),
                                              &store->position_counts_, counters, logger));
  return store;
}

Status Store::LoadCounts() {
  return db_->Read([&](sqlite::Database& r) -> Status {
    LDST_ASSIGN_OR_RETURN(PerTracker positions, CountPerTracker(r, "target_positions"));
    LDST_ASSIGN_OR_RETURN(PerTracker gaps, CountPerTracker(r, "position_gaps"));
    position_counts_.Reset(std::move(positions));
    gap_counts_.Reset(std::move(gaps));
    return Status::Ok();
  });
}

void Store::Close() {
  if (positions_ != nullptr) positions_->Stop();
}

bool Store::disk_full() const { return db_->disk_full(); }

// ---- Target positions ------------------------------------------------------------------------

void Store::NoteTrackerSeen(const std::string& tracker_id, std::int64_t seen_ns) {
  positions_->queue().NoteSeen(tracker_id, seen_ns);
}

std::uint64_t Store::StoredPositions(const std::string& tracker_id) const {
  return position_counts_.Of(tracker_id);
}

bool Store::EnqueuePosition(PositionRecord position) {
  return positions_->queue().Push(std::move(position));
}

std::size_t Store::EnqueuePositions(std::vector<PositionRecord>* positions) {
  return positions_->queue().PushAll(positions);
}

void Store::Flush() { positions_->queue().Flush(); }
Result<std::int64_t> Store::PruneNow() { return positions_->PruneNow(); }
std::size_t Store::queued() const { return positions_->queue().queued(); }
std::uint64_t Store::enqueued() const { return positions_->queue().enqueued(); }
std::uint64_t Store::done() const { return positions_->queue().done(); }
LatencySnapshot Store::batch_latency() const { return positions_->batch_latency(); }

Result<std::vector<PositionRow>> Store::QueryPositions(const PositionQuery& q) {
  // The keyset (stamp_ns, id) continues after the previous page; without one, the range
  // starts at start_ns. Index: positions_by_target_time or positions_by_tracker_time, whose
  // implicit trailing rowid gives the (stamp_ns, id) order.
  const std::int64_t from = q.has_after ? std::max(q.after_stamp_ns, q.start_ns) : q.start_ns;
  const std::int64_t after_id =
      q.has_after && q.after_stamp_ns >= q.start_ns ? q.after_id : INT64_MIN;
  std::string sql =
      std::string("SELECT ") + kPositionColumns + " FROM target_positions WHERE tracker_id = ?1";
  if (!q.target_id.empty()) sql += " AND target_id = ?6";
  sql +=
      " AND stamp_ns >= ?2 AND stamp_ns < ?3 AND (stamp_ns > ?2 OR id > ?4) ORDER BY stamp_ns, id "
      "LIMIT ?5";
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<PositionRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s, r.Prepare(sql));
    s.Bind(1, q.tracker_id).Bind(2, from).Bind(3, q.end_ns).Bind(4, after_id);
    s.Bind(5, static_cast<std::int64_t>(q.limit));
    if (!q.target_id.empty()) s.Bind(6, q.target_id);
    return s.Rows(PositionFrom, static_cast<std::size_t>(std::max(0, q.limit)));
  });
}

}  // namespace ldst::gateway
