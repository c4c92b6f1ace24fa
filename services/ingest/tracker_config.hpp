#pragma once
// One tracker's configuration (the elements of the config file's "trackers"), without DDS:
// ldst-ingest and `ldst observations` both read it. HelpText() (ingest_config.hpp) documents
// every member.

#include <cstdint>
#include <limits>
#include <string>

#include "aligner.hpp"
#include "base/result.hpp"
#include "io/json.hpp"
#include "model/observation.hpp"
#include "nmea_pose.hpp"
#include "sim/scenario.hpp"
#include "transport.hpp"

namespace ldst::ingest {

/// How fast a recorded or simulated session is played: at recorded speed times `factor`, or
/// as fast as the matched readers acknowledge (`max`).
struct Pace {
  bool max = false;
  double factor = 1.0;  ///< > 0; 1 = realtime
};
/// "realtime" | "max" | a factor > 0 ("2", "0.5", "10x").
Result<Pace> ParsePace(const std::string& text);
std::string PaceText(const Pace& pace);

enum class SourceKind { kSim, kReplay, kSensors };
const char* SourceKindName(SourceKind kind);

struct SimSourceConfig {
  std::string scenario_spec = "paper:12";  ///< "paper:N" or a scenario JSON file
  sim::Scenario scenario;                  ///< loaded from scenario_spec
  bool scenario_loaded = false;
  std::uint64_t seed = 1;
  Pace speed;  ///< realtime by default
  bool publish_references = false;
  std::int64_t session_start_ns = 0;  ///< stamp of stamp_s = 0; 0 = the start time
};

struct ReplaySourceConfig {
  std::string path;                   ///< observations CSV (common/io/sightings_csv.hpp)
  Pace speed;                         ///< realtime by default
  std::int64_t session_start_ns = 0;  ///< stamp of stamp_s = 0; 0 = the start time
  std::string select_tracker_id;      ///< only rows of this tracker; "" = all (one tracker)
};

/// An NMEA receiver: the INS/GPS unit ("pose": attitude and, unless a separate "position"
/// receiver is configured, fixes) or a separate GNSS receiver ("position": fixes only).
struct PoseSourceConfig {
  std::string format = "nmea";  ///< "" = this channel is absent
  TransportConfig transport;
  double latency_offset_s = 0.0;  ///< this receiver's stamps are this late
  NmeaPoseOptions nmea;           ///< nmea.geoid is resolved by the service from `geoid`
  std::string geoid = "auto";     ///< "auto" | "none" | path of a .gtx or GeographicLib .pgm
};

struct RangeSourceConfig {
  /// "lds" (lds_line.hpp), "pltit" (TruPulse) or "ptnla" (LaserAce): rangefinder_sentence.hpp.
  /// No auto-detection: a channel reads the one format it is configured for.
  std::string format = "lds";
  TransportConfig transport;
  double latency_offset_s = 0.0;  ///< LDS readings are taken this long before they arrive
  double sigma_range_m = -1.0;    ///< 1-sigma of the RangeSample; negative = unknown
  /// A reported signal strength below this flags the sighting OBS_WEAK_SIGNAL (device units);
  /// NaN (the default) = never flagged. Ranges without a reported strength are never flagged.
  double weak_signal_below = std::numeric_limits<double>::quiet_NaN();
  /// Rangefinder formats: the device's azimuth (+ declination_deg) or inclination more than this
  /// off the INS/GPS beam direction flags the sighting OBS_POINTING_MISMATCH (degrees, > 0).
  double pointing_check_deg = 5.0;
  /// Magnetic declination added to the device's compass azimuth (degrees, east positive); 0 when
  /// the device already applies it (it then sends true azimuths).
  double declination_deg = 0.0;
  /// false for a device without a compass (a TruPulse 200 sends azimuth 0.00 always): the
  /// pointing check then compares the inclination only.
  bool check_azimuth = true;
};

/// Whether a range's reported signal strength (negative = not reported) is below `threshold`.
inline bool IsWeak(double signal_strength, double threshold) {
  return signal_strength >= 0 && signal_strength < threshold;
}

/// Which instants get a PoseSample: every GNSS fix, or every attitude sample.
enum class PoseSampleRate { kFix, kAttitude };

struct TrackerConfig {
  std::string tracker_id = "tracker-1";
  std::string target_id;  ///< Observation.target_id of LDS sightings without ref=
  SourceKind source = SourceKind::kSim;
  SimSourceConfig sim;
  ReplaySourceConfig replay;
  PoseSourceConfig pose;
  PoseSourceConfig position;  ///< separate GNSS receiver; format "" (default) = none
  RangeSourceConfig range;
  AlignerOptions alignment;  ///< latencies copied from pose/position/range
  PoseSampleRate pose_sample_rate = PoseSampleRate::kFix;
  /// A range is decided at the latest this long after its stamp (covers a 1 Hz fix gap).
  double max_wait_s = 2.0;
  /// Sigmas an Observation gets where its sensor reported none (SightingSigmas units: m, rad).
  SightingSigmas default_sigmas;

  bool has_pose() const { return !pose.format.empty(); }
  bool has_position() const { return !position.format.empty(); }
  bool has_range() const { return !range.format.empty(); }
};

/// One element of the config file's "trackers" array -> a tracker (its sim scenario is not
/// loaded here: IngestConfig does that). `where` names the element in errors.
Status ReadTrackerJson(const io::JsonValue& json, const std::string& where, TrackerConfig* t);

}  // namespace ldst::ingest
