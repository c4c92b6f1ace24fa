#pragma once
// StreamTargetPositions on the gRPC callback API (the other stream, WatchCalibrationRun, is
// run_registry.hpp's).
//
//  * PositionHub + PositionStream: the DDS loop hands every received
//    TargetPosition to the hub, which copies it into the queue of each matching stream and
//    returns at once. Each stream writes one message at a time from its own bounded queue; when
//    a client reads too slowly the queue drops its oldest positions (counted per stream, in the
//    trailing metadata "ldst-dropped-positions", and in the gateway counter
//    stream_positions_dropped), so a slow client never blocks the DDS loop or other clients.
//    Counters streams_opened and streams_closed: their difference is the streams open now.

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <set>
#include <string>

#include <grpcpp/grpcpp.h>

#include "gateway/queued_writer.hpp"
#include "gateway/store.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "service/counters.hpp"

namespace ldst::gateway {

class PositionHub;

class PositionStream : public QueuedWriter<v1::TargetPosition> {
 public:
  /// Registers itself with the hub. tracker_id / target_id "" = all.
  PositionStream(grpc::CallbackServerContext* context, PositionHub* hub, std::string tracker_id,
                 std::string target_id, std::size_t queue_depth, service::Counters* counters);

  bool Matches(std::string_view tracker_id, std::string_view target_id) const;
  /// Queues one position (drops the oldest queued one when full). Never blocks on the client.
  void Push(const v1::TargetPosition& position);

  void OnDone() override;

 private:
  void BeforeFinishLocked() override;  // the drop count goes into the trailers

  grpc::CallbackServerContext* context_;
  PositionHub* hub_;
  const std::string tracker_id_, target_id_;
  const std::size_t queue_depth_;
  service::Counters* counters_;
  std::uint64_t dropped_ = 0;
};

class PositionHub {
 public:
  // The stream counters (streams_opened, ...) are each PositionStream's, not the hub's.
  /// Converts the sample once and queues it on every matching stream.
  void Publish(const PositionRecord& position);
  /// Ends every stream (shutdown); later Add()s are finished at once.
  void CloseAll(const grpc::Status& status);
  std::size_t size() const;

 private:
  friend class PositionStream;
  /// false when the hub is closed (the stream is then finished by the caller).
  bool Add(PositionStream* stream);
  void Remove(PositionStream* stream);

  mutable std::mutex mutex_;
  std::set<PositionStream*> streams_;
  bool closed_ = false;
};

}  // namespace ldst::gateway
