#pragma once
// PoseRangeAligner: puts each LDS range on the tracker's pose at the range's own instant, with
// the attitude and the position kept as two separate timed streams, each used at its own rate
// (an INS's attitude at 25-200 Hz, a GNSS receiver's fixes at 1-20 Hz).
//
// Latency: each sensor's reading is taken latency_offset_s before its stamp says (a positive
// offset means the stamp is late), so the aligner works on corrected stamps
//   stamp_corrected_ns = stamp_ns - latency_offset_s * 1e9
// with the pose sensor's offset for attitude samples and its own fixes, the position sensor's
// for the fixes of a separate GNSS receiver (PositionFix::sensor), the range's for ranges.
//
// At a range stamp t each stream is interpolated on its own (stream_interpolation.hpp):
//   attitude  on SO(3) between the samples just before and just after t (wrap-safe), sigmas
//             grown with the span; or the configured constant attitude (no attitude stream);
//   position  cubic Hermite in local ENU between the fixes around t, with the fixes' velocity
//             (reported, else differenced), sigma grown with the span (kHermite, the default);
//             or linear in ECEF / in latitude-longitude-height (kEcef, kGeodetic).
// A stamp equal to a sample's stamp takes that sample exactly.
//
// Gaps: a stream covers t when it has a sample no more than its max gap (attitude_max_gap_s,
// position_max_gap_s) before t AND one no more than that after t. A range that some stream does
// not cover is rejected (counted, with the stream(s) that lacked it), unless extrapolation is
// enabled: then a stream with a sample within max_extrapolation_s on one side is extrapolated
// from its two nearest samples on that side (held when there is only one), flagged.
//
// Ordering: samples may arrive out of order (inserted by stamp; a sample with the stamp of one
// already held replaces it and is counted). A range waits (pending) until it can be decided:
// as soon as both streams cover it, or a stream that does not cover it has a sample later than
// t + its max gap (no closer one can come), or Expire() says its time is over.
// Samples older than pose_history_s behind the newest of their stream are dropped.
//
// Pose queries: RequestPose(t) asks for the whole pose at t (a PoseSample at the fix rate or at
// the attitude rate); it is decided exactly like a range and comes out of TakePoses().
//
// Single-threaded; no locking inside.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "readings.hpp"
#include "stream_interpolation.hpp"

namespace ldst::ingest {

enum class PositionInterpolation {
  kHermite,   ///< cubic Hermite in local ENU with the fixes' velocities (default)
  kEcef,      ///< straight line in WGS-84 ECEF
  kGeodetic,  ///< linear in latitude, longitude (wrap-safe at +-180) and height
};

struct AlignerOptions {
  double attitude_max_gap_s = 0.2;     ///< attitude sample needed within this on both sides
  double position_max_gap_s = 1.5;     ///< GNSS fix needed within this on both sides (1 Hz fits)
  double pose_latency_offset_s = 0.0;  ///< subtracted from attitude and pose-sensor fixes
  double position_latency_offset_s = 0.0;  ///< subtracted from separate-receiver fixes
  double range_latency_offset_s = 0.0;     ///< subtracted from range stamps
  bool extrapolate = false;                ///< allow one-sided streams (flagged)
  double max_extrapolation_s = 0.2;        ///< ... at most this far from the nearest sample
  PositionInterpolation position = PositionInterpolation::kHermite;
  double sigma_velocity_mps = 0.1;              ///< 1-sigma of a reported fix velocity
  double sigma_velocity_differenced_mps = 0.5;  ///< 1-sigma of a differenced fix velocity
  double attitude_sigma_accel_rad_s2 = 0.5;     ///< angular acceleration behind sigma growth
  /// Constant attitude (a GNSS-only unit): no attitude stream is needed.
  std::optional<AttitudeSample> fixed_attitude;
  double pose_history_s = 30.0;             ///< samples kept behind the newest of each stream
  std::size_t max_pending_ranges = 100000;  ///< beyond this the oldest pending is rejected
};

/// What the aligner did, since construction.
struct AlignerCounters {
  std::uint64_t poses_in = 0;            ///< attitude samples + position fixes added
  std::uint64_t poses_out_of_order = 0;  ///< older than the newest of its stream when added
  std::uint64_t poses_duplicate = 0;     ///< same corrected stamp as a held sample (replaced)
  std::uint64_t ranges_in = 0;
  std::uint64_t aligned = 0;                ///< interpolated sightings produced
  std::uint64_t extrapolated = 0;           ///< extrapolated sightings produced
  std::uint64_t rejected_no_pose = 0;       ///< ranges some stream did not cover
  std::uint64_t rejected_no_attitude = 0;   ///< ... of them, the attitude stream
  std::uint64_t rejected_no_position = 0;   ///< ... of them, the position stream
  std::uint64_t pose_queries_rejected = 0;  ///< RequestPose() stamps a stream did not cover
};

class PoseRangeAligner {
 public:
  explicit PoseRangeAligner(AlignerOptions options = {});

