#pragma once
// The gateway store's target positions (store.hpp): the writer thread that commits the queued
// positions in batches (a transaction every flush_interval_ms or flush_rows rows) and prunes
// them to the retention limits (store_prune.cpp).

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "base/result.hpp"
#include "gateway/latency_histogram.hpp"
#include "gateway/store.hpp"
#include "gateway/store_counts.hpp"
#include "gateway/store_db.hpp"
#include "gateway/store_queue.hpp"

namespace ldst::gateway {

class PositionWriter {
 public:
  /// Prepares the statements and starts the writer thread; `db` and `counts` (the committed
  /// positions per tracker) outlive it.
  static Result<std::unique_ptr<PositionWriter>> Start(const StoreOptions& options, StoreDb* db,
                                                       TrackerCounts* counts,
                                                       service::Counters* counters,
                                                       service::Logger* logger);
  ~PositionWriter() { Stop(); }
  PositionWriter(const PositionWriter&) = delete;
  PositionWriter& operator=(const PositionWriter&) = delete;

  /// Writes what is queued and stops the thread. Idempotent.
  void Stop();
  PositionQueue& queue() { return queue_; }
  const PositionQueue& queue() const { return queue_; }
  /// Runs one pruning pass now, after what is queued is written; returns the rows deleted.
  Result<std::int64_t> PruneNow();
  LatencySnapshot batch_latency() const { return batch_latency_.Snapshot(); }

 private:
  PositionWriter(const StoreOptions& options, StoreDb* db, TrackerCounts* counts,
                 service::Counters* counters, service::Logger* logger);
  void Loop();
  Status WriteBatch(const std::vector<PositionRecord>& batch,
                    const std::map<std::string, std::int64_t>& seen);
  /// store_prune.cpp: at most kPrunePassMax rows per pass, so batches keep flowing.
  Result<std::int64_t> Prune();

  const StoreOptions options_;
  StoreDb* db_;
  TrackerCounts* counts_;
  service::Counters* counters_;
  service::Logger* logger_;
  PositionQueue queue_;
  sqlite::Statement insert_position_;  // on the writer connection: used inside db_->Write
  sqlite::Statement upsert_seen_;
  LatencyHistogram batch_latency_{
      {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5}};
  std::thread thread_;
};

/// Rows per pruning pass (store_prune.cpp); a pass that deletes this many is followed soon.
inline constexpr std::int64_t kPrunePassMax = 200000;

}  // namespace ldst::gateway
