#pragma once
// A latency histogram with fixed bucket bounds in seconds (Prometheus-style, not cumulative in
// memory); Observe from any thread, Snapshot for /metrics (web/metrics.hpp).

#include <cstdint>
#include <mutex>
#include <vector>

namespace ldst::gateway {

struct LatencySnapshot {
  std::vector<double> bounds_s;       ///< upper bounds, rising
  std::vector<std::uint64_t> counts;  ///< per bucket, bounds_s.size() + 1 (the last: above all)
  double sum_s = 0.0;
};

class LatencyHistogram {
 public:
  explicit LatencyHistogram(std::vector<double> bounds_s)
      : bounds_s_(std::move(bounds_s)), counts_(bounds_s_.size() + 1, 0) {}

  void Observe(double seconds) {
    std::size_t i = 0;
    while (i < bounds_s_.size() && seconds > bounds_s_[i]) ++i;
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_[i];
    sum_s_ += seconds;
  }

  LatencySnapshot Snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {bounds_s_, counts_, sum_s_};
  }

 private:
  const std::vector<double> bounds_s_;
  mutable std::mutex mutex_;
  std::vector<std::uint64_t> counts_;
  double sum_s_ = 0.0;
};

}  // namespace ldst::gateway
