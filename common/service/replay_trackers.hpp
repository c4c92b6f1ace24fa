#pragma once
// ReplayTrackers: which trackers an endpoint of the site's replay window (bus/replay_window.hpp)
// carries: the gateway's TargetPosition replay reader, the calibration service's Observation
// replay reader, positioning's TargetPosition writer. DDS keeps any number of trackers
// (bus/qos.cpp), so nothing is refused; but the window's memory bound is sized for max_trackers of
// them, so a tracker beyond that is counted and logged once:
//   counter replay_trackers               distinct trackers seen (at most kMaxRemembered)
//   counter replay_trackers_over_window   trackers seen beyond max_trackers
//   warn    replay_window_trackers_exceeded {tracker_id, trackers, max_trackers, variable}
// Create() logs the window at start-up (info replay_window, with ReplayWindow::Describe()).
// Not thread-safe: the thread that takes (or writes) the samples owns it.

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_set>

#include "bus/replay_window.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::service {

class ReplayTrackers {
 public:
  /// Distinct trackers remembered at most (the largest LDST_REPLAY_MAX_TRACKERS); ids seen
  /// beyond that are counted as over the window each time they are noted.
  static constexpr std::size_t kMaxRemembered = 100000;

  /// Watches an endpoint of `topic` created with `window`; logs the window.
  ReplayTrackers(const bus::ReplayWindow& window, std::string topic, Counters* counters,
                 Logger* logger);

  /// Notes a sample of `tracker_id` taken (or written).
  void Note(std::string_view tracker_id);

  std::size_t trackers() const { return seen_.size(); }

 private:
  bus::ReplayWindow window_;
  std::string topic_;
  Counters* counters_;
  Logger* logger_;
  std::unordered_set<std::string> seen_;
};

}  // namespace ldst::service
