#include "gateway/store_queue.hpp"

#include <algorithm>
#include <iterator>

namespace ldst::gateway {

bool PositionQueue::Push(PositionRecord position) {
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ || static_cast<std::int64_t>(queue_.size()) >= max_rows_) {
      if (counters_ != nullptr) counters_->Increment("positions_store_dropped");
      return false;
    }
    queue_.push_back(std::move(position));
    ++enqueued_;
    wake = Due();
  }
  if (wake) wake_cv_.notify_one();
  return true;
}

std::size_t PositionQueue::PushAll(std::vector<PositionRecord>* positions) {
  std::size_t accepted = 0;
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stopping_) {
      const std::size_t room = static_cast<std::size_t>(
          std::max<std::int64_t>(0, max_rows_ - static_cast<std::int64_t>(queue_.size())));
      accepted = std::min(room, positions->size());
      const auto end = positions->begin() + static_cast<std::ptrdiff_t>(accepted);
      queue_.insert(queue_.end(), std::make_move_iterator(positions->begin()),
                    std::make_move_iterator(end));
      positions->erase(positions->begin(), end);
      enqueued_ += accepted;
    }
    wake = Due();
  }
  if (!positions->empty() && counters_ != nullptr)
    counters_->Increment("positions_store_dropped", positions->size());
  if (wake) wake_cv_.notify_one();
  return accepted;
}

void PositionQueue::NoteSeen(const std::string& tracker_id, std::int64_t seen_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::int64_t& last = seen_[tracker_id];
  last = std::max(last, seen_ns);
}

bool PositionQueue::Take(std::chrono::milliseconds interval, std::vector<PositionRecord>* batch,
                         std::map<std::string, std::int64_t>* seen) {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_cv_.wait_for(lock, interval, [&] { return stopping_ || flush_requested_ || Due(); });
  flush_requested_ = false;
  batch->swap(queue_);
  queue_.clear();
  queue_.reserve(static_cast<std::size_t>(flush_rows_));
  seen->swap(seen_);
  seen_.clear();
  return stopping_;
}

void PositionQueue::Done(std::uint64_t count) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ += count;
  }
  flushed_cv_.notify_all();
}

bool PositionQueue::FinishIfDrained() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!queue_.empty() || !seen_.empty()) return false;
    writer_done_ = true;
  }
  flushed_cv_.notify_all();
  return true;
}

void PositionQueue::Flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t target = enqueued_;
  flush_requested_ = true;
  wake_cv_.notify_one();
  flushed_cv_.wait(lock, [&] { return done_ >= target || writer_done_; });
}

bool PositionQueue::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return false;
    stopping_ = true;
  }
  wake_cv_.notify_all();
  return true;
}

std::size_t PositionQueue::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::uint64_t PositionQueue::enqueued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return enqueued_;
}

std::uint64_t PositionQueue::done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

}  // namespace ldst::gateway
