#include "gateway/store_positions.hpp"

#include <chrono>

#include "base/status_macros.hpp"
#include "messages/row_major.hpp"

namespace ldst::gateway {

PositionWriter::PositionWriter(const StoreOptions& options, StoreDb* db, TrackerCounts* counts,
                               service::Counters* counters, service::Logger* logger)
    : options_(options),
      db_(db),
      counts_(counts),
      counters_(counters),
      logger_(logger),
      queue_(options.flush_rows, options.queue_max_rows, counters) {}

Result<std::unique_ptr<PositionWriter>> PositionWriter::Start(const StoreOptions& options,
                                                              StoreDb* db, TrackerCounts* counts,
                                                              service::Counters* counters,
                                                              service::Logger* logger) {
  std::unique_ptr<PositionWriter> writer(new PositionWriter(options, db, counts, counters, logger));
  LDST_RETURN_IF_ERROR(db->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(
        writer->insert_position_,
        w.Prepare("INSERT OR IGNORE INTO target_positions (tracker_id, target_id, stamp_ns, "
                  "lat_deg, lon_deg, height_m, ecef_x_m, ecef_y_m, ecef_z_m, cov_enu_m2, "
                  "calibration_id, calibration_version, flags, observation_sequence) VALUES (?1, "
                  "?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)"));
    LDST_ASSIGN_OR_RETURN(
        writer->upsert_seen_,
        w.Prepare("INSERT INTO trackers (tracker_id, last_seen_ns) VALUES (?1, ?2) ON CONFLICT "
                  "(tracker_id) DO UPDATE SET last_seen_ns = max(last_seen_ns, "
                  "excluded.last_seen_ns)"));
    return Status::Ok();
  }));
  writer->thread_ = std::thread([raw = writer.get()] { raw->Loop(); });
  return writer;
}

void PositionWriter::Stop() {
  if (queue_.Stop() && thread_.joinable()) thread_.join();
}

Result<std::int64_t> PositionWriter::PruneNow() {
  queue_.Flush();
  return Prune();
}

void PositionWriter::Loop() {
  using Clock = std::chrono::steady_clock;
  const auto interval = std::chrono::milliseconds(options_.flush_interval_ms);
  const auto prune_interval = std::chrono::milliseconds(options_.retention.prune_interval_ms);
  const bool prune = options_.retention.max_age_s > 0 || options_.retention.max_rows > 0;
  auto next_prune = Clock::now() + prune_interval;
  std::vector<PositionRecord> batch;
  std::map<std::string, std::int64_t> seen;
  for (;;) {
    // A batch waits for flush_rows positions, at most flush_interval_ms.
    const bool stop = queue_.Take(interval, &batch, &seen);
    const std::uint64_t count = batch.size();
    if (!batch.empty() || !seen.empty()) {
      const auto started = Clock::now();
      const Status s = WriteBatch(batch, seen);
      batch_latency_.Observe(std::chrono::duration<double>(Clock::now() - started).count());
      if (!s.ok()) {
        if (counters_ != nullptr) counters_->Increment("positions_store_failed", count);
        if (logger_ != nullptr)
          logger_->Error("store_batch_failed",
                         {{"rows", static_cast<double>(count)}, {"reason", s.ToString()}});
      }
    }
    batch.clear();
    seen.clear();
    queue_.Done(count);
    if (prune && (Clock::now() >= next_prune || stop)) {
      Result<std::int64_t> deleted = Prune();
      if (!deleted.ok() && logger_ != nullptr)
        logger_->Error("store_prune_failed", {{"reason", deleted.status().ToString()}});
      // A pass that hit its bound continues soon; otherwise wait a full interval.
      const bool more = deleted.ok() && *deleted >= kPrunePassMax;
      next_prune = Clock::now() + (more ? interval : prune_interval);
    }
    if (stop && queue_.FinishIfDrained()) break;
  }
}

Status PositionWriter::WriteBatch(const std::vector<PositionRecord>& batch,
                                  const std::map<std::string, std::int64_t>& seen) {
  std::map<std::string, std::uint64_t> added;
  std::uint64_t stored = 0;
  LDST_RETURN_IF_ERROR(db_->Write([&](sqlite::Database& w) -> Status {
    LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(w));
    double cov[9];
    for (const PositionRecord& p : batch) {
      sqlite::Statement& s = insert_position_;
      s.Bind(1, p.tracker_id).Bind(2, p.target_id).Bind(3, p.stamp_ns);
      s.Bind(4, p.lat_deg).Bind(5, p.lon_deg).Bind(6, p.height_m);
      s.Bind(7, p.ecef_m.x()).Bind(8, p.ecef_m.y()).Bind(9, p.ecef_m.z());
      msg::ToRowMajor(p.cov_enu_m2, cov);
      s.BindDoubles(10, cov, 9).Bind(11, p.calibration_id);
      s.Bind(12, p.calibration_version).Bind(13, static_cast<std::int64_t>(p.flags));
      s.Bind(14, static_cast<std::int64_t>(p.observation_sequence));
      LDST_RETURN_IF_ERROR(s.Run());
      if (w.Changes() == 0) continue;  // stored before (a replay): ignored
      ++added[p.tracker_id];
      ++stored;
    }
    for (const auto& [tracker, ns] : seen) {
      upsert_seen_.Bind(1, tracker).Bind(2, ns);
      LDST_RETURN_IF_ERROR(upsert_seen_.Run());
    }
    return tx.Commit();
  }));
  counts_->Add(added);
  if (counters_ != nullptr) {
    counters_->Increment("positions_stored", stored);
    counters_->Increment("positions_duplicate", batch.size() - stored);
  }
  return Status::Ok();
}

}  // namespace ldst::gateway
