#pragma once
// SensorPipeline: one tracker's sensor path, with no DDS and no sockets inside, so that the live
// service, the replay of a recording and `ldst observations` run exactly the same code:
//
//   pose bytes     -> NmeaStreamParser -> NmeaPoseAssembler -> attitude samples (+ fixes)
//   position bytes -> NmeaStreamParser -> NmeaPoseAssembler -> fixes (a separate receiver)
//   range bytes    -> LdsLineFramer    -> RangeReading (stamped receive_ns - latency)
//                  or LineFramer -> ParseRangefinderSentence (range format "pltit" / "ptnla")
//   samples + ranges -> PoseRangeAligner -> Observation (each stream interpolated at the range)
//                                       -> pointing check of a rangefinder's compass reading
//                                       -> PoseSample poses at the fix or the attitude rate
//
// Every framed line goes to PipelineSink::OnLine first (the recorder), then to its parser.
// Time: receive_ns is the UTC ns at which the chunk was read (live) or the recorded stamp
// (replay); ranges are stamped with it and pending ranges expire against it, so a replay with
// the recorded stamps makes the same decisions in the same order as the live run.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "aligner.hpp"
#include "lds_line.hpp"
#include "line_framer.hpp"
#include "model/observation.hpp"
#include "nmea/geoid.hpp"
#include "nmea/stream_parser.hpp"
#include "nmea_pose.hpp"
#include "pointing_check.hpp"
#include "rangefinder_sentence.hpp"
#include "readings.hpp"
#include "tracker_config.hpp"

namespace ldst::ingest {

/// How an Observation was made (the service maps these onto Observation.flags).
struct ObservationFlags {
  bool pose_extrapolated = false;
  bool weak_signal = false;
  bool pointing_mismatch = false;  ///< OBS_POINTING_MISMATCH (pointing_check.hpp)
};

/// What a pipeline hands out. Counters arrive as increments of ingest_counters.hpp names.
class PipelineSink {
 public:
  virtual ~PipelineSink() = default;
  /// A raw input line as framed (CR/LF removed), before it is parsed.
  virtual void OnLine(Channel channel, std::string_view line, std::int64_t receive_ns) = 0;
  /// The channel's input ended (a file read to its end), after its last line.
  virtual void OnEndOfStream(Channel channel, std::int64_t receive_ns) = 0;
  /// A pose for PoseSample (stamp latency-corrected).
  virtual void OnPose(const PoseReading& pose) = 0;
  /// A range for RangeSample (stamp latency-corrected).
  virtual void OnRange(const RangeReading& range) = 0;
  /// A fused sighting; stamp_ns is the range's corrected stamp (exact, not via stamp_s).
  virtual void OnObservation(const Observation& observation, std::int64_t stamp_ns,
                             ObservationFlags flags) = 0;
  virtual void OnCount(const char* counter, std::uint64_t n) = 0;
  /// Something a user should hear of: event name, a sentence, the offending line if any.
  virtual void OnWarning(std::string_view event, const std::string& message,
                         std::string_view line) = 0;
};

class SensorPipeline {
 public:
  /// `geoid` / `position_geoid`: the pose / position receiver's geoid models (not owned; null =
  /// GGA separation only). `sink` must outlive the pipeline.
  SensorPipeline(const TrackerConfig& tracker, const nmea::GeoidModel* geoid,
                 const nmea::GeoidModel* position_geoid, PipelineSink* sink);

  /// A chunk of a channel, read at receive_ns (UTC). `end_of_message`: a whole datagram, so its
  /// last line ends with it.
  void Feed(Channel channel, std::string_view bytes, bool end_of_message, std::int64_t receive_ns);
  /// One recorded line, fed as the framer would have produced it.
  void FeedLine(Channel channel, std::string_view line, std::int64_t receive_ns);
  /// The channel's input ended: its last unterminated line is parsed and its fixes emitted.
  void EndOfStream(Channel channel);
  /// Decides the pending ranges older than now_ns - max_wait_s.
  void Expire(std::int64_t now_ns);
  /// Decides everything still pending (end of the session).
  void Flush();

  bool has(Channel channel) const;
  const TrackerConfig& tracker() const { return tracker_; }
  std::uint64_t observations() const { return observations_; }
  const AlignerCounters& aligner_counters() const { return aligner_.counters(); }

 private:
  struct Nmea {
    nmea::NmeaStreamParser parser;
    NmeaPoseAssembler assembler;
    nmea::StreamCounters seen_stream;
    NmeaPoseCounters seen_pose;
    explicit Nmea(NmeaPoseOptions options) : assembler(options) {}
  };

  void OnNmeaLine(Channel channel, Nmea* n, std::string_view line,
                  const nmea::ParseOutcome& outcome);
  void OnNmeaSamples(const NmeaSamples& samples);
  void OnLdsLine(std::string_view line, const LdsParseOutcome& outcome);
  void OnRangefinderLine(std::string_view line, bool too_long);
  void AddRange(const RangeReading& range);
  /// A rangefinder range carries what the pointing check needs (the inclination, and the
  /// azimuth unless check_azimuth is off).
  bool CanCheckPointing(const RangeReading& range) const;
  void FrameRange(std::string_view bytes, bool end_of_message, bool end_of_stream);
  void SyncNmeaCounters(Nmea* n);
  void Publish(const std::vector<AlignedSighting>& sightings);
  Nmea* NmeaOf(Channel channel);

  const TrackerConfig& tracker_;
  PipelineSink* sink_;
  std::optional<Nmea> pose_;
  std::optional<Nmea> position_;
  std::optional<LdsLineFramer> lds_;
  std::optional<LineFramer> sentences_;  ///< range format "pltit" / "ptnla"
  RangefinderFormat rangefinder_format_ = RangefinderFormat::kPltit;  ///< with sentences_
  PointingCheckOptions pointing_;
  PoseRangeAligner aligner_;
  std::int64_t receive_ns_ = 0;
  AlignerCounters seen_aligner_;
  std::uint64_t observations_ = 0;
};

/// The aligner options of a tracker: its alignment section, latencies from its channels and
/// the constant attitude of "attitude": "fixed".
AlignerOptions AlignerOptionsOf(const TrackerConfig& tracker);

}  // namespace ldst::ingest
