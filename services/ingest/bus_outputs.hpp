#pragma once
// BusOutputs: the ingest's DDS participant and writers (PoseSample, RangeSample, Observation,
// and ReferencePoint for the simulator), and the conversions of readings into their samples.

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"
#include "bus/bus.hpp"
#include "readings.hpp"

namespace ldst::ingest {

/// One tracker's writers: in the tracker's own partition (bus/tracker_partition.hpp), so
/// under DDS Security only its ingest identity can publish there.
struct TrackerWriters {
  std::optional<bus::Writer<ldst_PoseSample>> pose;
  std::optional<bus::Writer<ldst_RangeSample>> range;
  std::optional<bus::Writer<ldst_Observation>> observation;
};

struct BusOutputs {
  /// Joins `domain` and creates each of `trackers`' writers, and the ReferencePoint one (in the
  /// site partition) only with `references`. InvalidArgument naming config.trackers and
  /// LDST_REPLAY_MAX_TRACKERS for more trackers than the site's replay window is sized for.
  Status Open(int domain, const std::vector<std::string>& trackers, bool references);

  std::optional<bus::Participant> participant;
  std::optional<bus::Topic<ldst_PoseSample>> pose_topic;
  std::optional<bus::Topic<ldst_RangeSample>> range_topic;
  std::optional<bus::Topic<ldst_Observation>> observation_topic;
  std::map<std::string, TrackerWriters, std::less<>> writers;  ///< by tracker id
  std::optional<bus::Topic<ldst_ReferencePoint>> reference_topic;
  std::optional<bus::Writer<ldst_ReferencePoint>> reference_writer;

  /// The writers of `tracker_id` (one of Open's trackers).
  TrackerWriters& For(std::string_view tracker_id) { return writers.find(tracker_id)->second; }

  Status WritePose(const std::string& tracker_id, const PoseReading& pose, const char* source) {
    ldst_PoseSample s{};
    if (Status st = bus::CopyToFixed(s.tracker_id, tracker_id, "tracker_id"); !st.ok()) return st;
    if (Status st = bus::CopyToFixed(s.source, source, "source"); !st.ok()) return st;
    s.stamp_ns = pose.stamp_ns;
    s.lat_deg = pose.position.lat_deg;
    s.lon_deg = pose.position.lon_deg;
    s.height_m = pose.position.height_m;
    s.heading_rad = pose.attitude.heading_rad;
    s.pitch_rad = pose.attitude.pitch_rad;
    s.roll_rad = pose.attitude.roll_rad;
    s.sigma_position_m = pose.sigma_position_m;
    s.sigma_heading_rad = pose.sigma_heading_rad;
    s.sigma_pitch_rad = pose.sigma_pitch_rad;
    s.sigma_roll_rad = pose.sigma_roll_rad;
    return For(tracker_id).pose->Write(s);
  }
  Status WriteRange(const std::string& tracker_id, const RangeReading& range) {
    ldst_RangeSample s{};
    if (Status st = bus::CopyToFixed(s.tracker_id, tracker_id, "tracker_id"); !st.ok()) return st;
    s.stamp_ns = range.stamp_ns;
    s.range_m = range.range_m;
    s.signal_strength = range.signal_strength;
    s.sigma_range_m = range.sigma_range_m;
    if (Status st = bus::CopyToFixed(s.reference_id, range.reference_id, "reference_id"); !st.ok())
      return st;
    return For(tracker_id).range->Write(s);
  }
  Status WaitForAcks(std::chrono::nanoseconds timeout);
  /// Whether any writer has a matched reader.
  bool AnyDataReader() const;
  /// Readers matched by every tracker's pose, range and observation writers (the fewest over
  /// the trackers; -1 when a count fails) and by the reference writer (0 without one).
  std::array<int, 4> MatchedReaders() const;
};

}  // namespace ldst::ingest
