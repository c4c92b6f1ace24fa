#include "sensor_pipeline.hpp"

#include <cmath>

#include <fmt/format.h>

#include "ingest_counters.hpp"

namespace ldst::ingest {
namespace {

NmeaPoseOptions PoseOptions(const TrackerConfig& t, const nmea::GeoidModel* geoid) {
  NmeaPoseOptions o = t.pose.nmea;
  o.geoid = geoid;
  o.emit_fixes = !t.has_position();  // a separate receiver gives the fixes
  o.fix_sensor = PositionSensor::kPose;
  return o;
}

NmeaPoseOptions PositionOptions(const TrackerConfig& t, const nmea::GeoidModel* geoid) {
  NmeaPoseOptions o = t.position.nmea;
  o.geoid = geoid;
  o.emit_attitude = false;
  o.fix_sensor = PositionSensor::kPosition;
  return o;
}

}  // namespace

AlignerOptions AlignerOptionsOf(const TrackerConfig& tracker) {
  AlignerOptions o = tracker.alignment;
  o.pose_latency_offset_s = tracker.pose.latency_offset_s;
  o.position_latency_offset_s = tracker.position.latency_offset_s;
  o.range_latency_offset_s = tracker.range.latency_offset_s;
  if (tracker.has_pose() && tracker.pose.nmea.attitude == AttitudeSource::kFixed) {
    o.fixed_attitude = FixedAttitude(tracker.pose.nmea);
  }
  return o;
}

SensorPipeline::SensorPipeline(const TrackerConfig& tracker, const nmea::GeoidModel* geoid,
                               const nmea::GeoidModel* position_geoid, PipelineSink* sink)
    : tracker_(tracker), sink_(sink), aligner_(AlignerOptionsOf(tracker)) {
  if (tracker.has_pose()) pose_.emplace(PoseOptions(tracker, geoid));
  if (tracker.has_position()) position_.emplace(PositionOptions(tracker, position_geoid));
  if (const auto format = RangefinderFormatOf(tracker.range.format)) {
    sentences_.emplace(kMaxRangefinderSentenceLength);
    rangefinder_format_ = *format;
    pointing_.bound_deg = tracker.range.pointing_check_deg;
    pointing_.declination_deg = tracker.range.declination_deg;
    pointing_.check_azimuth = tracker.range.check_azimuth;
  } else if (tracker.has_range()) {
    lds_.emplace();
  }
}

bool SensorPipeline::has(Channel channel) const {
  switch (channel) {
    case Channel::kPose:
      return pose_.has_value();
    case Channel::kPosition:
      return position_.has_value();
    case Channel::kRange:
      return lds_.has_value() || sentences_.has_value();
  }
  return false;
}

SensorPipeline::Nmea* SensorPipeline::NmeaOf(Channel channel) {
  if (channel == Channel::kPose && pose_) return &*pose_;
  if (channel == Channel::kPosition && position_) return &*position_;
  return nullptr;
}

void SensorPipeline::Feed(Channel channel, std::string_view bytes, bool end_of_message,
                          std::int64_t receive_ns) {
  receive_ns_ = receive_ns;
  Expire(receive_ns);
  if (channel == Channel::kRange) {
    FrameRange(bytes, end_of_message, false);
    return;
  }
  Nmea* n = NmeaOf(channel);
  if (n == nullptr) return;
  auto handler = [&](std::string_view line, const nmea::ParseOutcome& o) {
    sink_->OnLine(channel, line, receive_ns_);
    OnNmeaLine(channel, n, line, o);
  };
  n->parser.Feed(bytes, handler);
  // A datagram is a whole message: its last sentence ends with it.
  if (end_of_message && !bytes.empty() && bytes.back() != '\n' && bytes.back() != '\r') {
    n->parser.Feed("\n", handler);
  }
  SyncNmeaCounters(n);
}

void SensorPipeline::FeedLine(Channel channel, std::string_view line, std::int64_t receive_ns) {
  std::string framed(line);
  framed += '\n';
  Feed(channel, framed, false, receive_ns);
}

void SensorPipeline::EndOfStream(Channel channel) {
  if (channel == Channel::kRange) {
    if (has(Channel::kRange)) {
      FrameRange({}, false, true);
      sink_->OnEndOfStream(channel, receive_ns_);
    }
    return;
  }
  Nmea* n = NmeaOf(channel);
  if (n == nullptr) return;
  n->parser.Finish([&](std::string_view line, const nmea::ParseOutcome& o) {
    sink_->OnLine(channel, line, receive_ns_);
    OnNmeaLine(channel, n, line, o);
  });
  sink_->OnEndOfStream(channel, receive_ns_);
  NmeaSamples samples;
  n->assembler.Finish(&samples);
  OnNmeaSamples(samples);
  SyncNmeaCounters(n);
}

void SensorPipeline::FrameRange(std::string_view bytes, bool end_of_message, bool end_of_stream) {
  if (lds_) {
    const auto on_line = [&](std::string_view line, const LdsParseOutcome& o) {
      sink_->OnLine(Channel::kRange, line, receive_ns_);
      OnLdsLine(line, o);
    };
    end_of_stream ? lds_->Finish(on_line) : lds_->Feed(bytes, end_of_message, on_line);
  } else if (sentences_) {
    const auto on_line = [&](std::string_view line, bool too_long) {
      sink_->OnLine(Channel::kRange, line, receive_ns_);
      OnRangefinderLine(line, too_long);
    };
    end_of_stream ? sentences_->Finish(on_line) : sentences_->Feed(bytes, end_of_message, on_line);
  }
}

void SensorPipeline::Expire(std::int64_t now_ns) {
  if (!has(Channel::kRange) && aligner_.pending_ranges() == 0) return;
  const auto max_wait_ns = static_cast<std::int64_t>(std::llround(tracker_.max_wait_s * 1e9));
  std::vector<AlignedSighting> out;
  aligner_.Expire(now_ns - max_wait_ns, &out);
  Publish(out);
}

void SensorPipeline::Flush() {
  std::vector<AlignedSighting> out;
  aligner_.Flush(&out);
  Publish(out);
}

void SensorPipeline::OnNmeaLine(Channel channel, Nmea* n, std::string_view line,
                                const nmea::ParseOutcome& outcome) {
  if (outcome.ok()) {
    NmeaSamples samples;
    const std::string before = n->assembler.last_rejection();
    const NmeaPoseCounters counts = n->assembler.counters();
    n->assembler.Add(*outcome.sentence, &samples);
    const NmeaPoseCounters& now = n->assembler.counters();
    if (now.no_height_rejected + now.no_geoid_rejected !=
        counts.no_height_rejected + counts.no_geoid_rejected) {
      sink_->OnWarning("nmea_pose_rejected", n->assembler.last_rejection(), line);
    }
    OnNmeaSamples(samples);
    return;
  }
  const nmea::Rejection& r = outcome.rejection;
  if (r.kind == nmea::RejectKind::kChecksum || r.kind == nmea::RejectKind::kMalformed) {
    sink_->OnWarning(
        r.kind == nmea::RejectKind::kChecksum ? "nmea_checksum_error" : "nmea_malformed",
        fmt::format("{} NMEA {}", ChannelName(channel), r.reason), line);
  }
}

void SensorPipeline::OnNmeaSamples(const NmeaSamples& samples) {
  if (samples.empty()) return;
  std::vector<AlignedSighting> sightings;
  const bool at_attitude_rate = tracker_.pose_sample_rate == PoseSampleRate::kAttitude;
  for (const AttitudeSample& a : samples.attitudes) {
    aligner_.AddAttitude(a, &sightings);
    if (at_attitude_rate) aligner_.RequestPose(aligner_.CorrectedPoseStampNs(a.stamp_ns));
  }
  for (const PositionFix& f : samples.fixes) {
    aligner_.AddPosition(f, &sightings);
    if (!at_attitude_rate || aligner_.options().fixed_attitude) {
      aligner_.RequestPose(aligner_.CorrectedPositionStampNs(f.sensor, f.stamp_ns));
    }
  }
  sink_->OnCount(counter::kAttitudeSamplesIn, samples.attitudes.size());
  sink_->OnCount(counter::kPositionFixesIn, samples.fixes.size());
  Publish(sightings);
}

void SensorPipeline::OnLdsLine(std::string_view line, const LdsParseOutcome& outcome) {
  if (outcome.kind == LdsLineKind::kIgnored) {
    sink_->OnCount(counter::kLdsIgnoredLines, 1);
    return;
  }
  if (outcome.kind == LdsLineKind::kMalformed) {
    sink_->OnCount(counter::kLdsMalformed, 1);
    sink_->OnWarning("lds_malformed",
                     "LDS line '" + PrintableExcerpt(line, 40) + "': " + outcome.error, line);
    return;
  }
  RangeReading range;
  range.stamp_ns = receive_ns_;
  range.range_m = outcome.reading->range_m;
  range.signal_strength = outcome.reading->signal_strength.value_or(-1.0);
  range.sigma_range_m = tracker_.range.sigma_range_m;
  range.reference_id = outcome.reading->reference_id;
  range.target_id = outcome.reading->target_id;
  AddRange(range);
}

void SensorPipeline::OnRangefinderLine(std::string_view line, bool too_long) {
  const RangefinderOutcome outcome =
      too_long
          ? RangefinderOutcome{RangefinderKind::kMalformed,
                               std::nullopt,
                               {},
                               fmt::format("sentence longer than {} bytes (skipped to its end)",
                                           kMaxRangefinderSentenceLength)}
          : ParseRangefinderSentence(rangefinder_format_, line);
  const char* address = RangefinderAddress(rangefinder_format_);
  switch (outcome.kind) {
    case RangefinderKind::kIgnored:
      sink_->OnCount(counter::kRangefinderIgnoredLines, 1);
      return;
    case RangefinderKind::kOtherMessage:
      sink_->OnCount(counter::kRangefinderOtherMessages, 1);
      return;
    case RangefinderKind::kChecksum:
    case RangefinderKind::kMalformed:
    case RangefinderKind::kNoRange: {
      const bool checksum = outcome.kind == RangefinderKind::kChecksum;
      const bool no_range = outcome.kind == RangefinderKind::kNoRange;
      sink_->OnCount(checksum   ? counter::kRangefinderChecksumErrors
                     : no_range ? counter::kRangefinderNoRange
                                : counter::kRangefinderMalformed,
                     1);
      sink_->OnWarning(checksum   ? "rangefinder_checksum_error"
                       : no_range ? "rangefinder_no_range"
                                  : "rangefinder_malformed",
                       fmt::format("{} sentence '{}': {}", address, PrintableExcerpt(line, 40),
                                   no_range ? "no slope distance, no range (" + outcome.error + ")"
                                            : outcome.error),
                       line);
      return;
    }
    case RangefinderKind::kReading:
      break;
  }
  const RangefinderReading& reading = *outcome.reading;
  sink_->OnCount(counter::kRangefinderSentencesOk, 1);
  RangeReading range;
  range.stamp_ns = receive_ns_;
  range.range_m = reading.slope_distance_m;
  range.sigma_range_m = tracker_.range.sigma_range_m;
  range.device_azimuth_deg = reading.azimuth_deg;
  range.device_inclination_deg = reading.inclination_deg;
  if (!CanCheckPointing(range)) sink_->OnCount(counter::kRangefinderNoPointing, 1);
  AddRange(range);
}

bool SensorPipeline::CanCheckPointing(const RangeReading& range) const {
  return range.device_inclination_deg.has_value() &&
         (range.device_azimuth_deg.has_value() || !pointing_.check_azimuth);
}

void SensorPipeline::AddRange(const RangeReading& range) {
  RangeReading corrected = range;
  corrected.stamp_ns = aligner_.CorrectedRangeStampNs(range.stamp_ns);
  sink_->OnRange(corrected);
  if (!pose_ && !position_) return;  // ranges only: no Observation can be made
  std::vector<AlignedSighting> sightings;
  aligner_.AddRange(range, &sightings);
  Publish(sightings);
}

void SensorPipeline::SyncNmeaCounters(Nmea* n) {
  const nmea::StreamCounters& s = n->parser.counters();
  const NmeaPoseCounters& a = n->assembler.counters();
  auto sync = [&](const char* name, std::uint64_t now_value, std::uint64_t* seen) {
    sink_->OnCount(name, now_value - *seen);
    *seen = now_value;
  };
  sync(counter::kNmeaSentencesOk, s.sentences_ok, &n->seen_stream.sentences_ok);
  sync(counter::kNmeaChecksumErrors, s.checksum_errors, &n->seen_stream.checksum_errors);
  sync(counter::kNmeaMalformed, s.malformed, &n->seen_stream.malformed);
  sync(counter::kNmeaUnsupported, s.unsupported, &n->seen_stream.unsupported);
  sync(counter::kNmeaNoFixSkipped, s.no_fix_skipped, &n->seen_stream.no_fix_skipped);
  sync(counter::kNmeaEmptyFieldSkipped, s.empty_field_skipped, &n->seen_stream.empty_field_skipped);
  sync(counter::kNmeaUndatedSkipped, a.undated_skipped, &n->seen_pose.undated_skipped);
  sync(counter::kNmeaNoHeightRejected, a.no_height_rejected, &n->seen_pose.no_height_rejected);
  sync(counter::kNmeaNoGeoidRejected, a.no_geoid_rejected, &n->seen_pose.no_geoid_rejected);
  sync(counter::kNmeaGstMatched, a.gst_matched, &n->seen_pose.gst_matched);
  sync(counter::kNmeaRmcVelocityMatched, a.rmc_velocity_matched,
       &n->seen_pose.rmc_velocity_matched);
}

void SensorPipeline::Publish(const std::vector<AlignedSighting>& sightings) {
  std::vector<PoseReading> poses;
  aligner_.TakePoses(&poses);
  for (const PoseReading& pose : poses) sink_->OnPose(pose);
  const AlignerCounters& a = aligner_.counters();
  sink_->OnCount(counter::kNmeaNoAttitudeRejected,
                 a.pose_queries_rejected - seen_aligner_.pose_queries_rejected);
  sink_->OnCount(counter::kRangesRejectedNoAttitude,
                 a.rejected_no_attitude - seen_aligner_.rejected_no_attitude);
  sink_->OnCount(counter::kRangesRejectedNoPosition,
                 a.rejected_no_position - seen_aligner_.rejected_no_position);
  sink_->OnCount(counter::kPosesOutOfOrder,
                 a.poses_out_of_order - seen_aligner_.poses_out_of_order);
  sink_->OnCount(counter::kPosesDuplicate, a.poses_duplicate - seen_aligner_.poses_duplicate);
  if (a.rejected_no_pose != seen_aligner_.rejected_no_pose) {
    sink_->OnCount(counter::kRangesRejectedNoPose,
                   a.rejected_no_pose - seen_aligner_.rejected_no_pose);
    sink_->OnWarning(
        "range_rejected_no_pose",
        fmt::format("range rejected: {} (attitude.max_gap_s {} s, position.max_gap_s {} s)",
                    a.rejected_no_attitude != seen_aligner_.rejected_no_attitude
                        ? "no attitude sample on both sides"
                        : "no position fix on both sides",
                    aligner_.options().attitude_max_gap_s, aligner_.options().position_max_gap_s),
        "");
  }
  seen_aligner_ = a;
  const SightingSigmas& d = tracker_.default_sigmas;
  auto sigma = [](double value, double fallback) { return value < 0.0 ? fallback : value; };
  for (const AlignedSighting& s : sightings) {
    Observation o;
    o.stamp_s = static_cast<double>(s.range.stamp_ns) * 1e-9;
    o.tracker_id = tracker_.tracker_id;
    o.observer = s.pose.position;
    o.attitude = s.pose.attitude;
    o.range_m = s.range.range_m;
    ObservationFlags flags;
    if (!s.range.reference_id.empty()) {
      o.reference_id = s.range.reference_id;
    } else if (!s.range.target_id.empty()) {
      o.target_id = s.range.target_id;
      o.common_target = true;
    } else if (!tracker_.target_id.empty()) {
      o.target_id = tracker_.target_id;
    }
    o.sigma.position_m = sigma(s.pose.sigma_position_m, d.position_m);
    o.sigma.heading_rad = sigma(s.pose.sigma_heading_rad, d.heading_rad);
    o.sigma.pitch_rad = sigma(s.pose.sigma_pitch_rad, d.pitch_rad);
    o.sigma.roll_rad = sigma(s.pose.sigma_roll_rad, d.roll_rad);
    o.sigma.range_m = sigma(s.range.sigma_range_m, d.range_m);
    flags.pose_extrapolated = s.extrapolated;
    flags.weak_signal = IsWeak(s.range.signal_strength, tracker_.range.weak_signal_below);
    if (CanCheckPointing(s.range)) {
      const PointingCheckResult check =
          CheckPointing(s.pose.attitude, s.range.device_azimuth_deg.value_or(0.0),
                        *s.range.device_inclination_deg, pointing_);
      sink_->OnCount(counter::kPointingChecked, 1);
      if (check.mismatch) {
        flags.pointing_mismatch = true;
        sink_->OnCount(counter::kPointingMismatch, 1);
        sink_->OnWarning(
            "pointing_mismatch",
            fmt::format("rangefinder azimuth {:.1f} deg (declination {:.1f} deg), inclination "
                        "{:.1f} deg differ from the INS/GPS beam by {:.1f} / {:.1f} deg (bound "
                        "{:.1f} deg): sighting flagged OBS_POINTING_MISMATCH, kept as measured",
                        s.range.device_azimuth_deg.value_or(0.0), pointing_.declination_deg,
                        *s.range.device_inclination_deg, check.azimuth_difference_deg,
                        check.elevation_difference_deg, pointing_.bound_deg),
            "");
      }
    }
    ++observations_;
    if (s.extrapolated) sink_->OnCount(counter::kObservationsExtrapolated, 1);
    sink_->OnObservation(o, s.range.stamp_ns, flags);
  }
}

}  // namespace ldst::ingest
