#include "gateway/streams.hpp"

#include "bus/strings.hpp"
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"

namespace ldst::gateway {

// ---- PositionStream --------------------------------------------------------------------------

PositionStream::PositionStream(grpc::CallbackServerContext* context, PositionHub* hub,
                               std::string tracker_id, std::string target_id,
                               std::size_t queue_depth, service::Counters* counters)
    : context_(context),
      hub_(hub),
      tracker_id_(std::move(tracker_id)),
      target_id_(std::move(target_id)),
      queue_depth_(std::max<std::size_t>(1, queue_depth)),
      counters_(counters) {
  if (counters_ != nullptr) counters_->Increment("streams_opened");
  // Send the initial metadata now so a client sees the stream open before the first position.
  StartSendInitialMetadata();
  if (!hub_->Add(this)) {
    std::lock_guard<std::mutex> lock(mutex_);
    FinishLocked({grpc::StatusCode::UNAVAILABLE, "the gateway is shutting down"});
  }
}

bool PositionStream::Matches(std::string_view tracker_id, std::string_view target_id) const {
  return (tracker_id_.empty() || tracker_id_ == tracker_id) &&
         (target_id_.empty() || target_id_ == target_id);
}

void PositionStream::Push(const v1::TargetPosition& position) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  if (queue_.size() >= queue_depth_) {
    queue_.pop_front();
    ++dropped_;
    if (counters_ != nullptr) counters_->Increment("stream_positions_dropped");
  }
  EnqueueLocked(position);
}

void PositionStream::BeforeFinishLocked() {
  context_->AddTrailingMetadata("ldst-dropped-positions", std::to_string(dropped_));
}

void PositionStream::OnDone() {
  hub_->Remove(this);  // after this, the hub never touches the stream again
  // streams_opened - streams_closed = streams open now (a client that vanished is closed once
  // gRPC notices, i.e. when its connection or call is gone).
  if (counters_ != nullptr) counters_->Increment("streams_closed");
  delete this;
}

// ---- PositionHub -----------------------------------------------------------------------------

bool PositionHub::Add(PositionStream* stream) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return false;
  streams_.insert(stream);
  return true;
}

void PositionHub::Remove(PositionStream* stream) {
  std::lock_guard<std::mutex> lock(mutex_);
  streams_.erase(stream);
}

std::size_t PositionHub::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return streams_.size();
}

void PositionHub::Publish(const PositionRecord& sample) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (streams_.empty()) return;
  std::optional<v1::TargetPosition> proto;
  for (PositionStream* stream : streams_) {
    if (!stream->Matches(sample.tracker_id, sample.target_id)) continue;
    if (!proto) proto = ToProto(sample);
    stream->Push(*proto);
  }
}

void PositionHub::CloseAll(const grpc::Status& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  for (PositionStream* stream : streams_) stream->Close(status);
}

}  // namespace ldst::gateway
