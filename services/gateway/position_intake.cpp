#include "gateway/position_intake.hpp"

#include <algorithm>
#include <map>

#include "messages/messages.hpp"

namespace ldst::gateway {

using Clock = std::chrono::steady_clock;

Status PositionIntake::Load() { return gaps_.Load(*store_, Clock::now()); }

void PositionIntake::Accept(std::vector<PositionRecord> batch) {
  if (batch.empty()) return;
  counters_->Increment("positions_received", batch.size());
  std::stable_sort(
      batch.begin(), batch.end(),
      [](const PositionRecord& a, const PositionRecord& b) { return a.stamp_ns < b.stamp_ns; });
  const std::int64_t now = msg::NowNs();
  std::map<std::string, std::int64_t> seen;
  for (const PositionRecord& p : batch) {
    hub_->Publish(p);
    if (seen.find(p.tracker_id) == seen.end()) seen.emplace(p.tracker_id, now);
  }
  // Gap detection: a position counts as received once queued; one the store dropped (queue
  // full) is forgotten again, so its successor marks a gap.
  const std::uint64_t before = store_->enqueued();
  const auto steady = Clock::now();
  for (std::size_t i = 0; i < batch.size(); ++i) gaps_.Note(batch[i], before + i + 1, steady);
  if (Status s = gaps_.Save(*store_); !s.ok()) {
    counters_->Increment("gap_save_failures");
    logger_->Error("gap_save_failed", {{"reason", s.ToString()}});
  }
  store_->EnqueuePositions(&batch);
  for (const PositionRecord& dropped : batch) gaps_.Forget(dropped);
  for (const auto& [tracker, ns] : seen) trackers_->See(tracker, ns);
}

void PositionIntake::CheckGaps() {
  const auto now = Clock::now();
  if (now < next_gap_check_) return;
  next_gap_check_ = now + std::chrono::milliseconds(500);
  Result<std::vector<PositionGapRow>> gaps = gaps_.Check(*store_, now);
  if (!gaps.ok()) {
    logger_->Error("gap_check_failed", {{"reason", gaps.status().ToString()}});
    return;
  }
  for (const PositionGapRow& g : *gaps) {
    logger_->Warn("position_gap",
                  {{"tracker_id", g.tracker_id},
                   {"start_ns", static_cast<double>(g.start_ns)},
                   {"end_ns", static_cast<double>(g.end_ns)},
                   {"last_stored_sequence", static_cast<double>(g.last_stored_sequence)},
                   {"next_sequence", static_cast<double>(g.next_sequence)}});
  }
}

}  // namespace ldst::gateway
