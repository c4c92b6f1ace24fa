#pragma once
// The queue of target positions waiting for the gateway store's writer thread
// (store_positions.hpp): bounded, with the trackers seen since the last batch, and the counts
// that let a caller wait until what it queued is written (Flush).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "gateway/position.hpp"
#include "service/counters.hpp"

namespace ldst::gateway {

class PositionQueue {
 public:
  /// A batch is due at `flush_rows` positions; beyond `max_rows` waiting, positions are dropped
  /// and counted (positions_store_dropped).
  PositionQueue(std::int64_t flush_rows, std::int64_t max_rows, service::Counters* counters)
      : flush_rows_(flush_rows), max_rows_(max_rows), counters_(counters) {}

  /// Queues one; false when the queue is full or stopped (dropped, counted).
  bool Push(PositionRecord position);
  /// Queues what fits, moving it out of `positions` (what is left was dropped, counted).
  std::size_t PushAll(std::vector<PositionRecord>* positions);
  /// Remembers that a tracker was seen; handed to the writer with the next batch.
  void NoteSeen(const std::string& tracker_id, std::int64_t seen_ns);

  /// The writer thread: waits at most `interval` for a batch to be due (flush_rows queued, a
  /// Flush() or Stop()), then moves out everything queued and seen. Returns whether Stop() was
  /// called.
  bool Take(std::chrono::milliseconds interval, std::vector<PositionRecord>* batch,
            std::map<std::string, std::int64_t>* seen);
  /// The writer thread is done with `count` taken positions (written, ignored or failed).
  void Done(std::uint64_t count);
  /// The writer thread, after a Take() that returned true: when nothing is left, marks the
  /// writer finished (Flush() waits no more) and returns true.
  bool FinishIfDrained();

  /// Blocks until every position queued before the call is done, or the writer finished.
  void Flush();
  /// Stops accepting positions and wakes the writer; false when stopped before.
  bool Stop();

  std::size_t queued() const;
  std::uint64_t enqueued() const;  ///< positions ever queued
  std::uint64_t done() const;      ///< of those, the ones the writer is done with

 private:
  bool Due() const { return static_cast<std::int64_t>(queue_.size()) >= flush_rows_; }

  const std::int64_t flush_rows_;
  const std::int64_t max_rows_;
  service::Counters* counters_;
  mutable std::mutex mutex_;
  std::condition_variable wake_cv_;     // the writer waits on it
  std::condition_variable flushed_cv_;  // Flush() waits on it
  std::vector<PositionRecord> queue_;
  std::map<std::string, std::int64_t> seen_;
  std::uint64_t enqueued_ = 0;
  std::uint64_t done_ = 0;
  bool stopping_ = false;
  bool flush_requested_ = false;
  bool writer_done_ = false;
};

}  // namespace ldst::gateway
