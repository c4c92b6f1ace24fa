#pragma once
// Internal to the gateway: what it knows about each tracker (seen when, current calibration,
// counters, clocks, the observer's pose) and the latest ProcessStatus of each process on the bus.
// Written by the DDS loop (BusBridge), read by the gRPC handlers and the web view.

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bus/topics.hpp"
#include "gateway/process_report.hpp"
#include "gateway/store.hpp"
#include "service/clock_offset.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

/// The observer's pose from a tracker's latest Observation (WGS-84; the INS heading reading,
/// uncalibrated). The web page draws the tracker there.
struct ObserverPose {
  std::int64_t stamp_ns = 0;  ///< Observation.stamp_ns, UTC ns
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_m = 0.0;     ///< above the WGS-84 ellipsoid
  double heading_rad = 0.0;  ///< clockwise from true north
};

/// What the gateway knows about one tracker.
struct TrackerInfo {
  std::int64_t last_seen_ns = 0;
  std::string current_calibration_id;
  std::int64_t current_version = 0;
  std::map<std::string, std::uint64_t> counters;  ///< "<process_kind>.<counter>" from ProcessStatus
  /// process_id -> that process's clock minus this host's, from its heartbeats.
  std::map<std::string, service::ClockOffsetEstimator> clocks;
  std::optional<ObserverPose> pose;  ///< from the latest Observation seen; none before one
  /// A process whose latest ProcessStatus lists this tracker as degraded (ProcessStatus.trackers).
  struct Degraded {
    std::string reason;            ///< "<process_kind>: <reason>" (Tracker.degraded_reasons)
    std::int64_t received_ns = 0;  ///< that heartbeat's arrival (gateway clock)
  };
  std::map<std::string, Degraded> degraded;  ///< by process_id
};

/// Tracker.degraded counts a process's listing while its heartbeats keep coming: one silent this
/// long (killed, or cut off) no longer degrades the tracker it listed.
inline constexpr std::int64_t kDegradedStaleNs = 10'000'000'000;

/// A process silent this long is dropped from TrackerDirectory::Processes() (a new run of a
/// process has a new process_id; without this the list would grow with every restart).
inline constexpr std::int64_t kForgetProcessAfterNs = 3600LL * 1'000'000'000;

/// A tracker's clock offset past this is logged (warn) and flagged in Tracker.clock_offset_warning.
inline constexpr std::int64_t kClockOffsetWarnNs = 50'000'000;

class TrackerDirectory {
 public:
  /// `store` records when each tracker was seen (Store::NoteTrackerSeen).
  TrackerDirectory(Store* store, service::Logger* logger) : store_(store), logger_(logger) {}

  /// The trackers the store remembers (start-up).
  void Load(const std::vector<TrackerRow>& rows);
  /// `tracker_id` was heard from at `seen_ns` (ignored when empty).
  void See(const std::string& tracker_id, std::int64_t seen_ns);
  /// The latest observer pose of each tracker in `poses` (older ones than known are ignored).
  void SetPoses(const std::map<std::string, ObserverPose>& poses);
  /// `calibration_id` version `version` is the tracker's current calibration.
  void SetCalibration(const std::string& tracker_id, const std::string& calibration_id,
                      std::int64_t version);
  /// A ProcessStatus received at `now_ns`: the process's report, the tracker's counters and
  /// clock offset (logged once when newly past kClockOffsetWarnNs); the tracker is seen.
  void NoteStatus(const ldst_ProcessStatus& status, std::int64_t now_ns);

  std::map<std::string, TrackerInfo> Trackers() const;
  std::optional<TrackerInfo> Tracker(const std::string& tracker_id) const;
  /// The latest ProcessStatus of every process heard from within kForgetProcessAfterNs (those
  /// silent longer are dropped here), ordered by process_id.
  std::vector<ProcessReport> Processes();

 private:
  Store* store_;
  service::Logger* logger_;
  mutable std::mutex mutex_;
  std::map<std::string, TrackerInfo> trackers_;
  std::map<std::string, ProcessReport> processes_;  // by process_id
};

}  // namespace ldst::gateway
