#include "aligner.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "base/config_limits.hpp"

namespace ldst::ingest {
namespace {

std::int64_t SecondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

double WrapDeg180(double deg) {
  double wrapped = std::fmod(deg + 180.0, 360.0);
  if (wrapped < 0.0) wrapped += 360.0;
  return wrapped - 180.0;
}

template <class Sample>
Sample AtStamp(const Sample& sample, std::int64_t t_ns) {
  Sample out = sample;
  out.stamp_ns = t_ns;
  return out;
}

enum class LookupState { kReady, kPending, kMissing };

struct StreamRule {
  std::int64_t gap_ns = 0;
  bool extrapolate = false;
  std::int64_t max_extrapolation_ns = 0;
};

// One stream at t: exact sample, interpolation across a covered gap, or (when decidable)
// extrapolation / missing. `between(a, b, t)` interpolates between two held samples.
template <class Sample, class Between>
LookupState LookUp(const std::map<std::int64_t, Sample>& stream, std::int64_t t, bool final,
                   const StreamRule& rule, const Between& between, Sample* value,
                   bool* extrapolated) {
  *extrapolated = false;
  const auto after = stream.lower_bound(t);  // first sample >= t
  if (after != stream.end() && after->first == t) {
    *value = AtStamp(after->second, t);
    return LookupState::kReady;
  }
  const auto before = after == stream.begin() ? stream.end() : std::prev(after);
  const bool have_before = before != stream.end() && t - before->first <= rule.gap_ns;
  const bool have_after = after != stream.end() && after->first - t <= rule.gap_ns;
  if (have_before && have_after) {
    *value = between(before, after, t);
    return LookupState::kReady;
  }
  // No closer sample can be expected once one later than t + gap has arrived.
  const bool decidable = final || (!stream.empty() && stream.rbegin()->first > t + rule.gap_ns);
  if (!decidable) return LookupState::kPending;
  if (!rule.extrapolate) return LookupState::kMissing;
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  const std::int64_t before_gap = before != stream.end() ? t - before->first : kNone;
  const std::int64_t after_gap = after != stream.end() ? after->first - t : kNone;
  const bool use_before = before_gap <= after_gap;
  if ((use_before ? before_gap : after_gap) > rule.max_extrapolation_ns) {
    return LookupState::kMissing;
  }
  if (use_before) {
    *value = before == stream.begin() ? AtStamp(before->second, t)
                                      : between(std::prev(before), before, t);
  } else {
    const auto next = std::next(after);
    *value = next == stream.end() ? AtStamp(after->second, t) : between(after, next, t);
  }
  *extrapolated = true;
  return LookupState::kReady;
}

PositionFix InterpolateLinear(const PositionFix& p0, const PositionFix& p1, std::int64_t t_ns,
                              PositionInterpolation mode) {
  PositionFix out = p0;
  out.stamp_ns = t_ns;
  out.velocity_en_mps.reset();
  if (p1.stamp_ns == p0.stamp_ns) return out;
  const double f =
      static_cast<double>(t_ns - p0.stamp_ns) / static_cast<double>(p1.stamp_ns - p0.stamp_ns);
  if (mode == PositionInterpolation::kGeodetic) {
    out.position.lat_deg = p0.position.lat_deg + f * (p1.position.lat_deg - p0.position.lat_deg);
    const double dlon = WrapDeg180(p1.position.lon_deg - p0.position.lon_deg);
    out.position.lon_deg = WrapDeg180(p0.position.lon_deg + f * dlon);
    out.position.height_m =
        p0.position.height_m + f * (p1.position.height_m - p0.position.height_m);
  } else {
    const Eigen::Vector3d e0 = geo::EcefFromGeodetic(p0.position);
    const Eigen::Vector3d e1 = geo::EcefFromGeodetic(p1.position);
    out.position = geo::GeodeticFromEcef(e0 + f * (e1 - e0));
  }
  out.sigma_position_m = CombineSigma(p0.sigma_position_m, p1.sigma_position_m);
  return out;
}

}  // namespace

template <class Sample>
struct PoseRangeAligner::Lookup {
  LookupState state = LookupState::kMissing;
  Sample value;
  bool extrapolated = false;
};

PoseRangeAligner::PoseRangeAligner(AlignerOptions options)
    : options_(std::move(options)),
      attitude_gap_ns_(SecondsToNs(options_.attitude_max_gap_s)),
      position_gap_ns_(SecondsToNs(options_.position_max_gap_s)),
      max_extrapolation_ns_(SecondsToNs(options_.max_extrapolation_s)) {}

std::string PoseRangeAligner::Validate(const AlignerOptions& o) {
  // Durations are at most a day (base/config_limits.hpp): SecondsToNs must not overflow.
  const auto positive = [](double v) { return v > 0.0 && v <= kMaxConfigDurationS; };
  const auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  const auto latency = [](double v) { return std::isfinite(v) && std::abs(v) <= 60.0; };
  if (!positive(o.attitude_max_gap_s)) return "attitude.max_gap_s: must be in (0, 86400]";
  if (!positive(o.position_max_gap_s)) return "position.max_gap_s: must be in (0, 86400]";
  if (!non_negative(o.max_extrapolation_s) || o.max_extrapolation_s > kMaxConfigDurationS) {
    return "max_extrapolation_s: must be a number in [0, 86400]";
  }
  if (!latency(o.pose_latency_offset_s)) return "pose latency_offset_s: must be within +-60 s";
  if (!latency(o.position_latency_offset_s)) {
    return "position latency_offset_s: must be within +-60 s";
  }
  if (!latency(o.range_latency_offset_s)) return "range latency_offset_s: must be within +-60 s";
  if (!non_negative(o.sigma_velocity_mps) || !non_negative(o.sigma_velocity_differenced_mps) ||
      !non_negative(o.attitude_sigma_accel_rad_s2)) {
    return "sigma growth rates: must be finite numbers >= 0";
  }
  if (!(o.pose_history_s > std::max(o.attitude_max_gap_s, o.position_max_gap_s)) ||
      !(o.pose_history_s <= kMaxConfigDurationS)) {
    return "pose_history_s: must be > both max gaps and at most one day";
  }
  if (o.max_pending_ranges == 0) return "max_pending_ranges: must be > 0";
  return "";
}

std::int64_t PoseRangeAligner::CorrectedPoseStampNs(std::int64_t stamp_ns) const {
  return stamp_ns - SecondsToNs(options_.pose_latency_offset_s);
}

std::int64_t PoseRangeAligner::CorrectedPositionStampNs(PositionSensor sensor,
                                                        std::int64_t stamp_ns) const {
  return sensor == PositionSensor::kPosition
             ? stamp_ns - SecondsToNs(options_.position_latency_offset_s)
             : CorrectedPoseStampNs(stamp_ns);
}

std::int64_t PoseRangeAligner::CorrectedRangeStampNs(std::int64_t stamp_ns) const {
  return stamp_ns - SecondsToNs(options_.range_latency_offset_s);
}

PoseReading PoseRangeAligner::Interpolate(const PoseReading& p0, const PoseReading& p1,
                                          std::int64_t t_ns, PositionInterpolation position) {
  if (t_ns == p0.stamp_ns || p1.stamp_ns == p0.stamp_ns) return AtStamp(p0, t_ns);
  if (t_ns == p1.stamp_ns) return AtStamp(p1, t_ns);
  const double f =
      static_cast<double>(t_ns - p0.stamp_ns) / static_cast<double>(p1.stamp_ns - p0.stamp_ns);
  const PositionFix at = InterpolateLinear(PositionOf(p0), PositionOf(p1), t_ns, position);
  const AttitudeSample a0 = AttitudeOf(p0), a1 = AttitudeOf(p1);
  AttitudeSample attitude = a0;
  attitude.attitude = InterpolateAttitude(a0.attitude, a1.attitude, f);
  attitude.sigma_heading_rad = CombineSigma(a0.sigma_heading_rad, a1.sigma_heading_rad);
  attitude.sigma_pitch_rad = CombineSigma(a0.sigma_pitch_rad, a1.sigma_pitch_rad);
  attitude.sigma_roll_rad = CombineSigma(a0.sigma_roll_rad, a1.sigma_roll_rad);
  return PoseOf(at, attitude, t_ns);
}

template <class Sample>
void PoseRangeAligner::Insert(std::map<std::int64_t, Sample>* stream, const Sample& sample) {
  ++counters_.poses_in;
  if (!stream->empty() && sample.stamp_ns < stream->rbegin()->first) {
    ++counters_.poses_out_of_order;
  }
  auto [it, inserted] = stream->try_emplace(sample.stamp_ns, sample);
  if (!inserted) {
    ++counters_.poses_duplicate;
    it->second = sample;
  }
  const std::int64_t keep_from = stream->rbegin()->first - SecondsToNs(options_.pose_history_s);
  stream->erase(stream->begin(), stream->lower_bound(keep_from));
}

void PoseRangeAligner::AddAttitude(const AttitudeSample& sample,
                                   std::vector<AlignedSighting>* out) {
  Insert(&attitudes_, AtStamp(sample, CorrectedPoseStampNs(sample.stamp_ns)));
  Resolve(out);
}

void PoseRangeAligner::AddPosition(const PositionFix& fix, std::vector<AlignedSighting>* out) {
  Insert(&positions_, AtStamp(fix, CorrectedPositionStampNs(fix.sensor, fix.stamp_ns)));
  Resolve(out);
}

void PoseRangeAligner::AddPose(const PoseReading& pose, std::vector<AlignedSighting>* out) {
  const std::int64_t t = CorrectedPoseStampNs(pose.stamp_ns);
  Insert(&attitudes_, AtStamp(AttitudeOf(pose), t));
  Insert(&positions_, AtStamp(PositionOf(pose), t));
  Resolve(out);
}

void PoseRangeAligner::AddRange(const RangeReading& range, std::vector<AlignedSighting>* out) {
  Pending pending;
  pending.range = range;
  pending.range->stamp_ns = CorrectedRangeStampNs(range.stamp_ns);
  pending.stamp_ns = pending.range->stamp_ns;
  ++counters_.ranges_in;
  if (Decide(pending, false, out) == Decision::kDone) return;
  pending_.push_back(std::move(pending));
  while (pending_.size() > options_.max_pending_ranges) {
    Decide(pending_.front(), true, out);
    pending_.pop_front();
  }
}

void PoseRangeAligner::RequestPose(std::int64_t corrected_stamp_ns) {
  Pending pending;
  pending.stamp_ns = corrected_stamp_ns;
  std::vector<AlignedSighting> none;
  if (Decide(pending, false, &none) == Decision::kPending) pending_.push_back(pending);
}

void PoseRangeAligner::TakePoses(std::vector<PoseReading>* out) {
  out->insert(out->end(), decided_poses_.begin(), decided_poses_.end());
  decided_poses_.clear();
}

void PoseRangeAligner::Expire(std::int64_t horizon_ns, std::vector<AlignedSighting>* out) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->stamp_ns < horizon_ns) {
      Decide(*it, true, out);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
}

