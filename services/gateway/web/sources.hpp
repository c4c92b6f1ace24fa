#pragma once
// What feeds the live feed: a thread reading StreamTargetPositions (every tracker) through the
// in-process channel, and a thread that every 250 ms sends the trackers (ListTrackers plus the
// observer poses the gateway keeps) and the newest runs (ListCalibrationRuns trackers/-) when
// they changed.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "gateway/web/feed.hpp"
#include "ldst/v1/ldst.grpc.pb.h"

namespace ldst::gateway {

class Core;

/// The observer poses of the trackers, {"tracker-1": {"lat_deg", "lon_deg", "height_m",
/// "heading_deg", "time_ns"}}.
std::string PosesJson(const Core& core);

class FeedSources {
 public:
  FeedSources(Core* core, std::shared_ptr<grpc::Channel> channel, EventFeed* feed);
  ~FeedSources();  // Stop()
  void Stop();

 private:
  void ReadPositions();
  void PollSnapshots();

  Core* core_;
  std::unique_ptr<v1::TrackerApi::Stub> stub_;
  EventFeed* feed_;
  std::mutex mutex_;
  std::condition_variable stopping_;
  bool stop_ = false;
  grpc::ClientContext* stream_context_ = nullptr;  // under mutex_; cancelled by Stop()
  std::thread positions_, snapshots_;
};

}  // namespace ldst::gateway
