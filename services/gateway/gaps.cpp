#include "gateway/gaps.hpp"

#include "messages/messages.hpp"

namespace ldst::gateway {

void GapDetector::Note(const PositionRecord& p, std::uint64_t queued_mark, Clock::time_point now) {
  auto it = trackers_.find(p.tracker_id);
  if (it == trackers_.end()) it = trackers_.emplace(p.tracker_id, TrackerState{}).first;
  TrackerState& t = it->second;
  if (t.seen.insert(p.observation_sequence).second) {
    t.order.push_back(p.observation_sequence);
    if (t.order.size() > kSeenWindow) {
      t.seen.erase(t.order.front());
      t.order.pop_front();
    }
  }
  if (t.pending.erase(p.observation_sequence) != 0)
    arrived_.emplace_back(p.tracker_id, p.observation_sequence);
  const std::uint64_t previous = p.previous_observation_sequence;
  if (previous == 0 || t.seen.count(previous) != 0 || t.pending.count(previous) != 0) return;
  t.pending.emplace(previous, Pending{p.observation_sequence, p.stamp_ns, queued_mark, now});
  unsaved_.push_back(PendingGapRow{p.tracker_id, previous, p.observation_sequence, p.stamp_ns});
}

Status GapDetector::Save(Store& store) {
  if (Status s = store.SavePendingGaps(unsaved_); !s.ok()) return s;
  unsaved_.clear();
  return Status::Ok();
}

Status GapDetector::Load(Store& store, Clock::time_point now) {
  Result<std::vector<PendingGapRow>> rows = store.LoadPendingGaps();
  if (!rows.ok()) return rows.status();
  for (const PendingGapRow& row : *rows) {
    TrackerState& t = trackers_[row.tracker_id];
    t.pending.emplace(row.lost_sequence,
                      Pending{row.next_sequence, row.next_stamp_ns, 0, now, /*loaded=*/true});
  }
  return Status::Ok();
}

void GapDetector::Forget(const PositionRecord& p) {
  auto it = trackers_.find(p.tracker_id);
  if (it != trackers_.end()) it->second.seen.erase(p.observation_sequence);
}

Result<std::vector<PositionGapRow>> GapDetector::Check(Store& store, Clock::time_point now) {
  std::vector<PositionGapRow> recorded;
  // Pending rows of predecessors that arrived, and of those found stored below.
  std::vector<std::pair<std::string, std::uint64_t>> settled = std::move(arrived_);
  arrived_.clear();
  const std::uint64_t done = store.done();
  for (auto& [tracker, t] : trackers_) {
    for (auto it = t.pending.begin(); it != t.pending.end();) {
      const auto& [previous, pending] = *it;
      if (now - pending.since < settle_ || done < pending.queued_mark) {
        ++it;
        continue;
      }
      Result<bool> stored = store.HasPosition(tracker, previous);
      if (!stored.ok()) return stored.status();
      bool lost = !*stored;
      if (lost && pending.loaded) {
        // Left by a gateway killed before the position that named it was stored: then no
        // stored position bounds this hole from above, and the replay's first position after
        // the restart marks it instead.
        Result<bool> next_stored = store.HasPosition(tracker, pending.next_sequence);
        if (!next_stored.ok()) return next_stored.status();
        lost = *next_stored;
      }
      if (!lost) {
        settled.emplace_back(tracker, previous);
      } else {
        Result<std::optional<PositionRecord>> before =
            store.LastPositionBefore(tracker, pending.next_stamp_ns);
        if (!before.ok()) return before.status();
        PositionGapRow gap;
        gap.tracker_id = tracker;
        if (before->has_value()) {
          gap.start_ns = (*before)->stamp_ns;
          gap.last_stored_sequence = (*before)->observation_sequence;
        }
        gap.end_ns = pending.next_stamp_ns;
        gap.next_sequence = pending.next_sequence;
        gap.lost_sequence = previous;
        gap.detect_ns = msg::NowNs();
        if (Status s = store.RecordGap(&gap); !s.ok()) return s;
        recorded.push_back(std::move(gap));
      }
      it = t.pending.erase(it);
    }
  }
  if (Status s = store.DropPendingGaps(settled); !s.ok()) return s;
  return recorded;
}

}  // namespace ldst::gateway
