#pragma once
// Per-uid rate limit of CoT events, by the events' own time (the sighting's stamp): an event of
// a uid passes when it is at least min_interval_ns after the last one that passed for that uid;
// an older or closer one is refused (the caller counts it, cot_rate_limited). The clock is the
// stamp, not the wall clock, so the limit is exact whatever the delivery jitter; a replay at
// --speed N passes N times as many events per wall-clock second.

#include <cstdint>
#include <map>
#include <string>

namespace ldst::cot {

class RateLimiter {
 public:
  /// At most this many uids are remembered; past it the table starts over (counted by resets()).
  static constexpr std::size_t kMaxUids = 100000;

  explicit RateLimiter(std::int64_t min_interval_ns) : min_interval_ns_(min_interval_ns) {}

  /// True (and remembered) when an event of `uid` at `stamp_ns` may go out.
  bool Allow(const std::string& uid, std::int64_t stamp_ns) {
    auto it = last_ns_.find(uid);
    if (it == last_ns_.end()) {
      if (last_ns_.size() >= kMaxUids) {
        last_ns_.clear();
        ++resets_;
      }
      last_ns_.emplace(uid, stamp_ns);
      return true;
    }
    if (stamp_ns - it->second < min_interval_ns_) return false;
    it->second = stamp_ns;
    return true;
  }
  std::uint64_t resets() const { return resets_; }

 private:
  std::int64_t min_interval_ns_;
  std::map<std::string, std::int64_t> last_ns_;
  std::uint64_t resets_ = 0;
};

}  // namespace ldst::cot
