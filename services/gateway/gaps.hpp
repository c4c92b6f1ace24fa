#pragma once
// Gap detection for the stored positions. Every TargetPosition names the position its
// publisher sent for the same tracker just before it (previous_observation_sequence). When that
// predecessor is neither received in this session nor stored a settle time after its successor
// arrived (and after the store wrote everything queued until then), the positions in between
// were published but never stored: the gateway was down longer than the positioning replay
// window, or its store queue overflowed. Each such hole becomes one gap record (store.hpp
// PositionGapRow, ListPositionGaps in the API, counter position_gaps).
//
// A missing predecessor is also written to the store (pending_gaps, Save) before the position
// that named it is queued: a gateway killed within the settle time settles it after its
// restart (Load), instead of leaving a hole that no gap record names.
//
// Used by the DDS loop only (not thread-safe).

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <unordered_set>
#include <vector>

#include "gateway/position.hpp"
#include "gateway/store.hpp"

namespace ldst::gateway {

class GapDetector {
 public:
  using Clock = std::chrono::steady_clock;
  /// `settle`: how long a missing predecessor may still arrive (replays come out of order
  /// across targets) before the store is asked.
  explicit GapDetector(std::chrono::milliseconds settle) : settle_(settle) {}

  /// The predecessors a killed gateway left pending in `store`: each is settled a settle time
  /// from `now`, as one found missing now.
  Status Load(Store& store, Clock::time_point now);
  /// A position that is about to be queued for the store; `queued_mark` = Store::enqueued()
  /// after it. Call Save before queueing it.
  void Note(const PositionRecord& position, std::uint64_t queued_mark, Clock::time_point now);
  /// Writes the predecessors the Note calls since the last Save found missing.
  Status Save(Store& store);
  /// Un-notes a position that was not queued after all (the store dropped it).
  void Forget(const PositionRecord& position);
  /// Settles the missing predecessors whose time is up: those stored are dropped, the others
  /// recorded as gaps in `store` (a loaded one only when the position that named it is stored:
  /// else the replay after the restart bounds the hole). Returns the gaps recorded.
  Result<std::vector<PositionGapRow>> Check(Store& store, Clock::time_point now);

 private:
  struct Pending {
    std::uint64_t next_sequence = 0;
    std::int64_t next_stamp_ns = 0;
    std::uint64_t queued_mark = 0;
    Clock::time_point since;
    bool loaded = false;  // left by an earlier run (Load)
  };
  struct TrackerState {
    std::unordered_set<std::uint64_t> seen;  // sequences received, the newest kSeenWindow
    std::deque<std::uint64_t> order;
    std::map<std::uint64_t, Pending> pending;  // missing predecessor -> its successor
  };
  static constexpr std::size_t kSeenWindow = 1 << 17;

  const std::chrono::milliseconds settle_;
  std::map<std::string, TrackerState, std::less<>> trackers_;
  std::vector<PendingGapRow> unsaved_;                          // found missing since Save
  std::vector<std::pair<std::string, std::uint64_t>> arrived_;  // pending ones that came
};

}  // namespace ldst::gateway