void PoseRangeAligner::Flush(std::vector<AlignedSighting>* out) {
  Expire(std::numeric_limits<std::int64_t>::max(), out);
}

void PoseRangeAligner::Resolve(std::vector<AlignedSighting>* out) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (Decide(*it, false, out) == Decision::kDone) {
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
}

PoseRangeAligner::Lookup<AttitudeSample> PoseRangeAligner::AttitudeAt(std::int64_t t,
                                                                      bool final) const {
  Lookup<AttitudeSample> out;
  if (options_.fixed_attitude) {
    out.state = LookupState::kReady;
    out.value = AtStamp(*options_.fixed_attitude, t);
    return out;
  }
  const StreamRule rule{attitude_gap_ns_, options_.extrapolate, max_extrapolation_ns_};
  const double accel = options_.attitude_sigma_accel_rad_s2;
  const auto between = [accel](auto a, auto b, std::int64_t at) {
    return InterpolateAttitudeSample(a->second, b->second, at, accel);
  };
  out.state = LookUp(attitudes_, t, final, rule, between, &out.value, &out.extrapolated);
  return out;
}

PoseRangeAligner::Lookup<PositionFix> PoseRangeAligner::PositionAt(std::int64_t t,
                                                                   bool final) const {
  Lookup<PositionFix> out;
  const StreamRule rule{position_gap_ns_, options_.extrapolate, max_extrapolation_ns_};
  const auto between = [this](auto a, auto b, std::int64_t at) {
    return PositionBetween(a, b, at);
  };
  out.state = LookUp(positions_, t, final, rule, between, &out.value, &out.extrapolated);
  return out;
}