  /// Validates options: gaps in (0, 1 day], max_extrapolation_s in [0, 1 day], pose_history_s
  /// > both gaps and at most 1 day (so that every duration fits int64 ns), finite latencies within
  /// +-60 s, sigma rates >= 0. Returns an error text naming the option, or "".
  static std::string Validate(const AlignerOptions& options);

  /// The stamps after the latency correction of each sensor.
  std::int64_t CorrectedPoseStampNs(std::int64_t stamp_ns) const;
  std::int64_t CorrectedPositionStampNs(PositionSensor sensor, std::int64_t stamp_ns) const;
  std::int64_t CorrectedRangeStampNs(std::int64_t stamp_ns) const;

  /// Adds one sample (raw stamp; corrected here) and appends every range it decides to `out`.
  void AddAttitude(const AttitudeSample& sample, std::vector<AlignedSighting>* out);
  void AddPosition(const PositionFix& fix, std::vector<AlignedSighting>* out);
  /// Both streams at once from one combined pose reading (pose sensor, no fix velocity).
  void AddPose(const PoseReading& pose, std::vector<AlignedSighting>* out);
  /// Adds a range (raw stamp; corrected here); appends it to `out` at once when both streams
  /// already cover it (or it is rejected at once when it can never be).
  void AddRange(const RangeReading& range, std::vector<AlignedSighting>* out);
  /// Asks for the pose at a corrected stamp; decided like a range, taken with TakePoses().
  void RequestPose(std::int64_t corrected_stamp_ns);
  /// Moves the poses decided so far (stamp order of their decision) into `out`.
  void TakePoses(std::vector<PoseReading>* out);
  /// Decides every pending range and pose query with a corrected stamp < horizon_ns: aligned
  /// when covered, extrapolated when allowed, else rejected. Use now - max_wait on a live
  /// stream, and Flush() at the end of a stream.
  void Expire(std::int64_t horizon_ns, std::vector<AlignedSighting>* out);
  void Flush(std::vector<AlignedSighting>* out);

  std::size_t pending_ranges() const { return pending_.size(); }
  std::size_t poses_held() const { return attitudes_.size() + positions_.size(); }
  const AlignerCounters& counters() const { return counters_; }
  const AlignerOptions& options() const { return options_; }

  /// The pose linearly interpolated between p0 and p1 at t (position per kEcef/kGeodetic;
  /// kHermite is taken as kEcef here), attitude on the rotation, sigmas the larger of the two.
  static PoseReading Interpolate(const PoseReading& p0, const PoseReading& p1, std::int64_t t_ns,
                                 PositionInterpolation position);

 private:
  enum class Decision { kPending, kDone };
  template <class Sample>
  struct Lookup;
  struct Pending {
    std::int64_t stamp_ns = 0;
    std::optional<RangeReading> range;  // empty: a pose query
  };

  // Tries to decide `pending` (corrected stamp); `final` forces a decision.
  Decision Decide(const Pending& pending, bool final, std::vector<AlignedSighting>* out);
  Lookup<AttitudeSample> AttitudeAt(std::int64_t t, bool final) const;
  Lookup<PositionFix> PositionAt(std::int64_t t, bool final) const;
  PositionFix PositionBetween(std::map<std::int64_t, PositionFix>::const_iterator a,
                              std::map<std::int64_t, PositionFix>::const_iterator b,
                              std::int64_t t) const;
  FixVelocity VelocityOf(std::map<std::int64_t, PositionFix>::const_iterator fix,
                         const PositionFix& origin, const Eigen::Vector3d& chord_mps) const;
  void Resolve(std::vector<AlignedSighting>* out);
  template <class Sample>
  void Insert(std::map<std::int64_t, Sample>* stream, const Sample& sample);

  AlignerOptions options_;
  std::int64_t attitude_gap_ns_;
  std::int64_t position_gap_ns_;
  std::int64_t max_extrapolation_ns_;
  std::map<std::int64_t, AttitudeSample> attitudes_;  // by corrected stamp
  std::map<std::int64_t, PositionFix> positions_;     // by corrected stamp
  std::deque<Pending> pending_;                       // corrected stamps, arrival order
  std::vector<PoseReading> decided_poses_;
  AlignerCounters counters_;
};

}  // namespace ldst::ingest
