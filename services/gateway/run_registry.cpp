#include "gateway/run_registry.hpp"

#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"

namespace ldst::gateway {

std::string NameOf(const RunRow& row) {
  return KindOf(row) == RunKind::kTracker ? RunName(row.tracker_id, row.run_id)
                                          : NetworkRunName(row.run_id);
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
    const std::string name =
        active != active_.end() ? NameOf(active->second.row) : RunName(tracker_id, it->second);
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
  if (KindOf(row) == RunKind::kNetwork) return;  // network runs have no watchers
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