FixVelocity PoseRangeAligner::VelocityOf(std::map<std::int64_t, PositionFix>::const_iterator fix,
                                         const PositionFix& origin,
                                         const Eigen::Vector3d& chord_mps) const {
  FixVelocity v;
  v.enu_mps = chord_mps;
  v.sigma_mps = options_.sigma_velocity_differenced_mps;
  // Central difference of the neighbours when both are held and near (within the gap).
  if (fix != positions_.begin() && std::next(fix) != positions_.end()) {
    const auto prev = std::prev(fix);
    const auto next = std::next(fix);
    if (fix->first - prev->first <= position_gap_ns_ &&
        next->first - fix->first <= position_gap_ns_) {
      const double span_s = static_cast<double>(next->first - prev->first) * 1e-9;
      v.enu_mps = (EnuOf(origin.position, next->second.position) -
                   EnuOf(origin.position, prev->second.position)) /
                  span_s;
    }
  }
  if (fix->second.velocity_en_mps) {
    v.enu_mps.head<2>() = *fix->second.velocity_en_mps;
    v.sigma_mps = options_.sigma_velocity_mps;
  }
  return v;
}

PositionFix PoseRangeAligner::PositionBetween(std::map<std::int64_t, PositionFix>::const_iterator a,
                                              std::map<std::int64_t, PositionFix>::const_iterator b,
                                              std::int64_t t) const {
  if (options_.position != PositionInterpolation::kHermite) {
    return InterpolateLinear(a->second, b->second, t, options_.position);
  }
  const double dt_s = static_cast<double>(b->first - a->first) * 1e-9;
  const Eigen::Vector3d chord = EnuOf(a->second.position, b->second.position) / dt_s;
  return InterpolatePositionHermite(a->second, VelocityOf(a, a->second, chord), b->second,
                                    VelocityOf(b, a->second, chord), t);
}

