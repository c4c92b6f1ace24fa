#include "gateway/web/sources.hpp"

#include <cmath>

#include <fmt/format.h>

#include "gateway/web/json_api.hpp"
#include "io/json.hpp"

namespace ldst::gateway {
namespace {

constexpr auto kSnapshotEvery = std::chrono::milliseconds(250);
constexpr auto kReconnectAfter = std::chrono::milliseconds(500);
constexpr int kRunsShown = 20;

}  // namespace

std::string PosesJson(const TrackerDirectory& trackers) {
  std::string out = "{";
  for (const auto& [id, info] : trackers.Trackers()) {
    if (!info.pose) continue;
    if (out.size() > 1) out += ',';
    const ObserverPose& p = *info.pose;
    out += fmt::format(
        "{}:{{\"lat_deg\":{},\"lon_deg\":{},\"height_m\":{},\"heading_deg\":{},\"time_ns\":{}}}",
        io::WriteJson(io::JsonValue(id), 0), p.lat_deg, p.lon_deg, p.height_m,
        p.heading_rad * 180.0 / M_PI, p.stamp_ns);
  }
  return out + "}";
}

FeedSources::FeedSources(const WebParts& parts, std::shared_ptr<grpc::Channel> channel,
                         std::shared_ptr<FeedClient> client, std::string authorization)
    : trackers_(parts.trackers),
      counters_(parts.counters),
      logger_(parts.logger),
      stub_(v1::TrackerApi::NewStub(channel)),
      client_(std::move(client)),
      authorization_(std::move(authorization)) {
  positions_ = std::thread([this] { ReadPositions(); });
  snapshots_ = std::thread([this] { PollSnapshots(); });
}

FeedSources::~FeedSources() { Stop(); }

void FeedSources::Prepare(grpc::ClientContext* context) const {
  if (!authorization_.empty()) context->AddMetadata("authorization", authorization_);
}

void FeedSources::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    if (stream_context_ != nullptr) stream_context_->TryCancel();
    stopping_.notify_all();
  }
  if (positions_.joinable()) positions_.join();
  if (snapshots_.joinable()) snapshots_.join();
}

void FeedSources::ReadPositions() {
  for (;;) {
    grpc::ClientContext context;
    Prepare(&context);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      stream_context_ = &context;
    }
    v1::StreamTargetPositionsRequest request;  // every tracker, every target
    std::unique_ptr<grpc::ClientReader<v1::TargetPosition>> reader =
        stub_->StreamTargetPositions(&context, request);
    v1::TargetPosition position;
    while (reader->Read(&position)) {
      if (client_->PushPosition(PositionJson(position)))
        counters_->Increment("web_positions_dropped");
    }
    const grpc::Status status = reader->Finish();
    std::unique_lock<std::mutex> lock(mutex_);
    stream_context_ = nullptr;
    if (!stop_) logger_->Warn("web_position_stream_ended", {{"reason", status.error_message()}});
    if (stopping_.wait_for(lock, kReconnectAfter, [this] { return stop_; })) return;
  }
}

void FeedSources::PollSnapshots() {
  std::string last_trackers, last_runs;
  std::unique_lock<std::mutex> lock(mutex_);
  for (auto wait = std::chrono::milliseconds(0);
       !stopping_.wait_for(lock, wait, [this] { return stop_; }); wait = kSnapshotEvery) {
    lock.unlock();
    const auto deadline = std::chrono::system_clock::now() + std::chrono::seconds(5);
    v1::ListTrackersResponse trackers;
    grpc::ClientContext tracker_context;
    tracker_context.set_deadline(deadline);
    Prepare(&tracker_context);
    if (stub_->ListTrackers(&tracker_context, {}, &trackers).ok()) {
      std::string json = MessageJson(trackers);
      json.pop_back();  // the closing brace: the poses join the same object
      json += ",\"poses\":" + PosesJson(*trackers_) + "}";
      if (json != last_trackers) client_->PushSnapshot("trackers", json);
      last_trackers = std::move(json);
    }
    v1::ListCalibrationRunsRequest runs_request;
    runs_request.set_parent("trackers/-");
    runs_request.set_page_size(kRunsShown);
    v1::ListCalibrationRunsResponse runs;
    grpc::ClientContext runs_context;
    runs_context.set_deadline(deadline);
    Prepare(&runs_context);
    if (stub_->ListCalibrationRuns(&runs_context, runs_request, &runs).ok()) {
      std::string json = MessageJson(runs);
      if (json != last_runs) client_->PushSnapshot("runs", json);
      last_runs = std::move(json);
    }
    lock.lock();
  }
}

}  // namespace ldst::gateway
