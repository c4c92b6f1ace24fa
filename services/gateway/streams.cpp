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

// ---- RunWatch --------------------------------------------------------------------------------

RunWatch::RunWatch(RunRegistry* registry, std::string run_id)
    : registry_(registry), run_id_(std::move(run_id)) {}

void RunWatch::Push(const v1::CalibrationRun& run) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_ || terminal_queued_) return;
  // Progress states may be many (collect mode): keep the newest ones when a client lags.
  constexpr std::size_t kMaxQueued = 1000;
  if (queue_.size() >= kMaxQueued) queue_.pop_front();
  if (run.state() == v1::CalibrationRun::SUCCEEDED || run.state() == v1::CalibrationRun::FAILED)
    terminal_queued_ = true;
  EnqueueLocked(run);
}

void RunWatch::OnDrainedLocked() {
  if (terminal_queued_) FinishLocked(grpc::Status::OK);
}

void RunWatch::OnDone() {
  if (registry_ != nullptr) registry_->Unwatch(this);
  delete this;
}

// ---- RunRegistry -----------------------------------------------------------------------------

Status RunRegistry::Reserve(const std::vector<std::string>& trackers, const std::string& run_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return {StatusCode::kUnavailable, "the gateway is shutting down"};
  for (const std::string& tracker_id : trackers) {
    auto it = by_tracker_.find(tracker_id);
    if (it == by_tracker_.end()) continue;
    auto active = active_.find(it->second);
    const std::string state =
        active != active_.end() ? RunStateName(active->second.row.state) : "PENDING";
    const std::string name = active != active_.end() && !active->second.row.trackers.empty()
                                 ? NetworkRunName(it->second)
                                 : RunName(tracker_id, it->second);
    return {StatusCode::kAborted, "tracker " + tracker_id + " already has calibration run " + name +
                                      " in progress (state " + state +
                                      "); watch it or wait for it to end"};
  }
  for (const std::string& tracker_id : trackers) by_tracker_[tracker_id] = run_id;
  return Status::Ok();
}

void RunRegistry::Release(const std::vector<std::string>& trackers, const std::string& run_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string& tracker_id : trackers) {
    auto it = by_tracker_.find(tracker_id);
    if (it != by_tracker_.end() && it->second == run_id) by_tracker_.erase(it);
  }
}

void RunRegistry::Activate(const RunRow& row, std::chrono::steady_clock::time_point deadline) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string& tracker_id : RunTrackers(row)) by_tracker_[tracker_id] = row.run_id;
  active_[row.run_id] = Active{row, deadline, std::chrono::steady_clock::now(), row.state};
}

std::vector<RunRow> RunRegistry::ActiveRows() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<RunRow> rows;
  rows.reserve(active_.size());
  for (const auto& [id, active] : active_) rows.push_back(active.row);
  return rows;
}

std::optional<RunRow> RunRegistry::Get(const std::string& run_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(run_id);
  if (it == active_.end()) return std::nullopt;
  return it->second.row;
}

std::optional<RunRow> RunRegistry::Prepare(const std::string& run_id, const Update& update) const {
  RunRow row;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = active_.find(run_id);
    if (it == active_.end()) return std::nullopt;
    row = it->second.row;
  }
  if (!update(&row)) return std::nullopt;
  return row;
}

bool RunRegistry::ShouldPersist(const std::string& run_id, RunState state,
                                std::chrono::milliseconds every) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(run_id);
  if (it == active_.end()) return false;
  Active& a = it->second;
  const auto now = std::chrono::steady_clock::now();
  if (state == a.persisted_state && !IsTerminal(state) && now - a.persisted < every) return false;
  a.persisted = now;
  a.persisted_state = state;
  return true;
}

void RunRegistry::Commit(const RunRow& row) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(row.run_id);
  if (it == active_.end()) return;
  it->second.row = row;
  if (IsTerminal(row.state)) {
    // The trackers are free for a new run as soon as anyone can see this one ended.
    for (const std::string& tracker_id : RunTrackers(row)) {
      auto t = by_tracker_.find(tracker_id);
      if (t != by_tracker_.end() && t->second == row.run_id) by_tracker_.erase(t);
    }
  }
  if (!row.trackers.empty()) return;  // network runs have no watchers
  const v1::CalibrationRun proto = ToProto(row);
  auto [begin, end] = watchers_.equal_range(row.run_id);
  for (auto w = begin; w != end; ++w) w->second->Push(proto);
}

void RunRegistry::Retire(const std::string& run_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(run_id);
  if (it == active_.end()) return;
  for (const std::string& tracker_id : RunTrackers(it->second.row)) {
    auto t = by_tracker_.find(tracker_id);
    if (t != by_tracker_.end() && t->second == run_id) by_tracker_.erase(t);
  }
  active_.erase(it);
}

std::vector<std::string> RunRegistry::Expired(std::chrono::steady_clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [id, a] : active_)
    if (now >= a.deadline && !IsTerminal(a.row.state)) out.push_back(id);
  return out;
}

bool RunRegistry::Watch(RunWatch* watch) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(watch->run_id());
  if (it == active_.end() || closed_) return false;
  watchers_.emplace(watch->run_id(), watch);
  watch->Push(ToProto(it->second.row));
  return true;
}

void RunRegistry::Unwatch(RunWatch* watch) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto [begin, end] = watchers_.equal_range(watch->run_id());
  for (auto w = begin; w != end; ++w) {
    if (w->second == watch) {
      watchers_.erase(w);
      return;
    }
  }
}

void RunRegistry::CloseAll(const grpc::Status& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  for (auto& [id, watch] : watchers_) watch->Close(status);
}

}  // namespace ldst::gateway
