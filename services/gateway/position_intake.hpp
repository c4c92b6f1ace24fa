#pragma once
// Internal to the gateway: where the TargetPositions taken off the bus go, in one call per wake
// of the DDS loop (Accept): to the live streams (PositionHub), through gap detection
// (gaps.hpp: noted, saved, then forgotten again when the store's queue dropped them) into the
// store's write queue, and their trackers into the directory. DDS loop only.

#include <chrono>
#include <vector>

#include "gateway/gaps.hpp"
#include "gateway/position.hpp"
#include "gateway/store.hpp"
#include "gateway/streams.hpp"
#include "gateway/tracker_directory.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

class PositionIntake {
 public:
  PositionIntake(Store* store, PositionHub* hub, TrackerDirectory* trackers,
                 service::Counters* counters, service::Logger* logger)
      : store_(store), hub_(hub), trackers_(trackers), counters_(counters), logger_(logger) {}

  /// The gaps an earlier run left pending (start-up).
  Status Load();
  /// One wake's positions, in any order: put in stamp order (one take hands samples out grouped
  /// by instance, so a later take of the same wake may hold older samples than an earlier one),
  /// then streamed, noted for gap detection, queued for the store and their trackers seen.
  void Accept(std::vector<PositionRecord> batch);
  /// Records the gaps settled by now (at most every 500 ms), each logged (position_gap).
  void CheckGaps();

 private:
  Store* store_;
  PositionHub* hub_;
  TrackerDirectory* trackers_;
  service::Counters* counters_;
  service::Logger* logger_;
  GapDetector gaps_{std::chrono::milliseconds(2000)};
  std::chrono::steady_clock::time_point next_gap_check_;
};

}  // namespace ldst::gateway
