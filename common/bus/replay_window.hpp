#pragma once
// The replay window of a site: how much of the Observation and TargetPosition streams their
// transient-local writers keep for a subscriber that (re)joins (the calibration service after
// its restart, the gateway after its restart). Sized by time, per tracker, and bounded in
// bytes: the key of both topics is tracker_id, so the window is one DDS instance per tracker of
// history depth Depth().
//
// Every process of a site must agree on it (a reader's replay history must hold what the
// writer replays), so it is a site setting, read from the environment like LDST_SITE
// (deploy/package/etc/host.env):
//   LDST_REPLAY_WINDOW_S      outage bridged, seconds, (0, 3600]; default 60
//   LDST_REPLAY_RATE_HZ       per-tracker rate the window is sized for, Hz, (0, 100000];
//                             default 100 (bus_bench: 1 kHz over 10 trackers)
//   LDST_REPLAY_MAX_TRACKERS  trackers of the site the window is sized for, [1, 100000];
//                             default 64
//   LDST_REPLAY_MAX_MIB       memory one window may take in one process, MiB, [16, 1048576]
//   (kMaxReplayMib);
//                             default 2048
//
// Depth() = ceil(window_s * rate_hz) samples per tracker, at most kMaxReplayDepth, and at most
// what the memory bound leaves each tracker: floor(max_mib MiB / (kReplaySampleBytes *
// max_trackers)). So the per-tracker depth shrinks as the network grows and the whole window
// (MaxBytes() = Depth() * max_trackers * kReplaySampleBytes) stays within LDST_REPLAY_MAX_MIB:
// at the defaults 60 s for up to 77 trackers, 23 s for 200 (WindowS() is what is bridged). A
// window that would bridge less than 1 s (Depth() < rate_hz) is refused at start-up, naming the
// variables.
//
// The tracker count is not a DDS limit: readers and writers keep any number of instances
// (bus/qos.cpp), so a tracker beyond max_trackers is never refused and never stalls the
// others; the gateway and the calibration service count and log it (service::ReplayTrackers)
// because the memory bound then no longer holds.

#include <cstdint>
#include <string>

#include "base/result.hpp"

namespace ldst::bus {

inline constexpr const char* kReplayWindowVariable = "LDST_REPLAY_WINDOW_S";
inline constexpr const char* kReplayRateVariable = "LDST_REPLAY_RATE_HZ";
inline constexpr const char* kReplayMaxTrackersVariable = "LDST_REPLAY_MAX_TRACKERS";
inline constexpr const char* kReplayMaxMibVariable = "LDST_REPLAY_MAX_MIB";

inline constexpr std::int64_t kMaxReplayDepth = 1'000'000;  ///< samples per tracker
inline constexpr std::int64_t kMaxReplayMib = 1 << 20;      ///< LDST_REPLAY_MAX_MIB at most (1 TiB)
/// What one kept sample costs, an upper estimate. Measured with Cyclone DDS 0.10.2 (RSS growth
/// over 200,000 kept TargetPositions, 200 instances x 1000): 4,334 B per sample in a
/// transient-local writer's history, ~550 B in a reader's. The writer's (rounded up) is used:
/// a single positioning process may write every tracker's positions.
inline constexpr std::int64_t kReplaySampleBytes = 4608;

struct ReplayWindow {
  double window_s = 60;            ///< outage bridged, seconds (at most: see WindowS())
  double rate_hz = 100;            ///< per-tracker sample rate the window is sized for, Hz
  std::int32_t max_trackers = 64;  ///< trackers of the site the memory bound is sized for
  std::int64_t max_mib = 2048;     ///< memory one window may take in one process, MiB

  /// Samples kept per tracker: ceil(window_s * rate_hz), clamped to [1, kMaxReplayDepth] and
  /// to what max_mib leaves each of max_trackers trackers (at least 1).
  std::int32_t Depth() const;
  /// The outage actually bridged at rate_hz: Depth() / rate_hz (< window_s when the memory
  /// bound shrank the depth).
  double WindowS() const { return Depth() / rate_hz; }
  /// Samples kept in all: Depth() * max_trackers.
  std::int64_t MaxSamples() const { return std::int64_t{Depth()} * max_trackers; }
  /// The window's memory bound: MaxSamples() * kReplaySampleBytes (<= max_mib MiB).
  std::int64_t MaxBytes() const { return MaxSamples() * kReplaySampleBytes; }
  /// One line for start-up logs, e.g. "60 s at 100 Hz: 6000 samples per tracker for 64
  /// trackers, 1688 MiB at most".
  std::string Describe() const;
};

/// Ok when every member is in range and the window bridges at least 1 s (Depth() >= rate_hz,
/// or the whole window_s when that is shorter); otherwise InvalidArgument naming the
/// environment variable(s) and the limit.
Status ValidateReplayWindow(const ReplayWindow& window);

/// The window named by LDST_REPLAY_WINDOW_S / LDST_REPLAY_RATE_HZ / LDST_REPLAY_MAX_TRACKERS /
/// LDST_REPLAY_MAX_MIB (unset or empty = default), validated; InvalidArgument naming the
/// variable otherwise.
Result<ReplayWindow> ReplayWindowFromEnvironment();

}  // namespace ldst::bus
