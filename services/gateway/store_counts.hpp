#pragma once
// Rows of the gateway store counted per tracker, kept in memory (committed positions, gap
// records): read by the API and metrics without a query. Thread-safe.

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace ldst::gateway {

class TrackerCounts {
 public:
  /// Replaces every count (what the file holds at open).
  void Reset(std::map<std::string, std::uint64_t> counts) {
    std::lock_guard<std::mutex> lock(mutex_);
    total_ = 0;
    for (const auto& [tracker, n] : counts) total_ += n;
    counts_ = std::move(counts);
  }
  void Add(const std::map<std::string, std::uint64_t>& added) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [tracker, n] : added) {
      counts_[tracker] += n;
      total_ += n;
    }
  }
  /// Subtracts, never below 0.
  void Remove(const std::map<std::string, std::uint64_t>& removed) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [tracker, n] : removed) {
      std::uint64_t& have = counts_[tracker];
      const std::uint64_t k = have >= n ? n : have;
      have -= k;
      total_ -= k;
    }
  }
  std::uint64_t Of(const std::string& tracker) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = counts_.find(tracker);
    return it == counts_.end() ? 0 : it->second;
  }
  std::uint64_t total() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return total_;
  }
  /// The trackers counted above 0.
  std::vector<std::string> Trackers() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    for (const auto& [tracker, n] : counts_)
      if (n > 0) out.push_back(tracker);
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counts_;
  std::uint64_t total_ = 0;
};

}  // namespace ldst::gateway
