#pragma once
// The replay window of a site: how much of the Observation and TargetPosition streams their
// transient-local writers keep for a subscriber that (re)joins (the calibration service after
// its restart, the gateway after its restart). Sized by time, per tracker, and bounded in count
// (and so in bytes): the key of both topics is tracker_id, so the window is one DDS instance
// per tracker of history depth Depth().
//
// Every process of a site must agree on it (a reader's replay history must hold what the
// writer replays), so it is a site setting, read from the environment like LDST_SITE
// (deploy/package/etc/host.env):
//   LDST_REPLAY_WINDOW_S      outage bridged, seconds, (0, 3600]; default 60
//   LDST_REPLAY_RATE_HZ       per-tracker rate the window is sized for, Hz, (0, 100000];
//                             default 100 (bus_bench: 1 kHz over 10 trackers)
//   LDST_REPLAY_MAX_TRACKERS  trackers (instances) a window holds, [1, 100000]; default 64
// Depth() = ceil(window_s * rate_hz) samples per tracker, at most kMaxReplayDepth; the whole
// window (Depth() * max_trackers samples) at most kMaxReplaySamples (about kMaxReplayBytes).

#include <cstdint>

#include "base/result.hpp"

namespace ldst::bus {

inline constexpr const char* kReplayWindowVariable = "LDST_REPLAY_WINDOW_S";
inline constexpr const char* kReplayRateVariable = "LDST_REPLAY_RATE_HZ";
inline constexpr const char* kReplayMaxTrackersVariable = "LDST_REPLAY_MAX_TRACKERS";

inline constexpr std::int64_t kMaxReplayDepth = 1'000'000;  ///< samples per tracker
/// Upper estimate of what one kept sample costs (serialized TargetPosition ~330 B plus
/// Cyclone's per-sample bookkeeping), used to turn kMaxReplayBytes into a count.
inline constexpr std::int64_t kReplaySampleBytes = 1024;
inline constexpr std::int64_t kMaxReplayBytes = std::int64_t{1} << 30;  ///< 1 GiB per writer
inline constexpr std::int64_t kMaxReplaySamples = kMaxReplayBytes / kReplaySampleBytes;

struct ReplayWindow {
  double window_s = 60;            ///< outage bridged, seconds
  double rate_hz = 100;            ///< per-tracker sample rate the window is sized for, Hz
  std::int32_t max_trackers = 64;  ///< instances (trackers) kept

  /// Samples kept per tracker: ceil(window_s * rate_hz), clamped to [1, kMaxReplayDepth].
  std::int32_t Depth() const;
  /// Samples kept in all: Depth() * max_trackers.
  std::int64_t MaxSamples() const { return std::int64_t{Depth()} * max_trackers; }
};

/// Ok when every member is in range and MaxSamples() <= kMaxReplaySamples; otherwise
/// InvalidArgument naming the environment variable and the limit.
Status ValidateReplayWindow(const ReplayWindow& window);

/// The window named by LDST_REPLAY_WINDOW_S / LDST_REPLAY_RATE_HZ / LDST_REPLAY_MAX_TRACKERS
/// (unset or empty = default), validated; InvalidArgument naming the variable otherwise.
Result<ReplayWindow> ReplayWindowFromEnvironment();

}  // namespace ldst::bus
