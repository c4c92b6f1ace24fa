#include "service/replay_trackers.hpp"

#include <utility>

namespace ldst::service {

ReplayTrackers::ReplayTrackers(const bus::ReplayWindow& window, std::string topic,
                               Counters* counters, Logger* logger)
    : window_(window), topic_(std::move(topic)), counters_(counters), logger_(logger) {
  counters_->Get("replay_trackers");
  counters_->Get("replay_trackers_over_window");
  logger_->Info("replay_window", {{"topic", topic_},
                                  {"window", window_.Describe()},
                                  {"window_s", window_.WindowS()},
                                  {"depth", window_.Depth()},
                                  {"max_trackers", window_.max_trackers},
                                  {"max_mib", static_cast<double>(window_.max_mib)}});
}

void ReplayTrackers::Note(std::string_view tracker_id) {
  if (seen_.size() >= kMaxRemembered && seen_.find(std::string(tracker_id)) == seen_.end()) {
    counters_->Increment("replay_trackers_over_window");
    return;
  }
  if (!seen_.emplace(tracker_id).second) return;
  counters_->Increment("replay_trackers");
  if (seen_.size() <= static_cast<std::size_t>(window_.max_trackers)) return;
  counters_->Increment("replay_trackers_over_window");
  logger_->Warn(
      "replay_window_trackers_exceeded",
      {{"topic", topic_},
       {"tracker_id", std::string(tracker_id)},
       {"trackers", static_cast<double>(seen_.size())},
       {"max_trackers", window_.max_trackers},
       {"variable", bus::kReplayMaxTrackersVariable},
       {"reason", "the replay window's memory bound (" + window_.Describe() +
                      ") is sized for fewer trackers; this tracker's samples are kept, but raise " +
                      bus::kReplayMaxTrackersVariable}});
}

}  // namespace ldst::service
