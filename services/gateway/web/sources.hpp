#pragma once
// What feeds one live-feed client: a thread reading StreamTargetPositions (every tracker) through
// the in-process channel, and a thread that every 250 ms sends the trackers (ListTrackers plus
// the observer poses the gateway keeps) and the newest runs (ListCalibrationRuns trackers/-)
// when they changed. Every call carries the client's Authorization value, so the gRPC layer
// checks (and counts) it as that caller's.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "gateway/web/feed.hpp"
#include "gateway/web/parts.hpp"
#include "ldst/v1/ldst.grpc.pb.h"

namespace ldst::gateway {

/// The observer poses of the trackers, {"tracker-1": {"lat_deg", "lon_deg", "height_m",
/// "heading_deg", "time_ns"}}.
std::string PosesJson(const TrackerDirectory& trackers);

class FeedSources {
 public:
  FeedSources(const WebParts& parts, std::shared_ptr<grpc::Channel> channel,
              std::shared_ptr<FeedClient> client, std::string authorization);
  ~FeedSources();  // Stop()
  void Stop();

 private:
  void ReadPositions();
  void PollSnapshots();

  const TrackerDirectory* trackers_;
  service::Counters* counters_;
  service::Logger* logger_;
  std::unique_ptr<v1::TrackerApi::Stub> stub_;
  /// A context for a call of this client (deadline, Authorization).
  void Prepare(grpc::ClientContext* context) const;

  std::shared_ptr<FeedClient> client_;
  const std::string authorization_;
  std::mutex mutex_;
  std::condition_variable stopping_;
  bool stop_ = false;
  grpc::ClientContext* stream_context_ = nullptr;  // under mutex_; cancelled by Stop()
  std::thread positions_, snapshots_;
};

}  // namespace ldst::gateway
