#include "bus_outputs.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace ldst::ingest {
namespace {

// Creates an entity into `slot`, or returns why it failed.
template <class T, class Made>
Status Make(std::optional<T>* slot, Made made) {
  if (!made.ok()) return made.status();
  slot->emplace(std::move(made).value());
  return Status::Ok();
}

}  // namespace

Status BusOutputs::Open(int domain, const std::vector<std::string>& trackers, bool references) {
  Result<bus::Participant> joined = bus::Participant::Create(static_cast<dds_domainid_t>(domain));
  if (!joined.ok()) {
    return Status(StatusCode::kUnavailable,
                  fmt::format("cannot join DDS domain {}: {}", domain, joined.status().message()));
  }
  participant.emplace(std::move(joined).value());
  // Each tracker's Observation writer keeps the site's replay window, whose per-tracker depth is
  // sized so that LDST_REPLAY_MAX_TRACKERS of them fit the window's memory bound.
  const bus::ReplayWindow& window = participant->replay_window();
  if (trackers.size() > static_cast<std::size_t>(window.max_trackers)) {
    return InvalidArgument(fmt::format(
        "config.trackers: {} trackers, more than {} = {} (the site's replay window, {}, is sized "
        "for that many; bus/replay_window.hpp)",
        trackers.size(), bus::kReplayMaxTrackersVariable, window.max_trackers, window.Describe()));
  }
  Status s = Make(&pose_topic, bus::Topic<ldst_PoseSample>::Create(*participant));
  if (s.ok()) s = Make(&range_topic, bus::Topic<ldst_RangeSample>::Create(*participant));
  if (s.ok()) s = Make(&observation_topic, bus::Topic<ldst_Observation>::Create(*participant));
  for (const std::string& tracker : trackers) {
    if (!s.ok()) break;
    TrackerWriters& w = writers[tracker];
    s = Make(&w.pose, bus::Writer<ldst_PoseSample>::Create(*participant, *pose_topic, tracker));
    if (s.ok()) {
      s = Make(&w.range,
               bus::Writer<ldst_RangeSample>::Create(*participant, *range_topic, tracker));
    }
    if (s.ok()) {
      s = Make(&w.observation,
               bus::Writer<ldst_Observation>::Create(*participant, *observation_topic, tracker));
    }
  }
  if (s.ok() && references) {
    s = Make(&reference_topic, bus::Topic<ldst_ReferencePoint>::Create(*participant));
    if (s.ok()) {
      s = Make(&reference_writer,
               bus::Writer<ldst_ReferencePoint>::Create(*participant, *reference_topic));
    }
  }
  return s;
}

Status BusOutputs::WaitForAcks(std::chrono::nanoseconds timeout) {
  Status s = Status::Ok();
  auto wait = [&](const auto& writer) {
    if (Status w = writer->WaitForAcks(timeout); s.ok()) s = w;
  };
  for (auto& [tracker, w] : writers) {
    wait(w.observation);
    wait(w.pose);
    wait(w.range);
  }
  if (reference_writer) wait(reference_writer);
  return s;
}

bool BusOutputs::AnyDataReader() const {
  for (const auto& [tracker, w] : writers) {
    for (const Result<std::uint32_t>& n :
         {w.pose->MatchedReaders(), w.range->MatchedReaders(), w.observation->MatchedReaders()}) {
      if (n.ok() && *n > 0) return true;
    }
  }
  return false;
}

std::array<int, 4> BusOutputs::MatchedReaders() const {
  auto count = [](const auto& writer) {
    const Result<std::uint32_t> n = writer->MatchedReaders();
    return n.ok() ? static_cast<int>(*n) : -1;
  };
  std::array<int, 4> fewest = {0, 0, 0, reference_writer ? count(reference_writer) : 0};
  bool first = true;
  for (const auto& [tracker, w] : writers) {
    const std::array<int, 3> n = {count(w.pose), count(w.range), count(w.observation)};
    for (std::size_t i = 0; i < n.size(); ++i) fewest[i] = first ? n[i] : std::min(fewest[i], n[i]);
    first = false;
  }
  return fewest;
}

}  // namespace ldst::ingest