PoseRangeAligner::Decision PoseRangeAligner::Decide(const Pending& pending, bool final,
                                                    std::vector<AlignedSighting>* out) {
  const std::int64_t t = pending.stamp_ns;
  const Lookup<AttitudeSample> attitude = AttitudeAt(t, final);
  const Lookup<PositionFix> position = PositionAt(t, final);
  if (attitude.state == LookupState::kPending || position.state == LookupState::kPending) {
    return Decision::kPending;
  }
  const bool no_attitude = attitude.state == LookupState::kMissing;
  const bool no_position = position.state == LookupState::kMissing;
  if (no_attitude || no_position) {
    if (!pending.range) {
      ++counters_.pose_queries_rejected;
      return Decision::kDone;
    }
    ++counters_.rejected_no_pose;
    if (no_attitude) ++counters_.rejected_no_attitude;
    if (no_position) ++counters_.rejected_no_position;
    return Decision::kDone;
  }
  const PoseReading pose = PoseOf(position.value, attitude.value, t);
  if (!pending.range) {
    decided_poses_.push_back(pose);
    return Decision::kDone;
  }
  const bool extrapolated = attitude.extrapolated || position.extrapolated;
  out->push_back({*pending.range, pose, extrapolated});
  ++(extrapolated ? counters_.extrapolated : counters_.aligned);
  return Decision::kDone;
}

}  // namespace ldst::ingest
