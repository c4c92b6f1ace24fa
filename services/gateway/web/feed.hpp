#pragma once
// The web view's live feed (Server-Sent Events on /api/v1/events), bounded per client like the
// gRPC streams (gateway/streams.hpp). Each client's feed is fed by gRPC calls made with that
// client's own credentials (sources.hpp), so the access policy checks every feed as what it is:
//   event "positions": {"dropped": N, "positions": [TargetPosition, ...]} - every position
//                      queued since the last event; a client that reads too slowly loses the
//                      oldest beyond WebOptions::client_queue_depth (N counts them, cumulative
//                      per client; the gateway counter web_positions_dropped sums them);
//   event "trackers":  {"trackers": [Tracker...], "poses": {tracker id: pose}} and
//   event "runs":      {"calibration_runs": [CalibrationRun...]} - the latest state only
//                      (a newer snapshot replaces one not yet sent; nothing is lost).
// Positions carry the proto field names of ldst.v1.TargetPosition (a subset, numbers written
// shortest round-trip, so they equal the gRPC API's doubles).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "ldst/v1/ldst.pb.h"
#include "service/counters.hpp"

namespace ldst::gateway {

/// One live-feed client's queue.
class FeedClient {
 public:
  explicit FeedClient(std::size_t depth) : depth_(depth) {}
  /// Queues one position's JSON; the oldest goes (counted) when the queue is full.
  /// Returns true when one was dropped.
  bool PushPosition(std::string json);
  /// Replaces the pending snapshot of an event kind.
  void PushSnapshot(const std::string& event, std::string json);
  void Close();
  /// Waits up to `wait` for something to send and writes it as SSE frames into `frame` (a
  /// keep-alive comment when nothing came). false once the client is closed.
  bool Next(std::string* frame, std::chrono::milliseconds wait);

 private:
  const std::size_t depth_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::string> positions_;
  std::map<std::string, std::string> snapshots_;
  std::uint64_t dropped_ = 0;
  bool closed_ = false;
};

/// The connected clients: at most max_clients at once.
class EventFeed {
 public:
  EventFeed(std::size_t max_clients, std::size_t depth, service::Counters* counters)
      : max_clients_(max_clients), depth_(depth), counters_(counters) {}
  /// A new client, or nullptr when max_clients are connected or the feed is closed.
  std::shared_ptr<FeedClient> Add();
  void Remove(const std::shared_ptr<FeedClient>& client);
  /// Ends every client (shutdown); later Add()s fail.
  void Close();
  std::size_t size() const;

 private:
  const std::size_t max_clients_, depth_;
  service::Counters* counters_;
  mutable std::mutex mutex_;
  std::set<std::shared_ptr<FeedClient>> clients_;
  bool closed_ = false;
};

/// The compact JSON of a position the feed sends.
std::string PositionJson(const v1::TargetPosition& p);

}  // namespace ldst::gateway
